"""Downstream learning: the discovered base action set as the action set of a conventional learner.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, section 5: using the discovered set
as the base action set of a learner is left to future work. This module builds that step and
compares four action sets on one task.

The task (``TaskParams``, ``BoxTask``)
    Bring box 1 (index 0; it starts 1 m north of the robot, in region 5) into region 2 (the
    north-middle region, keypad numbering, Fig 4b) within 60 s = 3000 physics steps of
    dt = 0.02 s. The world is ``world.World`` untouched, reset to the paper's fixed start for
    every episode. Why region 2: playing uniformly random fragments of the hand-designed
    set, or of a set of 10 f_rnd fragments, reaches it in 10-21 % of 60 s episodes (200
    episodes per set, measured while choosing), a learnable signal and not a certainty; a
    corner (region 1 or 3) was reached in at most 2.5 %, even in 120 s: too rare for a
    sparse reward.
    Reward: +1 when the box's centre enters region 2 (the episode then ends: terminal), 0
    otherwise, minus ``time_cost`` per second (0 by default: the discount alone rewards speed).
    The episode is truncated (not terminal) at the time limit; the last fragment is cut there,
    as the paper's reset cuts its last piece (eq 16).
State: the paper's own sensor, s(t) = the regions of the three boxes, as the bin of D_m
    (``algorithm.bin_index``, 0..728). The robot's pose is HIDDEN: as long as no box changes
    region the learner sees one state, so its policy is, in effect, one action choice per box
    configuration, repeated. That is deliberate: the point is to compare action sets through
    the paper's sensor, not to solve the task optimally. Because a repeated single fragment
    is so harsh a test, ``TaskParams(last_action=True)`` adds one action of memory: the state
    is the bin and the last fragment played (none after a reset), 729 x (K + 1) states,
    still without the pose. ``run_downstream`` runs the comparison with both.

The learner (``LearnerParams``, ``q_learning``, ``smdp_update``)
    Tabular Q-learning with semi-Markov (SMDP) updates (Bradtke & Duff 1995; Sutton, Precup &
    Singh 1999): action k plays fragment k of the set whole, l_k steps (an open-loop option).
    After it, with R the reward it earned, tau its duration in SECONDS (played steps x dt) and
    s' the state at its end::

        Q(s, k) += alpha * (R + gamma**tau * max_k' Q(s', k') - Q(s, k))     (not terminal)
        Q(s, k) += alpha * (R - Q(s, k))                                       (terminal)

    gamma is a discount per second, so sets with short and long fragments are discounted
    alike. The reward of a fragment arrives at its end (no discount inside it). The fragment
    that reaches the goal ends there: tau counts its steps up to and including the one whose
    sensor value shows the box in the goal region. A truncated last fragment bootstraps from
    its end state (the time limit is not part of the state). Behaviour: epsilon-greedy,
    ties of the greedy choice broken uniformly at random; Q starts at 0. Every
    ``eval_every`` episodes the greedy policy (epsilon = 0, random tie-breaks, no updates)
    plays ``eval_episodes`` episodes: the learned policy's own success rate.

The four action sets (``FragmentSet``)
    ``discovered_set``  the base action set of a full-scale A trial (``actions.base_action_set``):
                        one fragment per base action, its representative; K = len(set).
    ``hand_designed_set`` forward, backward (both (u, u), (-u, -u) with u = 0.5, about 0.9 m in
                        1 s, the size of the discovered straight moves), turn left / right 90°
                        ((-u, u), (u, -u) with u calibrated by ``turn_command`` so that
                        ``actions.measure_effect`` reads 90°), each l_u = 50 steps.
    ``random_set``      K random Fourier fragments f_rnd (eq 14), lengths uniform in
                        [l_min, l_max] = [10, 50] steps, from one seeded generator.
    ``kept_set``        A' (no discard): its final U_I holds hundreds of fragments, so the K
                        MOST PLAYED (ties: more credit v_i, then lower id), K = len(A's set).

``run_downstream`` (``python -m sandbox downstream --out figures``) runs the source trials
(cached under ``runs/downstream/``), the comparison over seeds, and writes
``downstream_learning.png``, ``gif_downstream_policy.gif`` and ``gif_base_action_<k>.gif``.
Floor: beside ``reproduce`` and ``widgets`` (it uses experiment, actions, render, plots).
"""

from __future__ import annotations

import json
import math
import numbers
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Protocol, Sequence

import numpy as np
from matplotlib.figure import Figure

from . import plots
from .actions import BaseActionSet, base_action_set, empty_field, measure_effect
from .algorithm import ExplorerParams, bin_index, f_rnd, preset
from .experiment import DEFAULT_SETTING, Config, EpisodeRecord, TrialResult, as_config, run_trial, setting
from .files import (DamagedFile, atomic_write, atomic_write_text, check_writable_folder, move_aside,
                    read_json, read_npz, reading, remove_stale_tmp)
from .limits import (MAX_EPISODES, MAX_LEARNING_SEEDS, MAX_RESETS, MAX_SEED, MAX_STEPS_PER_RESET,
                     check_int)
from .manifest import Producer, guard
from .manifest import record as manifest_record
from .workers import local_pool
from .world import World, WorldParams, region_of

__all__ = ["EmptyActionSet", "TaskParams", "LearnerParams", "FragmentSet", "Outcome", "SmdpTask", "BoxTask",
           "smdp_update", "greedy_action", "q_learning", "LearningRun", "turn_command",
           "hand_designed_set", "random_set", "discovered_set", "kept_set", "Comparison",
           "compare", "learning_figure", "results_table", "greedy_record", "DownstreamScale",
           "DOWNSTREAM_SCALES", "source_trial", "build_sets", "best_seed", "DownstreamPlan",
           "plan_downstream", "run_downstream", "notebook_sets", "sets_markdown", "stored_tables",
           "Panel"]

SET_COLOURS = MappingProxyType({"A (discovered)": plots.ALGORITHM_COLOURS["A"],
                                "A' (kept, most played)": plots.ALGORITHM_COLOURS["A'"],
                                "hand-designed": "#009E73",
                                "random f_rnd": plots.ALGORITHM_COLOURS["Random"]})


class EmptyActionSet(ValueError):
    """A source trial kept no fragment in U_I, so there is no action set to learn with."""


