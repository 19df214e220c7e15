"""Offline animations and GIFs of the world (section 3.1), for notebooks and figures/.

``animate`` gives a FuncAnimation of a recorded episode, ``to_jshtml`` its HTML + JavaScript
player, ``save_gif`` the same drawing as a GIF (grabbed by blitting, faster than
``anim.save``); ``fragments.py`` draws fragments played from the reset pose. GIFs are written with
Pillow (what matplotlib's PillowWriter uses) with one palette for all frames, so colours do
not flicker.

Notebook cells: ``to_jshtml`` (an animation) and ``gif_html`` (a GIF) give HTML that needs no
kernel and no network, so it also plays in a page exported with ``jupyter nbconvert --to html``.
"""

from __future__ import annotations

import base64
import re
from html import escape as html_escape
from pathlib import Path
from types import MappingProxyType

import numpy as np
from matplotlib.animation import FuncAnimation
from PIL import Image

from ..episodes import EpisodeRecord
from ..files import atomic_write
from .palette import (BOX_COLOURS, FIELD_COLOUR, FRAGMENT_COLOURS, GRID_COLOUR, LIT_COLOUR,
                      LIT_NUMBER_COLOUR, NUMBER_COLOUR, RANDOM_PIECE_COLOUR, ROBOT_COLOUR, ROBOT_EDGE,
                      TEXT_COLOUR, WALL_COLOUR, WHEEL_COLOUR)
from .canvas import Blitter
from .cards import Card, card_rgb
from .text import make_readable
from .view import FRAME_SIZE_IN, _EpisodeFrames, _frame_layout

__all__ = ["animate", "to_jshtml", "gif_html", "save_gif", "GifFrames"]

class GifFrames:
    """Collects RGB frames as palette images and writes them as one looping GIF: the one GIF
    writer of the package (every GIF, the studies' too, is written here).

    One palette for all frames, so colours do not flicker: a median cut of the first frame
    plus a swatch of the palette constants blended with the floor and with white (so colours
    that appear later, such as a new I_i badge, and their anti-aliased edges are in it).
    Frames are kept as palette images (1 byte per pixel). Pillow merges identical
    neighbouring frames into one longer frame, so callers make every frame differ.
    """

    def __init__(self, palette_frame: "np.ndarray | None" = None, *, colours: int = 256,
                 swatch: bool = True):
        """``palette_frame``: the (H, W, 3) frame the palette is cut from (default: the first
        frame added; give a typical frame when the first is a plain title card, or a stack of
        sampled frames). ``colours``: the palette's size (<= 256); ``swatch``: add the swatch
        of the palette constants (off for pictures drawn in other colours)."""
        self.images: list[Image.Image] = []
        self.durations: list = []  # ms per frame; None: 1000 / fps
        self._cut = (int(colours), bool(swatch))
        self._palette = None if palette_frame is None else self._make_palette(palette_frame)

    def add(self, rgb: np.ndarray, duration_ms: "int | None" = None) -> None:
        """Append one (H, W, 3) uint8 frame, shown ``duration_ms`` (default 1000 / fps)."""
        if self._palette is None:
            self._palette = self._make_palette(rgb)
        self.images.append(Image.fromarray(rgb).quantize(palette=self._palette,
                                                         dither=Image.Dither.NONE))
        self.durations.append(duration_ms)

    def _make_palette(self, first: np.ndarray) -> Image.Image:
        n_colours, swatch = self._cut
        if not swatch:
            return Image.fromarray(first).quantize(n_colours, method=Image.Quantize.MEDIANCUT)
        colours = np.array([FIELD_COLOUR, LIT_COLOUR, GRID_COLOUR, NUMBER_COLOUR, LIT_NUMBER_COLOUR,
                            WALL_COLOUR, ROBOT_COLOUR, ROBOT_EDGE, WHEEL_COLOUR, TEXT_COLOUR,
                            RANDOM_PIECE_COLOUR, *BOX_COLOURS, *FRAGMENT_COLOURS])
        mix = np.linspace(0.0, 1.0, 8)[:, None, None]
        swatch = np.concatenate([colours + mix * (np.array(end) - colours)
                                 for end in (FIELD_COLOUR, (1.0, 1.0, 1.0))], axis=1)
        swatch = np.kron((swatch * 255).round().astype(np.uint8), np.ones((4, 4, 1), np.uint8))
        h, w = first.shape[:2]
        sample = np.full((h + swatch.shape[0], max(w, swatch.shape[1]), 3), 255, np.uint8)
        sample[:h, :w] = first
        sample[h:, :swatch.shape[1]] = swatch
        return Image.fromarray(sample).quantize(n_colours, method=Image.Quantize.MEDIANCUT)

    def save(self, path, fps: float) -> Path:
        """Write the GIF atomically (a temp file in the same folder, then os.replace)."""
        frame_ms = int(round(1000 / fps))
        duration = frame_ms if all(d is None for d in self.durations) else \
            [frame_ms if d is None else int(d) for d in self.durations]
        return atomic_write(path, lambda f: self.images[0].save(
            f, format="GIF", save_all=True, append_images=self.images[1:],
            duration=duration, loop=0))


