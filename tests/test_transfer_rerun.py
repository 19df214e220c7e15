"""A learning run of the first transfer study, rerun on today's code, repeats the curve that
``figures/transfer_values.npz`` stores for it, bit for bit (issue 29: the first study keeps
``World.reset()``; docs/transfer.md, P2.3). The hand-designed set needs no source trial, so
one run of 18,000 s of physics (about 15 s) is the whole check."""

from pathlib import Path

import numpy as np

from sandbox.studies.transfer import TASKS, BudgetParams, PoseTask, hand_set, tabular_run

VALUES = Path(__file__).resolve().parent.parent / "figures" / "transfer_values.npz"


def test_a_first_study_run_repeats_its_stored_curve():
    stored = np.load(VALUES)
    task = next(t for t in TASKS if t.name == "box1-north")
    fs = hand_set()
    row = np.flatnonzero((stored["learner"] == "tabular") & (stored["task"] == task.name)
                         & (stored["set"] == fs.name) & (stored["seed"] == 3))
    assert len(row) == 1
    run, _ = tabular_run(PoseTask(task, fs), BudgetParams(), np.random.default_rng(3))
    assert np.array_equal(run.points_s, stored["points_s"])
    assert np.array_equal(run.scores, stored["scores"][row[0]])
    assert run.auc == stored["auc"][row[0]] and run.final == stored["final"][row[0]]
