"""The learner: tabular Q-learning with semi-Markov (SMDP) updates, one action = one whole fragment.

``LearnerParams`` (validated), ``smdp_update`` (the update, gamma per second), ``greedy_action``
(random tie-breaks), ``q_learning`` (training with periodic greedy evaluations) and its
``LearningRun``. The update rule and its choices: docs/decisions.md, "Downstream learning".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...limits import MAX_EPISODES, check_int, check_real
from ..env import Outcome, SmdpTask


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
