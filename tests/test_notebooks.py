"""Every notebook runs top to bottom on a fresh kernel at small scale, and is committed clean.

The run: ``SANDBOX_SCALE=quick`` (every heavy cell small) and ``SANDBOX_FIGURES`` pointing at a
quick reproduction made once per session, executed with nbclient like a reader's "Run all".
"""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient


NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = sorted(p.name for p in NOTEBOOKS.glob("*.ipynb"))
WIDGET = "application/vnd.jupyter.widget-view+json"


@pytest.fixture(scope="session")
def quick_figures(quick_reproduction):
    return quick_reproduction.out


def outputs(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


def test_the_notebooks_are_there():
    assert NAMES == ["00_overview.ipynb", "01_world_and_sensor.ipynb", "02_random_motion.ipynb",
                     "03_fragments_extraction_discard.ipynb", "04_cover_rate.ipynb",
                     "05_motion_vectors.ipynb", "06_random_rate.ipynb", "07_time_interval.ipynb",
                     "08_downstream_learning.ipynb", "09_which_choices_carry_the_claims.ipynb"]


@pytest.mark.parametrize("name", NAMES)
def test_committed_without_outputs(name):
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{name}: a code cell has outputs"
            assert cell.execution_count is None, f"{name}: a code cell has an execution count"
    assert "widgets" not in nb.metadata, f"{name}: saved widget state"
    assert nb.metadata["kernelspec"]["name"] == "python3"


def test_overview_names_every_notebook():
    text = "".join(c.source for c in nbformat.read(NOTEBOOKS / NAMES[0], as_version=4).cells)
    for name in NAMES[1:]:
        assert name in text, f"00_overview does not mention {name}"


@pytest.mark.parametrize("name", NAMES)
def test_runs_top_to_bottom_at_small_scale(name, quick_figures, monkeypatch, tmp_path):
    monkeypatch.setenv("SANDBOX_SCALE", "quick")
    monkeypatch.setenv("SANDBOX_FIGURES", str(quick_figures))
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    # an error in any cell raises CellExecutionError naming the cell
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    out = outputs(nb)
    assert not [o for o in out if o.output_type == "error"]
    assert any(WIDGET in o.get("data", {}) for o in out), f"{name}: no live panel shown"
    assert any("image/png" in o.get("data", {}) or "text/markdown" in o.get("data", {})
               for o in out)
    if name.startswith(("01_", "02_")):  # offline animations: HTML + JavaScript, no kernel needed
        html = [o["data"]["text/html"] for o in out if "text/html" in o.get("data", {})]
        assert any("<script" in h and "data:image/png;base64" in h for h in html)
    assert str(quick_figures) in str(out[0]["data"]["text/markdown"])  # the scale line
