"""The students' "predict, try, check" tasks: every notebook 00-07, 09 poses 2-3 of them in the
agreed form, and every answer still matches the committed data (figures/).

Form: a Markdown cell tagged ``task`` starting "**Task N — predict, try, check.**", then a
Markdown cell tagged ``prediction`` ("Your prediction: …"), then a code cell tagged ``answer``
with ``"jupyter": {"source_hidden": true}`` that calls ``lessons.answer("<nb>.<N>", ...)``.

Check: each answer cell is run as it stands against the committed figures/ (full scale), and
its answer is recomputed here independently, from the stored files with numpy (a bootstrap
written out in this file, not sandbox.bootstrap), and must agree with the answer's value and
with the text it shows.
"""

import ast
import json
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from sandbox import lessons
from sandbox.notebook import notebook_scale
from sandbox.reproduce import load_results

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
FIGURES = ROOT / "figures"
OWNED = ["00_overview", "01_world_and_sensor", "02_random_motion", "03_fragments_extraction_discard",
         "04_cover_rate", "05_motion_vectors", "06_random_rate", "07_time_interval",
         "09_which_choices_carry_the_claims"]
B, SEED = 10_000, 20261216


def tagged(cell, tag):
    return tag in cell.get("metadata", {}).get("tags", [])


def task_triples(name):
    """[(task cell, prediction cell, answer cell), ...] of a notebook, in order."""
    cells = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4).cells
    return [(c, cells[i + 1] if i + 1 < len(cells) else None, cells[i + 2] if i + 2 < len(cells) else None)
            for i, c in enumerate(cells) if tagged(c, "task")]


@pytest.mark.parametrize("name", OWNED)
def test_two_or_three_tasks_each_with_a_prediction_and_a_hidden_answer(name):
    triples = task_triples(name)
    assert 2 <= len(triples) <= 3, f"{name}: {len(triples)} task cells"
    for n, (task, prediction, answer) in enumerate(triples, start=1):
        assert task.cell_type == "markdown"
        assert task.source.startswith(f"**Task {n} — predict, try, check.** "), task.source[:60]
        assert prediction is not None and prediction.cell_type == "markdown" and tagged(prediction, "prediction")
        assert prediction.source.startswith("Your prediction:")
        assert answer is not None and answer.cell_type == "code" and tagged(answer, "answer")
        assert answer.metadata["jupyter"] == {"source_hidden": True}
        assert f'lessons.answer("{name[:2]}.{n}"' in answer.source, answer.source


def test_every_answer_function_has_its_task_cell():
    """Every key of lessons.TASKS is asked by exactly one answer cell, in any notebook."""
    used = [m.group(1) for path in sorted(NOTEBOOKS.glob("*.ipynb"))
            for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"
            for m in re.finditer(r'lessons\.answer\("([\d.]+)"', c.source)]
    assert sorted(used) == sorted(lessons.TASKS)


def test_a_task_that_does_not_exist_is_named():
    with pytest.raises(ValueError, match="task must be one of"):
        lessons.answer("99.1", notebook_scale({}))


# --------------------------------------------------------------------------- the data, read here

@pytest.fixture(scope="module")
def scale():
    return notebook_scale({"SANDBOX_FIGURES": str(FIGURES)}, start=ROOT)


@pytest.fixture(scope="module")
def results(scale):
    return load_results(scale.figures)


@pytest.fixture(scope="module")
def claims():
    return json.loads((FIGURES / "claims.json").read_text())


@pytest.fixture(scope="module")
def answers(scale, results):
    """{task: Answer} from running each notebook's answer cell as it stands."""
    out = {}
    for name in OWNED:
        for _, _, cell in task_triples(name):
            tree = ast.parse(cell.source)
            *body, last = tree.body
            space = {"lessons": lessons, "scale": scale, "results": results}
            exec(compile(ast.Module(body=body, type_ignores=[]), "<answer>", "exec"), space)
            got = eval(compile(ast.Expression(last.value), "<answer>", "eval"), space)
            out[got.task] = got
    return out


