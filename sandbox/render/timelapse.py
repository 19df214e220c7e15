"""Whole recorded episodes as a time-lapse, panels side by side (A beside Random), with the
boxes' paths drawn, running counters, a title card and a closing card.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (Fig 5 as a moving picture; the
counters are eq 20's discoveries, n_d growing, and the boxes' path lengths).

It only draws ``episodes.EpisodeRecord``s and text it is given; ``gifs.learning_gif``
records the episodes and computes the closing card's numbers from the trial store.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from ..episodes import EpisodeRecord
from .canvas import Blitter, new_figure
from .movie import GifFrames
from .palette import BOX_COLOURS, TEXT_COLOUR
from .cards import Card, card_rgb
from .text import make_readable
from .view import WorldView

__all__ = ["TIMELAPSE_SIZE_IN", "Panel", "box_travel_until", "episode_counters",
           "frame_steps", "timelapse_figure", "save_timelapse_gif"]

TIMELAPSE_SIZE_IN = (9.6, 6.0)  # in, width x height (x dpi = pixels)
TRAVEL_SAMPLE_EVERY = 10  # steps: box positions are measured as the trial store measures them


@dataclass(frozen=True)
class Panel:
    """One column of the time-lapse: a name (its heading) and consecutive recorded episodes
    (``records[k]`` is episode ``episodes[k]``, 1-based)."""

    name: str
    records: tuple
    episodes: tuple


def box_travel_until(record: EpisodeRecord, steps, sample_every: int = TRAVEL_SAMPLE_EVERY
                     ) -> np.ndarray:
    """(len(steps), n_boxes) m: each box's path from the episode's start to after record step
    ``steps[j]``, measured as the trial store does (``experiment.run_trial``'s box_travel):
    through the box's start position, its positions after every ``sample_every``-th step,
    and its position after step ``steps[j]``. After the episode's last step it equals the
    stored box_travel of that episode."""
    steps = np.asarray(steps, dtype=int)
    start = np.asarray(record.start_boxes, float)[None, :, :2]
    samples = np.concatenate([start, record.boxes[sample_every - 1::sample_every, :, :2]])
    cum = np.concatenate([np.zeros((1, samples.shape[1])),
                          np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=2), axis=0)])
    j = (steps + 1) // sample_every  # samples taken up to and including each step
    tail = np.linalg.norm(record.boxes[steps, :, :2] - samples[j], axis=2)
    return cum[j] + tail


def episode_counters(record: EpisodeRecord, steps) -> tuple[np.ndarray, np.ndarray]:
    """(new s(t) found, box travel in m per box) from the episode's start to after each record
    step of ``steps``: the discoveries (sensor values never seen before in the trial) and
    the mean over the boxes of ``box_travel_until``."""
    steps = np.asarray(steps, dtype=int)
    found = np.searchsorted(np.sort(record.discoveries), steps, side="right")
    return found.astype(int), box_travel_until(record, steps).mean(axis=1)


def frame_steps(n_steps: int, every: int) -> list[int]:
    """Record steps shown by a time-lapse of one episode of ``n_steps``: the last step of each
    block of ``every`` steps, the episode's last step always included."""
    steps = list(range(every - 1, n_steps, every))
    if not steps or steps[-1] != n_steps - 1:
        steps.append(n_steps - 1)
    return steps


def _check(panels, every, fps, hold_s, card_s) -> None:
    if len(panels) < 1:
        raise ValueError("panels must hold at least one Panel")
    counts = {len(p.records) for p in panels}
    if len(counts) != 1 or 0 in counts or any(len(p.records) != len(p.episodes) for p in panels):
        raise ValueError("every panel needs the same number (>= 1) of records, one per episode")
    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    for name, value in (("fps", fps), ("hold_s", hold_s), ("card_s", card_s)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value!r}")


def timelapse_figure(panels, dpi: float = 100):
    """(figure, views, status texts, box-path lines) of the time-lapse layout, text made
    readable (``text.make_readable``)."""
    fig = new_figure(*TIMELAPSE_SIZE_IN, dpi)
    n = len(panels)
    width = 0.88 / n
    side_in = min(width * TIMELAPSE_SIZE_IN[0], 0.70 * TIMELAPSE_SIZE_IN[1])
    w, h = side_in / TIMELAPSE_SIZE_IN[0], side_in / TIMELAPSE_SIZE_IN[1]
    views, status, paths = [], [], []
    for k, panel in enumerate(panels):
        x0 = 0.06 + k * (0.88 / n) + (width - w) / 2
        view = WorldView(fig.add_axes((x0, 0.075, w, h)), panel.records[0].config.world,
                         show_caption=False, show_axes=False)
        fig.text(x0 + w / 2, 0.975, panel.name, ha="center", va="top", fontsize=12,
                 fontweight="bold", color=TEXT_COLOUR, gid=f"heading{k + 1}")
        status.append(fig.text(x0, 0.925, "", ha="left", va="top", fontsize=10.5,
                               color=TEXT_COLOUR, family="monospace", linespacing=1.35,
                               gid=f"status{k + 1}"))
        lines = []
        for i in range(view.params.n_boxes):
            line = Line2D([], [], color=BOX_COLOURS[i % len(BOX_COLOURS)], linewidth=1.3,
                          alpha=0.85, zorder=2.5, gid=f"box_path{i + 1}")
            view.ax.add_line(line)
            lines.append(line)
        views.append(view)
        paths.append(lines)
    fig.text(0.5, 0.012, "counters and coloured lines (each box's path) from the episode's "
             "start · red: the robot's path in the last frame", ha="center", va="bottom",
             fontsize=9.5, color=TEXT_COLOUR, gid="legend")
    make_readable(fig)
    return fig, views, status, paths


def _status(panel: Panel, k: int, step: int, found: int, before: int, travel: float,
            dt: float) -> str:
    first, episode = panel.episodes[0], panel.episodes[k]
    since = f", {before + found} since ep. {first}" if k else ""
    return (f"episode {episode} · t = {(step + 1) * dt:4.0f} s\n"
            f"new s(t): {found} this episode{since}\n"
            f"box travel: {travel:4.1f} m per box")


def save_timelapse_gif(panels, path, *, title: Card, closing: Card, every: int = 1000,
                       fps: float = 10, dpi: float = 100, hold_s: float = 1.0,
                       card_s: float = 5.0, closing_s: float = 10.0) -> Path:
    """Write the panels' episodes as one looping time-lapse GIF; return its path.

    Frames: the title card (``card_s`` s), then for each episode k the frames of
    ``frame_steps`` (one per ``every`` steps, at ``fps``; the episode's last frame held
    ``hold_s`` s), then the closing card (``closing_s`` s). Each panel shows its episode k:
    the boxes' paths since the episode's start, the robot's path over the frame's ``every``
    steps, and counters (``episode_counters``): new s(t) this episode and since the first
    episode, box travel this episode (m per box). Panels' records of episode k must have
    the same length.
    """
    panels = list(panels)
    _check(panels, every, fps, hold_s, card_s)
    fig, views, status, box_lines = timelapse_figure(panels, dpi)
    moving = [a for v in views for a in v.moving_artists()] + status + \
        [line for lines in box_lines for line in lines]
    blitter = Blitter(fig, moving, lambda: tuple(v.static_key() for v in views))
    gif = None  # the palette is cut from the first episode frame, then the title card goes first
    totals = [0] * len(panels)
    frame_ms = int(round(1000 / fps))
    for k in range(len(panels[0].records)):
        n = min(len(p.records[k].actions) for p in panels)
        steps = frame_steps(n, int(every))
        counters = [episode_counters(p.records[k], steps) for p in panels]
        samples = [np.concatenate([np.asarray(p.records[k].start_boxes, float)[None, :, :2],
                                   p.records[k].boxes[TRAVEL_SAMPLE_EVERY - 1::TRAVEL_SAMPLE_EVERY, :, :2]])
                   for p in panels]
        for j, step in enumerate(steps):
            for p, panel in enumerate(panels):
                r = panel.records[k]
                robot = np.vstack([np.asarray(r.start_robot, float)[None, :2], r.robot[:, :2]])
                lo = max(0, step + 1 - int(every))
                views[p].update(r.robot[step], r.boxes[step], sensors=r.sensors[step],
                                trail_xy=robot[lo:step + 2:max(1, int(every) // 200)])
                upto = np.concatenate([samples[p][:(step + 1) // TRAVEL_SAMPLE_EVERY + 1],
                                       r.boxes[step][None, :, :2]])
                for i, line in enumerate(box_lines[p]):
                    line.set_data(upto[:, i, 0], upto[:, i, 1])
                found, travel = counters[p][0][j], counters[p][1][j]
                status[p].set_text(_status(panel, k, step, int(found), totals[p], float(travel), r.dt))
            last = j == len(steps) - 1
            rgb = blitter.grab()
            if gif is None:
                gif = GifFrames(palette_frame=rgb)
                gif.add(card_rgb(title, TIMELAPSE_SIZE_IN, dpi), int(round(1000 * card_s)))
            gif.add(rgb, int(round(1000 * hold_s)) if last else frame_ms)
        totals = [t + int(c[0][-1]) for t, c in zip(totals, counters)]
    gif.add(card_rgb(closing, TIMELAPSE_SIZE_IN, dpi), int(round(1000 * closing_s)))
    return gif.save(path, fps)
