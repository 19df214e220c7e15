"""The paper-sensor task: bring a box into a region on the paper's world, one fragment per action.

``TaskParams`` (the task, validated) and ``BoxTask`` (the task on the one environment,
``env.TaskEnv``, which ``learner.q_learning`` drives). The state is the
paper's sensor, the bin of s(t), optionally with the last action played; the robot's pose is
hidden. The rule (box k's centre in region r) is ``tasks.BoxToRegion``, the one gym.py's
``task="box_to_region"`` uses; a fragment is played by ``TaskEnv.step``. Why this task
and this state: docs/decisions.md, "Downstream learning".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..env import TaskEnv
from ...experiment import DEFAULT_SETTING, setting
from ...limits import check_bool, check_int, check_real
from ..tasks import BoxToRegion, box_to_region, start_region
from ...world import WorldParams

if TYPE_CHECKING:
    from ..actions import FragmentSet

# --------------------------------------------------------------------------- parameters

def state_label(last_action: bool) -> str:
    """The learner's state in words: the sensor value s(t), with or without the last action."""
    return "s(t) + last action" if last_action else "s(t)"


@dataclass(frozen=True)
class TaskParams:
    """The box-pushing task. Validated on creation.

    box: index of the box to bring (0 = box 1, which starts 1 m north of the robot).
    goal_region: the region it must reach, 1..9 in keypad order (1 = north-west, Fig 4b).
    time_limit_steps: physics steps per episode (3000 x 0.02 s = 60 s); the episode is
        truncated there.
    goal_reward: reward R on reaching the goal (terminal).
    time_cost: reward per second of play, subtracted (>= 0; 0 = the discount alone).
    last_action: False (default): the state is the bin of s(t) alone (the paper's sensor);
        True: the bin and the last action played (none after a reset), one action of memory,
        729 x (K + 1) states. The robot's pose stays hidden either way.
    world: the physical constants (the paper's world by default).
    """

    box: int = 0
    goal_region: int = 2
    time_limit_steps: int = 3000
    goal_reward: float = 1.0
    time_cost: float = 0.0
    last_action: bool = False
    world: WorldParams = field(default_factory=lambda: setting(DEFAULT_SETTING).world())

    def __post_init__(self):
        if not isinstance(self.world, WorldParams):
            raise TypeError("world must be a WorldParams")
        check_int("box", self.box, 0)
        box_to_region(self.box, self.goal_region, self.world, region_name="goal_region")
        check_int("time_limit_steps", self.time_limit_steps, 1)
        check_real("goal_reward", self.goal_reward, 0.0, open_low=True)
        check_real("time_cost", self.time_cost, 0.0)
        object.__setattr__(self, "last_action", check_bool("last_action", self.last_action))

    @property
    def start_region(self) -> int:
        """The region the box starts in (read off the world's start layout)."""
        return start_region(self.world, self.box)

    @property
    def goal(self) -> BoxToRegion:
        """The rule: box ``box`` in region ``goal_region`` (``tasks.BoxToRegion``)."""
        return BoxToRegion(self.box, self.goal_region)

    def to_dict(self) -> dict:
        return {"box": self.box, "goal_region": self.goal_region,
                "time_limit_steps": self.time_limit_steps, "goal_reward": self.goal_reward,
                "time_cost": self.time_cost, "last_action": self.last_action,
                "world": self.world.to_dict()}

    @property
    def state_label(self) -> str:
        return state_label(self.last_action)


# --------------------------------------------------------------------------- the task

class BoxTask(TaskEnv):
    """The box-pushing task on the one environment (``env.TaskEnv``), one fragment of
    ``fragment_set`` per action: state "sensor" (or "sensor+last" with ``task.last_action``),
    the goal rule ``task.goal``, R = goal_reward at the goal step minus time_cost per second.

    Args:
        task: the task's parameters.
        fragment_set: the learner's actions.
        sample_every: passed to World (1 records every step, for ``greedy_record``).
    """

    def __init__(self, task: TaskParams, fragment_set: FragmentSet, sample_every: int = 0):
        if not isinstance(task, TaskParams):
            raise TypeError("task must be a TaskParams")
        super().__init__(task.world, fragment_set,
                         state="sensor+last" if task.last_action else "sensor", goal=task.goal,
                         limit_steps=task.time_limit_steps, goal_reward=task.goal_reward,
                         time_cost=task.time_cost, sample_every=sample_every)
        self.task = task