def boot(x, y, paired=False, level=0.95):
    """The 95 % percentile bootstrap interval of mean(x) - mean(y), written out here."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    rng = np.random.default_rng(SEED)
    if paired:
        i = rng.integers(0, len(x), (B, len(x)))
        d = x[i].mean(axis=1) - y[i].mean(axis=1)
    else:
        ix = rng.integers(0, len(x), (B, len(x)))
        mx = x[ix].mean(axis=1)
        iy = rng.integers(0, len(y), (B, len(y)))
        d = mx - y[iy].mean(axis=1)
    return np.quantile(d, [(1 - level) / 2, (1 + level) / 2])


def word(x, y, name, paired=False):
    lo, hi = boot(x, y, paired)
    return f"{name} higher" if lo > 0 else f"{name} lower" if hi < 0 else "no difference at this size"


def stage2(claims):
    return claims["protocol_2"]["claims"]


def clear_from(x, y):
    clear = None
    for n in range(len(x), 1, -1):
        lo, hi = boot(x[:n], y[:n])
        if not (lo > 0 or hi < 0):
            break
        clear = n
    return clear


def grid_final():
    meta = json.loads((FIGURES / "data" / "slider_grid.json").read_text())
    with np.load(FIGURES / "data" / "slider_grid.npz") as z:
        final = z["final"]
    return {label: final[k] for k, label in enumerate(meta["labels"])}


def best_and_ties(cells):
    best = max(cells, key=lambda k: cells[k][0])
    ties = [k for k, c in cells.items() if k != best and not (cells[best][1] > c[2] or cells[best][2] < c[1])]
    return best, ties


def peak(counts, centre):
    per_col = counts.sum(axis=0)
    centres = -np.pi + (np.arange(len(per_col)) + 0.5) * 2 * np.pi / len(per_col)
    d = np.abs(np.angle(np.exp(1j * (centres - centre))))
    return per_col[d <= np.pi / 12 + 1e-9].sum() / per_col.sum()


# --------------------------------------------------------------------------- each answer

@pytest.mark.parametrize("task, x, y", [("00.1", "A", "Random"), ("04.2", "A", "A'"),
                                        ("06.2", "A", "A r_r=0.7")])
def test_trials_until_the_difference_is_clear(answers, claims, task, x, y):
    stage = stage2(claims)
    xs = np.array(stage["lock_in"][x]["final_cover_rate"])
    ys = (np.array(stage["verdicts"]["C2"]["description"]["arguments"]["y"]) if y == "Random"
          else np.array(stage["lock_in"][y]["final_cover_rate"]))
    assert answers[task].value == clear_from(xs, ys)
    assert f"from {answers[task].value} trials each on" in answers[task].text


def test_the_hand_checked_trial_counts(answers):
    """A − A′ needs most of the 30 seeds; A − Random and r_r 0.3 − 0.7 show at once."""
    assert answers["04.2"].value == 25 and answers["00.1"].value == 2 and answers["06.2"].value == 2


@pytest.mark.parametrize("task, axis", [("00.2", "l_u"), ("06.3", "r_r")])
def test_which_grid_cell_finds_most(answers, task, axis):
    final = grid_final()
    if axis == "l_u":
        cells = {f"l_u = {lu}": final[f"A r_r=0.3 l_u={lu}"] for lu in (10, 25, 50, 75, 100)}
    else:
        cells = {f"r_r = {rr}": final[f"A r_r={rr} l_u=50"] for rr in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)}
    best, ties = best_and_ties(cells)
    assert answers[task].value == {"best": best, "not_separated": ties}
    assert f"20 × 10³ s: {best} ({cells[best][0]:.3f}" in answers[task].text


def test_discoveries_per_episode_of_random(answers, results):
    per = np.array([np.histogram(s.discoveries[:, 0], bins=s.resets, range=(0, s.resets * s.steps_per_reset))[0]
                    for s in results.main["Random"]], dtype=float)
    v = answers["01.1"].value
    assert v["first"] == pytest.approx(per[:, 0].mean()) and v["last"] == pytest.approx(per[:, -1].mean())
    assert v["verdict"] == word(per[:, 0], per[:, -1], "episode 1", paired=True)
    assert f"{per[:, 0].mean():.1f} new sensor values in its first episode" in answers["01.1"].text


def test_share_of_episodes_with_a_box_near_a_wall(answers, results, claims):
    share = np.mean([np.mean(np.min(s.box_wall_distance, axis=1) < 1.0) for s in results.main["Random"]])
    assert answers["01.2"].value == round(float(share), 3)
    assert f"In {100 * share:.0f} % of Random's episodes" in answers["01.2"].text


def test_randoms_theta_band_and_forward_share(answers, results, claims):
    heat = [s.heatmaps[50] for s in results.main["Random"]]
    cols = [h.sum(axis=0) for h in heat]
    centres = -np.pi + (np.arange(len(cols[0])) + 0.5) * 2 * np.pi / len(cols[0])
    share = np.mean([c[np.abs(centres) < np.pi / 2].sum() / c.sum() for c in cols])
    assert answers["02.1"].value == round(float(share), 3)
    assert "C4b fails" in answers["02.1"].text  # the registered verdict: 0.566 against 0.9
    forward = np.array([peak(h, 0.0) for h in heat])
    assert answers["02.2"].value == word(forward, np.full(len(forward), 1 / 12), "Random's forward share", True)


def test_empty_sets_and_lineage(answers, results):
    assert answers["03.1"].value == {"base_rate": sum(s.n_fragments == 0 for s in results.earlier_a),
                                     "A": sum(s.n_fragments == 0 for s in results.main["A"])}
    x = [s.top_lineage_share() for s in results.main["A'"]]
    y = [s.top_lineage_share() for s in results.main["A"]]
    assert answers["03.2"].value == word(x, y, "A′")


def test_table2_and_r_r_one(answers, results, claims):
    assert answers["04.1"].value == stage2(claims)["verdicts"]["C3"]["verdict"]["verdict"]
    sd = np.std([s.final_cover_rate for s in results.main["A'"]], ddof=1)
    assert f"A′ {sd:.4f}" in answers["04.1"].text
    rr = results.by_rr()
    final = grid_final()
    top, rnd = final["A r_r=0.9 l_u=50"], final["Random"]
    apart = top[1] > rnd[2] or top[2] < rnd[1]
    assert answers["04.3"].value == {
        "rr07_vs_random": word([s.final_cover_rate for s in rr[0.7]], [s.final_cover_rate for s in rr[1.0]], "r_r = 0.7"),
        "grid_top_vs_random": ("r_r = 0.9 higher" if top[0] > rnd[0] else "r_r = 0.9 lower") if apart
        else "no difference at this size"}


def test_directions_and_quarters(answers, results, claims):
    per = np.array([[peak(s.heatmaps[50], c) for c in (0.0, np.pi / 2, -np.pi / 2, np.pi)] for s in results.main["A"]])
    names = ("forward", "turn left", "turn right", "backward")
    first, second = np.argsort(-per.mean(axis=0), kind="stable")[:2]
    assert answers["05.1"].value == {"largest": names[first],
                                     "verdict": word(per[:, first], per[:, second], names[first], True)}
    turns = [np.array([peak(s.quarter_heatmaps[q], np.pi / 2) + peak(s.quarter_heatmaps[q], -np.pi / 2)
                       for s in results.main["A"]]) for q in (0, 1)]
    assert answers["05.2"].value == {"C5": stage2(claims)["verdicts"]["C5"]["verdict"]["verdict"],
                                     "description": word(turns[1], turns[0], "quarter 2", True)}


def test_level_r_r_and_time_interval(answers, results, claims):
    rr = results.by_rr()
    assert answers["06.1"].value == {
        "description": word([s.final_cover_rate for s in rr[0.1]], [s.final_cover_rate for s in rr[0.3]], "r_r = 0.1"),
        "C6": stage2(claims)["verdicts"]["C6"]["verdict"]["verdict"]}
    shares = {t: np.array([sum(peak(s.heatmaps[t], c) for c in (0.0, np.pi / 2, -np.pi / 2, np.pi))
                           for s in results.main["A"]]) for t in (20, 50, 100, 150)}
    order = sorted(shares, key=lambda t: -shares[t].mean())
    assert answers["07.1"].value == {"largest": order[0], "verdict": word(shares[order[0]], shares[order[1]],
                                                                          f"t′ = {order[0]}", True)}
    assert answers["07.2"].value == stage2(claims)["verdicts"]["C7"]["verdict"]["verdict"] == "fails"


def test_the_protocol_tasks(answers, claims):
    assert answers["09.1"].value == sum(r["R1"] for r in claims["calibration"]["rows"]) == 0
    one, two = claims["claims"]["verdicts"], stage2(claims)["verdicts"]
    changed = [c for c in one if one[c]["verdict"]["verdict"] != two[c]["verdict"]["verdict"]]
    assert answers["09.2"].value == changed == ["C1", "C6"]
    cell = next(c for c in claims["protocol_2"]["map"]["cells"]
                if c["setting"] == claims["map"]["chosen"]["setting"])
    assert answers["09.3"].value == cell["verdicts"]["C1"]
    assert f"C1 {cell['verdicts']['C1']}:" in answers["09.3"].text


def test_an_answer_shows_collapsed(answers):
    page = answers["09.1"]._repr_html_()
    assert page.startswith("<details><summary><b>Answer to task 1</b> (click to show)</summary>")
    assert "candidate worlds meet R1" in page and "<details open" not in page
