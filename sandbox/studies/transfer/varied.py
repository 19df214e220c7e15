"""Protocol 2's tasks (docs/transfer.md, "Protocol 2"): starts that vary, a cheap reset.

Paper: section 3.1's world (robot at (5, 5) m facing east, boxes 1 m from it at 90°, 210°,
330°); the abstract's promise of a set "usable universally" is tested from many starts, so a
policy must generalise over the pose instead of replaying one sequence.

``StartDistribution``  the registered start distribution: the robot's position and every box's
                       centre uniform in a square around the built start, the heading uniform
                       over the full circle, overlapping draws rejected.
``VariedPoseTask``     ``env.PoseTask`` whose every episode starts from a drawn start
                       (``World.reset_in_place``); the greedy evaluations use fixed starts.
``varied_run``         tabular SMDP Q-learning on it (``learner.tabular_run``'s schedule).
``reachability``       the share of Algorithm Random episodes from drawn starts reaching each
                       box task (the check made before the protocol was registered).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...algorithm import f_rnd
from ...experiment import DEFAULT_SETTING, as_config, setting
from ...limits import check_real
from ...world import StartPose, World, WorldParams
from ..env import PoseGrid
from .pose_task import PoseTask
from .learner import BudgetParams, TransferRun, run_episode, tabular_run
from .tasks import TransferTask

__all__ = ["StartDistribution", "VariedPoseTask", "varied_run", "reachability", "START_TAG",
           "REACH_SEEDS_2", "start_streams", "reset_bench"]

START_TAG = 29  # the start generators: default_rng([29, stream, learning seed]) (issue 29)
REACH_SEEDS_2 = range(8100, 8300)  # protocol 2's reachability check: used nowhere else


@dataclass(frozen=True)
class StartDistribution:
    """robot_m: half side of the square (m) around (L/2, L/2) the robot's centre is drawn in;
    heading: uniform in [0, 2 pi) rad if full_heading, else 0 (east); box_m: half side of the
    square (m) around each box's built start (section 3.1) its centre is drawn in; gap_m: the
    least clearance between bounding circles (m); a draw that overlaps is drawn again."""

    robot_m: float = 0.25
    full_heading: bool = True
    box_m: float = 0.25
    gap_m: float = 0.05

    def __post_init__(self):
        check_real("robot_m", self.robot_m, 0.0, 1.0)
        check_real("box_m", self.box_m, 0.0, 0.5)
        check_real("gap_m", self.gap_m, 0.0, 0.5)

    def draw(self, rng: np.random.Generator, params: WorldParams) -> StartPose:
        """One start (uses only ``rng``): robot x, y, then heading, then each box's x, y."""
        c = params.field_size / 2
        r_robot = math.hypot(params.robot_length, params.robot_width) / 2
        r_box = params.box_size * math.sqrt(0.5)
        built = [(c + params.box_start_radius * math.cos(math.radians(d)),
                  c + params.box_start_radius * math.sin(math.radians(d)))
                 for d in params.box_start_angles_deg]
        while True:
            x, y = c + rng.uniform(-self.robot_m, self.robot_m, 2)
            heading = float(rng.uniform(0.0, 2 * math.pi)) if self.full_heading else 0.0
            boxes = [tuple(float(v) for v in np.asarray(b) + rng.uniform(-self.box_m, self.box_m, 2))
                     for b in built]
            centres = [(x, y)] + boxes
            radii = [r_robot] + [r_box] * len(boxes)
            if all(math.dist(centres[i], centres[j]) >= radii[i] + radii[j] + self.gap_m
                   for i in range(len(centres)) for j in range(i)):
                return StartPose((float(x), float(y), heading), tuple(boxes))

    def to_dict(self) -> dict:
        return {"robot_m": self.robot_m, "full_heading": self.full_heading, "box_m": self.box_m,
                "gap_m": self.gap_m}