def _steps(record: EpisodeRecord, start: int, stop, every: int) -> range:
    n = len(record.actions)
    stop = n if stop is None else min(int(stop), n)
    if not (isinstance(every, (int, np.integer)) and every >= 1):
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    if not 0 <= start < stop:
        raise ValueError(f"need 0 <= start < stop <= {n} steps, got start={start!r}, stop={stop!r}")
    return range(int(start), stop, int(every))


def animate(record: EpisodeRecord, *, every: int = 5, fps: int = 20, trail_s: float = 5.0,
            start: int = 0, stop: int | None = None, dpi: float = 100) -> FuncAnimation:
    """An animation of a recorded episode; frame f shows record step start + f * every.

    There are len(range(start, stop, every)) = ceil((stop - start) / every) frames (stop
    defaults to the record's length). Each frame moves the artists (no clearing): robot,
    boxes, lit regions, a trail of the last ``trail_s`` s, the caption (time, s(t), the piece
    playing in its colour: grey f_rnd or a coloured I_i) and the wheel commands a_1, a_2.
    Play it in a notebook with ``to_jshtml(anim)``; for a GIF file use ``save_gif`` (faster
    than ``anim.save``, same drawing).
    """
    steps = _steps(record, start, stop, every)
    frames = _EpisodeFrames(record, steps, trail_s, dpi, agg=False)
    return FuncAnimation(frames.fig, frames.draw, frames=len(steps), interval=1000 / fps,
                         blit=False, cache_frame_data=False)


# The control icons of matplotlib's jshtml player, drawn inline (16 x 16, currentColor) in
# place of its Font Awesome <i> tags, whose stylesheet comes from a CDN (blank offline).
_BAR = '<rect x="{}" y="2" width="2.5" height="12"/>'
_ICONS = MappingProxyType({
    "fa fa-minus": '<rect x="2" y="7" width="12" height="2"/>',
    "fa fa-plus": '<rect x="2" y="7" width="12" height="2"/><rect x="7" y="2" width="2" height="12"/>',
    "fa fa-play": '<path d="M4 2L14 8L4 14Z"/>',
    "fa fa-play fa-flip-horizontal": '<path d="M12 2L2 8L12 14Z"/>',
    "fa fa-pause": '<rect x="3" y="2" width="4" height="12"/><rect x="9" y="2" width="4" height="12"/>',
    "fa fa-step-forward": '<path d="M3 2L11 8L3 14Z"/>' + _BAR.format(11),
    "fa fa-step-backward": _BAR.format(2.5) + '<path d="M13 2L5 8L13 14Z"/>',
    "fa fa-fast-forward": '<path d="M1 2L7 8L1 14Z"/><path d="M7 2L13 8L7 14Z"/>' + _BAR.format(12.5),
    "fa fa-fast-backward": _BAR.format(1) + '<path d="M9 2L3 8L9 14Z"/><path d="M15 2L9 8L15 14Z"/>',
})
_FA_LINK = re.compile(r"<link\b[^>]*font-awesome[^>]*>\s*", re.IGNORECASE)
_FA_ICON = re.compile(r'<i class="(fa [^"]*)"></i>')


