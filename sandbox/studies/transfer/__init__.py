"""Does the discovered set transfer? The paper's purpose tested across tasks and learners.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161: the abstract's "usable universally"
and "interoperability among multiple tasks and machine learning methods"; section 5 leaves the
test to future work. The pre-registration: docs/transfer.md. Every learner plays the one
environment, ``studies.env.TaskEnv``; its paper-sensor option (the state is s(t) alone,
``python -m sandbox downstream``, docs/downstream.md) was the first study.

    tasks.py, sets.py   TransferTask, TASKS, reachability; the K = 8 sets (A, A', random f_rnd,
                        hand-designed) and the paper-sensor comparison's four (build_sets)
    pose_task.py        PoseTask: the robot's cell and heading and the box regions as state
    sensor_task.py      TaskParams, BoxTask: the paper's sensor s(t) (and the last action)
    learner.py          tabular SMDP Q-learning: q_learning over episodes (LearnerParams),
                        tabular_run over a physics-time budget (BudgetParams, TransferRun)
    sensor_comparison.py, downstream_run.py, sensor_panel.py
                        the paper-sensor comparison, its command, notebook 08's live panel
    deep.py             SB3 DQN over FragmentActions and PPO on raw control (extra "deep")
    records.py, table.py  learning runs in the one store; Values, the verdict table
    figures.py, outputs.py, study.py  curves and GIF; what the command writes; run_transfer
    notebook.py         the answers of notebook 08's tasks, from the committed results
    varied.py           protocol 2's starts that vary, VariedPoseTask on the cheap reset
    study2.py           protocol 2 (docs/transfer.md, "Protocol 2"): sets, jobs, the decision
    outputs2.py         its verdict's two committed files (transfer2_verdict.json, _differences.png)

Layer: the top of the studies shelf (it uses store, verdicts, env, plots, render, gym).
"""

from .tasks import BOX_TASKS, NOVELTY, TASKS, TransferTask, reachability
from .sets import K, SET_NAMES, a_set, aprime_set, hand_set, random_set_for, source_jobs
from .pose_task import PoseTask
from .learner import BudgetParams, TransferRun, auc_of, tabular_run
from .records import LEARNING_RUNS, LearnJob
from .table import Values, markdown, read_part, recompute, verdict_doc
from .study import SCALES, TransferScale, plan_transfer, run_transfer, stored_status

__all__ = ["TransferTask", "TASKS", "BOX_TASKS", "NOVELTY", "reachability", "K", "SET_NAMES",
           "a_set", "aprime_set", "hand_set", "random_set_for", "source_jobs", "PoseTask", "BudgetParams", "TransferRun", "auc_of", "tabular_run", "LearnJob",
           "LEARNING_RUNS", "Values", "markdown", "read_part", "recompute", "verdict_doc", "SCALES",
           "TransferScale", "plan_transfer", "run_transfer", "stored_status"]