def _check_int(name: str, value, low: int, high: int | None = None) -> int:
    if high is not None:
        return check_int(name, value, low, high)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _check_real(name: str, value, low: float, high: float, *, open_low: bool = False) -> float:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value > low if open_low else value >= low) and value <= high
    if not ok:
        bracket = "(" if open_low else "["
        raise ValueError(f"{name} must be in {bracket}{low:g}, {high:g}], got {value!r}")
    return float(value)


# --------------------------------------------------------------------------- parameters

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
        _check_int("box", self.box, 0)
        if self.box >= self.world.n_boxes:
            raise ValueError(f"box must be an index 0..{self.world.n_boxes - 1}, got {self.box!r}")
        _check_int("goal_region", self.goal_region, 1)
        if self.goal_region > self.world.n_regions:
            raise ValueError(f"goal_region must be a region 1..{self.world.n_regions}, "
                             f"got {self.goal_region!r}")
        if self.goal_region == self.start_region:
            raise ValueError(f"box {self.box} starts in region {self.goal_region}: "
                             f"choose another goal_region")
        _check_int("time_limit_steps", self.time_limit_steps, 1)
        _check_real("goal_reward", self.goal_reward, 0.0, math.inf, open_low=True)
        _check_real("time_cost", self.time_cost, 0.0, math.inf)
        if not isinstance(self.last_action, (bool, np.bool_)):
            raise ValueError(f"last_action must be True or False, got {self.last_action!r}")
        object.__setattr__(self, "last_action", bool(self.last_action))

    @property
    def start_region(self) -> int:
        """The region the box starts in (read off the world's start layout)."""
        p = self.world
        deg = p.box_start_angles_deg[self.box]
        c = p.field_size / 2
        xy = (c + p.box_start_radius * math.cos(math.radians(deg)),
              c + p.box_start_radius * math.sin(math.radians(deg)))
        return int(region_of(xy, p))

    @property
    def time_limit_s(self) -> float:
        return self.time_limit_steps * self.world.dt

    def to_dict(self) -> dict:
        return {"box": self.box, "goal_region": self.goal_region,
                "time_limit_steps": self.time_limit_steps, "goal_reward": self.goal_reward,
                "time_cost": self.time_cost, "last_action": self.last_action,
                "world": self.world.to_dict()}

    @property
    def state_label(self) -> str:
        return "s(t) + last action" if self.last_action else "s(t)"



@dataclass(frozen=True)
class LearnerParams:
    """Tabular SMDP Q-learning. Validated on creation.

    episodes: training episodes per run.
    alpha: step size of the update, in (0, 1].
    gamma: discount PER SECOND, in [0, 1]; a fragment of tau s is discounted by gamma**tau.
    epsilon: probability of a uniformly random action (epsilon-greedy), in [0, 1].
    eval_every: episodes between evaluations of the greedy policy (also after the last one).
    eval_episodes: greedy episodes per evaluation (0: no evaluation).
    """

    episodes: int = 400
    alpha: float = 0.1
    gamma: float = 0.95
    epsilon: float = 0.1
    eval_every: int = 25
    eval_episodes: int = 5

    def __post_init__(self):
        for name in ("episodes", "eval_every"):
            object.__setattr__(self, name, _check_int(name, getattr(self, name), 1, MAX_EPISODES))
        object.__setattr__(self, "eval_episodes",
                           _check_int("eval_episodes", self.eval_episodes, 0, MAX_EPISODES))
        object.__setattr__(self, "alpha", _check_real("alpha", self.alpha, 0.0, 1.0, open_low=True))
        object.__setattr__(self, "gamma", _check_real("gamma", self.gamma, 0.0, 1.0))
        object.__setattr__(self, "epsilon", _check_real("epsilon", self.epsilon, 0.0, 1.0))

    @property
    def eval_at(self) -> np.ndarray:
        """Training episodes after which the greedy policy is evaluated (1-based counts)."""
        at = list(range(self.eval_every, self.episodes + 1, self.eval_every))
        if not at or at[-1] != self.episodes:
            at.append(self.episodes)
        return np.array(at if self.eval_episodes else [], dtype=np.int64)

    def to_dict(self) -> dict:
        return {f: getattr(self, f) for f in ("episodes", "alpha", "gamma", "epsilon",
                                                "eval_every", "eval_episodes")}


@dataclass(frozen=True, eq=False)
class FragmentSet:
    """K named action fragments: action k of the learner plays ``fragments[k]`` whole.

    name: the set's label in tables and plots.
    labels: one name per fragment ("forward 0.9 m", ...).
    fragments: K read-only float arrays (l_k, 2): wheel commands a_1 (left), a_2 (right) in
        [-1, 1], one row per step of dt.
    sources: per fragment, the id of the extracted fragment I_i it is (-1 if none).
    """

    name: str
    labels: tuple[str, ...]
    fragments: tuple[np.ndarray, ...]
    sources: tuple[int, ...] = ()

    def __post_init__(self):
        frags = []
        for a in self.fragments:
            a = np.array(a, dtype=np.float64)
            if a.ndim != 2 or a.shape[1] != 2 or len(a) == 0:
                raise ValueError(f"every fragment must have shape (l, 2) with l >= 1, got {a.shape}")
            if not np.abs(a).max() <= 1.0:
                raise ValueError("fragment wheel commands must be finite and in [-1, 1]")
            a.flags.writeable = False
            frags.append(a)
        if not frags:
            raise ValueError(f"the set {self.name!r} holds no fragment")
        if len(self.labels) != len(frags):
            raise ValueError(f"labels must have {len(frags)} entries, got {len(self.labels)}")
        sources = tuple(int(s) for s in self.sources) or (-1,) * len(frags)
        if len(sources) != len(frags):
            raise ValueError(f"sources must have {len(frags)} entries, got {len(sources)}")
        object.__setattr__(self, "fragments", tuple(frags))
        object.__setattr__(self, "labels", tuple(str(s) for s in self.labels))
        object.__setattr__(self, "sources", sources)

    def __len__(self) -> int:
        return len(self.fragments)

    @property
    def lengths(self) -> np.ndarray:
        """l_k of every fragment, steps."""
        return np.array([len(a) for a in self.fragments], dtype=np.int64)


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
        self.steps = 0  # physics steps since the reset
        self.last_sensors = np.zeros((0, task.world.n_boxes), dtype=np.int64)

    def success(self, sensors: np.ndarray) -> np.ndarray:
        """Per row of s(t) (k, n_boxes) or one s(t) (n_boxes,): is the box in the goal region?"""
        s = np.asarray(sensors)
        return s[..., self.task.box] == self.task.goal_region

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
        actions = self.fragment_set.fragments[action][: t.time_limit_steps - self.steps]
        sensors = self.world.run(actions)
        hit = np.flatnonzero(self.success(sensors))
        terminal = bool(hit.size)
        played = int(hit[0]) + 1 if terminal else len(actions)
        self.steps += played
        self.last_sensors = sensors[:played]  # s(t) of the steps that count
        tau = played * t.world.dt
        reward = (t.goal_reward if terminal else 0.0) - t.time_cost * tau
        truncated = not terminal and self.steps >= t.time_limit_steps
        state = self.state(sensors[played - 1], action)
        return Outcome(state, reward, tau, terminal, truncated, played, self.steps * t.world.dt)


