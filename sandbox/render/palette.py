"""The colours (RGB 0..1; the white ground and text are matplotlib names) and drawn sizes of
the world's pictures (Figs 4a, 4b, 5, GIFs).

One definition each: ``view.py`` draws with them, ``movie.py`` builds its GIF palette from
them, and ``sandbox.style`` (a layer above) re-exports the piece colours, so Fig 2b colours
f_rnd and the extracted fragments I_i as the GIFs do (``piece_colour``). British spelling.
"""

__all__ = ["FIELD_COLOUR", "LIT_COLOUR", "GRID_COLOUR", "NUMBER_COLOUR", "LIT_NUMBER_COLOUR",
           "WALL_COLOUR", "ROBOT_COLOUR", "ROBOT_EDGE", "WHEEL_COLOUR", "HEADING_COLOUR",
           "TRAIL_COLOUR", "BOX_COLOURS", "TEXT_COLOUR", "BACKGROUND_COLOUR", "ON_PATCH_COLOUR", "RANDOM_PIECE_COLOUR", "FRAGMENT_COLOURS",
           "piece_colour", "MARGIN_M", "WALL_M", "WHEEL_WIDTH_M"]

# ----------------------------------------------------------------------------- palette (RGB 0..1)
FIELD_COLOUR = (0.965, 0.957, 0.933)  # warm light floor
LIT_COLOUR = (1.0, 0.918, 0.620)  # a region with a box in it "lights up"
GRID_COLOUR = (0.74, 0.73, 0.70)  # region borders
NUMBER_COLOUR = (0.80, 0.79, 0.76)  # region numbers, faint
LIT_NUMBER_COLOUR = (0.66, 0.52, 0.16)  # region number of a lit region
WALL_COLOUR = (0.17, 0.19, 0.23)  # dark border
ROBOT_COLOUR = (0.835, 0.153, 0.157)  # strong red
ROBOT_EDGE = (0.45, 0.05, 0.06)
WHEEL_COLOUR = (0.10, 0.10, 0.10)
HEADING_COLOUR = (1.0, 1.0, 1.0)
TRAIL_COLOUR = ROBOT_COLOUR
BOX_COLOURS = ((0.122, 0.467, 0.706),  # box 1 blue
               (0.929, 0.604, 0.067),  # box 2 amber
               (0.173, 0.627, 0.173))  # box 3 green
TEXT_COLOUR = (0.15, 0.15, 0.18)
BACKGROUND_COLOUR = "white"  # the figure and the axes behind the field
ON_PATCH_COLOUR = "white"  # text on a coloured patch: the box numbers, the piece badge
# The pieces of eqs 15-17, in every picture (Fig 2b, the GIFs' badge): f_rnd grey, I_i by id.
# The six fragment hues stay clear of the robot's red and the boxes' blue, amber and green.
RANDOM_PIECE_COLOUR = (0.50, 0.50, 0.52)  # f_rnd pieces: grey
FRAGMENT_COLOURS = ((0.58, 0.40, 0.74), (0.09, 0.75, 0.81), (0.89, 0.47, 0.76),
                    (0.55, 0.34, 0.29), (0.74, 0.74, 0.13), (0.30, 0.45, 0.85))  # I_i, by id

MARGIN_M = 0.3  # m of floor shown around the field (outside the walls)
WALL_M = 0.1  # m, drawn wall thickness (the world's walls: segments of radius 0.05 m outside)
WHEEL_WIDTH_M = 0.08  # m, drawn tyre width (display only)


def piece_colour(source: int) -> tuple:
    """Colour of a piece: grey for f_rnd (source -1), one of FRAGMENT_COLOURS (cycled by id)
    for the extracted fragment I_source."""
    return RANDOM_PIECE_COLOUR if source < 0 else FRAGMENT_COLOURS[source % len(FRAGMENT_COLOURS)]

