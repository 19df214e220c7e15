"""Base-action sandbox: a differential-wheeled robot discovers its base actions.

Reproduces "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor
Values", Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

Floors, bottom up (../shared/DESIGN.md; nothing imports upward, tests/test_house_rules.py):
    world, algorithm, files, limits, manifest, workers   physics (sec 3.1) / the algorithm
                                         (sec 2) / atomic writes, bounds, MANIFEST.json, pools
    experiment, episodes                 the one loop that joins them; trials, results on disk
    analysis, verdicts, store, render/, actions   eqs 20-21, statistics, the trial store,
                                         drawing and GIFs, the discovered base action set
    plots/, claims_map, gym, downstream/ paper figures / Gymnasium (extra) / future work
    reproduce, fidelity, sweep, slider_grid, gifs   protocols
    widgets, notebook, grid_panel, how_many_seeds   notebook panels and text
    bench; cli                           the benchmark; python -m sandbox ... (parsing only)
"""

__version__ = "0.1.0"
