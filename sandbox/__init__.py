"""Base-action sandbox: a differential-wheeled robot discovers its base actions.

Reproduces "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor
Values", Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

    world.py       the pymunk world (section 3.1, Figs 4-5)
    algorithm.py   the paper's algorithm (section 2, eqs 1-19)
    experiment.py  the trial loop, parallel trials, results on disk
"""

__version__ = "0.1.0"
