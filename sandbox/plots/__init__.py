"""One function per figure of the paper, each taking results and returning a matplotlib Figure.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161. Its figures are not published
with the text, so each figure here is drawn from its caption and the prose around it.

The functions never decide physics or algorithm behaviour: they read TrialSummary /
TrialResult (analysis.py, experiment.py) and EpisodeRecord objects, and build a
``matplotlib.figure.Figure`` directly (no pyplot, no global state), so they run without a
display. Save with ``fig.savefig("fig07.png", dpi=150)``; in a notebook the figure shows
when it is the cell's value.

Modules (every name is importable from ``sandbox.plots`` as well):
    common.py    footnotes, scale notes, the cover-rate band; the house style (colours,
                 scales, the paper's Table 2) is sandbox.style
    method.py    Figs 1-6: random motion (eq 14), extraction, generation (eqs 15-17), the
                 flowchart (sections 2.4-2.5), environment and regions, a frame (sec 3.1),
                 motion vectors (eq 21)
    cover.py     Figs 7, 11 and Table 2: the sensor cover rate r_s (eq 20, section 3.2)
    heatmaps.py  Figs 8-10, 12, 13: motion-vector heat maps (section 3.3), heat_map_guides
    study.py     fig_discard_readings: the project's study of the w = 0 discard rule (eq 18)
    claims.py    the claims map, the calibration on Random, the lock-in figure (docs/protocol.md)
    learning.py  learning_figure: the downstream comparison's training curves (future work)
    lineage.py   fig_ui_life: the life of U_I over a run (size, births, discards, lock-in)
"""

from __future__ import annotations

from .common import _figure, _footnote, band_times, colour_for, rr_colour
from .claims import calibration_figure, claims_map_figure, lock_in_figure
from .cover import fig07_cover_rate, fig11_cover_rate_rr, table2
from .heatmaps import (PER_PANEL_NOTE, PER_PANEL_QUANTILE, fig08_heatmaps, fig09_heatmaps_per_trial,
                       fig10_quarters, fig12_heatmaps_rr, fig13_heatmaps_tprime, heat_map_guides)
from .method import (fig01_random_motion, fig02a_extraction, fig02b_generation, fig03_flowchart,
                     fig04a_environment, fig04b_regions, fig05_frame, fig06_motion_vectors)
from .learning import SET_COLOURS, learning_figure
from .lineage import fig_ui_life
from .study import fig_discard_readings

__all__ = [
    "colour_for", "rr_colour", "band_times", "heat_map_guides",
    "fig01_random_motion", "fig02a_extraction", "fig02b_generation", "fig03_flowchart",
    "fig04a_environment", "fig04b_regions", "fig05_frame", "fig06_motion_vectors",
    "fig07_cover_rate", "table2", "fig08_heatmaps", "fig09_heatmaps_per_trial",
    "fig10_quarters", "fig11_cover_rate_rr", "fig12_heatmaps_rr", "fig13_heatmaps_tprime",
    "fig_discard_readings", "claims_map_figure", "calibration_figure", "lock_in_figure",
    "SET_COLOURS", "learning_figure", "fig_ui_life",
]
