"""The deep learners of the transfer study (optional extra ``deep``: stable-baselines3, torch).

docs/transfer.md, section 4. ``dqn``: Stable-Baselines3 DQN over ``gym.FragmentActions`` (one
action = one whole fragment of the set) on ``FlattenObservation(BoxPushEnv(observe_pose=True,
task=...))``: x, y, cos, sin of the heading and the regions one-hot (31 inputs). ``ppo`` (raw
control): PPO on the same observation with the Box(2) wheel commands, frame_skip 10. Both
train for the budget's physics time and evaluate the deterministic policy at its points, as
the tabular learner does (``learner.BudgetParams``).
"""

from __future__ import annotations

import math

import numpy as np

from ...limits import DT
from .learner import TransferRun

__all__ = ["require_deep", "make_env", "deep_run", "FRAME_SKIP"]

FRAME_SKIP = 10  # physics steps per PPO decision on raw control (0.2 s)


def require_deep() -> None:
    """ImportError in one line when the extra is missing."""
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        raise ImportError("--deep needs the deep extra: pip install -e \".[deep]\" "
                          "(stable-baselines3 and torch)") from None


def make_env(task, fragment_set=None):
    """The wrapped Gymnasium environment of a task: FragmentActions over ``fragment_set``, or
    raw wheel commands (frame_skip 10) when it is None; the observation flattened."""
    import gymnasium

    from ..gym import BoxPushEnv, FragmentActions
    kwargs = dict(observe_pose=True, max_episode_steps=task.time_limit_steps)
    if task.kind == "box":
        kwargs.update(task="box_to_region", target_box=task.box, target_region=task.region)
    else:
        kwargs.update(task="novelty")
    if fragment_set is None:
        env = BoxPushEnv(frame_skip=FRAME_SKIP, **kwargs)
        return gymnasium.wrappers.FlattenObservation(env)
    return gymnasium.wrappers.FlattenObservation(FragmentActions(BoxPushEnv(**kwargs), fragment_set))


def deep_run(job) -> TransferRun:
    """Train ``job.learner`` ("dqn" or "ppo") for the budget's physics time, evaluating the
    deterministic policy at every point (the first decision at or after it)."""
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(1)
    b = job.budget
    env, probe = make_env(job.task, job.fragment_set), make_env(job.task, job.fragment_set)
    env.reset(seed=job.seed, options={"forget_seen": True})
    points = b.eval_points_s
    marks = np.rint(points / DT).astype(np.int64)
    at, scores = np.zeros(len(points)), np.zeros(len(points))

    def score(model):
        runs = []
        for _ in range(b.deep_eval_episodes):
            obs, _ = probe.reset(options={"forget_seen": True})
            total, done = 0.0, False
            while not done:
                action, _ = model.predict(obs, deterministic=True)
                obs, reward, terminated, truncated, _ = probe.step(action)
                total, done = total + float(reward), terminated or truncated
            runs.append(total)
        return float(np.mean(runs))

    class Budget(BaseCallback):
        def __init__(self):
            super().__init__()
            self.played, self.j, self.episodes = 0, 0, 0

        def _on_step(self) -> bool:
            self.played += sum(int(i["steps"]) for i in self.locals["infos"])
            self.episodes += int(np.sum(self.locals["dones"]))
            while self.j < len(marks) and self.played >= marks[self.j]:
                at[self.j], scores[self.j] = self.played * DT, score(self.model)
                self.j += 1
            return self.j < len(marks)

    if job.fragment_set is None:
        decisions = math.ceil(b.budget_s / (FRAME_SKIP * DT))
        model = PPO("MlpPolicy", env, seed=job.seed, device="cpu", verbose=0)
    else:
        mean_s = float(np.mean(job.fragment_set.lengths)) * DT
        decisions = math.ceil(b.budget_s / mean_s)
        model = DQN("MlpPolicy", env, seed=job.seed, device="cpu", verbose=0, learning_starts=1000,
                    buffer_size=50_000, exploration_fraction=0.2, exploration_final_eps=0.05,
                    train_freq=4, target_update_interval=1000)
    callback = Budget()
    at[0], scores[0] = 0.0, score(model)
    callback.j = 1
    model.learn(total_timesteps=decisions, callback=callback)
    if callback.j < len(marks):  # total_timesteps came before the budget: the last policy stands
        for j in range(callback.j, len(marks)):
            at[j], scores[j] = callback.played * DT, score(model)
    return TransferRun(points, at, scores, callback.episodes)
