"""Figures with an Agg canvas and the blitter that grabs their RGB frames (for view.py, movie.py).

No pyplot and no display: every figure is a plain ``Figure``. ``Blitter`` is matplotlib's
classic blitting recipe: the static layer is drawn once and again only when its key
changes; per frame only the moving artists are drawn over it.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .palette import BACKGROUND_COLOUR

__all__ = ["new_figure", "Blitter"]


def new_figure(width_in: float, height_in: float, dpi: float = 100, agg: bool = True) -> Figure:
    """A Figure (no pyplot, no display), with an Agg canvas unless ``agg`` is False.

    Animations keep matplotlib's base canvas, whose ``draw()`` does nothing: FuncAnimation
    calls ``canvas.draw_idle()`` after every frame, and with an Agg canvas that would render
    each frame twice when saving (once for nothing). ``savefig`` works with either canvas.
    """
    fig = Figure(figsize=(width_in, height_in), dpi=dpi, facecolor=BACKGROUND_COLOUR)
    if agg:
        FigureCanvasAgg(fig)
    return fig


class Blitter:
    """Grabs RGB frames of a figure by blitting (the classic matplotlib recipe).

    The static layer (everything but ``moving``) is drawn once and kept; it is redrawn only
    when ``static_key()`` changes. For each frame the kept layer is restored and only the
    moving artists are drawn over it. The moving artists are marked ``animated``, which a
    normal ``canvas.draw()`` skips, so use this figure for grabbing only.
    """

    def __init__(self, fig: Figure, moving: list, static_key=lambda: None):
        self.fig, self.moving, self.static_key = fig, moving, static_key
        self.canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
        for artist in moving:
            artist.set_animated(True)
        self._key, self._background = object(), None

    def grab(self) -> np.ndarray:
        """(H, W, 3) uint8 picture of the figure as it is now."""
        key = self.static_key()
        if key != self._key:
            self.canvas.draw()  # the static layer only: animated artists are skipped
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
            self._key = key
        else:
            self.canvas.restore_region(self._background)
        for artist in self.moving:
            self.fig.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()
