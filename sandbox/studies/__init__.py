"""The studies shelf: everything this sandbox does beyond the paper.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

The paper's wing (``sandbox/`` above this package: the world, the algorithm, the trial loop,
eqs 20-21, plots, render, panels, notebook helpers) never imports from here; the studies
import the wing. The command line, the benchmark and the course pack (``cli``, ``parser``,
``bench``, ``export``) sit above both.

    protocols, protocol3            the pre-registered claims protocols 1-2 (one table of
                                    stages) and 3 (docs/protocol.md, docs/decisive-test.md)
    slider_grid_maker               the r_r x l_u grid the grid panel reads (docs/slider_grid.md)
    actions/                        the discovered base action set as a product: groups,
                                    names, its JSON (docs/actions.md)
    tasks, gym                      box tasks and the Gymnasium environment (docs/gym.md)
    env                             one environment over the world for every learner (TaskEnv)
    transfer/                       the transfer study (docs/transfer.md) and its paper-sensor
                                    option, the first downstream test (docs/downstream.md)
"""