def _svg_icon(match: "re.Match") -> str:
    shape = _ICONS.get(match.group(1), '<circle cx="8" cy="8" r="4"/>')  # an unknown icon: a dot
    return ('<svg viewBox="0 0 16 16" width="1em" height="1em" fill="currentColor" '
            f'aria-hidden="true" style="vertical-align:-0.125em">{shape}</svg>')


def to_jshtml(anim: FuncAnimation, *, default_mode: str = "loop") -> str:
    """HTML + JavaScript that plays the animation with no kernel (kept by a saved notebook).

    Self-contained: matplotlib's player links Font Awesome from a CDN for its button icons;
    here that link is dropped and every icon is an inline SVG, so the controls keep their
    icons offline and in an exported page (``jupyter nbconvert --to html``).

    The frames are embedded as PNGs; matplotlib stops embedding at
    rcParams["animation.embed_limit"] (20 MB by default): keep animations for notebooks short
    (a larger ``every``, a ``stop``, a smaller ``dpi``) rather than raising the limit.
    """
    html = anim.to_jshtml(default_mode=default_mode)
    return _FA_ICON.sub(_svg_icon, _FA_LINK.sub("", html))


def gif_html(gif, *, alt: str = "animated GIF") -> "IPython.display.HTML":
    """A GIF for a notebook cell, as ``<img src="data:image/gif;base64,...">`` HTML.

    ``gif``: the GIF's bytes or a path to it. IPython's ``Image`` of a GIF gives an
    ``image/gif`` output that ``jupyter nbconvert --to html`` leaves out; HTML is shown by
    JupyterLab, VS Code and the exported page alike (the GIF keeps playing there).
    """
    from IPython.display import HTML  # only a notebook needs IPython

    data = gif if isinstance(gif, (bytes, bytearray, memoryview)) else Path(gif).read_bytes()
    data = bytes(data)
    if not data.startswith((b"GIF87a", b"GIF89a")):
        raise ValueError(f"gif must be the bytes of a GIF file (or its path), got {data[:6]!r}...")
    encoded = base64.b64encode(data).decode("ascii")
    return HTML(f'<img src="data:image/gif;base64,{encoded}" alt="{html_escape(alt)}" '
                'style="max-width:100%">')


def save_gif(record: EpisodeRecord, path, *, every: int = 5, fps: int = 20, start: int = 0,
             stop: int | None = None, dpi: float = 80, trail_s: float = 5.0,
             title: "Card | None" = None, title_s: float = 5.0) -> Path:
    """Write the animation of ``animate`` as a looping GIF; return its path.

    It has len(range(start, stop or len(record.actions), every)) frames, each showing its
    time to 0.01 s, so no two neighbours are identical (Pillow would merge them). At dpi 80
    a frame is 528 x 448 px; at dpi >= 100 every digit is at least 9 px high (``text.py``).
    With a ``title`` card (``cards.Card``) it comes first, shown ``title_s`` s. Written
    atomically: a temp file in the same folder, then ``os.replace``.
    """
    steps = _steps(record, start, stop, every)
    frames = _EpisodeFrames(record, steps, trail_s, dpi)
    make_readable(frames.fig)  # text.py: every digit at least 9 px high at dpi >= 100
    frames.view.fit_captions()
    frames.bars.fit_values()
    blitter = Blitter(frames.fig, frames.moving_artists(), frames.static_key)
    gif = None
    for f in range(len(steps)):
        frames.draw(f)
        rgb = blitter.grab()
        if gif is None:  # one palette, cut from the first frame of the episode
            gif = GifFrames(palette_frame=rgb)
            if title is not None:
                gif.add(card_rgb(title, FRAME_SIZE_IN, dpi), int(round(1000 * title_s)))
        gif.add(rgb)
    return gif.save(path, fps)
