"""Does the discovered set transfer? The paper's purpose tested across tasks and learners.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161: the abstract's "usable universally"
and "interoperability among multiple tasks and machine learning methods"; section 5 leaves the
test to future work. The pre-registration, committed before any run: docs/transfer.md.

    tasks.py    TransferTask, TASKS (four box-to-region tasks and novelty), reachability
    sets.py     the K = 8 sets: A's base action set, A' most played, random f_rnd, hand-designed
    env.py      PoseTask (on ``studies.env.TaskEnv``): the state sees the robot's cell and heading and the box regions
    learner.py  BudgetParams, tabular SMDP Q-learning on a physics-time budget, TransferRun
    deep.py     SB3 DQN over FragmentActions and PPO on raw wheel control (extra "deep")
    records.py  LearnJob, LEARNING_RUNS: learning runs as entries of the one store (store.Store)
    table.py    Values, the families of comparisons, the verdict table (verdicts.greater_family)
    figures.py  learning curves per task, the greedy policy's GIF
    outputs.py  what the command writes; study.py  scales, plan, jobs, run_transfer
    notebook.py the answers of notebook 08's tasks, from the committed results
    varied.py   protocol 2's starts that vary (StartDistribution), VariedPoseTask on the cheap
                reset (World.reset_in_place), its learner schedule, its reachability check
    study2.py   protocol 2 (docs/transfer.md, "Protocol 2"): sets by one rule, jobs, the pooled
                endpoint per source seed, the pilot's sizes, the decision, run / status

Layer: the top of the studies shelf (it uses store, verdicts, downstream, plots, render, gym).
"""

from .tasks import BOX_TASKS, NOVELTY, TASKS, TransferTask, reachability
from .sets import K, SET_NAMES, a_set, aprime_set, hand_set, random_set_for, source_jobs
from .env import PoseTask
from .learner import BudgetParams, TransferRun, auc_of, tabular_run
from .records import LEARNING_RUNS, LearnJob
from .table import Values, markdown, read_part, recompute, verdict_doc
from .study import SCALES, TransferScale, plan_transfer, run_transfer, stored_status

__all__ = ["TransferTask", "TASKS", "BOX_TASKS", "NOVELTY", "reachability", "K", "SET_NAMES",
           "a_set", "aprime_set", "hand_set", "random_set_for", "source_jobs", "PoseTask", "BudgetParams", "TransferRun", "auc_of", "tabular_run", "LearnJob",
           "LEARNING_RUNS", "Values", "markdown", "read_part", "recompute", "verdict_doc", "SCALES",
           "TransferScale", "plan_transfer", "run_transfer", "stored_status"]
