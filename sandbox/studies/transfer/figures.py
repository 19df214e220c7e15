"""The transfer study's pictures: greedy learning curves per task, and the best policy's GIF.

``curves_figure`` draws stored values (``table.Values``): the greedy score against training
physics time per set and learner, mean ± 1 sample std over source seeds (of each source
seed's mean over learning seeds; over learning seeds for the hand-designed set and raw
control). ``policy_gif`` draws a recorded greedy episode (``episodes.EpisodeRecord``) with
``render.WorldView`` and names the action set and the fragment playing in every frame. Both
only draw; colours come from the palettes (``style``, ``render.palette``).
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

import numpy as np
from matplotlib.figure import Figure

from ...plots.learning import SET_COLOURS
from ...render import WorldView
from ...render.canvas import new_figure
from ...render.movie import GifFrames
from ...render.palette import TEXT_COLOUR
from ...style import NOTE_COLOUR, OKABE_ITO

__all__ = ["curves_figure", "policy_gif", "LINESTYLES"]

COLOURS = MappingProxyType({**SET_COLOURS, "raw control": OKABE_ITO["reddish_purple"]})
LINESTYLES = MappingProxyType({"tabular": "-", "dqn": "--", "ppo": ":"})


def _curve(values, learner, task, name) -> tuple[np.ndarray, np.ndarray, int] | None:
    m = values.select(learner, task, name)
    if not m.any():
        return None
    sources = sorted(set(values.source[m]))
    rows = np.array([values.scores[m & (values.source == s)].mean(axis=0) for s in sources]) \
        if sources != [-1] else values.scores[m]
    std = rows.std(axis=0, ddof=1) if len(rows) > 1 else np.zeros(rows.shape[1])
    return rows.mean(axis=0), std, len(rows)


def curves_figure(values, task) -> Figure:
    """One task: greedy score against training physics time (h), every set; one panel per
    kind of learner that ran on it (the tabular learner; SB3's DQN on the sets with PPO on raw
    control), so that the bands of one learner do not hide another's."""
    score = "success rate" if task.kind == "box" else "new s(t) per 60 s episode"
    panels = [(title, learners) for title, learners in
              (("tabular SMDP Q-learning", ("tabular",)), ("SB3: DQN on the sets, PPO on raw control", ("dqn", "ppo")))
              if any(_curve(values, ln, task.name, name) for ln in learners for name in COLOURS)]
    fig = Figure(figsize=(5.2 * len(panels) + 1.4, 4.8), layout="constrained")
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
    hours = values.points_s / 3600.0
    for ax, (title, learners) in zip(axes, panels):
        for learner in learners:
            for name, colour in COLOURS.items():
                found = _curve(values, learner, task.name, name)
                if found is None:
                    continue
                mean, std, n = found
                ax.plot(hours, mean, color=colour, ls=LINESTYLES[learner], lw=1.8, marker="o", ms=2.5,
                        label=f"{name}, {learner} (n = {n})")
                if n > 1:
                    ax.fill_between(hours, mean - std, mean + std, color=colour, alpha=0.10, lw=0)
        ax.set(xlabel="training time (h of simulated physics)", title=title)
        if task.kind == "box":
            ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    axes[0].set_ylabel(f"greedy policy: {score}")
    fig.suptitle(f"{task.name}: {task.words}")
    fig.text(0.01, 0.0, "mean ± 1 sample std over source seeds, each the mean of its learning seeds\n"
             "(hand-designed and raw control: over learning seeds); docs/transfer.md",
             fontsize=7, color=NOTE_COLOUR, va="bottom")
    fig.get_layout_engine().set(rect=(0, 0.06, 1, 0.94))
    return fig


def policy_gif(record, played: list[int], labels, title: str, path, *, frames_max: int = 150,
               fps: int = 15, dpi: float = 60) -> Path:
    """A looping GIF of a greedy episode: ``record`` (every step), ``played`` the fragment index
    of each step, ``labels`` the set's fragment names, ``title`` the line naming the set. One
    frame every ``every`` = max(5, ceil(steps / frames_max)) steps, the last on the last step."""
    fig = new_figure(6.6, 6.0, dpi)
    view = WorldView(fig.add_axes((0.10, 0.12, 0.85, 0.74)), record.config.world)
    fig.text(0.5, 0.975, title, ha="center", va="top", fontsize=8.5, color=TEXT_COLOUR)
    playing = fig.text(0.5, 0.02, "", ha="center", va="bottom", fontsize=8.5, color=TEXT_COLOUR)
    n = len(record.actions)
    every = max(5, -(-n // frames_max))
    steps = list(range((n - 1) % every, n, every))
    path_xy = np.vstack([np.asarray(record.start_robot)[None, :2], record.robot[:, :2]])
    frames = []
    for step in steps:
        view.update(record.robot[step], record.boxes[step], sensors=record.sensors[step],
                    trail_xy=path_xy[max(0, step - 250):step + 2], time_s=(step + 1) * record.dt)
        playing.set_text(f"playing: {labels[played[step]]}")
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    # one palette of 255 colours cut from eight frames spread over the episode (its colours
    # are the study's, not only the palette constants'); the last frame is held 1.5 s
    gif = GifFrames(np.concatenate(frames[:: max(1, len(frames) // 8)], axis=0), colours=255, swatch=False)
    for k, rgb in enumerate(frames, 1):
        gif.add(rgb, 1500 if k == len(frames) else int(1000 / fps))
    return gif.save(path, fps)
