"""The learning curves of the downstream comparison (section 5 of the paper leaves reusing the
base action set to future work; ``sandbox.studies.transfer``'s paper-sensor option builds that step).

``learning_figure`` draws what ``transfer.sensor_comparison.compare`` returned (a ``Comparison``): per action
set, the success rate and the time to the goal of the training episodes in blocks, and the
success of the greedy policy at its evaluations, mean ± 1 sample std over seeds.
``SET_COLOURS``: one colour per action set (A's and A''s as in every other figure).
It reads a ``Comparison``'s fields and imports nothing of ``sandbox.studies.transfer``, which draws
with it (``transfer.downstream_run``): the two modules share a layer, and the import goes one way.
"""

from __future__ import annotations

from collections.abc import Iterable
from types import MappingProxyType

import numpy as np
from matplotlib.figure import Figure

from ..style import ALGORITHM_COLOURS, NOTE_COLOUR, OKABE_ITO
from .common import colour_for

__all__ = ["SET_COLOURS", "learning_figure"]

SET_COLOURS = MappingProxyType({"A (discovered)": ALGORITHM_COLOURS["A"],
                                "A' (kept, most played)": ALGORITHM_COLOURS["A'"],
                                "hand-designed": OKABE_ITO["bluish_green"],
                                "random f_rnd": ALGORITHM_COLOURS["Random"]})


def _blocks(x: np.ndarray, block: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-block means along the last axis; returns (block end episodes, means)."""
    n = x.shape[-1] // block * block
    means = x[..., :n].reshape(*x.shape[:-1], -1, block).mean(axis=-1)
    return np.arange(block, n + 1, block), means


def _mean_std(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample std (ddof = 1) over the seeds (axis 0); std 0 for a single seed."""
    std = x.std(axis=0, ddof=1) if len(x) > 1 else np.zeros(x.shape[1:])
    return x.mean(axis=0), std


def learning_figure(comparisons, block: int = 20) -> Figure:
    """Learning curves, one row per comparison (e.g. state = s(t), state = s(t) + last action):
    (a) success rate and (b) time to goal of the training episodes, in blocks of ``block``
    episodes, (c) success rate of the greedy policy at its evaluations; mean ± 1 sample std
    over seeds (a band, not drawn for one seed; clipped by the axes). ``comparisons``: one
    ``transfer.sensor_comparison.Comparison`` or a sequence of them."""
    comparisons = list(comparisons) if isinstance(comparisons, Iterable) else [comparisons]
    if not comparisons:
        raise ValueError("need at least one Comparison")
    fig = Figure(figsize=(12, 0.5 + 3.6 * len(comparisons)), layout="constrained")
    subfigs = fig.subfigures(len(comparisons), 1, squeeze=False)[:, 0]
    for sub, c in zip(subfigs, comparisons):
        row = sub.subplots(1, 3)
        b = max(1, min(block, c.success.shape[-1]))
        for i, name in enumerate(c.names):
            colour = SET_COLOURS.get(name, colour_for(name, i))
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
        limit = c.time_limit_s
        row[0].set(title="(a) training episodes (ε-greedy): success",
                   ylabel=f"success rate per {b} episodes", ylim=(-0.03, 1.03))
        row[1].set(title="(b) training episodes: time to goal",
                   ylabel=f"time to goal (s; {limit:g} if not reached)", ylim=(0, limit * 1.03))
        row[2].set(title="(c) greedy policy (ε = 0)", ylabel="success rate", ylim=(-0.03, 1.03))
        for ax in row:
            ax.set_xlabel("training episode")
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7.5, loc="upper left")
        world = c.task["world"]
        n_bins = (world["regions_per_side"] ** 2) ** world["n_boxes"]  # n_bin of eq 20
        sub.suptitle(f"state = {c.state_label}" + (
            f" (one action of memory, {n_bins} × (K + 1) states)" if c.task.get("last_action") else
            f" (the paper's sensor: {n_bins} bins of the box regions)"), fontsize=10.5, fontweight="bold")
    c = comparisons[0]
    t, lr, limit = c.task, c.learner, c.time_limit_s
    fig.suptitle(f"Box {t['box'] + 1} into region {t['goal_region']} within {limit:g} s: tabular SMDP "
                 f"Q-learning, one action = one whole fragment, per action set", fontsize=11.5)
    fig.text(0.01, 0.0, f"{len(c.seeds)} seeds × {c.success.shape[-1]} episodes per set; mean ± 1 "
             f"sample std over seeds; α = {lr['alpha']:g}, γ = {lr['gamma']:g} per s, ε = "
             f"{lr['epsilon']:g}, Q = 0 at the start; greedy: {lr['eval_episodes']} episodes every "
             f"{lr['eval_every']}; the robot's pose is never part of the state", fontsize=7.5,
             color=NOTE_COLOUR, va="bottom")
    fig.get_layout_engine().set(rect=(0, 0.025, 1, 0.975))
    return fig