def start_streams(learning_seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """(training starts, evaluation starts) of a learning seed: default_rng([29, 1, seed]) and
    default_rng([29, 2, seed]); the same for every set (paired)."""
    return (np.random.default_rng([START_TAG, 1, int(learning_seed)]),
            np.random.default_rng([START_TAG, 2, int(learning_seed)]))


class VariedPoseTask(PoseTask):
    """A PoseTask whose training episodes start from ``starts.draw(train_rng)`` and whose
    evaluation episodes (``evaluating = True``) cycle through ``eval_starts`` in order: the
    one environment's drawn start (``TaskEnv``'s ``starts``, played on ``World.reset_in_place``)."""

    def __init__(self, task: TransferTask, fragment_set, starts: StartDistribution,
                 train_rng: np.random.Generator, eval_starts: Sequence[StartPose],
                 grid: PoseGrid = PoseGrid(), params: WorldParams | None = None):
        super().__init__(task, fragment_set, grid, params, starts=self._next_start)
        self.distribution, self.train_rng, self.eval_starts = starts, train_rng, tuple(eval_starts)
        self.evaluating, self._next_eval = False, 0

    def _next_start(self) -> StartPose:
        """The next episode's start: the next evaluation start, or a fresh draw."""
        if self.evaluating:
            start = self.eval_starts[self._next_eval % len(self.eval_starts)]
            self._next_eval += 1
            return start
        return self.distribution.draw(self.train_rng, self.params)


def varied_run(env: VariedPoseTask, params: BudgetParams, rng: np.random.Generator) -> TransferRun:
    """``learner.tabular_run``'s schedule on a VariedPoseTask: train for ``budget_s`` of physics
    time; at each point play the greedy policy once from each of the env's evaluation starts
    (the score: their mean). All the learner's randomness from ``rng``."""
    def evaluate(q: np.ndarray) -> float:  # once from each evaluation start, in order
        env.evaluating, env._next_eval = True, 0
        runs = [run_episode(env, q, rng, 0.0, None, params.gamma)[0] for _ in env.eval_starts]
        env.evaluating = False
        return float(np.mean(runs))

    return tabular_run(env, params, rng, evaluate)[0]


def reachability(tasks: Sequence[TransferTask], starts: StartDistribution,
                 seeds: Sequence[int] = REACH_SEEDS_2, steps: int = 3000) -> dict[str, float]:
    """Share of Random episodes from a drawn start (``starts.draw(default_rng([29, 3, seed]))``)
    in which each box task's goal is reached within ``steps`` physics steps. Random is played as
    Algorithm Random behaves (r_r = 1, eq 17): f_rnd(l) pieces (eq 14) back to back, l uniform in
    [l_min, l_max] of ``preset("Random")``, from ``default_rng(seed)``; no learner, no set."""
    config = as_config("Random")
    p, e = config.world, config.explorer
    hits = {t.name: 0 for t in tasks if t.kind == "box"}
    world = World(p)
    for seed in seeds:
        rng = np.random.default_rng(int(seed))
        seen = [world.reset_in_place(starts.draw(np.random.default_rng([START_TAG, 3, int(seed)]), p))[None]]
        played = 0
        while played < steps:
            n = min(int(rng.integers(e.l_min, e.l_max + 1)), steps - played)
            seen.append(world.run(f_rnd(n, rng, n_k=e.n_k, time_base=e.time_base,
                                        coefficients=e.coefficients, step_s=e.step_s)))
            played += n
        sensors = np.concatenate(seen)
        for t in tasks:
            if t.kind == "box":
                hits[t.name] += bool(np.any(t.goal.reached(sensors)))
    return {name: n / len(seeds) for name, n in hits.items()}


def reset_bench(blocks: int = 20, per_block: int = 50) -> dict:
    """Bench-style, one run: ``World.reset()`` against ``World.reset_in_place()``, alone and
    with a 2 s episode (100 steps driving straight; a solved box task takes 1.6-3.3 s), in
    interleaved blocks so both meet the same load. Returns ms per reset / episode and the ratios
    (fresh / in place). ``python -c "from sandbox.studies.transfer.varied import reset_bench;
    print(reset_bench())"``."""
    import time
    world = World(setting(DEFAULT_SETTING).world())
    drive = np.tile([0.5, 0.5], (100, 1))
    spent = {"fresh": 0.0, "in_place": 0.0, "fresh_episode": 0.0, "in_place_episode": 0.0}
    for _ in range(blocks):
        for key, reset, run in (("fresh", world.reset, False), ("in_place", world.reset_in_place, False),
                                ("fresh_episode", world.reset, True), ("in_place_episode", world.reset_in_place, True)):
            started = time.perf_counter()
            for _ in range(per_block):
                reset()
                if run:
                    world.run(drive)
            spent[key] += time.perf_counter() - started
    n = blocks * per_block
    out = {f"{k}_ms": 1e3 * v / n for k, v in spent.items()}
    out["reset_ratio"] = spent["fresh"] / spent["in_place"]
    out["episode_ratio"] = spent["fresh_episode"] / spent["in_place_episode"]
    return out
