"""The house style of the drawing modules, one definition each: the palette (a colour per role),
the labels, the paper's reported numbers and the scales of the figures and panels.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (Figs 2, 7-13, Table 2, section 4).

Palette (Okabe-Ito where a role has a hue, colour-blind safe; ``OKABE_ITO`` names them):
    ALGORITHM_COLOURS   A blue, A' orange, Random grey: every figure, panel and table
    RANDOM_PIECE_COLOUR, FRAGMENT_COLOURS, piece_colour
                        the pieces of eqs 15-17, f_rnd grey and I_i by id, in Fig 2b and the
                        GIFs alike; defined in ``render/palette.py`` (render is a layer below
                        style and draws them too) and re-exported here
    DISCARD_COLOURS     the discard readings of eq 18 ("lifetime_rate", A's, is A's blue)
    VERDICT_COLOURS     holds / fails / undecided (claims map); VERDICT_TINTS their light
                        table backgrounds (the claims panel)
    ACTUATOR_COLOURS, BOX_TRACE_COLOURS, DISCOVERY_COLOUR, OTHER_COLOURS   Figs 1, 2a, others
    PAPER_COLOUR, ON_DARK_COLOUR, MARK_COLOUR, INK_COLOUR and the greys (NOTE_COLOUR, ...);
    FLOWCHART_COLOURS (Fig 3), GRID_PANEL_COLOURS, WARNING_COLOURS, ...: every other colour
    a figure or panel draws, named by what it shows (no module writes a colour of its own)
Scales: HEATMAP_CMAP with HEAT_GAMMA (square-root colour scale), RR_CMAP (r_r), and the θ axis
of every heat map, PI_TICKS (positions, labels).
Labels: VERDICT_SYMBOLS ✓ ✗ ? of a claim's verdict (a preset's label, "random" -> "Random", is
``experiment.PRESET_LABELS``: the layer that names trials).
The paper: PAPER (section 4, Fig 7, Table 2), PAPER_TABLE2, PAPER_SCALE.
Everything here is immutable (tuples, strings, MappingProxyType).
"""

from __future__ import annotations

import math
from types import MappingProxyType

from .render.palette import FRAGMENT_COLOURS, RANDOM_PIECE_COLOUR, piece_colour

__all__ = ["OKABE_ITO", "ALGORITHM_COLOURS", "RANDOM_PIECE_COLOUR", "FRAGMENT_COLOURS",
           "piece_colour", "DISCARD_COLOURS", "VERDICT_COLOURS", "VERDICT_TINTS",
           "ACTUATOR_COLOURS", "BOX_TRACE_COLOURS", "DISCOVERY_COLOUR", "OTHER_COLOURS",
           "PAPER_COLOUR", "ON_DARK_COLOUR", "MARK_COLOUR", "INK_COLOUR", "LABEL_COLOUR",
           "REFERENCE_COLOUR", "NOTE_COLOUR", "OTHER_GROUP_COLOUR", "BAND_COLOURS",
           "FRAGMENT_BOUNDARY_COLOUR", "EXTRACTED_LABEL_COLOUR", "PIECE_BOUNDARY_COLOUR",
           "FLOWCHART_COLOURS", "TRAJECTORY_COLOUR", "PATH_COLOUR", "VERDICT_TEXT_COLOURS",
           "MISSING_COLOUR", "MISSING_HATCH_COLOUR", "ORIGINAL_COLOUR", "POINT_NUMBER_COLOUR",
           "GRID_PANEL_COLOURS", "WARNING_COLOURS", "NO_VERDICT_TINT", "SNAPSHOT_NOTE_COLOUR",
           "INTERVAL_COLOUR", "ZERO_LINE_COLOUR", "PAIRING_COLOUR", "UNIT_POINT_COLOUR",
           "HEATMAP_CMAP", "HEAT_GAMMA", "RR_CMAP", "PI_TICKS", "VERDICT_SYMBOLS",
           "PAPER", "PAPER_TABLE2", "PAPER_SCALE"]

# --------------------------------------------------------------------------- palette

OKABE_ITO = MappingProxyType({
    "orange": "#E69F00", "sky_blue": "#56B4E9", "bluish_green": "#009E73", "yellow": "#F0E442",
    "blue": "#0072B2", "vermillion": "#D55E00", "reddish_purple": "#CC79A7", "black": "#000000",
})
_OI = OKABE_ITO

ALGORITHM_COLOURS = MappingProxyType({"A": _OI["blue"], "A'": _OI["orange"], "Random": "#555555"})
DISCARD_COLOURS = MappingProxyType({
    "never": ALGORITHM_COLOURS["A'"], "literal": _OI["vermillion"],
    "after_window": _OI["bluish_green"], "after_plays": _OI["sky_blue"],
    "birth_credit": _OI["reddish_purple"], "base_rate": _OI["black"],
    "lifetime_rate": ALGORITHM_COLOURS["A"], "window_rate": _OI["yellow"], "noise_rate": "#8C564B",
})
VERDICT_COLOURS = MappingProxyType({"holds": _OI["bluish_green"], "fails": _OI["vermillion"],
                                    "undecided": "#DDDDDD"})
VERDICT_TINTS = MappingProxyType({"holds": "#c7ead9", "fails": "#f6d0bd", "undecided": "#eeeeee"})
# a name that is not A, A' or Random takes one of these by its index
OTHER_COLOURS = (_OI["bluish_green"], _OI["reddish_purple"], _OI["vermillion"], _OI["sky_blue"],
                 _OI["yellow"], _OI["black"])