# --------------------------------------------------------------------------- the learner

def smdp_update(q: np.ndarray, state: int, action: int, outcome: Outcome, alpha: float,
                gamma: float) -> float:
    """One SMDP Q-learning update of ``q`` (n_states, n_actions) in place; return the TD error.

    target = R                                         if the option ended the episode (goal)
    target = R + gamma**tau * max_k' Q(s', k')         otherwise (a truncation bootstraps)
    Q(s, k) += alpha * (target - Q(s, k)); tau = ``outcome.duration``.
    """
    target = outcome.reward
    if not outcome.terminal:
        target += gamma ** outcome.duration * float(q[outcome.state].max())
    delta = target - q[state, action]
    q[state, action] += alpha * delta
    return float(delta)


def greedy_action(q_row: np.ndarray, rng: np.random.Generator) -> int:
    """argmax of one row of Q, ties broken uniformly at random with ``rng``."""
    best = np.flatnonzero(q_row == q_row.max())
    return int(best[0]) if len(best) == 1 else int(best[rng.integers(len(best))])


@dataclass
class LearningRun:
    """One learning run. Per training episode (index 0 = the first):

    success: (episodes,) bool, the goal was reached; time_s: (episodes,) float, time to the
    goal in s (the time limit when not reached); actions: (episodes,) int, actions taken.
    eval_at: (j,) training episodes after which the greedy policy was evaluated;
    eval_success: (j,) its success rate then; eval_time_s: (j,) its mean time (s, limit if
    failed). q: the final table (n_states, n_actions).
    """

    success: np.ndarray
    time_s: np.ndarray
    actions: np.ndarray
    eval_at: np.ndarray
    eval_success: np.ndarray
    eval_time_s: np.ndarray
    q: np.ndarray


def _episode(task: SmdpTask, q: np.ndarray, rng: np.random.Generator, epsilon: float,
             learner: LearnerParams | None) -> tuple[bool, float, int]:
    """Play one episode; update q when ``learner`` is given. Returns (success, time, actions)."""
    state = task.reset()
    n = 0
    while True:
        if epsilon > 0 and rng.random() < epsilon:
            action = int(rng.integers(task.n_actions))
        else:
            action = greedy_action(q[state], rng)
        outcome = task.step(action)
        n += 1
        if learner is not None:
            smdp_update(q, state, action, outcome, learner.alpha, learner.gamma)
        state = outcome.state
        if outcome.terminal or outcome.truncated:
            return outcome.terminal, outcome.time_s, n


