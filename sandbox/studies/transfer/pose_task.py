"""The learner's view of a transfer task: the robot's discretised pose and the box regions.

``PoseTask``  a ``transfer.tasks.TransferTask`` on the one environment (``studies.env.TaskEnv``)
              with state "pose": the pose grid's cell and heading sector (``env.PoseGrid``,
              docs/transfer.md, section 4: 1 m cells, 8 sectors of 45°) times the bin of s(t),
              583,200 states; one whole fragment of an ``actions.FragmentSet`` per action,
              stopped at the goal step. Box tasks: +1 and terminal at the goal step; novelty: +1
              per s(t) not seen since the reset (``tasks.Novelty``), never terminal.
"""

from __future__ import annotations

from ..actions import FragmentSet
from ..env import PoseGrid, TaskEnv
from ...experiment import DEFAULT_SETTING, setting
from ...world import WorldParams
from .tasks import TransferTask

__all__ = ["PoseTask"]


class PoseTask(TaskEnv):
    """A transfer task for a learner over whole fragments (``env.SmdpTask``).

    state = pose_index * n_bins + bin of s(t). ``reset(limit_steps)`` starts an episode of at
    most ``limit_steps`` physics steps (default: the task's limit; the training budget cuts the
    last one) from the built start; ``step(k)`` plays fragment k whole (cut at the limit,
    stopped at the goal step). ``starts``: each episode's start instead (``varied.py``).
    """

    def __init__(self, task: TransferTask, fragment_set: FragmentSet, grid: PoseGrid = PoseGrid(),
                 params: WorldParams | None = None, sample_every: int = 0, *, starts=None):
        super().__init__(params if params is not None else setting(DEFAULT_SETTING).world(),
                         fragment_set, state="pose", goal=task.goal, novelty=task.goal is None,
                         limit_steps=task.time_limit_steps, grid=grid, starts=starts,
                         sample_every=sample_every)
        self.task = task