ACTUATOR_COLOURS = (_OI["blue"], _OI["vermillion"])  # a_1 (left wheel), a_2 (right wheel)
# Fig 2a's s(t) traces of boxes 1-3. Not the boxes' colours of the world's pictures
# (render/palette.py BOX_COLOURS): unifying them would change Fig 2a.
BOX_TRACE_COLOURS = ("#8C564B", "#2CA02C", "#9467BD")
DISCOVERY_COLOUR = "#C0392B"  # an undiscovered sensor value (Fig 2a)

# Neutrals, by what they draw (matplotlib's grey levels "0" black ... "1" white)
PAPER_COLOUR = "white"  # the page: gaps between pieces (Fig 2b), a hollow marker's face
ON_DARK_COLOUR = "white"  # text and guides on a dark or saturated ground: heat maps, I_i pieces
MARK_COLOUR = "black"  # marks that must stand out: chosen outlines and rings, medians, points
INK_COLOUR = "#333333"  # arrows and arcs of the method figures (Figs 3, 6)
LABEL_COLOUR = "0.25"  # small labels inside a plot: Fig 1's f_rnd(l), a claims-map cell not run
REFERENCE_COLOUR = "0.3"  # reference marks: thresholds, panel frames, a heat map's direction names
NOTE_COLOUR = "0.35"  # the footnote under a figure
OTHER_GROUP_COLOUR = "0.3"  # a group that is not A, A' or Random where no other hue is free
# Fig 1: alternate f_rnd fragments on alternate grounds, dashed where one ends
BAND_COLOURS = ("0.93", PAPER_COLOUR)
FRAGMENT_BOUNDARY_COLOUR = "0.45"
EXTRACTED_LABEL_COLOUR = "#1F5F8B"  # Fig 2a: the name of each I_i over its window
PIECE_BOUNDARY_COLOUR = "0.8"  # Fig 2b: where a piece begins, faint behind the traces
# Fig 3's boxes by kind (fill), their edges and its arrows
FLOWCHART_COLOURS = MappingProxyType({
    "process": "#EAF2FB", "terminal": "#E3F1E3", "extract": "#E8F0FF", "judge": "#FBEAEA",
    "decision": "#FFF4D6", "decision_edge": "#8A6D00", "edge": "#2F4F6F", "arrow": INK_COLOUR,
})
TRAJECTORY_COLOUR = "0.55"  # Fig 6: the sampled trajectory
PATH_COLOUR = "0.6"  # Fig 6: the path around the three points of the zoom
# the claims map and the calibration (plots/claims.py)
VERDICT_TEXT_COLOURS = MappingProxyType({"holds": ON_DARK_COLOUR, "fails": ON_DARK_COLOUR,
                                         "undecided": INK_COLOUR})  # the symbol on its cell
MISSING_COLOUR = PAPER_COLOUR  # a cell not run, with a hatch and the words "not run"
MISSING_HATCH_COLOUR = "0.6"
ORIGINAL_COLOUR = "0.35"  # the square around the "original" world (calibration)
POINT_NUMBER_COLOUR = "#222222"  # the number beside each calibration point
# the panels (widgets/)
GRID_PANEL_COLOURS = MappingProxyType({  # the grid panel's curves (widgets/grid.py)
    "cell": ALGORITHM_COLOURS["A"], "pinned": "#7b3294", "paper": "#1a1a1a",
    "Random": ALGORITHM_COLOURS["Random"], "live": "#d7301f"})
# the live panel's "U_I is empty" warning, on its figure and in its status line
WARNING_COLOURS = MappingProxyType({"text": "#8a4b00", "fill": "#fff4e0", "edge": "#e0a040"})
NO_VERDICT_TINT = "#fff"  # the claims panel's table: a cell with no verdict
SNAPSHOT_NOTE_COLOUR = "#666"  # the line under a panel's static picture
INTERVAL_COLOUR = "C0"  # the seed lesson: the 95 % interval of each seed count
ZERO_LINE_COLOUR = "0.5"  # the seed lesson: no effect
PAIRING_COLOUR = "0.8"  # the line joining one source seed's values (transfer protocol 2)
UNIT_POINT_COLOUR = "0.55"  # one source seed's difference (transfer protocol 2)

# --------------------------------------------------------------------------- scales

HEATMAP_CMAP = "inferno"
HEAT_GAMMA = 0.5  # PowerNorm gamma of every heat map: a square-root colour scale
RR_CMAP = "viridis"
PI_TICKS = ((-math.pi, -math.pi / 2, 0.0, math.pi / 2, math.pi), ("−π", "−π/2", "0", "π/2", "π"))

# --------------------------------------------------------------------------- labels

VERDICT_SYMBOLS = MappingProxyType({"holds": "✓", "fails": "✗", "undecided": "?"})

# --------------------------------------------------------------------------- the paper

_TRIALS, _EPISODES, _EPISODE_S = 10, 200, 1000.0  # section 3.2: 10 trials x 200 resets x 1000 s
PAPER = MappingProxyType({
    # section 4, Fig 7, Table 2: at the end, t = 200 x 10^3 s, over ten trials
    "gap_A_minus_Random_final": 0.092,
    "gap_A_minus_Random_bins": 67,
    "table2_std": MappingProxyType({"A": 0.0261, "A'": 0.1443, "Random": 0.0102}),
    "duration_s": _EPISODES * _EPISODE_S,
    "trials": _TRIALS,
    "episodes": _EPISODES,
    "episode_s": _EPISODE_S,
})
PAPER_TABLE2 = PAPER["table2_std"]
PAPER_SCALE = f"{PAPER['trials']} trials × {PAPER['episodes']} episodes × {PAPER['episode_s']:g} s"
