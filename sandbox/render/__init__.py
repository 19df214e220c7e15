"""Drawing the world: the figures of section 3.1 (Figs 4a, 4b, 5), offline animations, GIFs.

Paper: "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values",
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, Figs 4a, 4b and 5.

This package only draws. It takes poses that the world (``world.py``) or a recorded episode
(``experiment.EpisodeRecord``) produced and never decides physics or algorithm behaviour;
``fragment_gif`` plays actuator arrays through ``world.World`` as it is.

Rooms (every name is importable from ``sandbox.render`` as well):
    palette.py  the colours (RGB 0..1) and drawn sizes, MARGIN_M
    view.py     the top-down view (WorldView, WheelBars), Figs 4a, 4b (environment_figure,
                regions_figure), Fig 5 (frame_figure), RGB pictures (RgbRenderer, render_rgb)
    movie.py    animations and GIFs: animate, to_jshtml, gif_html, save_gif, fragment_gif
"""

from __future__ import annotations

from .movie import animate, fragment_gif, gif_html, save_gif, to_jshtml
from .palette import (BOX_COLORS, FIELD_COLOR, FRAGMENT_COLORS, GRID_COLOR, HEADING_COLOR,
                      LIT_COLOR, LIT_NUMBER_COLOR, MARGIN_M, NUMBER_COLOR, RANDOM_PIECE_COLOR,
                      ROBOT_COLOR, ROBOT_EDGE, TEXT_COLOR, TRAIL_COLOR, WALL_COLOR, WALL_M,
                      WHEEL_COLOR, WHEEL_WIDTH_M)
from .view import (RgbRenderer, WheelBars, WorldView, environment_figure, frame_figure,
                   piece_color, piece_label, regions_figure, render_rgb)

__all__ = ["WorldView", "WheelBars", "RgbRenderer", "environment_figure", "regions_figure",
           "frame_figure", "animate", "to_jshtml", "gif_html", "save_gif", "fragment_gif", "render_rgb",
           "piece_label", "piece_color", "MARGIN_M"]
