"""The classroom face: every ipywidgets panel of the notebooks (``notebooks/*.ipynb``), and the
static picture each panel leaves in an exported page.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

The panels decide no physics and no algorithm behaviour: they build the paper's parameters,
run ``experiment.run_trial`` (or read stored results) and draw what comes back.

Modules (every name below is importable from ``sandbox.widgets`` as well):
    snapshot.py    snapshot_bundle, show_panel, figure_png: the static picture of a panel
                   that an exported page (nbconvert, no kernel) shows
    experiment.py  ExperimentPanel (CONTROLS, UI_EMPTY): sliders for r_r (eq 17), l_u, w
                   (eq 18), the seed, t' (eq 21) that rerun one small trial and redraw its
                   cover rate (eq 20) and heat map (eq 21)
    grid.py        GridPanel, slider_panel: the r_r / l_u panel answered from the stored
                   grid (``slider_grid.py``)
    stored.py      StoredTrials: the stored paper-scale trials an ExperimentPanel's one short
                   run is set beside ("one run of 4 episodes cannot tell", voice.cannot_tell)
    claims.py      ClaimsMapPanel: notebook 09's verdicts of one cell of the claims map
    seeds.py       the 1/3/10/30-seed lesson (a figure and a table, no widget)
The notebooks' scale switch and their paper-vs-ours text are in ``sandbox/notebook.py``
(the notebooks call them as ``notebook.<name>``).
"""

from __future__ import annotations

from .claims import ClaimsMapPanel
from .experiment import CONTROLS, UI_EMPTY, ExperimentPanel
from .grid import GridPanel, slider_panel
from .snapshot import figure_png, show_panel, snapshot_bundle

__all__ = ["ExperimentPanel", "CONTROLS", "UI_EMPTY", "figure_png", "snapshot_bundle", "show_panel",
           "ClaimsMapPanel", "GridPanel", "slider_panel"]
