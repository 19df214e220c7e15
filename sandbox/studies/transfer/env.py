"""The learner's view of a transfer task: the robot's discretised pose and the box regions.

``PoseGrid``  the discretisation (docs/transfer.md, section 4): 1 m x 1 m cells over the 10 m
              field, 8 heading sectors of 45° (sector 0 centred on east, counter-clockwise),
              times the bin of s(t) (0..728): 583,200 states.
``PoseTask``  a ``transfer.tasks.TransferTask`` on ``world.World``, one whole fragment of an
              ``actions.FragmentSet`` per action (``episodes.play_until``), returning a
              ``downstream.Outcome`` (tau in s) as ``downstream.BoxTask`` does, with the pose in
              the state. Box tasks: +1 and terminal at the goal step; novelty: +1 per s(t) not
              seen since the reset (``tasks.Novelty``), never terminal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..actions import FragmentSet
from ...algorithm import bin_index
from ..downstream import Outcome
from ...episodes import cut_at_limit, play_until
from ...experiment import DEFAULT_SETTING, setting
from ...limits import check_int, check_real
from ..tasks import Novelty
from ...world import World, WorldParams
from .tasks import TransferTask

__all__ = ["PoseGrid", "PoseTask"]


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


class PoseTask:
    """A transfer task for a learner over whole fragments (``downstream.SmdpTask``).

    state = pose_index * n_bins + bin of s(t). ``reset(limit_steps)`` starts an episode of at
    most ``limit_steps`` physics steps (default: the task's limit; the training budget cuts the
    last one); ``step(k)`` plays fragment k whole (cut at the limit, stopped at the goal step).
    """

    def __init__(self, task: TransferTask, fragment_set: FragmentSet, grid: PoseGrid = PoseGrid(),
                 params: WorldParams | None = None, sample_every: int = 0):
        self.task, self.fragment_set, self.grid = task, fragment_set, grid
        self.params = params if params is not None else setting(DEFAULT_SETTING).world()
        self.world = World(self.params, sample_every=sample_every)
        self.n_values = self.params.n_regions
        self.n_bins = self.n_values ** self.params.n_boxes
        self.n_actions = len(fragment_set)
        self.n_states = grid.n_poses(self.params) * self.n_bins
        self.goal = task.goal
        self.novelty = Novelty()
        self.steps, self.limit = 0, task.time_limit_steps

    def state(self, sensors) -> int:
        """The state of the world now, with s(t) = ``sensors`` (n_boxes,)."""
        x, y, heading = self.world.robot_pose()
        pose = self.grid.pose_index(x, y, heading, self.params)
        return pose * self.n_bins + int(bin_index(np.asarray(sensors), self.n_values))

    def reset(self, limit_steps: int | None = None) -> int:
        self.steps = 0
        self.limit = self.task.time_limit_steps if limit_steps is None else min(
            self.task.time_limit_steps, check_int("limit_steps", limit_steps, 1))
        s0 = self.world.reset()
        self.novelty.forget()
        self.novelty.see(s0)
        return self.state(s0)

    def step(self, action: int) -> Outcome:
        actions = cut_at_limit(self.fragment_set.fragments[action], self.steps, self.limit)
        goal = self.goal.reached if self.goal is not None else None
        sensors, played, terminal = play_until(self.world, actions, goal)
        self.steps += played
        if self.goal is not None:
            reward = 1.0 if terminal else 0.0
        else:
            reward = float(self.novelty.reward(sensors[:played]))
        tau = played * self.params.dt
        truncated = not terminal and self.steps >= self.limit
        return Outcome(self.state(sensors[played - 1]), reward, tau, terminal, truncated, played,
                       self.steps * self.params.dt)
