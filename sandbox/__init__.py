"""Base-action sandbox: a differential-wheeled robot discovers its base actions.

Reproduces "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor
Values", Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

Layers, bottom up (tests/test_house_rules.py checks them: nothing imports upward, no import
cycle). The paper's wing:
    world, algorithm, params, readings, fragments, files, limits, scales, manifest, workers, locks
                        physics (sec 3.1), the algorithm (sec 2) with Table 1, its
                        alternative readings and the fragment types, atomic writes, bounds
                        and DT, the scale tables, MANIFEST.json, worker pools, lock files
    experiment, episodes                    trials and their results; the one play loop
    analysis, motion, effects, verdicts, bootstrap, intervals, claims, records, store, render/
                        eqs 20-21 and summaries, what a fragment does to the robot,
                        statistics and the seven claims, the one results store (records: its
                        format and reader),
                        drawing the world and GIFs
    style, voice, plots/, slider_grid       palette and labels, every verdict in words,
                                            paper figures, the stored r_r x l_u grid (read)
    reproduce, sweep, gifs/, widgets/, notebook, claims_tables, lessons/
                                            section 3, grids, GIFs, panels, notebook helpers
The studies shelf, ``studies/`` (beyond the paper; it imports the wing, never the reverse):
    actions/, tasks, env, protocols, slider_grid_maker; gym, protocol3; transfer/
The front doors, above both:
    bench, export; cli, parser, __main__
"""

__version__ = "0.1.0"
