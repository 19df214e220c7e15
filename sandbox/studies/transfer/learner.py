"""Tabular Q-learning with semi-Markov (SMDP) updates, one action = one whole fragment.

The update and the tie-breaks (docs/decisions.md, "Downstream learning"): Q(s, k) += alpha
[R + gamma^tau max Q(s', .) - Q(s, k)], tau in s, no bootstrap at the goal; the greedy action
breaks ties at random. Two schedules: a number of episodes (the paper-sensor comparison,
``python -m sandbox downstream``), and a fixed physics time with the greedy policy evaluated
at fixed points of training time, so sets of long and short fragments get the same robot time
(docs/transfer.md, section 5).

``LearnerParams``  the episode schedule: episodes, alpha, gamma, epsilon, evaluations.
``smdp_update``    the update (gamma per second); ``greedy_action``: argmax, random ties.
``q_learning``     training for ``episodes`` on an ``env.SmdpTask``, and its ``LearningRun``.
``BudgetParams``   budget, evaluation points and the learner's alpha, gamma, epsilon.
``TransferRun``    one run's greedy curve (score at each point) and ``auc`` / ``final``.
``tabular_run``    the learner on a ``pose_task.PoseTask``, all randomness from one rng.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..env import Outcome, SmdpTask
from ...limits import DT, MAX_EPISODES, check_int, check_real

__all__ = ["LearnerParams", "smdp_update", "greedy_action", "LearningRun", "q_learning",
           "BudgetParams", "TransferRun", "tabular_run", "auc_of", "run_episode"]


# --------------------------------------------------------------------------- episodes (python -m sandbox downstream)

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
        for name, low in (("episodes", 1), ("eval_every", 1), ("eval_episodes", 0)):
            object.__setattr__(self, name, check_int(name, getattr(self, name), low, MAX_EPISODES))
        object.__setattr__(self, "alpha", check_real("alpha", self.alpha, 0.0, 1.0, open_low=True))
        object.__setattr__(self, "gamma", check_real("gamma", self.gamma, 0.0, 1.0))
        object.__setattr__(self, "epsilon", check_real("epsilon", self.epsilon, 0.0, 1.0))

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


# --- the update and the episode schedule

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
    """Tabular SMDP Q-learning on ``task`` (docs/decisions.md, "Downstream learning"); all
    randomness from ``rng``."""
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


# --------------------------------------------------------------------------- a physics-time budget (transfer)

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
