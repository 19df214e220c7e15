"""Base-action sandbox: a differential-wheeled robot discovers its base actions.

Reproduces "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor
Values", Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

Floors, bottom up (docs/decisions.md, "The code's layout"; nothing imports upward, no import
cycle, tests/test_house_rules.py):
    world, algorithm, params, readings, fragments, files, limits, manifest, workers, locks
                        physics (sec 3.1), the algorithm (sec 2) with Table 1, its
                        alternative readings and the fragment types, atomic writes, bounds
                        and DT, MANIFEST.json, worker pools, lock files
    experiment, episodes                    trials and their results; the one play loop
    analysis, motion, verdicts, bootstrap, claims, store, run_folder, render/, actions/, tasks
                        eqs 20-21 and summaries, statistics and the seven claims, the trial
                        store and run --out, drawing the world and GIFs, the base action
                        set, the tasks
    style, voice, plots/, gym, downstream/  palette and labels, every verdict in words,
                                            paper figures, Gymnasium, the base action set
                                            reused by Q-learning
    reproduce, fidelity, protocol2, sweep, slider_grid, gifs, widgets/, notebook, lessons
                                            protocols, panels, the students' task answers
    bench; cli                              the benchmark; python -m sandbox (parsing only)
"""

__version__ = "0.1.0"
