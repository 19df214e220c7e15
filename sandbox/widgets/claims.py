"""Notebook 09's claims-map panel: the verdicts of one cell of the claims map, read from
claims.json (nothing is rerun), beside the decisive 30-trial verdicts, each with its reason
in the one voice (``voice.say``)."""

from __future__ import annotations

from typing import Mapping

import ipywidgets

from .. import voice
from ..style import NO_VERDICT_TINT, VERDICT_TINTS
from .snapshot import show_panel

__all__ = ["ClaimsMapPanel", "map_columns"]


def map_columns(claims: Mapping) -> tuple[list[str], list[str], dict, tuple[str, str]]:
    """(settings, columns, {(setting, column): cell}, the chosen cell) of the claims map, with
    protocol 2's column (A's reading now) added where it ran; chosen: protocol 2's cell on the
    frozen setting if it ran, else protocol 1's."""
    m = claims["map"]
    second = (claims.get("protocol_2") or {}).get("map") or {}
    cells = {(c["setting"], c["column"]): c for c in m["cells"]}
    cells.update({(c["setting"], c["column"]): c for c in second.get("cells", [])})
    columns = list(dict.fromkeys([*m["columns"], *([second["column"]] if second.get("column") else [])]))
    settings = list(dict.fromkeys([*m["settings"], *second.get("settings", [])]))
    chosen = (m["chosen"]["setting"], m["chosen"]["column"])
    if second.get("column") and (chosen[0], second["column"]) in cells:
        chosen = (chosen[0], second["column"])
    return settings, columns, cells, chosen


def _buttons(options, value, description: str) -> ipywidgets.ToggleButtons:
    """Toggle buttons as wide as their text (no "periods-symmetri…"), on as many rows as needed."""
    return ipywidgets.ToggleButtons(options=options, value=value, description=description,
                                    tooltips=list(options),
                                    style={"description_width": "initial", "button_width": "auto"},
                                    layout=ipywidgets.Layout(flex_flow="row wrap", width="auto"))


class ClaimsMapPanel:
    """Pick a setting and a discard reading: the seven verdicts of that cell of the claims map
    (claims.json "map", 10 trials per cell; protocol 2's column included) beside the decisive
    30-trial verdicts of the current protocol, each with its reason. It reads the stored
    verdicts; nothing is rerun."""

    def __init__(self, claims: Mapping):
        self.claims = claims
        settings, columns, self.cells, chosen = map_columns(claims)
        self.setting = _buttons(settings, chosen[0], "setting")
        self.column = _buttons(columns, chosen[1], "discard reading")
        self.table = ipywidgets.HTML()
        for w in (self.setting, self.column):
            w.observe(lambda change: self.redraw(), names="value")
        self.redraw()

    def verdicts(self) -> dict:
        """{claim: verdict} of the chosen cell; {} if that cell was not run."""
        cell = self.cells.get((self.setting.value, self.column.value))
        return dict(cell["verdicts"]) if cell else {}

    def _decisive(self, cid: str) -> voice.Statement | None:
        stage, _ = voice.stage_of(self.claims)
        if cid not in stage.get("verdicts", {}):
            return None
        return voice.say(claims=self.claims, claim=cid)

    def redraw(self) -> None:
        cell = self.verdicts()
        found = self.cells.get((self.setting.value, self.column.value)) or {}
        effects = found.get("effects") or {}
        rows = []
        for cid, text in self.claims["claims_text"].items():
            here = cell.get(cid, "not run")
            effect = f"<br><small>effect {voice.num(effects[cid])}</small>" if cid in effects else ""
            said = self._decisive(cid)
            best = said.verdict if said else "not run"
            why = said.reason if said else ""
            rows.append(f"<tr><td><b>{cid}</b></td><td style='text-align:left'>{text}</td>"
                        f"<td style='text-align:left;background:{VERDICT_TINTS.get(here, NO_VERDICT_TINT)}'>{voice.label(here)}{effect}</td>"
                        f"<td style='text-align:left;background:{VERDICT_TINTS.get(best, NO_VERDICT_TINT)}'>{voice.label(best)}</td>"
                        f"<td style='text-align:left;font-size:85%'>{why}</td></tr>")
        m = self.claims["map"]
        _, source = voice.stage_of(self.claims) if self.claims.get("claims") else ({}, "decisive")
        self.table.value = (
            "<table><tr><th>claim</th><th>the paper says</th>"
            f"<th>{self.setting.value} / {self.column.value}<br>({m['trials']} trials)</th>"
            f"<th>decisive<br>({source})</th><th>why (decisive)</th></tr>" + "".join(rows) + "</table>"
            "<p style='font-size:85%'>A map cell's verdict is the registered rule on its 10 trials; "
            "the map keeps no intervals, so its reasons are those of the decisive column. A "
            "\"greater\" claim also fails when its difference is shown to be within the margin "
            "(±0.03 for r_s) and its lead is not shown: the equivalence rule counts a lead that "
            "small as none. Where both are shown, the verdict takes \"holds\" and its reason "
            "says so (docs/protocol.md, deviation 5).</p>")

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

