"""Base-action sandbox: a differential-wheeled robot discovers its base actions.

Reproduces "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor
Values", Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

Floors (nothing imports upward):
    world.py, algorithm.py   the pymunk world (sec 3.1) / the paper's algorithm (sec 2)
    experiment.py, render.py the trial loop and results on disk / drawing, animations, GIFs
    analysis.py              cover rate (eq 20), motion vectors (eq 21), heat maps, summaries
    plots.py, store.py       one function per paper figure / the resumable trial store
    reproduce.py, widgets.py the paper's protocol, demo and run / notebook panels
    cli.py                   python -m sandbox demo | run | reproduce | gif | bench
"""

__version__ = "0.1.0"