def q_learning(task: SmdpTask, learner: LearnerParams, rng: np.random.Generator) -> LearningRun:
    """Tabular SMDP Q-learning on ``task`` (see the module docstring); all randomness from ``rng``."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    q = np.zeros((task.n_states, task.n_actions))
    n = learner.episodes
    success, time_s, actions = np.zeros(n, bool), np.zeros(n), np.zeros(n, np.int64)
    eval_at = learner.eval_at
    eval_success, eval_time = np.zeros(len(eval_at)), np.zeros(len(eval_at))
    j = 0
    for e in range(n):
        success[e], time_s[e], actions[e] = _episode(task, q, rng, learner.epsilon, learner)
        if j < len(eval_at) and e + 1 == eval_at[j]:
            runs = [_episode(task, q, rng, 0.0, None) for _ in range(learner.eval_episodes)]
            eval_success[j] = np.mean([r[0] for r in runs])
            eval_time[j] = np.mean([r[1] for r in runs])
            j += 1
    return LearningRun(success, time_s, actions, eval_at, eval_success, eval_time, q)


# --------------------------------------------------------------------------- the action sets

def turn_command(params: WorldParams = WorldParams(), steps: int = 50,
                 degrees: float = 90.0) -> float:
    """The wheel command u for which (-u, u) held ``steps`` steps turns the robot ``degrees``
    to the left, from rest in an empty field (``actions.measure_effect``).

    Start from the no-slip kinematics, turn rate = 2 u v_max / track (rad/s), so
    u0 = (degrees in rad) * track / (2 v_max * steps * dt); then a few secant steps on the
    measured turn (the robot needs a moment to spin up, so u0 turns a little less).
    """
    target = math.radians(degrees)

    def turn(u: float) -> float:
        return measure_effect(np.tile([-u, u], (steps, 1)), params).turn_rad

    u0 = target * params.wheel_track / (2 * params.max_wheel_speed * steps * params.dt)
    u1 = u0 * 1.1
    f0, f1 = turn(u0) - target, turn(u1) - target
    for _ in range(8):
        if abs(f1) < math.radians(0.1) or f1 == f0:
            break
        u0, u1, f0 = u1, min(1.0, u1 - f1 * (u1 - u0) / (f1 - f0)), f1
        f1 = turn(u1) - target
    return float(u1)


def hand_designed_set(params: WorldParams = WorldParams(), steps: int = 50,
                      forward_u: float = 0.5) -> FragmentSet:
    """Forward, backward, turn left 90°, turn right 90°: constant wheel commands, ``steps``
    (l_u = 50) steps each. forward_u = 0.5 drives about 0.9 m in 1 s (the size of the
    discovered straight moves); the turn command comes from ``turn_command``."""
    _check_real("forward_u", forward_u, 0.0, 1.0, open_low=True)
    u = turn_command(params, steps)
    commands = [(forward_u, forward_u), (-forward_u, -forward_u), (-u, u), (u, -u)]
    return FragmentSet("hand-designed", ("forward", "backward", "turn left 90°", "turn right 90°"),
                       tuple(np.tile(c, (steps, 1)) for c in commands))


def random_set(k: int, rng: np.random.Generator, explorer: ExplorerParams = ExplorerParams()) -> FragmentSet:
    """``k`` random Fourier fragments f_rnd (eq 14), lengths uniform in [l_min, l_max] of
    ``explorer`` (10-50 steps), n_k and the eq 14 setting of ``explorer``."""
    _check_int("k", k, 1)
    lengths = [int(rng.integers(explorer.l_min, explorer.l_max + 1)) for _ in range(k)]
    frags = tuple(f_rnd(n, rng, n_k=explorer.n_k, time_base=explorer.time_base,
                        coefficients=explorer.coefficients, step_s=explorer.step_s) for n in lengths)
    return FragmentSet("random f_rnd", tuple(f"f_rnd {i + 1} ({n} steps)" for i, n in enumerate(lengths)),
                       frags)


def discovered_set(action_set: BaseActionSet, name: str = "A (discovered)") -> FragmentSet:
    """One fragment per base action: its representative (the group's most played member)."""
    if not len(action_set):
        raise EmptyActionSet("the base action set is empty: the trial kept no fragment in U_I")
    return FragmentSet(name, tuple(b.name for b in action_set), tuple(b.actions for b in action_set),
                       tuple(b.members[0][1] for b in action_set))


def kept_set(result: TrialResult, k: int, name: str = "A' (kept, most played)") -> FragmentSet:
    """The ``k`` most played fragments of a trial's final U_I (ties: more credit v_i, then id)."""
    _check_int("k", k, 1)
    ranked = sorted(result.fragments, key=lambda f: (-int(f["plays"]), -int(f["v"]), int(f["id"])))[:k]
    if not ranked:
        raise EmptyActionSet("the trial kept no fragment in U_I")
    return FragmentSet(name, tuple(f"I_{f['id']} ({f['plays']} plays)" for f in ranked),
                       tuple(f["actions"] for f in ranked), tuple(int(f["id"]) for f in ranked))


# --------------------------------------------------------------------------- the comparison

def _learn_job(fragment_set: FragmentSet, task: TaskParams, learner: LearnerParams,
               seed: int) -> LearningRun:
    return q_learning(BoxTask(task, fragment_set), learner, np.random.default_rng(seed))


@dataclass
class Comparison:
    """Learning runs of several action sets over the same seeds.

    names: (n_sets,) set names; k: (n_sets,) actions per set; seeds: (n_seeds,).
    success, time_s: (n_sets, n_seeds, episodes) per training episode (see LearningRun).
    eval_at: (j,); eval_success, eval_time_s: (n_sets, n_seeds, j).
    task, learner: the dicts of TaskParams / LearnerParams; wall_time_s: s of computing.
    """

    names: list[str]
    k: np.ndarray
    seeds: np.ndarray
    success: np.ndarray
    time_s: np.ndarray
    eval_at: np.ndarray
    eval_success: np.ndarray
    eval_time_s: np.ndarray
    task: dict
    learner: dict
    wall_time_s: float = 0.0
    q: list = field(default_factory=list, repr=False)  # [set][seed] final Q tables

    def save(self, path: "str | os.PathLike") -> Path:
        """``path`` + .npz (arrays, Q tables included) and + .json (the rest), atomically."""
        path = Path(path)
        arrays = {"k": self.k, "seeds": self.seeds, "success": self.success, "time_s": self.time_s,
                  "eval_at": self.eval_at, "eval_success": self.eval_success,
                  "eval_time_s": self.eval_time_s}
        arrays.update({f"q_{i}_{j}": q for i, row in enumerate(self.q) for j, q in enumerate(row)})
        atomic_write(path.with_name(path.name + ".npz"), lambda f: np.savez_compressed(f, **arrays))
        meta = {"format": "sandbox.downstream.Comparison/1", "names": self.names, "task": self.task,
                "learner": self.learner, "wall_time_s": self.wall_time_s}
        return atomic_write_text(path.with_name(path.name + ".json"), json.dumps(meta, indent=1))

    @classmethod
    def load(cls, path: "str | os.PathLike") -> "Comparison":
        """Read what ``save`` wrote (no pickles); a file that cannot be decoded is a
        ``files.DamagedFile`` naming it."""
        path = Path(path)
        js, npz = path.with_name(path.name + ".json"), path.with_name(path.name + ".npz")
        meta = read_json(js)
        with reading(js):
            n_sets = len(meta["names"])
        a = read_npz(npz)
        with reading(npz):
            q = [[a[f"q_{i}_{j}"] for j in range(len(a["seeds"]))] for i in range(n_sets) if f"q_{i}_0" in a]
            arrays = [a[k] for k in ("k", "seeds", "success", "time_s", "eval_at", "eval_success",
                                     "eval_time_s")]
        with reading(js):
            return cls(meta["names"], *arrays, meta["task"], meta["learner"], meta["wall_time_s"], q)


def compare(sets: Sequence[FragmentSet], task: TaskParams, learner: LearnerParams,
            seeds: Sequence[int], workers: int | None = 1) -> Comparison:
    """Run ``q_learning`` for every set with every seed (seed s: ``default_rng(s)``, the same
    seeds for every set). ``workers`` > 1 runs the jobs in worker processes; the results do
    not depend on it."""
    sets, seeds = list(sets), [int(s) for s in seeds]
    if not sets or not seeds:
        raise ValueError("need at least one action set and one seed")
    started = time.perf_counter()
    jobs = [(fs, task, learner, s) for fs in sets for s in seeds]
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(jobs) == 1:
        runs = [_learn_job(*job) for job in jobs]
    else:
        with local_pool(min(workers, len(jobs))) as pool:
            runs = list(pool.map(_learn_job, *zip(*jobs)))
    shape = (len(sets), len(seeds))

    def stack(attr):
        return np.array([getattr(r, attr) for r in runs]).reshape(*shape, -1)

    return Comparison(
        names=[fs.name for fs in sets], k=np.array([len(fs) for fs in sets]),
        seeds=np.array(seeds), success=stack("success"), time_s=stack("time_s"),
        eval_at=learner.eval_at, eval_success=stack("eval_success"),
        eval_time_s=stack("eval_time_s"), task=task.to_dict(), learner=learner.to_dict(),
        wall_time_s=time.perf_counter() - started,
        q=[[runs[i * len(seeds) + j].q for j in range(len(seeds))] for i in range(len(sets))])


def _blocks(x: np.ndarray, block: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-block means along the last axis; returns (block end episodes, means)."""
    n = x.shape[-1] // block * block
    means = x[..., :n].reshape(*x.shape[:-1], -1, block).mean(axis=-1)
    return np.arange(block, n + 1, block), means


def _mean_std(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample std (ddof = 1) over the seeds (axis 0); std 0 for a single seed."""
    std = x.std(axis=0, ddof=1) if len(x) > 1 else np.zeros(x.shape[1:])
    return x.mean(axis=0), std


def results_table(c: Comparison, last: int = 100) -> str:
    """A Markdown table: per set, mean ± std over seeds of the success rate of the last
    ``last`` training episodes (epsilon-greedy), of the final greedy evaluation, and of the
    greedy time to the goal (s; a failed episode counts as the time limit)."""
    last = min(last, c.success.shape[-1])
    lines = [f"state = {_state_label(c.task)}", "",
             f"| action set | K | success, last {last} training episodes | greedy policy: success "
             f"| greedy policy: time to goal (s) |", "|---|---|---|---|---|"]
    for i, name in enumerate(c.names):
        train = c.success[i, :, -last:].mean(axis=1)
        cells = [f"{name}", f"{int(c.k[i])}", _pm(train)]
        if c.eval_success.shape[-1]:
            cells += [_pm(c.eval_success[i, :, -1]), _pm(c.eval_time_s[i, :, -1], 1)]
        else:
            cells += ["—", "—"]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append(f"\n{len(c.seeds)} seeds each, {c.success.shape[-1]} episodes of "
                 f"{c.task['time_limit_steps'] * c.task['world']['dt']:g} s; mean ± sample std over seeds.")
    return "\n".join(lines)


def _pm(x: np.ndarray, digits: int = 2) -> str:
    std = float(np.std(x, ddof=1)) if len(x) > 1 else 0.0
    return f"{float(np.mean(x)):.{digits}f} ± {std:.{digits}f}"


def _state_label(task: dict) -> str:
    return "s(t) + last action" if task.get("last_action") else "s(t)"


def learning_figure(comparisons: "Comparison | Sequence[Comparison]", block: int = 20) -> Figure:
    """Learning curves, one row per comparison (e.g. state = s(t), state = s(t) + last action):
    (a) success rate and (b) time to goal of the training episodes, in blocks of ``block``
    episodes, (c) success rate of the greedy policy at its evaluations; mean ± 1 sample std
    over seeds (a band, not drawn for one seed; clipped by the axes)."""
    comparisons = [comparisons] if isinstance(comparisons, Comparison) else list(comparisons)
    if not comparisons:
        raise ValueError("need at least one Comparison")
    fig = Figure(figsize=(12, 0.5 + 3.6 * len(comparisons)), layout="constrained")
    subfigs = fig.subfigures(len(comparisons), 1, squeeze=False)[:, 0]
    for sub, c in zip(subfigs, comparisons):
        row = sub.subplots(1, 3)
        b = max(1, min(block, c.success.shape[-1]))
        for i, name in enumerate(c.names):
            colour = SET_COLOURS.get(name, plots.colour_for(name, i))
            label = f"{name}, K = {int(c.k[i])}"
            x, succ = _blocks(c.success[i].astype(float), b)
            _, tgo = _blocks(c.time_s[i], b)
            panels = [(row[0], x, succ), (row[1], x, tgo)]
            if c.eval_success.shape[-1]:
                panels.append((row[2], c.eval_at, c.eval_success[i]))
            for ax, xs, ys in panels:
                mean, std = _mean_std(ys)
                ax.plot(xs, mean, color=colour, lw=1.8, label=label, marker="o", ms=2.5)
                if len(c.seeds) > 1:
                    ax.fill_between(xs, mean - std, mean + std, color=colour, alpha=0.12, lw=0)
        limit = c.task["time_limit_steps"] * c.task["world"]["dt"]
        row[0].set(title="(a) training episodes (ε-greedy): success",
                   ylabel=f"success rate per {b} episodes", ylim=(-0.03, 1.03))
        row[1].set(title="(b) training episodes: time to goal",
                   ylabel=f"time to goal (s; {limit:g} if not reached)", ylim=(0, limit * 1.03))
        row[2].set(title="(c) greedy policy (ε = 0)", ylabel="success rate", ylim=(-0.03, 1.03))
        for ax in row:
            ax.set_xlabel("training episode")
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7.5, loc="upper left")
        memory = c.task.get("last_action")
        sub.suptitle(f"state = {_state_label(c.task)}" + (
            " (one action of memory, 729 × (K + 1) states)" if memory else
            " (the paper's sensor: 729 bins of the box regions)"), fontsize=10.5, fontweight="bold")
    c = comparisons[0]
    t, lr = c.task, c.learner
    limit = t["time_limit_steps"] * t["world"]["dt"]
    fig.suptitle(f"Box {t['box'] + 1} into region {t['goal_region']} within {limit:g} s: tabular SMDP "
                 f"Q-learning, one action = one whole fragment, per action set", fontsize=11.5)
    fig.text(0.01, 0.0, f"{len(c.seeds)} seeds × {c.success.shape[-1]} episodes per set; mean ± 1 "
             f"sample std over seeds; α = {lr['alpha']:g}, γ = {lr['gamma']:g} per s, ε = "
             f"{lr['epsilon']:g}, Q = 0 at the start; greedy: {lr['eval_episodes']} episodes every "
             f"{lr['eval_every']}; the robot's pose is never part of the state", fontsize=7.5,
             color="0.35", va="bottom")
    fig.get_layout_engine().set(rect=(0, 0.025, 1, 0.975))
    return fig


def greedy_record(task: TaskParams, fragment_set: FragmentSet, q: np.ndarray,
                  rng: np.random.Generator, config: Config | None = None) -> tuple[EpisodeRecord, bool]:
    """Record one episode of the greedy policy of ``q`` (random tie-breaks from ``rng``), every
    step, as an ``experiment.EpisodeRecord`` for ``render.save_gif``. ``source`` of a step is
    the id of the extracted fragment I_i played (``FragmentSet.sources``; -1 if it is none),
    so the GIF's caption names it. The record ends at the goal step. Returns (record, success).
    """
    env = BoxTask(task, fragment_set, sample_every=1)
    state = env.reset()
    world = env.world
    start_robot = world.robot_pose()
    start_boxes = np.column_stack([world.box_positions(), world.box_angles()])
    acts, source, starts, sens, robot, boxes = [], [], [], [], [], []
    done = reached = False
    while not done:
        k = greedy_action(q[state], rng)
        before = len(world.pose_samples())
        a = fragment_set.fragments[k][: task.time_limit_steps - env.steps]
        out = env.step(k)
        n = out.steps
        acts.append(a[:n])
        source.append(np.full(n, fragment_set.sources[k]))
        starts.append(np.arange(n) == 0)
        robot.append(world.pose_samples()[before:before + n])
        boxes.append(world.box_samples()[before:before + n])
        sens.append(env.last_sensors)
        state, done, reached = out.state, out.terminal or out.truncated, out.terminal
    config = config or Config(explorer=preset("A"), world=task.world, name=fragment_set.name)
    record = EpisodeRecord(
        config=config, seed=0, learned_resets=0, actions=np.concatenate(acts),
        source=np.concatenate(source), piece_start=np.concatenate(starts),
        sensors=np.concatenate(sens).astype(np.int64), robot=np.concatenate(robot),
        boxes=np.concatenate(boxes), discoveries=np.zeros(0, np.int64), extracted=[],
        fragments=[], start_robot=start_robot, start_boxes=start_boxes)
    return record, reached


# --------------------------------------------------------------------------- the protocol

@dataclass(frozen=True)
class DownstreamScale:
    """How big ``run_downstream`` is.

    name: "paper" (the source trials at the paper's size) or "quick" (a smoke test).
    source_resets, source_steps: episodes x steps of the A and A' source trials (paper: 200 x
        50,000 steps of 0.02 s); source_seed: their seed.
    seeds: learning runs per action set (seeds 0 .. seeds-1).
    learner: the Q-learner (episodes, alpha, gamma, epsilon, evaluation).
    random_seed: seed of the generator that draws the random set.
    block: episodes per point of the training curves.
    gif_dpi: resolution of the GIFs (60: each well under 1 MB).
    """

    name: str
    source_resets: int
    source_steps: int
    seeds: int
    learner: LearnerParams
    source_seed: int = 0
    random_seed: int = 0
    block: int = 20
    gif_dpi: float = 60.0

    def __post_init__(self):
        for n, low, high in (("source_resets", 1, MAX_RESETS), ("source_steps", 1, MAX_STEPS_PER_RESET),
                             ("seeds", 1, MAX_LEARNING_SEEDS), ("source_seed", 0, MAX_SEED),
                             ("random_seed", 0, MAX_SEED), ("block", 1, MAX_EPISODES)):
            _check_int(n, getattr(self, n), low, high)
        if not isinstance(self.learner, LearnerParams):
            raise TypeError("learner must be a LearnerParams")
        _check_real("gif_dpi", self.gif_dpi, 10.0, 300.0)


DOWNSTREAM_SCALES = MappingProxyType({
    # paper: seed 4 is the first of the reproduction's A seeds (figures/summary.json) whose
    # U_I is not empty after 200 episodes under A's reading base_rate (seeds 0-3 keep none)
    "paper": DownstreamScale("paper", 200, 50_000, seeds=10, source_seed=4,
                             learner=LearnerParams(episodes=400)),
    # quick: seed 7 is a seed whose short A trial keeps fragments (most keep none that early)
    "quick": DownstreamScale("quick", 4, 10_000, seeds=2, source_seed=7, block=5, gif_dpi=40.0,
                             learner=LearnerParams(episodes=20, eval_every=10, eval_episodes=2)),
})


def source_trial(algorithm: str, scale: DownstreamScale, cache: "str | os.PathLike",
                 log=None) -> TrialResult:
    """``run_trial(preset(algorithm), source_seed, source_resets, source_steps)``, cached.

    The result is stored in ``cache`` as ``<A|Aprime>_seed<s>_<resets>x<steps>.json/.npz``
    (``TrialResult.save``) and read back from there the next time; a trial depends only on
    its config and seed, so the cache holds exactly what a rerun would compute. A cached trial
    whose stored config differs from today's preset and WorldParams is run again (a change
    of the code's physics is not detected: delete the cache folder after one). A damaged one
    is moved into ``cache/damaged/`` with one line on stderr (``files.move_aside``) and run again.
    """
    if algorithm not in ("A", "A'"):
        raise ValueError(f"algorithm must be 'A' or \"A'\", got {algorithm!r}")
    label = "Aprime" if algorithm == "A'" else "A"
    stem = Path(cache) / f"{label}_seed{scale.source_seed}_{scale.source_resets}x{scale.source_steps}"
    cached = _cached_trial(stem)
    if cached is not None and cached.config.to_dict() == as_config(algorithm).to_dict():
        return cached  # else absent, damaged, or the parameters changed since it was stored
    if log:
        log(f"running the source trial {algorithm} seed {scale.source_seed}: {scale.source_resets} x "
            f"{scale.source_steps} steps (cached in {stem}.json/.npz) ...")
    result = run_trial(algorithm, scale.source_seed, scale.source_resets, scale.source_steps)
    result.save(stem)
    return result


def _cached_trial(stem: Path) -> TrialResult | None:
    """The TrialResult stored at ``stem`` (.json + .npz), or None if absent or damaged (then
    moved aside, with one line on stderr)."""
    files = [stem.with_name(stem.name + ".json"), stem.with_name(stem.name + ".npz")]
    if not all(f.exists() for f in files):
        return None
    try:
        return TrialResult.load(stem)
    except DamagedFile as damage:
        move_aside(files, damage, what="damaged cached trial")
        return None


def build_sets(a_result: TrialResult, aprime_result: TrialResult, random_seed: int = 0,
               params: WorldParams | None = None) -> tuple[list[FragmentSet], BaseActionSet]:
    """The four sets of the comparison (module docstring) and A's base action set.
    K = len(A's base action set) for the random and A' sets; the hand-designed set has 4.
    params: the world the sets are measured in (default: the A trial's own world)."""
    params = a_result.config.world if params is None else params
    a_set = base_action_set(a_result, params)
    discovered = discovered_set(a_set)
    k = len(discovered)
    sets = [discovered, kept_set(aprime_result, k), hand_designed_set(params),
            random_set(k, np.random.default_rng(random_seed), a_result.config.explorer)]
    return sets, a_set


@dataclass(frozen=True)
class DownstreamPlan:
    """A validated ``python -m sandbox downstream``."""

    scale: DownstreamScale
    out: Path
    cache: Path
    workers: int | None
    task: TaskParams = field(default_factory=TaskParams)


def plan_downstream(scale: str = "paper", out=None, cache=None, *,
                    seeds: int | None = None, episodes: int | None = None,
                    workers: int | None = None) -> DownstreamPlan:
    """Validate everything before anything runs or is created; a ValueError names the option
    and its range. ``out``/``cache`` default to figures/ and runs/downstream/ at paper scale,
    and to runs/quick-downstream/ (figures and cache) at any smaller scale: a quick run never
    writes into figures/."""
    if scale not in DOWNSTREAM_SCALES:
        raise ValueError(f"--scale must be one of {', '.join(DOWNSTREAM_SCALES)}, got {scale!r}")
    sc = DOWNSTREAM_SCALES[scale]
    if seeds is not None:
        sc = replace(sc, seeds=check_int("--seeds", seeds, 1, MAX_LEARNING_SEEDS))
    if episodes is not None:
        sc = replace(sc, learner=replace(sc.learner, episodes=check_int("--episodes", episodes, 1,
                                                                          MAX_EPISODES)))
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"--workers must be an integer >= 1, got {workers!r}")
    paper = scale == "paper"
    out = Path(out if out is not None else ("figures" if paper else "runs/quick-downstream"))
    cache = Path(cache if cache is not None else ("runs/downstream" if paper else "runs/quick-downstream/cache"))
    check_writable_folder(out, "--out")
    check_writable_folder(cache, "--cache")
    guard(out, _producer(sc))
    return DownstreamPlan(sc, out, cache, workers)


