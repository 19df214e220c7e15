"""Downstream learning: the discovered base action set as the action set of a conventional learner.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, section 5: using the discovered set
as the base action set of a learner is left to future work. This package builds that step and
compares four action sets (A's discovered set, A' kept, hand-designed, random f_rnd) on one
box-pushing task with tabular SMDP Q-learning. The task, the state, the learner and the sets,
with the reasons for each choice: docs/decisions.md, "Downstream learning".

    task.py        TaskParams, BoxTask (on ``env.TaskEnv``): box 1 into region 2 within 60 s
    learner.py     LearnerParams, smdp_update, greedy_action, q_learning, LearningRun
    sets.py        EmptyActionSet and the four sets (each an ``actions.FragmentSet``);
                   build_sets, turn_command
    comparison.py  compare, Comparison (save / load), comparison_key, results_table (its figure,
                   ``plots.learning_figure``, is drawn in plots/learning.py)
    run.py         DownstreamScale, DOWNSTREAM_SCALES, plan_downstream, source_trial,
                   best_seed, greedy_record, run_downstream
    notebook.py    notebook_sets, sets_markdown, stored_tables (notebook 08; its live
                   panel is ``panel.DownstreamPanel``)

``run_downstream`` (``python -m sandbox downstream --out figures``) runs the source trials
(cached under ``runs/downstream/``), the comparison over seeds, and writes
``downstream_learning.png``, ``gif_downstream_policy.gif`` and ``gif_base_action_<k>.gif``.
Every name of these modules is exported here: ``from sandbox.studies.downstream import ...`` is the
import path (``FragmentSet``, the sets' type, is imported from ``sandbox.studies.actions``).
Layer: the studies shelf's second, with ``gym`` (it uses experiment, episodes, actions, tasks, render, plots);
the task rule is ``tasks.BoxToRegion`` and the greedy episode ``episodes.record_fragments``.
"""

from .task import BoxTask, TaskParams
from .learner import LearnerParams, LearningRun, greedy_action, q_learning, smdp_update
from .sets import (EmptyActionSet, build_sets, discovered_set, hand_designed_set, kept_set,
                   random_set, turn_command)
from .comparison import Comparison, compare, comparison_key, results_table
from .run import (DOWNSTREAM_SCALES, DownstreamPlan, DownstreamScale, _producer, best_seed,
                  greedy_record, plan_downstream, run_downstream, source_trial)
from .notebook import notebook_sets, sets_markdown, stored_tables

__all__ = ["EmptyActionSet", "TaskParams", "LearnerParams", "BoxTask",
           "smdp_update", "greedy_action", "q_learning", "LearningRun", "turn_command",
           "hand_designed_set", "random_set", "discovered_set", "kept_set", "Comparison",
           "compare", "comparison_key", "results_table", "greedy_record", "DownstreamScale",
           "DOWNSTREAM_SCALES", "source_trial", "build_sets", "best_seed", "DownstreamPlan",
           "plan_downstream", "run_downstream", "notebook_sets", "sets_markdown", "stored_tables"]
