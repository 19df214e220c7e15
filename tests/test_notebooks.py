"""Every notebook runs top to bottom on a fresh kernel at small scale, and is committed clean.

The run: ``SANDBOX_SCALE=quick`` (every heavy cell small) and ``SANDBOX_FIGURES`` pointing at a
quick reproduction made once per session, executed with nbclient like a reader's "Run all",
once per session for every test that reads it (``notebook_runs``, tests/conftest.py). The
notebooks are found by glob: a new one is run and checked without editing this file.

"Committed clean" is checked on the notebook as committed (``git show HEAD:notebooks/X``), not
on the working file: JupyterLab's autosave writes outputs into the working file of whoever ran
it, a teacher included (docs/notebooks.md says what to do with them). Outside a git checkout
the check is skipped; a notebook not committed yet is checked as it is on disk.
"""

import re
import subprocess
from pathlib import Path

import nbformat
import pytest


NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = sorted(p.name for p in NOTEBOOKS.glob("*.ipynb"))
WIDGET = "application/vnd.jupyter.widget-view+json"


@pytest.fixture(scope="session")
def quick_figures(quick_reproduction):
    return quick_reproduction.out


def outputs(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


def errors(nb):
    """One line per error output: the cell's index, the exception and the cell's first line."""
    return [f"cell {i}: {o.ename}: {o.evalue} [{c.source.splitlines()[0] if c.source else ''}]"
            for i, c in enumerate(nb.cells) if c.cell_type == "code"
            for o in c.outputs if o.output_type == "error"]


def test_the_notebooks_are_found_and_numbered_in_order():
    """NAMES is every notebooks/*.ipynb (a new one is run below without editing this file),
    each named ``NN_words.ipynb``, numbered 00, 01, ... with no gap or double."""
    assert len(NAMES) >= 10 and NAMES[0] == "00_overview.ipynb"
    for name in NAMES:
        assert re.fullmatch(r"\d\d_[a-z0-9_]+\.ipynb", name), (
            f"{name}: a notebook is named NN_words.ipynb, lower case (docs/adding.md)")
    assert [int(n[:2]) for n in NAMES] == list(range(len(NAMES))), (
        f"notebooks/ numbered with a gap or a double: {NAMES}")


def committed(path: Path):
    """The notebook at ``path`` as committed at HEAD of its git checkout; the file on disk if
    it is not committed yet; None outside a git checkout (or without git)."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=path.parent, capture_output=True, encoding="utf-8")
    try:
        top = git("rev-parse", "--show-toplevel")
    except OSError:  # no git on this machine
        return None
    if top.returncode != 0:
        return None
    relative = path.resolve().relative_to(Path(top.stdout.strip()).resolve()).as_posix()
    shown = git("show", f"HEAD:{relative}")
    if shown.returncode != 0:  # a new notebook: what will be committed is the file
        return nbformat.read(path, as_version=4)
    return nbformat.reads(shown.stdout, as_version=4)


@pytest.mark.parametrize("name", NAMES)
def test_committed_without_outputs(name):
    nb = committed(NOTEBOOKS / name)
    if nb is None:
        pytest.skip("not a git checkout: nothing committed to check")
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{name}: a code cell has outputs"
            assert cell.execution_count is None, f"{name}: a code cell has an execution count"
    assert "widgets" not in nb.metadata, f"{name}: saved widget state"
    assert nb.metadata["kernelspec"]["name"] == "python3"


def _clean_notebook(text: str = "x = 1"):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(text)])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


def test_the_committed_notebook_is_read_not_the_autosaved_file(tmp_path):
    """A notebook committed clean, then run and autosaved with outputs: the check reads the
    commit; a new notebook not committed is read from disk; outside git there is none."""
    def git(*args):
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path,
                       check=True, capture_output=True)
    assert committed(tmp_path / "a.ipynb") is None  # a temporary folder is no git checkout
    git("init", "-q")
    (tmp_path / "nb").mkdir()
    nbformat.write(_clean_notebook(), tmp_path / "nb" / "a.ipynb")
    git("add", "nb/a.ipynb")
    git("commit", "-qm", "clean")
    ran = _clean_notebook()
    ran.cells[0].outputs = [nbformat.v4.new_output("stream", text="1\n")]
    ran.cells[0].execution_count = 1
    nbformat.write(ran, tmp_path / "nb" / "a.ipynb")  # what autosave leaves
    assert committed(tmp_path / "nb" / "a.ipynb").cells[0].outputs == []
    nbformat.write(ran, tmp_path / "nb" / "new.ipynb")
    assert committed(tmp_path / "nb" / "new.ipynb").cells[0].execution_count == 1


def test_overview_names_every_notebook():
    text = "".join(c.source for c in nbformat.read(NOTEBOOKS / NAMES[0], as_version=4).cells)
    for name in NAMES[1:]:
        assert name in text, f"00_overview does not mention {name}"


def test_an_error_in_a_cell_is_caught_and_the_run_goes_on(run_notebook):
    """The check of the notebook runs can fail: a cell that raises is named, later cells ran."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s)
                                         for s in ("x = 1", "1 / 0  # breaks", "y = 2")])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    run_notebook(nb, timeout=60)
    assert errors(nb) == ["cell 1: ZeroDivisionError: division by zero [1 / 0  # breaks]"]
    assert nb.cells[2].execution_count is not None