def _producer(sc: DownstreamScale) -> Producer:
    """Sized by the computation: learning runs x episodes x the source trial's steps."""
    base = DOWNSTREAM_SCALES[sc.name]
    options = "".join(f" --{name} {mine}" for name, mine, theirs in
                      (("seeds", sc.seeds, base.seeds), ("episodes", sc.learner.episodes, base.learner.episodes))
                      if mine != theirs)
    return Producer("downstream", f"python -m sandbox downstream --scale {sc.name}{options}",
                    f"{sc.name} scale: {sc.seeds} seeds x {sc.learner.episodes} episodes",
                    float(sc.seeds * sc.learner.episodes * sc.source_resets * sc.source_steps))


def best_seed(c: Comparison, i: int = 0) -> tuple[int, float, float]:
    """The seed index whose greedy policy of set ``i`` did best at the last evaluation: highest
    success rate, then shortest time to goal, then first. Returns (index, success, time s)."""
    n = len(c.seeds)
    if not c.eval_success.shape[-1]:
        return 0, math.nan, math.nan
    success, t = c.eval_success[i, :, -1], c.eval_time_s[i, :, -1]
    j = int(np.lexsort((np.arange(n), t, -success))[0])
    return j, float(success[j]), float(t[j])


def _source_trials(sc: DownstreamScale, cache: Path, workers: int | None, log) -> list[TrialResult]:
    """A and A' (cached); the two run side by side when both are missing and workers allow."""
    if (workers or os.cpu_count() or 1) > 1:
        with local_pool(2) as pool:
            futures = [pool.submit(source_trial, name, sc, cache) for name in ("A", "A'")]
            if log:
                log(f"source trials A and A' seed {sc.source_seed}, {sc.source_resets} x "
                    f"{sc.source_steps} steps: read from or written to {cache}/")
            return [f.result() for f in futures]
    return [source_trial(name, sc, cache, log) for name in ("A", "A'")]


