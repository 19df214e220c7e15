"""Tabular SMDP Q-learning on a physics-time budget, its greedy evaluations and the two metrics.

The update and the tie-breaks are ``downstream.smdp_update`` and ``downstream.greedy_action``
(docs/decisions.md, "Downstream learning"): Q(s, k) += alpha [R + gamma^tau max Q(s', .) -
Q(s, k)], tau in s, no bootstrap at the goal. What is new here (docs/transfer.md, section 5):
training lasts a fixed physics time, not a number of episodes, and the greedy policy is
evaluated at fixed points of training time, so sets of long and short fragments get the same
robot time.

``BudgetParams``  budget, evaluation points and the learner's alpha, gamma, epsilon.
``TransferRun``   one run's greedy curve (score at each point) and ``auc`` / ``final``.
``tabular_run``   the learner on a ``transfer.env.PoseTask``, all randomness from one rng.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..downstream import greedy_action, smdp_update
from ...limits import DT, check_int, check_real

__all__ = ["BudgetParams", "TransferRun", "tabular_run", "auc_of", "run_episode"]


@dataclass(frozen=True)
class BudgetParams:
    """budget_s: training physics time per run, s; eval_every_s: s of training time between
    greedy evaluations (also one at 0); eval_episodes: greedy episodes per evaluation (tabular;
    the deep learners use ``deep_eval_episodes``); alpha, gamma (per second), epsilon: the
    tabular learner's step size, discount and exploration."""

    budget_s: float = 18_000.0
    eval_every_s: float = 1_200.0
    eval_episodes: int = 3
    deep_eval_episodes: int = 1
    alpha: float = 0.1
    gamma: float = 0.95
    epsilon: float = 0.1

    def __post_init__(self):
        check_real("budget_s", self.budget_s, 0.0, open_low=True)
        check_real("eval_every_s", self.eval_every_s, 0.0, self.budget_s, open_low=True)
        check_int("eval_episodes", self.eval_episodes, 1)
        check_int("deep_eval_episodes", self.deep_eval_episodes, 1)
        check_real("alpha", self.alpha, 0.0, 1.0, open_low=True)
        check_real("gamma", self.gamma, 0.0, 1.0)
        check_real("epsilon", self.epsilon, 0.0, 1.0)

    @property
    def budget_steps(self) -> int:
        return int(round(self.budget_s / DT))

    @property
    def eval_points_s(self) -> np.ndarray:
        """Training time (s) of each evaluation: 0, eval_every_s, ..., budget_s."""
        n = int(round(self.budget_s / self.eval_every_s))
        return np.linspace(0.0, n * self.eval_every_s, n + 1)

    def to_dict(self) -> dict:
        return {f: getattr(self, f) for f in ("budget_s", "eval_every_s", "eval_episodes",
                                                "deep_eval_episodes", "alpha", "gamma", "epsilon")}


def auc_of(scores: np.ndarray, points_s: np.ndarray) -> np.ndarray:
    """Area under the greedy curve over training time, trapezoid, divided by its span (units of
    the score: a success rate, or new s(t) per episode). scores: (..., j) at points_s (j,)."""
    span = float(points_s[-1] - points_s[0])
    return np.trapezoid(scores, points_s, axis=-1) / span


@dataclass
class TransferRun:
    """One learning run. points_s: (j,) nominal evaluation points (s of training time);
    at_s: (j,) training time when each evaluation was made (the first episode end at or after
    the point); scores: (j,) mean greedy score there; episodes: training episodes played;
    wall_s: computing time, s."""

    points_s: np.ndarray
    at_s: np.ndarray
    scores: np.ndarray
    episodes: int
    wall_s: float = 0.0

    @property
    def auc(self) -> float:
        return float(auc_of(self.scores, self.points_s))

    @property
    def final(self) -> float:
        return float(self.scores[-1])

    def arrays(self) -> dict:
        return {"points_s": self.points_s, "at_s": self.at_s, "scores": self.scores,
                "episodes": np.int64(self.episodes), "wall_s": np.float64(self.wall_s)}

    @classmethod
    def from_arrays(cls, a) -> "TransferRun":
        return cls(a["points_s"], a["at_s"], a["scores"], int(a["episodes"]), float(a["wall_s"]))


def run_episode(env, q: np.ndarray, rng: np.random.Generator, epsilon: float, alpha: float | None,
                gamma: float, limit_steps: int | None = None) -> tuple[float, int]:
    """One episode of ``env`` (a PoseTask or any task with reset(limit) / step); Q updated in
    place when ``alpha`` is given. Returns (score: 1/0 success for a box task, the reward sum
    for novelty; physics steps played)."""
    state, score = env.reset(limit_steps), 0.0
    while True:
        if epsilon > 0 and rng.random() < epsilon:
            action = int(rng.integers(env.n_actions))
        else:
            action = greedy_action(q[state], rng)
        outcome = env.step(action)
        score += outcome.reward
        if alpha is not None:
            smdp_update(q, state, action, outcome, alpha, gamma)
        state = outcome.state
        if outcome.terminal or outcome.truncated:
            return score, env.steps


def tabular_run(env, params: BudgetParams, rng: np.random.Generator,
                evaluate: "Callable[[np.ndarray], float] | None" = None) -> tuple[TransferRun, np.ndarray]:
    """Train tabular SMDP Q-learning on ``env`` for ``params.budget_s`` of physics time (the
    last episode cut at the budget); evaluate the greedy policy at each point: ``evaluate(q)``
    (default: the mean score of ``params.eval_episodes`` greedy episodes, drawn from ``rng``).
    Returns the run and the final Q table (n_states, n_actions)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    q = np.zeros((env.n_states, env.n_actions))
    points = params.eval_points_s
    marks = np.rint(points / DT).astype(np.int64)
    at, scores = np.zeros(len(points)), np.zeros(len(points))
    played, episodes, j = 0, 0, 0

    if evaluate is None:
        def evaluate(q):
            runs = [run_episode(env, q, rng, 0.0, None, params.gamma)[0] for _ in range(params.eval_episodes)]
            return float(np.mean(runs))

    while j < len(points):
        if played >= marks[j]:
            at[j], scores[j] = played * DT, evaluate(q)
            j += 1
            continue
        _, n = run_episode(env, q, rng, params.epsilon, params.alpha, params.gamma,
                           limit_steps=min(env.task.time_limit_steps, params.budget_steps - played))
        played += n
        episodes += 1
    return TransferRun(points, at, scores, episodes), q
