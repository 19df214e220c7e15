"""Base-action sandbox: a differential-wheeled robot discovers its base actions.

Reproduces "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor
Values", Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

Floors (nothing imports upward):
    world.py, algorithm.py, files.py   the pymunk world (sec 3.1) / the algorithm (sec 2) / atomic writes
    experiment.py, render.py           the trial loop, results on disk / drawing, animations, GIFs
    analysis.py, actions.py            eqs 20-21, heat maps, summaries / the discovered base action set
    plots.py, store.py, gym.py         paper figures / the resumable trial store / Gymnasium (extra)
    reproduce.py, sweep.py, widgets.py, gifs.py, downstream.py   protocols and notebook panels
    cli.py                             python -m sandbox ... (parsing only)
"""

__version__ = "0.1.0"
