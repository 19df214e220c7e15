"""Notebook 09's claims-map panel: the verdicts of one cell of the claims map, read from
claims.json (nothing is rerun), beside the decisive 30-trial verdicts."""

from __future__ import annotations

from typing import Mapping

import ipywidgets

from ..notebook import _SYMBOL
from ..style import NO_VERDICT_TINT, VERDICT_TINTS
from .snapshot import show_panel

__all__ = ["ClaimsMapPanel"]


class ClaimsMapPanel:
    """Pick a setting and a discard reading: the seven verdicts of that cell of the claims map
    (claims.json "map", 10 trials per cell) beside the decisive 30-trial verdicts. It reads
    the stored verdicts; nothing is rerun."""

    def __init__(self, claims: Mapping):
        self.claims = claims
        m = claims["map"]
        self.cells = {(c["setting"], c["column"]): c for c in m["cells"]}
        style = {"description_width": "initial"}
        self.setting = ipywidgets.ToggleButtons(options=list(m["settings"]), value=m["chosen"]["setting"],
                                                description="setting", style=style)
        self.column = ipywidgets.ToggleButtons(options=list(m["columns"]), value=m["chosen"]["column"],
                                               description="discard reading", style=style)
        self.table = ipywidgets.HTML()
        for w in (self.setting, self.column):
            w.observe(lambda change: self.redraw(), names="value")
        self.redraw()

    def verdicts(self) -> dict:
        """{claim: verdict} of the chosen cell; {} if that cell was not run."""
        cell = self.cells.get((self.setting.value, self.column.value))
        return dict(cell["verdicts"]) if cell else {}

    def redraw(self) -> None:
        cell = self.verdicts()
        decisive = self.claims.get("claims", {}).get("verdicts", {})
        colour = VERDICT_TINTS
        rows = []
        for cid, text in self.claims["claims_text"].items():
            here = cell.get(cid, "not run")
            best = decisive.get(cid, {}).get("verdict", {}).get("verdict", "not run")
            rows.append(f"<tr><td><b>{cid}</b></td><td>{text}</td>"
                        f"<td style='background:{colour.get(here, NO_VERDICT_TINT)}'>{_SYMBOL.get(here, here)}</td>"
                        f"<td style='background:{colour.get(best, NO_VERDICT_TINT)}'>{_SYMBOL.get(best, best)}</td></tr>")
        m = self.claims["map"]
        self.table.value = (
            "<table><tr><th>claim</th><th>the paper says</th>"
            f"<th>{self.setting.value} / {self.column.value}<br>({m['trials']} trials)</th>"
            "<th>decisive<br>(30 trials)</th></tr>" + "".join(rows) + "</table>")

    def _repr_mimebundle_(self, **kwargs):
        """The live widgets, with the chosen cell's table as static HTML for an exported page."""
        bundle = ipywidgets.VBox([self.setting, self.column, self.table])._repr_mimebundle_(**kwargs)
        bundle = dict(bundle) if bundle else {}
        bundle["text/html"] = self.table.value
        return bundle

    def _ipython_display_(self):
        """The chosen cell's table as a static output (kept by an exported page even when the
        notebook saved its widget state), then the live widgets (``show_panel``)."""
        show_panel(ipywidgets.VBox([self.setting, self.column, self.table]), html=self.table.value)
