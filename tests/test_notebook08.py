"""Notebook 08 ready for class (issue 25): its task answers are collapsed as in 06 and 09
(``lessons.Answer``), its live panel's table is an HTML table, not raw Markdown, the panel opens
on the committed figure without learning (Run All in seconds), says what a press is doing, and
shows no machine's absolute path."""

import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from sandbox.notebook import NotebookScale, find_repo_root
from sandbox.studies.transfer import notebook as transfer_nb
from sandbox.studies.transfer import sensor_panel
from sandbox.studies.transfer.sets import hand_designed_set, random_set
from sandbox.studies.transfer.sensor_panel import DownstreamPanel
from sandbox.studies.transfer.sensor_panel import table_html

ROOT = find_repo_root()
NB = nbformat.read(ROOT / "notebooks" / "08_downstream_learning.ipynb", as_version=4)


def _full_scale() -> NotebookScale:
    return NotebookScale.of("paper", ROOT, ROOT / "figures")


def test_every_answer_cell_shows_a_collapsed_answer():
    results = transfer_nb.load_results(ROOT / "figures")
    cells = [c for c in NB.cells if "answer" in c.metadata.get("tags", [])]
    assert len(cells) == 4
    for k, cell in enumerate(cells, 1):
        shown = eval(cell.source, {"transfer_nb": transfer_nb, "results": results, "scale": _full_scale()})
        html = shown._repr_html_()
        assert html.startswith("<details><summary>") and "<details open" not in html
        assert html.endswith("</details>") and f"Answer to task {k}" in html
        assert shown.task == f"08.{k}"
    assert transfer_nb.task_answer("08.1", results).value == transfer_nb.row(
        results[0], "box1-north: A > random f_rnd")["verdict"]
    assert transfer_nb.task_answer("08.2", results).value[0] == transfer_nb.ranking(results[1], "box3-corner")[0][0]
    assert "**" not in transfer_nb.task_answer("08.3", results).text  # no Markdown left in an HTML list
    assert transfer_nb.task_answer("08.1", None).value is None
    protocol2 = transfer_nb.task_answer("08.4", results, ROOT)
    assert "**" not in protocol2.text and len(protocol2.lines) == 2  # one sentence per comparison
    assert all(f" {verdict}: " in line for verdict, line in zip(protocol2.value, protocol2.lines))
    with pytest.raises(ValueError, match="task must be one of 08.1"):
        transfer_nb.task_answer("06.1", results)


def test_the_results_table_is_html_not_raw_markdown():
    fs = [hand_designed_set(), random_set(4, np.random.default_rng(0))]
    panel = DownstreamPanel(fs, episodes=5, seeds=1, workers=1)
    shown = panel.table.value
    assert "<table" in shown and "<th" in shown and "|---|" not in shown and "| " not in shown
    assert shown.count("<tr>") == 1 + len(fs)  # the header and one row per set
    assert "hand-designed" in shown and "learned again in" in panel.progress.value


def test_table_html_by_hand():
    text = "state = s(t)\n\n| a | b |\n|---|---|\n| 1 ± 0 | x < y |\n\n2 seeds each."
    assert table_html(text) == (
        "<p style='margin:4px 0'>state = s(t)</p><table style='border-collapse:collapse'><thead><tr>"
        "<th style='padding:2px 8px;text-align:left'>a</th><th style='padding:2px 8px;text-align:left'>b</th>"
        "</tr></thead><tbody><tr><td style='padding:2px 8px;text-align:left'>1 ± 0</td>"
        "<td style='padding:2px 8px;text-align:left'>x &lt; y</td></tr></tbody></table>"
        "<p style='margin:4px 0'>2 seeds each.</p>")


def test_the_live_panel_opens_on_the_committed_figure_and_learns_only_on_run(monkeypatch):
    built = []
    with monkeypatch.context() as m:
        m.setattr(sensor_panel, "compare", lambda *a, **k: pytest.fail("learned at Run All"))
        panel = transfer_nb.live_panel(_full_scale())
    assert panel.comparison is None
    assert bytes(panel.image.value) == (ROOT / "figures" / "downstream_learning.png").read_bytes()
    assert "figures/downstream_learning.png" in panel.table.value and str(ROOT) not in panel.table.value

    fs = [hand_designed_set()]

    def sets(quick, root, log=print):  # a missing cache: the source trials' log names absolute paths
        log(f"running the source trial A seed 0: 200 x 50000 steps (cached in {root}/runs/downstream/A.json) ...")
        built.append(panel.progress.value)
        return fs, None

    monkeypatch.setattr(transfer_nb, "paper_sensor_sets", sets)
    panel.episodes.value, panel.seeds.value = 5, 1
    panel.workers = 1
    panel.rerun()
    assert "running the source trial" in built[0] and "runs/downstream/A.json" in built[0]
    assert str(ROOT) not in built[0]
    assert panel.comparison is not None and "<table" in panel.table.value


def test_the_notebook_shows_no_absolute_path_and_links_existing_docs():
    text = "".join(c.source for c in NB.cells)
    assert "/work/" not in text and "paper_sensor_sets(" not in text  # the panel builds its sets on run
    links = re.findall(r"\]\((\.\./[^)]+)\)", text)
    assert links and all(l.startswith("../docs/") and l.endswith(".md") for l in links)
    for link in links:
        assert (ROOT / "notebooks" / link).resolve().is_file(), link
    setup = NB.cells[2].source
    assert 'include=["text/markdown"]' in setup  # the scale line only, relative to the repository
    assert transfer_nb.relative(ROOT / "figures" / "x.png", ROOT) == "figures/x.png"
    assert transfer_nb.relative("/elsewhere/x.png", ROOT) == "/elsewhere/x.png"


def test_protocol2_status_is_honest_until_its_verdict(tmp_path):
    """Notebook 08's protocol-2 cell: nothing stored, then "running: n of N", then the
    registered verdicts, each sentence from the one voice (voice.say_transfer2)."""
    import json

    from sandbox.studies.transfer.study2 import PROTOCOL2, SETS2, decide
    from sandbox.voice import say_transfer2

    cell = next(c for c in NB.cells if "protocol2_markdown" in c.source)
    assert cell.cell_type == "code"
    total = len(PROTOCOL2.source_seeds)
    assert f"N = {total} source seeds" in transfer_nb.protocol2_markdown(ROOT, tmp_path)
    (tmp_path / "study" / "trials").mkdir(parents=True)
    assert f"running: 0 of {total} source seeds done" in transfer_nb.protocol2_markdown(ROOT, tmp_path)
    running = {"state": "running", "n_sources": 3, "of": total, "values": {k: [0.9, 0.9, 0.9] for k in SETS2}}
    (tmp_path / "study" / "verdict.json").write_text(json.dumps(running))
    shown = transfer_nb.protocol2_markdown(ROOT, tmp_path)
    assert f"running: 3 of {total} source seeds done" in shown and "holds" not in shown
    rng = np.random.default_rng(0)
    a = rng.uniform(0.3, 0.7, 30)
    values = {"sources": list(range(30)), SETS2[0]: list(a), SETS2[1]: list(a - 0.3), SETS2[2]: list(a + rng.normal(0, 0.2, 30))}
    done = {**decide(values), "state": "done"}
    (tmp_path / "study" / "verdict.json").write_text(json.dumps(done))
    shown = transfer_nb.protocol2_markdown(ROOT, tmp_path)
    for part in done["comparisons"]:
        assert say_transfer2(part, 30).reason in shown
    assert "✓ holds" in shown  # A − A′ = +0.3 on every seed
