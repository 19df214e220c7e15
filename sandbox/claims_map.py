"""The figures of the fidelity protocol: their code lives in ``sandbox/plots/claims.py``.

This module keeps the import path the notebooks use (``from sandbox.claims_map import
lock_in_figure``); see ``plots/claims.py`` for the claims map, the calibration figure and the
lock-in figure.
"""

from .plots.claims import (MISSING_COLOUR, R3_COLOURS, VERDICT_COLOURS, VERDICT_SYMBOLS,
                           calibration_figure, claims_map_figure, lock_in_figure)

__all__ = ["VERDICT_COLOURS", "VERDICT_SYMBOLS", "MISSING_COLOUR", "R3_COLOURS",
           "claims_map_figure", "calibration_figure", "lock_in_figure"]