def run_downstream(plan: DownstreamPlan, log=print) -> dict:
    """The whole experiment: the source trials (cached), the four sets, one comparison per
    state reading (s(t); s(t) + last action), the figure, the GIFs.

    Writes into ``plan.out``: downstream_learning.png, gif_base_action_<k>.gif (k = 1..K, one
    per base action of A's set) and gif_downstream_policy.gif (the greedy policy of A's set:
    the best seed of the state reading whose best seed does best, ties to s(t)); into
    ``plan.cache``: comparison_<scale>_<state>.json/.npz and summary_<scale>.json.
    Returns {"figure", "policy_gif", "base_action_gifs", "comparisons", "tables", "timings_s"}.
    """
    from .render import fragment_gif, save_gif  # matplotlib animation only here

    sc, timings = plan.scale, {}
    started = time.perf_counter()
    for folder in (plan.out, plan.cache):  # the .tmp files of a run killed while writing
        remove_stale_tmp(folder)
    a_result, aprime_result = _source_trials(sc, plan.cache, plan.workers, log)
    timings["source_trials_s"] = time.perf_counter() - started

    t0 = time.perf_counter()
    sets, a_set = build_sets(a_result, aprime_result, sc.random_seed, plan.task.world)
    timings["sets_s"] = time.perf_counter() - t0
    log("action sets: " + "; ".join(f"{fs.name}: K = {len(fs)}" for fs in sets))

    t0 = time.perf_counter()
    tasks = [replace(plan.task, last_action=False), replace(plan.task, last_action=True)]
    comparisons, stems = [], []
    for task in tasks:
        c = compare(sets, task, sc.learner, range(sc.seeds), plan.workers)
        stem = plan.cache / f"comparison_{sc.name}_{'last_action' if task.last_action else 'sensor'}"
        c.save(stem)
        comparisons.append(c)
        stems.append(stem)
    timings["learning_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    figure = plan.out / "downstream_learning.png"
    fig = learning_figure(comparisons, sc.block)
    atomic_write(figure, lambda f: fig.savefig(f, format="png", dpi=100))
    timings["figure_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    gifs = []
    for k, b in enumerate(a_set, 1):
        label = f"base action {k}/{len(a_set)} of A: {b.name} ({100 * b.credit_share:.0f}% credit)"
        gifs.append(fragment_gif([b.actions], plan.out / f"gif_base_action_{k}.gif",
                                 params=empty_field(plan.task.world), labels=[label], every=2,
                                 fps=20, dpi=sc.gif_dpi))
    for stale in plan.out.glob("gif_base_action_*.gif"):  # left by a run with a larger set
        tail = stale.stem.rsplit("_", 1)[-1]
        if tail.isdigit() and int(tail) > len(a_set):
            stale.unlink()
    picks = [best_seed(c, 0) for c in comparisons]
    v = max(range(len(tasks)), key=lambda j: (np.nan_to_num(picks[j][1]), -j))
    j = picks[v][0]
    seed = int(comparisons[v].seeds[j])
    record, reached = greedy_record(tasks[v], sets[0], comparisons[v].q[0][j],
                                    np.random.default_rng(seed),
                                    Config(explorer=a_result.config.explorer, world=plan.task.world,
                                           name="greedy Q policy over A's set"))
    n = len(record.actions)
    every = max(5, math.ceil(n / 240))  # at most ~240 frames: well under 1 MB at dpi 60
    policy_gif = save_gif(record, plan.out / "gif_downstream_policy.gif", every=every, fps=20,
                          start=(n - 1) % every, dpi=sc.gif_dpi)  # the last frame: the goal step
    timings["gifs_s"] = time.perf_counter() - t0
    timings["total_s"] = time.perf_counter() - started

    tables = [results_table(c) for c in comparisons]
    policy = {"state": tasks[v].state_label, "seed": seed, "reached_goal": bool(reached),
              "seconds": len(record.actions) * plan.task.world.dt}
    summary = {"scale": sc.name, "task": plan.task.to_dict(), "learner": sc.learner.to_dict(),
               "seeds": sc.seeds, "source": {"seed": sc.source_seed, "resets": sc.source_resets,
                                             "steps_per_reset": sc.source_steps},
               "sets": {fs.name: list(fs.labels) for fs in sets}, "tables_markdown": tables,
               "policy_gif": policy, "timings_s": timings}
    atomic_write_text(plan.cache / f"summary_{sc.name}.json", json.dumps(summary, indent=1))
    manifest_record(plan.out, _producer(sc), [figure, policy_gif, *gifs])
    for table in tables:
        log(table + "\n")
    log(f"gif_downstream_policy.gif: greedy policy over A's set, state = {policy['state']}, seed "
        f"{seed}: {'reached the goal' if reached else 'did not reach the goal'} in "
        f"{policy['seconds']:.1f} s")
    log("timings (s): " + ", ".join(f"{k[:-2]} {v:.1f}" for k, v in timings.items()))
    return {"figure": figure, "policy_gif": policy_gif, "base_action_gifs": gifs,
            "comparisons": stems, "tables": tables, "timings_s": timings}


# --------------------------------------------------------------------------- for the notebook

def notebook_sets(quick: bool, root: "str | os.PathLike") -> tuple[list[FragmentSet], BaseActionSet]:
    """The four sets for notebook 08. Full scale: from the paper-scale source trials cached in
    ``root/runs/downstream`` (run there once, about 2 min, if missing); quick: from the quick
    source trials, in a temporary folder (nothing is left in the repository)."""
    import tempfile

    sc = DOWNSTREAM_SCALES["quick" if quick else "paper"]
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) if quick else Path(root) / "runs" / "downstream"
        a_result, aprime_result = (source_trial(name, sc, cache) for name in ("A", "A'"))
    return build_sets(a_result, aprime_result, sc.random_seed)


def sets_markdown(sets: Sequence[FragmentSet]) -> str:
    """A Markdown table of the sets: name, K, and each fragment's label and length (s)."""
    lines = ["| action set | K | actions (duration) |", "|---|---|---|"]
    for fs in sets:
        items = "; ".join(f"{label} ({len(a) * 0.02:.2f} s)" for label, a in zip(fs.labels, fs.fragments))
        lines.append(f"| {fs.name} | {len(fs)} | {items} |")
    return "\n".join(lines)


def stored_tables(cache: "str | os.PathLike", scale: str = "paper") -> str:
    """The results tables of the comparisons ``run_downstream`` stored in ``cache`` (Markdown),
    or a line saying which command makes them."""
    cache = Path(cache)
    found = [cache / f"comparison_{scale}_{v}" for v in ("sensor", "last_action")]
    found = [p for p in found if p.with_name(p.name + ".json").exists()]
    if not found:
        return (f"No stored comparison in `{cache}` yet: `python -m sandbox downstream --out figures` "
                f"(a few minutes on 2 cores) makes it.")
    return "\n\n".join(results_table(Comparison.load(p)) for p in found)


class Panel:
    """A small live comparison for the classroom: pick the state reading, the episodes and
    the seeds, press "run"; the learning curves and the table are redrawn (ipywidgets, PNG)."""

    def __init__(self, sets: Sequence[FragmentSet], *, episodes: int = 100, seeds: int = 2,
                 last_action: bool = True, workers: int | None = None, autorun: bool = True):
        import ipywidgets  # only the notebook needs it

        self.sets, self.workers = list(sets), workers
        style = {"description_width": "12em"}
        self.state = ipywidgets.ToggleButtons(options=[("s(t)", False), ("s(t) + last action", True)],
                                              value=last_action, description="state", style=style)
        self.episodes = ipywidgets.IntSlider(value=episodes, min=min(5, episodes), max=max(400, episodes),
                                             step=5, description="training episodes", style=style)
        self.seeds = ipywidgets.IntSlider(value=seeds, min=1, max=max(5, seeds),
                                          description="seeds", style=style)
        self.button = ipywidgets.Button(description="run", button_style="primary")
        self.image = ipywidgets.Image(format="png")
        self.table = ipywidgets.HTML()
        self.button.on_click(lambda _: self.rerun())
        self.widget = ipywidgets.VBox([self.state, self.episodes, self.seeds, self.button,
                                       self.image, self.table])
        self.comparison: Comparison | None = None
        if autorun:
            self.rerun()

    def rerun(self) -> Comparison:
        import io

        episodes = int(self.episodes.value)
        learner = LearnerParams(episodes=episodes, eval_every=max(1, episodes // 4), eval_episodes=2)
        self.comparison = compare(self.sets, TaskParams(last_action=bool(self.state.value)), learner,
                                  range(int(self.seeds.value)), self.workers)
        fig = learning_figure(self.comparison, block=max(1, episodes // 10))
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=70)
        self.image.value = buf.getvalue()
        rows = results_table(self.comparison, last=max(1, episodes // 4)).splitlines()
        self.table.value = "<pre>" + "\n".join(rows) + "</pre>"
        return self.comparison

    def _ipython_display_(self):
        """A static picture of the curves and the table (an exported page keeps it), then the
        live panel (``widgets.show_panel``)."""
        from .widgets import show_panel

        show_panel(self.widget, bytes(self.image.value), self.table.value)
