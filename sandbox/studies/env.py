"""One environment over ``world.World`` for every learner: a task played on the paper's world.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161: section 3.1 (the world, s(t) = the
region of each box), section 2.4 (undiscovered sensor values) and section 5 (the set reused as
a learner's actions: future work there, the transfer study here).

``Outcome``   what one action did: s', R, tau (s), terminal, truncated, physics steps, time.
``SmdpTask``  what a learner over whole actions drives: ``reset()`` and ``step(k)``.
``PoseGrid``  the pose discretisation of the pose state (docs/transfer.md, section 4).
``TaskEnv``   the world, a task's rule and a learner's state, in one class. Its options:
              state "sensor" (the bin of s(t), the paper's sensor), "sensor+last" (and the
              last action played) or "pose" (pose cell x heading sector x bin); start fixed
              (``World.reset``, optionally another heading) or drawn (``starts()`` gives a
              ``StartPose`` per episode, played on ``World.reset_in_place``); reward the goal
              rule (``tasks.BoxToRegion``: R and terminal at the goal step) or novelty (+1 per
              s(t) not seen, ``tasks.Novelty``), minus ``time_cost`` per second.
              ``step(k)`` plays fragment k whole and stops the clock at the goal step
              (``episodes.play_until``); ``play(actions)`` plays a piece whole and scores all
              of it (``gym.BoxPushEnv``'s step).

Built on it: ``transfer.sensor_task.BoxTask`` (the paper-sensor option), ``transfer.pose_task
.PoseTask``, ``transfer.varied.VariedPoseTask`` and ``gym.BoxPushEnv``. No gymnasium here: it
is an optional extra (``[gym]``), and the tabular studies run on this class with
``pip install -e .`` alone; gym.py puts gymnasium's API around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from ..algorithm import bin_index
from ..episodes import cut_at_limit, play_until
from ..limits import check_choice, check_int, check_real
from ..world import StartPose, World, WorldParams
from .actions import FragmentSet
from .tasks import BoxToRegion, Novelty

__all__ = ["Outcome", "SmdpTask", "PoseGrid", "TaskEnv", "STATES"]

STATES = ("sensor", "sensor+last", "pose")


@dataclass(frozen=True)
class Outcome:
    """What one action (one whole fragment) did.

    state: s' at its end; reward: R earned; duration: tau, s (the fake tasks of the tests may
    use any unit); terminal: the goal was reached; truncated: the time limit cut the episode;
    steps: physics steps played (up to the goal step if reached); time_s: time since the reset
    at its end, s.
    """

    state: int
    reward: float
    duration: float
    terminal: bool
    truncated: bool
    steps: int = 0
    time_s: float = 0.0


class SmdpTask(Protocol):
    """What the learners drive: a reset and a whole action at a time."""

    n_states: int
    n_actions: int

    def reset(self) -> int: ...

    def step(self, action: int) -> Outcome: ...


@dataclass(frozen=True)
class PoseGrid:
    """cell_m: side of a grid cell, m; sectors: heading sectors over 2 pi rad."""

    cell_m: float = 1.0
    sectors: int = 8

    def __post_init__(self):
        check_real("cell_m", self.cell_m, 0.0, open_low=True)
        check_int("sectors", self.sectors, 1)

    def side(self, params: WorldParams) -> int:
        """Cells per side of the field."""
        return math.ceil(params.field_size / self.cell_m - 1e-9)

    def n_poses(self, params: WorldParams) -> int:
        return self.side(params) ** 2 * self.sectors

    def pose_index(self, x: float, y: float, heading: float, params: WorldParams) -> int:
        """(column + side * row) * sectors + sector of a pose (m, m, rad): column = x // cell,
        row = y // cell (clipped to the field), sector = floor((heading + pi/sectors) mod 2 pi
        / (2 pi / sectors)), so sector 0 spans east +- 22.5° with 8 sectors."""
        n = self.side(params)
        col = min(max(int(x // self.cell_m), 0), n - 1)
        row = min(max(int(y // self.cell_m), 0), n - 1)
        width = 2 * math.pi / self.sectors
        sector = int(((heading + width / 2) % (2 * math.pi)) // width) % self.sectors
        return (col + n * row) * self.sectors + sector

    def to_dict(self) -> dict:
        return {"cell_m": self.cell_m, "sectors": self.sectors}


class TaskEnv:
    """A task on ``world.World`` (the module docstring has the options).

    Args:
        params: the physical constants.
        fragment_set: the learner's K actions (``actions.FragmentSet``); None for ``play`` only.
        state: "sensor", "sensor+last" or "pose" (``STATES``).
        goal: the goal rule (``tasks.BoxToRegion``), or None.
        novelty: reward +1 per s(t) not seen (exclusive with ``goal``).
        limit_steps: physics steps per episode (dt each), truncated there; None: never.
        goal_reward: R at the goal step; time_cost: reward per second of play, subtracted.
        grid: the pose state's cells and sectors.
        starts: None (the built start) or a callable giving each episode's ``StartPose``.
        forget_on_reset: novelty's memory is cleared at each reset (False: it lasts).
        sample_every: passed to World (1 records every step).
    """

    def __init__(self, params: WorldParams, fragment_set: FragmentSet | None = None, *,
                 state: str = "sensor", goal: BoxToRegion | None = None, novelty: bool = False,
                 limit_steps: int | None = 3000, goal_reward: float = 1.0, time_cost: float = 0.0,
                 grid: PoseGrid = PoseGrid(), starts: Callable[[], StartPose] | None = None,
                 forget_on_reset: bool = True, sample_every: int = 0):
        self.state_kind = check_choice("state", state, STATES)
        if goal is not None and novelty:
            raise ValueError("a task has one reward: a goal or novelty, not both")
        self.world = World(params, sample_every=sample_every)
        self.params = self.world.params
        self.fragment_set, self.grid, self.starts = fragment_set, grid, starts
        self.goal, self.rewards_novelty, self.forget_on_reset = goal, bool(novelty), forget_on_reset
        self.goal_reward, self.time_cost = goal_reward, time_cost
        self.n_values = self.params.n_regions
        self.n_bins = self.n_values ** self.params.n_boxes
        self.n_actions = 0 if fragment_set is None else len(fragment_set)
        self._memory = self.n_actions + 1 if state == "sensor+last" else 1
        poses = grid.n_poses(self.params) if state == "pose" else 1
        self.n_states = poses * self.n_bins * self._memory
        self.novelty = Novelty()  # the s(t) seen: this env's own memory
        self.limit_steps = self.limit = limit_steps
        self.steps = 0  # physics steps since the reset, up to the goal step
        self.last_sensors = np.zeros((0, self.params.n_boxes), dtype=np.int64)

    # ------------------------------------------------------------------ state and reward
    def state(self, sensors, last: int = -1) -> int:
        """The learner's state with s(t) = ``sensors`` (n_boxes,): "sensor" the bin b of s(t)
        (0..728); "sensor+last" b * (K + 1) + (last + 1), ``last`` the action just played (-1:
        none since the reset); "pose" pose_index * n_bins + b, the pose read off the world now."""
        b = int(bin_index(np.asarray(sensors), self.n_values))
        if self.state_kind == "pose":
            x, y, heading = self.world.robot_pose()
            return self.grid.pose_index(x, y, heading, self.params) * self.n_bins + b
        return b * self._memory + (last + 1 if self._memory > 1 else 0)

    def success(self, sensors) -> np.ndarray:
        """Per row of s(t) (k, n_boxes), or for one s(t): is the goal reached?"""
        return self.goal.reached(sensors)

    def _reward(self, sensors: np.ndarray, reached: bool, seconds: float) -> float:
        """R of the rows of s(t) that count: the goal's R if reached, or the new s(t) (novelty),
        minus time_cost per second."""
        if self.goal is not None:
            earned = self.goal_reward if reached else 0.0
        elif self.rewards_novelty:
            earned = float(self.novelty.reward(sensors))
        else:
            earned = 0.0
        return earned - self.time_cost * seconds

    # ------------------------------------------------------------------ episodes
    def reset(self, limit_steps: int | None = None, *, heading: float | None = None,
              forget: bool | None = None) -> int:
        """Start an episode; return the state of s(0). ``limit_steps``: at most that many
        physics steps (default: the env's limit; a training budget cuts the last episode);
        ``heading``: the robot's start heading, rad (the built start only); ``forget``: clear
        novelty's memory (default: ``forget_on_reset``). s(0) is seen, never rewarded."""
        self.steps = 0
        if limit_steps is None:
            self.limit = self.limit_steps
        else:
            limit = check_int("limit_steps", limit_steps, 1)
            self.limit = limit if self.limit_steps is None else min(self.limit_steps, limit)
        start = None if self.starts is None else self.starts()
        s0 = self.world.reset() if start is None else self.world.reset_in_place(start)
        if heading is not None:
            self.world.robot.angle = float(heading)
            self.world.space.reindex_shapes_for_body(self.world.robot)
            s0 = self.world.sensors()
        if self.forget_on_reset if forget is None else forget:
            self.novelty.forget()
        self.novelty.see(s0)
        return self.state(s0)

    def step(self, action: int) -> Outcome:
        """Play fragment ``action`` whole (cut at the limit); the clock stops at the goal step."""
        actions = cut_at_limit(self.fragment_set.fragments[action], self.steps, self.limit)
        sensors, played, terminal = play_until(self.world, actions,
                                               None if self.goal is None else self.goal.reached)
        self.steps += played
        self.last_sensors = sensors[:played]  # s(t) of the steps that count
        tau = played * self.params.dt
        reward = self._reward(self.last_sensors, terminal, tau)
        truncated = not terminal and self.steps >= self.limit
        return Outcome(self.state(sensors[played - 1], action), reward, tau, terminal, truncated,
                       played, self.steps * self.params.dt)

    def play(self, actions: np.ndarray) -> tuple[np.ndarray, float, bool, bool]:
        """Play a piece (k, 2) whole through one ``World.run`` (cut at the limit) and score all
        of it, the steps after the goal too. Returns (s(t) of every step, R, goal reached,
        truncated: the episode's steps reached the limit)."""
        if self.limit is not None:
            actions = cut_at_limit(actions, self.world.steps, self.limit)
        sensors = self.world.run(actions)
        self.steps = self.world.steps
        reached = self.goal is not None and bool(np.any(self.goal.reached(sensors)))
        reward = self._reward(sensors, reached, len(actions) * self.params.dt)
        return sensors, reward, reached, self.limit is not None and self.world.steps >= self.limit
