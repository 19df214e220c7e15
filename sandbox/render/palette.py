"""The colours (RGB 0..1) and drawn sizes of the world's pictures (Figs 4a, 4b, 5, GIFs).

One definition each: ``view.py`` draws with them and ``movie.py`` builds its GIF palette
from them.
"""

__all__ = ["FIELD_COLOR", "LIT_COLOR", "GRID_COLOR", "NUMBER_COLOR", "LIT_NUMBER_COLOR",
           "WALL_COLOR", "ROBOT_COLOR", "ROBOT_EDGE", "WHEEL_COLOR", "HEADING_COLOR",
           "TRAIL_COLOR", "BOX_COLORS", "TEXT_COLOR", "RANDOM_PIECE_COLOR", "FRAGMENT_COLORS",
           "MARGIN_M", "WALL_M", "WHEEL_WIDTH_M"]

# ----------------------------------------------------------------------------- palette (RGB 0..1)
FIELD_COLOR = (0.965, 0.957, 0.933)  # warm light floor
LIT_COLOR = (1.0, 0.918, 0.620)  # a region with a box in it "lights up"
GRID_COLOR = (0.74, 0.73, 0.70)  # region borders
NUMBER_COLOR = (0.80, 0.79, 0.76)  # region numbers, faint
LIT_NUMBER_COLOR = (0.66, 0.52, 0.16)  # region number of a lit region
WALL_COLOR = (0.17, 0.19, 0.23)  # dark border
ROBOT_COLOR = (0.835, 0.153, 0.157)  # strong red
ROBOT_EDGE = (0.45, 0.05, 0.06)
WHEEL_COLOR = (0.10, 0.10, 0.10)
HEADING_COLOR = (1.0, 1.0, 1.0)
TRAIL_COLOR = ROBOT_COLOR
BOX_COLORS = ((0.122, 0.467, 0.706),  # box 1 blue
              (0.929, 0.604, 0.067),  # box 2 amber
              (0.173, 0.627, 0.173))  # box 3 green
TEXT_COLOR = (0.15, 0.15, 0.18)
RANDOM_PIECE_COLOR = (0.50, 0.50, 0.52)  # f_rnd pieces: grey
FRAGMENT_COLORS = ((0.58, 0.40, 0.74), (0.09, 0.75, 0.81), (0.89, 0.47, 0.76),
                   (0.55, 0.34, 0.29), (0.74, 0.74, 0.13), (0.30, 0.45, 0.85))  # I_i, by id

MARGIN_M = 0.3  # m of floor shown around the field (outside the walls)
WALL_M = 0.1  # m, drawn wall thickness (the world's walls: segments of radius 0.05 m outside)
WHEEL_WIDTH_M = 0.08  # m, drawn tyre width (display only)
