"""Drawing the world: the figures of section 3.1 (Figs 4a, 4b, 5), offline animations, GIFs.

Paper: "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values",
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, Figs 4a, 4b and 5.

This package only draws. It takes poses that the world (``world.py``) or a recorded episode
(``episodes.EpisodeRecord``, ``episodes.FromRest``) produced and never decides physics
or algorithm behaviour.

Modules (every name is importable from ``sandbox.render`` as well):
    palette.py  the colours (RGB 0..1), piece_colour (f_rnd / I_i, as in Fig 2b), drawn sizes
    view.py     the top-down view (WorldView, WheelBars), Figs 4a, 4b (environment_figure,
                regions_figure), Fig 5 (frame_figure), RGB pictures (RgbRenderer, render_rgb)
    movie.py    animations and GIFs: animate, to_jshtml, gif_html, save_gif
    fragments.py  fragments played from the reset pose, zoomed, with title cards: fragment_gif
    pair.py     two recorded episodes side by side with their counters: save_pair_gif
    timelapse.py  whole episodes side by side as a time-lapse, box paths, counters, cards
    cards.py    title and closing cards (still frames of text): Card, card_rgb
    text.py     the text-size rule of every GIF (digits at least 9 px high): make_readable
    canvas.py   a Figure without pyplot (new_figure) and blitting for the live panels (Blitter)
"""

from __future__ import annotations

from .fragments import fragment_gif, zoom_box
from .movie import animate, gif_html, save_gif, to_jshtml
from .pair import PAIR_FRAME_SIZE_IN, pair_counters, save_pair_gif
from .text import MIN_TEXT_PX, glyph_px, make_readable, min_fontsize_pt, smallest_text_px
from .cards import Card, card_figure, card_rgb
from .timelapse import (TIMELAPSE_SIZE_IN, Panel, box_travel_until, episode_counters,
                        save_timelapse_gif)
from .palette import (BOX_COLOURS, FIELD_COLOUR, FRAGMENT_COLOURS, GRID_COLOUR, HEADING_COLOUR,
                      LIT_COLOUR, LIT_NUMBER_COLOUR, MARGIN_M, NUMBER_COLOUR, RANDOM_PIECE_COLOUR,
                      ROBOT_COLOUR, ROBOT_EDGE, TEXT_COLOUR, TRAIL_COLOUR, WALL_COLOUR, WALL_M,
                      WHEEL_COLOUR, WHEEL_WIDTH_M, piece_colour)
from .view import (FRAME_SIZE_IN, RgbRenderer, WheelBars, WorldView, environment_figure,
                   frame_figure, piece_label, regions_figure, render_rgb)

__all__ = ["WorldView", "WheelBars", "RgbRenderer", "environment_figure", "regions_figure",
           "frame_figure", "animate", "to_jshtml", "gif_html", "save_gif", "fragment_gif", "zoom_box",
           "save_pair_gif", "pair_counters", "render_rgb", "piece_label", "piece_colour",
           "MARGIN_M", "FRAME_SIZE_IN", "PAIR_FRAME_SIZE_IN", "MIN_TEXT_PX", "glyph_px",
           "make_readable", "min_fontsize_pt", "smallest_text_px", "TIMELAPSE_SIZE_IN", "Card",
           "Panel", "box_travel_until", "episode_counters", "save_timelapse_gif", "card_figure", "card_rgb"]
