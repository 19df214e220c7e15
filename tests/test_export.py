"""Notebooks outside JupyterLab: a notebook executed at small scale and exported with
nbconvert's HTMLExporter (what ``jupyter nbconvert --to html`` does) keeps its pictures in a
page that needs no kernel and no network: every PNG figure, the GIF (HTML ``<img>``, since the
HTML template leaves ``image/gif`` outputs out), the jshtml animation with its frames and its
control icons (inline SVG, no Font Awesome from a CDN) and a static picture of each slider
panel (its widget stays blank offline).

The run is tests/test_notebooks.py's: ``SANDBOX_SCALE=quick``, ``SANDBOX_FIGURES`` at the
session's quick reproduction (tests/conftest.py), nbclient with its defaults, which store the
widget state in the notebook (as ``jupyter nbconvert --execute`` does); the page is exported
with that state and without it (JupyterLab saves none by default).
"""

import base64
import copy
import re
from pathlib import Path

import nbformat
import pytest
from bs4 import BeautifulSoup
from nbclient import NotebookClient
from nbconvert import HTMLExporter

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
WIDGET = "application/vnd.jupyter.widget-view+json"
# 01: an animation, Figs 4a, 4b, 5 and a panel; 03: a GIF of the base actions, Figs 2a, 2b,
# 3 and a panel. Each runs in a few seconds at quick scale.
EXPORTED = ("01_world_and_sensor.ipynb", "03_fragments_extraction_discard.ipynb")


@pytest.fixture(scope="module")
def executed(quick_reproduction):
    """{name: the notebook run top to bottom at quick scale, outputs kept}."""
    mp = pytest.MonkeyPatch()
    mp.setenv("SANDBOX_SCALE", "quick")
    mp.setenv("SANDBOX_FIGURES", str(quick_reproduction.out))
    try:
        runs = {}
        for name in EXPORTED:
            nb = nbformat.read(NOTEBOOKS / name, as_version=4)
            NotebookClient(nb, timeout=300, kernel_name="python3",
                           resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
            runs[name] = nb
        return runs
    finally:
        mp.undo()


def export(nb, widget_state: bool) -> BeautifulSoup:
    nb = copy.deepcopy(nb)
    if not widget_state:
        nb.metadata.pop("widgets", None)
    html, _ = HTMLExporter().from_notebook_node(nb)
    return BeautifulSoup(html, "html.parser")


def outputs(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


def data_uri(src: str, mime: str) -> bytes:
    prefix = f"data:{mime};base64,"
    assert src.startswith(prefix), src[:40]
    return base64.b64decode(src[len(prefix):])


def images(soup, mime: str) -> list[bytes]:
    return [data_uri(img["src"], mime) for img in soup.find_all("img")
            if img.get("src", "").startswith(f"data:{mime};base64,")]


@pytest.fixture(scope="module", params=[True, False], ids=["widget-state", "no-widget-state"])
def pages(request, executed):
    return {name: export(nb, request.param) for name, nb in executed.items()}


def test_the_gif_is_in_the_page(pages):
    gifs = images(pages["03_fragments_extraction_discard.ipynb"], "image/gif")
    assert len(gifs) == 1, "notebook 03 showed no GIF of the base actions (U_I empty?)"
    assert gifs[0].startswith(b"GIF89a")


def test_the_animation_plays_from_the_page_alone(executed, pages):
    soup = pages["01_world_and_sensor.ipynb"]
    [player] = soup.find_all("div", class_="animation")
    output = str(player.find_parent("div", class_="jp-OutputArea-output"))
    assert "new Animation(" in output
    # the frames: every one embedded (quick scale: 200 steps, a frame every 20)
    assert output.count("data:image/png;base64,") == 10
    # the nine controls, each with an inline icon; nothing fetched from elsewhere
    buttons = player.find_all("button")
    assert len(buttons) == 9 and all(b.find("svg") is not None for b in buttons)
    assert not player.find_all("i")
    code = re.sub(r'data:image/png;base64,[^"]*', "", output).lower()  # the frames aside
    for remote in ("font-awesome", "fontawesome", "cdn", "http:", "https:", "<link", "url("):
        assert remote not in code
    assert all(tag["src"].startswith("data:") for tag in player.find_all(src=True))
    assert "font-awesome" not in str(soup).lower()


@pytest.mark.parametrize("name", EXPORTED)
def test_every_figure_is_in_the_page_the_panel_s_too(name, executed, pages):
    """Every PNG the notebook showed, and a picture of each live panel (whose widget is blank
    offline) with its status line."""
    page = pages[name]
    shown = set(images(page, "image/png"))
    figures = [base64.b64decode(o["data"]["image/png"]) for o in outputs(executed[name])
               if "image/png" in o.get("data", {})]
    assert len(figures) >= 4
    for png in figures:
        assert png.startswith(b"\x89PNG")
        assert png in shown
    panels = [o for o in outputs(executed[name]) if WIDGET in o.get("data", {})]
    snapshots = page.find_all("div", class_="sandbox-panel-snapshot")
    assert len(panels) == len(snapshots) == 1
    [img] = snapshots[0].find_all("img")
    png = data_uri(img["src"], "image/png")
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    assert "final r" in snapshots[0].get_text()  # the panel's status line under its figure


def test_the_downstream_panel_also_sends_a_picture_first(monkeypatch):
    import IPython.display
    import ipywidgets

    from sandbox.widgets import DownstreamPanel

    panel = DownstreamPanel([], autorun=False)
    panel.image.value = b"\x89PNG\r\n\x1a\n fake"
    panel.table.value = "<pre>| set | return |</pre>"
    calls = []
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: calls.append((obj, kw)))
    panel._ipython_display_()
    (picture, kw), (live, _) = calls
    assert kw == {"raw": True} and base64.b64decode(picture["image/png"]) == panel.image.value
    assert "sandbox-panel-snapshot" in picture["text/html"]
    assert "<pre>| set | return |</pre>" in picture["text/html"]
    assert isinstance(live, ipywidgets.VBox) and live.children[1] is panel.widget
