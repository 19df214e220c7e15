"""What every panel leaves in an exported page: a static picture of it, and the live widget.

Outside a live notebook (``jupyter nbconvert --to html``, offline, no kernel) a widget is
blank. Displaying a panel therefore emits two outputs: a static picture of it as it is now
(its figure as PNG, in HTML; ``snapshot_bundle``), then the live widget; the live widget
hides that picture with a one-line ``<style>`` once a widget manager draws it
(``show_panel``), so a live notebook shows the panel once and an exported page still shows
its figure. ``figure_png``: a Figure as PNG bytes, no display.
"""

from __future__ import annotations

import base64
import io
import uuid

import ipywidgets
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..style import SNAPSHOT_NOTE_COLOUR

__all__ = ["snapshot_bundle", "show_panel", "figure_png"]

_SNAPSHOT = "sandbox-panel-snapshot"


def snapshot_bundle(png: bytes = b"", html: str = "", *, key: str = "") -> dict:
    """A display bundle (raw, for ``display(..., raw=True)``) with a static picture of a panel:
    ``png`` (its figure now) as ``image/png`` and, with the ``html`` below it, as ``text/html``
    in a ``<div class="sandbox-panel-snapshot" data-panel="key">``, which is what an exported
    page (nbconvert prefers text/html) shows."""
    parts = [f'<div class="{_SNAPSHOT}" data-panel="{key}">']
    bundle = {"text/plain": "<the panel as it was drawn; its controls need a running kernel>"}
    if png:
        encoded = base64.b64encode(bytes(png)).decode("ascii")
        bundle["image/png"] = encoded
        parts.append(f'<img src="data:image/png;base64,{encoded}" alt="the panel\'s figure" '
                     'style="display:block;max-width:100%">')
    if html:
        parts.append(f"<div>{html}</div>")
    parts.append(f"<div style='font-size:85%;color:{SNAPSHOT_NOTE_COLOUR}'>A picture of the live panel as it was "
                 "run: its controls need a running kernel.</div></div>")
    bundle["text/html"] = "".join(parts)
    return bundle


def _hide_snapshot(key: str) -> str:
    return f'<style>.{_SNAPSHOT}[data-panel="{key}"] {{display: none}}</style>'


def show_panel(widget, png: bytes = b"", html: str = "") -> None:
    """Display a static picture of a panel (``snapshot_bundle``), then the live ``widget``
    with an invisible HTML widget whose ``<style>`` hides that picture once the widget is
    drawn: a live notebook shows the panel once; an exported page, where the widget stays
    blank (offline, or no widget state), shows the picture."""
    from IPython.display import display

    key = uuid.uuid4().hex
    display(snapshot_bundle(png, html, key=key), raw=True)
    hide = ipywidgets.HTML(_hide_snapshot(key), layout=ipywidgets.Layout(display="none"))
    display(ipywidgets.VBox([hide, widget]))


def figure_png(fig: Figure, dpi: float | None = None) -> bytes:
    """The Figure as PNG bytes (Agg, no display)."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi if dpi is not None else fig.dpi)
    return buf.getvalue()
