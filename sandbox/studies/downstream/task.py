"""The downstream task: bring a box into a region on the paper's world, one whole fragment per action.

``TaskParams`` (the task, validated), ``Outcome`` (what one action did), ``SmdpTask`` (what
``learner.q_learning`` drives) and ``BoxTask`` (the task on ``world.World``). The state is the
paper's sensor, the bin of s(t), optionally with the last action played; the robot's pose is
hidden. The rule (box k's centre in region r) is ``tasks.BoxToRegion``, the one gym.py's
``task="box_to_region"`` uses; a fragment is played by ``episodes.play_until``. Why this task
and this state: docs/decisions.md, "Downstream learning".
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from ...algorithm import bin_index
from ...episodes import cut_at_limit, play_until
from ...experiment import DEFAULT_SETTING, setting
from ...limits import check_bool, check_int, check_real
from ..tasks import BoxToRegion, box_to_region, start_region
from ...world import World, WorldParams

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

@dataclass(frozen=True)
class Outcome:
    """What one action (one whole fragment) did.

    state: s' (bin 0..728) at its end; reward: R earned; duration: tau, s (the fake tasks of
    the tests may use any unit); terminal: the goal was reached; truncated: the time limit
    cut the episode; steps: physics steps played (up to the goal step if reached);
    time_s: time since the reset at its end, s.
    """

    state: int
    reward: float
    duration: float
    terminal: bool
    truncated: bool
    steps: int = 0
    time_s: float = 0.0


class SmdpTask(Protocol):
    """What ``q_learning`` drives: a reset and a whole action at a time."""

    n_states: int
    n_actions: int

    def reset(self) -> int: ...

    def step(self, action: int) -> Outcome: ...


class BoxTask:
    """The box-pushing task on ``world.World``, one fragment of ``fragment_set`` per action.

    Args:
        task: the task's parameters.
        fragment_set: the learner's actions.
        sample_every: passed to World (1 records every step, for ``greedy_record``).
    """

    def __init__(self, task: TaskParams, fragment_set: FragmentSet, sample_every: int = 0):
        if not isinstance(task, TaskParams):
            raise TypeError("task must be a TaskParams")
        self.task = task
        self.fragment_set = fragment_set
        self.world = World(task.world, sample_every=sample_every)
        self.n_values = task.world.n_regions
        self.n_bins = self.n_values ** task.world.n_boxes
        self.n_actions = len(fragment_set)
        self._memory = self.n_actions + 1 if task.last_action else 1
        self.n_states = self.n_bins * self._memory
        self.goal = task.goal
        self.steps = 0  # physics steps since the reset
        self.last_sensors = np.zeros((0, task.world.n_boxes), dtype=np.int64)

    def success(self, sensors: np.ndarray) -> np.ndarray:
        """Per row of s(t) (k, n_boxes) or one s(t) (n_boxes,): is the box in the goal region?"""
        return self.goal.reached(sensors)

    def state(self, sensors: np.ndarray, last: int = -1) -> int:
        """The learner's state: bin b of s(t) (0..728), or b * (K + 1) + (last + 1) with the
        last action played (-1: none since the reset) when ``task.last_action``."""
        b = int(bin_index(np.asarray(sensors), self.n_values))
        return b * self._memory + (last + 1 if self._memory > 1 else 0)

    def reset(self) -> int:
        """Reset the world; return the state of s(0)."""
        self.steps = 0
        return self.state(self.world.reset())

    def step(self, action: int) -> Outcome:
        """Play fragment ``action`` whole (cut at the time limit); stop the clock at the goal."""
        t = self.task
        actions = cut_at_limit(self.fragment_set.fragments[action], self.steps, t.time_limit_steps)
        sensors, played, terminal = play_until(self.world, actions, self.goal.reached)
        self.steps += played
        self.last_sensors = sensors[:played]  # s(t) of the steps that count
        tau = played * t.world.dt
        reward = (t.goal_reward if terminal else 0.0) - t.time_cost * tau
        truncated = not terminal and self.steps >= t.time_limit_steps
        state = self.state(sensors[played - 1], action)
        return Outcome(state, reward, tau, terminal, truncated, played, self.steps * t.world.dt)
