"""GIFs of fragments I_i (sec 2.4) played one after another from the reset pose: the base
actions, zoomed to the robot, each behind a title card and followed by a pause.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

It only draws what was played (``episodes.play_from_rest``); the one front door that plays
the fragments and writes the captions is ``gifs.fragments_gif`` (``studies.actions.gif``
calls it for a base action set).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from ..world import WorldParams
from .canvas import Blitter
from .movie import GifFrames
from .text import make_readable
from .palette import BACKGROUND_COLOUR, TEXT_COLOUR
from .view import _frame_layout

__all__ = ["fragment_gif", "zoom_box"]

ZOOM_MIN_SIDE_M = 2.0  # m, the smallest square the zoom shows
ZOOM_MARGIN_M = 0.45  # m of floor around every pose the robot's centre takes
CARD_WIDTH = 42  # characters per line of a title card (longer lines are wrapped at spaces)


def zoom_box(paths, params: WorldParams, *, min_side_m: float = ZOOM_MIN_SIDE_M,
             margin_m: float = ZOOM_MARGIN_M) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1), m: the square around every robot position of ``paths`` (each (j, 3)
    or (j, 2)), ``margin_m`` beyond them and at least ``min_side_m`` wide, kept inside the
    field and its drawn border (it never shows more than the whole field)."""
    xy = np.concatenate([np.asarray(p, dtype=float)[:, :2] for p in paths])
    lo, hi = xy.min(axis=0) - margin_m, xy.max(axis=0) + margin_m
    L, edge = params.field_size, 0.3  # m: the drawn floor outside the walls
    side = min(max(float((hi - lo).max()), min_side_m), L + 2 * edge)
    centre = np.clip((lo + hi) / 2, -edge + side / 2, L + edge - side / 2)
    return (centre[0] - side / 2, centre[0] + side / 2, centre[1] - side / 2, centre[1] + side / 2)


def _zoom(view, box) -> None:
    x0, x1, y0, y1 = box
    ax = view.ax
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    for number in view.region_numbers.values():  # a number whose corner is out of view would
        x, y = number.get_position()              # be drawn outside the axes: hide it
        number.set_visible(bool(x0 <= x <= x1 - 0.3 and y0 + 0.3 <= y <= y1))
    step = 0.5 if x1 - x0 <= 4.0 else 1.0
    ticks = np.arange(np.ceil(x0 / step) * step, x1 + 1e-9, step)
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ticks = np.arange(np.ceil(y0 / step) * step, y1 + 1e-9, step)
    ax.set_yticks(ticks, [f"{t:g}" for t in ticks])


def _plan(lengths, every: int, pause: int, card: int) -> list:
    """(fragment k, index into its path, phase, frames left in the phase) of every frame."""
    plan = []
    for k, n in enumerate(lengths):
        plan += [(k, 0, "card", left) for left in range(card, 0, -1)]
        plan += [(k, i + 1, "play", 0) for i in range(0, n, every)]
        plan += [(k, n, "pause", left) for left in range(pause, 0, -1)]
    return plan


def _check(played, fragments, labels, cards, every, pause, card) -> None:
    if not fragments:
        raise ValueError("fragments must hold at least one actuator array")
    if len(played) != len(fragments) or any(
            len(p.path) != len(a) + 1 for p, a in zip(played, fragments)):
        raise ValueError("played must hold one FromRest per fragment, its path one pose longer "
                         "than the fragment's actions")
    for name, texts in (("labels", labels), ("cards", cards)):
        if len(texts) != len(fragments):
            raise ValueError(f"{name} must have {len(fragments)} entries, got {len(texts)}")
    for name, value, low in (("every", every, 1), ("pause", pause, 0), ("card", card, 0)):
        if not (isinstance(value, (int, np.integer)) and value >= low):
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