def _printed(cell) -> str:
    """Everything a code cell showed, as text (Markdown, HTML, plain text, streams)."""
    parts = []
    for o in cell.get("outputs", []):
        parts.append(o.get("text", ""))
        parts += [str(v) for k, v in o.get("data", {}).items() if k.startswith("text/")]
    return " ".join(" ".join(parts).split())


def given_away(name, nb, figures) -> list[str]:
    """Each task whose evidence (the statements its answer rests on, ``Answer.evidence``) was
    printed by a cell above the task's prediction: the evidence must come after it."""
    from sandbox import lessons
    from sandbox.notebook import notebook_scale

    scale = notebook_scale({"SANDBOX_SCALE": "quick", "SANDBOX_FIGURES": str(figures)})
    found, printed = [], ""
    for cell in nb.cells:
        if "prediction" in cell.get("metadata", {}).get("tags", []):
            found.append(printed)
        printed += " " + _printed(cell) if cell.cell_type == "code" else ""
    tasks = [t for t in lessons.TASKS if t.startswith(name[:2])]
    assert len(found) == len(tasks)
    leaks = []
    for task, above in zip(tasks, found):
        for evidence in lessons.answer(task, scale).evidence:
            if " ".join(evidence.split()) in above:
                leaks.append(f"{task}: {evidence[:80]}")
    return leaks


def test_the_evidence_check_finds_an_answer_printed_above_its_task(quick_figures):
    """The check can fail: 06 as it was committed before the tasks moved (Fig 11's statements
    printed right above task 1) gives task 06.1 away."""
    import json as _json

    from sandbox import notebook as nbmod
    from sandbox.reproduce import load_results

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("x"), nbformat.v4.new_markdown_cell("p")])
    nb.cells[1].metadata["tags"] = ["prediction"]
    from sandbox.notebook import notebook_scale
    scale = notebook_scale({"SANDBOX_SCALE": "quick", "SANDBOX_FIGURES": str(quick_figures)})
    results = load_results(quick_figures)
    text = nbmod.compare_random_rate(scale.summary(), results.by_rr(), scale.claims())
    nb.cells[0].outputs = [nbformat.v4.new_output("display_data", data={"text/markdown": text})]
    for k in range(3):  # 06's other three tasks, nothing above them
        extra = nbformat.v4.new_markdown_cell("p")
        extra.metadata["tags"] = ["prediction"]
        nb.cells.append(extra)
    assert [leak.split(":")[0] for leak in given_away("06_random_rate.ipynb", nb, quick_figures)][:1] == ["06.1"]


def test_the_scale_is_called_paper_as_in_the_tables():
    from sandbox.notebook import notebook_scale

    shown = notebook_scale({})._repr_markdown_()
    assert shown.startswith("**scale `paper`**") and "`full`" not in shown


@pytest.mark.parametrize("name", NAMES)
def test_runs_top_to_bottom_at_small_scale(name, quick_figures, notebook_runs):
    assert notebook_runs.env == {"SANDBOX_SCALE": "quick", "SANDBOX_FIGURES": str(quick_figures)}
    nb = notebook_runs[name]  # run once per session (tests/conftest.py), on a fresh kernel
    assert not errors(nb), f"{name}: cells raised:\n" + "\n".join(errors(nb))
    out = outputs(nb)
    assert any(WIDGET in o.get("data", {}) for o in out), f"{name}: no live panel shown"
    assert any("image/png" in o.get("data", {}) or "text/markdown" in o.get("data", {})
               for o in out)
    if name.startswith(("01_", "02_")):  # offline animations: HTML + JavaScript, no kernel needed
        html = [o["data"]["text/html"] for o in out if "text/html" in o.get("data", {})]
        assert any("<script" in h and "data:image/png;base64" in h for h in html)
    if name != "08_downstream_learning.ipynb":
        assert not given_away(name, nb, quick_figures)
    scale_line = str(out[0]["data"]["text/markdown"])
    assert f"…/{quick_figures.name}" in scale_line and str(quick_figures) not in scale_line  # no machine path
