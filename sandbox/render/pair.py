"""Two recorded episodes side by side in one GIF (A beside Random, the same seed and the same
window of the same episode), each panel titled with its counters.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (Fig 5 as a moving picture; the
counters are eq 20's discoveries and eq 17's share of pieces from U_I).

It only draws ``episodes.EpisodeRecord``s; ``gifs.pair_gif`` records them and picks the window.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..episodes import EpisodeRecord
from .canvas import Blitter, new_figure
from .cards import Card, card_rgb
from .movie import GifFrames
from .palette import TEXT_COLOUR
from .text import make_readable
from .view import WorldView

__all__ = ["save_pair_gif", "pair_counters", "PAIR_FRAME_SIZE_IN"]

PAIR_FRAME_SIZE_IN = (10.4, 6.0)  # in, two panels: width x height (x dpi = pixels)


def pair_counters(record: EpisodeRecord, start: int, step: int) -> tuple[int, float]:
    """(new s(t) found, share of steps played from U_I) over record steps start .. step
    (inclusive): the discoveries (sensor values never seen before in the trial, eq 20's n_d
    growing) and the share of those steps whose piece was an extracted fragment I_i."""
    found = int(np.count_nonzero((record.discoveries >= start) & (record.discoveries <= step)))
    return found, float(np.mean(record.source[start:step + 1] >= 0))


def _title(name: str, record: EpisodeRecord, start: int, step: int) -> str:
    found, share = pair_counters(record, start, step)
    extracts = bool(record.config.explorer.extract)
    played = f"steps from U_I: {100 * share:3.0f} %" if extracts else "no U_I: f_rnd only"
    return f"{name}\nnew s(t) found: {found} · {played}"


def save_pair_gif(records, names, path, *, start: int, stop: int, every: int = 5, fps: int = 20,
                  dpi: float = 70, trail_s: float = 5.0, card: "Card | None" = None,
                  title_s: float = 5.0) -> Path:
    """Write the two ``records`` side by side as a looping GIF; return its path.

    Frame f shows record step start + f * every of both (len(range(start, stop, every))
    frames, ``stop`` at most the shorter record's length), each panel as ``animate`` draws
    it (robot, boxes, lit regions, the trail of the last ``trail_s`` s, time, s(t), the piece
    playing) under a title: ``names[k]``, then the new s(t) found and the share of steps
    from U_I since step ``start`` (``pair_counters``). At dpi 80 a frame is 832 x 480 px; at
    dpi >= 100 every digit is at least 9 px high (``text.py``). A title ``card`` comes first,
    shown ``title_s`` s.
    """
    if len(records) != 2 or len(names) != 2:
        raise ValueError(f"need two records and two names, got {len(records)} and {len(names)}")
    n = min(len(r.actions) for r in records)
    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    if not 0 <= start < min(stop, n):
        raise ValueError(f"need 0 <= start < stop <= {n} steps, got start={start!r}, stop={stop!r}")
    steps = range(int(start), min(int(stop), n), int(every))
    fig = new_figure(*PAIR_FRAME_SIZE_IN, dpi)
    views, titles, paths = [], [], []
    for k, record in enumerate(records):
        view = WorldView(fig.add_axes((0.07 + 0.5 * k, 0.075, 0.42, 0.73)), record.config.world)
        views.append(view)
        titles.append(view.ax.text(0.5, 1.075, "", transform=view.ax.transAxes, ha="center",
                                   va="bottom", fontsize=10, color=TEXT_COLOUR, linespacing=1.4,
                                   gid=f"title{k + 1}"))
        paths.append(np.vstack([np.asarray(record.start_robot, float)[None, :2], record.robot[:, :2]]))
    make_readable(fig)  # text.py: every digit at least 9 px high at dpi >= 100
    for view in views:
        view.fit_captions()
    moving = [artist for v in views for artist in v.moving_artists()] + titles
    blitter = Blitter(fig, moving, lambda: tuple(v.static_key() for v in views))
    trail = max(0, int(round(trail_s / records[0].dt)))
    gif = None
    for step in steps:
        for view, title, record, name, path_k in zip(views, titles, records, names, paths):
            lo = max(0, step + 1 - trail)
            view.update(record.robot[step], record.boxes[step], sensors=record.sensors[step],
                        source=int(record.source[step]), trail_xy=path_k[lo:step + 2],
                        time_s=(step + 1) * record.dt)
            title.set_text(_title(name, record, int(start), step))
        rgb = blitter.grab()
        if gif is None:  # one palette, cut from the first frame
            gif = GifFrames(palette_frame=rgb)
            if card is not None:
                gif.add(card_rgb(card, PAIR_FRAME_SIZE_IN, dpi), int(round(1000 * title_s)))
        gif.add(rgb)
    return gif.save(path, fps)