def fragment_gif(played, fragments, path, *, params: WorldParams = WorldParams(), fps: int = 20,
                 dpi: float = 80, labels=None, cards=None, every: int = 1, pause: int = 10,
                 card: int = 16, zoom: bool = True) -> Path:
    """A GIF of fragments played one after another, each from the reset pose; it only draws.

    ``played``: one ``episodes.FromRest`` per fragment (``episodes.play_from_rest``);
    ``fragments``: the actuator arrays (l, 2) played, a_1, a_2 in [-1, 1], for the wheel bars.
    Only the robot, its path since the start and a dashed outline of the start pose are
    drawn, zoomed (``zoom``) to the square ``zoom_box`` of every path; when a box moved
    (``FromRest.touched_a_box``) the caption says so.

    Frames: fragment k of length l_k gets ``card`` frames of its title card (``cards[k]``,
    over the start pose, with a count-down), len(range(0, l_k, every)) = ceil(l_k / every)
    frames (the states after its steps 0, every, 2 every, ...), then ``pause`` frames holding
    its final state: sum_k (card + ceil(l_k / every) + pause) frames, each showing a
    different time or count-down (so Pillow merges none while 1 / fps >= 0.01 s).

    Args:
        params: the world the fragments were played in (field, robot, dt).
        labels: one caption per fragment (e.g. "base action 3/7: forward 1.2 m");
            default "fragment k/n". cards: the title card of each (default its label), its
            lines wrapped at CARD_WIDTH characters.
        every: steps per frame (1 = every 0.02 s step; at 20 fps that is 2.5 x slow motion).
    """
    fragments = [np.asarray(a, dtype=float).reshape(-1, 2) for a in fragments]
    n = len(fragments)
    labels = [f"fragment {k + 1}/{n}" for k in range(n)] if labels is None else list(labels)
    cards = list(labels) if cards is None else list(cards)
    cards = ["\n".join(textwrap.fill(line, CARD_WIDTH) for line in str(c).splitlines()) for c in cards]
    _check(played, fragments, labels, cards, every, pause, card)
    plan = _plan([len(a) for a in fragments], every, pause, card)
    if not plan:
        raise ValueError("nothing to draw: all fragments are empty and pause = card = 0")

    fig, view, bars = _frame_layout(params, dpi, show_boxes=False)
    view.sensor_caption.set_visible(False)  # no boxes drawn, so no s(t)
    view.add_start_outline(played[0].path[0])
    if zoom:
        _zoom(view, zoom_box([p.path for p in played], params))
    title = view.ax.text(0.5, 0.5, "", transform=view.ax.transAxes, ha="center", va="center",
                         fontsize=11, color=TEXT_COLOUR, zorder=10, gid="card", linespacing=1.5,
                         bbox=dict(boxstyle="round,pad=0.8", facecolor=BACKGROUND_COLOUR,
                                   edgecolor=TEXT_COLOUR, alpha=0.93))
    make_readable(fig)  # text.py: every digit at least 9 px high at dpi >= 100
    view.fit_captions()
    bars.fit_values()
    no_boxes, dt = np.zeros((0, 3)), params.dt
    blitter = Blitter(fig, view.moving_artists() + bars.moving_artists() + [title],
                      lambda: bars.note.get_text())
    gif = GifFrames()
    for k, i, phase, left in plan:
        path_k, steps = played[k].path, len(fragments[k])
        view.update(path_k[i], no_boxes, trail_xy=path_k[:i + 1, :2])
        status = {"card": f"starts in {left / fps:4.2f} s",
                  "play": f"t = {i * dt:5.2f} s of {steps * dt:.2f} s",
                  "pause": f"done ({steps * dt:.2f} s), next in {left / fps:4.2f} s"}[phase]
        touched = "  (pushed a box)" if played[k].touched_a_box and phase != "card" else ""
        view.caption.set_text(f"{labels[k]}\n{status}{touched}")
        title.set_text(cards[k])
        title.set_visible(phase == "card")
        bars.update(fragments[k][i - 1] if phase == "play" else (0.0, 0.0))
        bars.note.set_text(f"action\n{k + 1} / {n}")
        gif.add(blitter.grab())
    return gif.save(path, fps)
