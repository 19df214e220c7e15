"""The r_r / l_u grid panel, kept at its old import path (``from sandbox import grid_panel``,
notebooks 00 and 06). Its code lives in ``sandbox/widgets/grid.py``, with every other panel."""

from .widgets.grid import LIVE_TAIL_S, NO_GRID, GridPanel, slider_panel

__all__ = ["GridPanel", "slider_panel", "LIVE_TAIL_S", "NO_GRID"]
