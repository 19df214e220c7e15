"""The students' "predict, try, check" tasks: every notebook 00-07, 09 poses 3-4 of them in the
agreed form, at three levels, with the evidence after the prediction, and every answer still
matches the committed data (figures/).

Form: a Markdown cell tagged ``task`` starting "**Task N (level) — predict, try, check.**"
(warm-up first, extension last), at once a Markdown cell tagged ``prediction`` ("Your
prediction: …"); the code cells tagged ``evidence-<nb>.<N>`` (what gives the answer away) come
after that prediction and before the task's answer, a code cell tagged ``answer`` with
``"jupyter": {"source_hidden": true}`` that calls ``lessons.answer("<nb>.<N>", ...)``; an
extension has a code cell tagged ``extension`` between them.

Check: each answer cell is run as it stands against the committed figures/ (full scale), and
its answer is recomputed here independently, from the stored files with numpy (a bootstrap and
a t interval written out in this file, not sandbox.bootstrap or sandbox.voice), and must agree
with the answer's value and with the text it shows. The small-n rule is checked by hand.
"""

import ast
import json
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from sandbox import intervals, lessons
from sandbox.notebook import notebook_scale
from sandbox.reproduce import load_results

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = ROOT / "notebooks"
FIGURES = ROOT / "figures"
# Notebooks whose tasks lessons.answer does not answer, with where they are checked instead.
ANSWERED_ELSEWHERE = {"08_downstream_learning": "the transfer study answers its tasks "
                                                "(transfer_nb.task_answer; tests/test_notebook08.py)"}
# Every other notebook, found on disk: a new one is checked here without editing this file.
OWNED = sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb") if p.stem not in ANSWERED_ELSEWHERE)
B, SEED = 10_000, 20261216


def tagged(cell, tag):
    return tag in cell.get("metadata", {}).get("tags", [])


def tasks_of(name):
    """[(N, level, task index, prediction index, answer index)] of a notebook, and its cells."""
    cells = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4).cells
    found = []
    for i, c in enumerate(cells):
        if tagged(c, "task"):
            m = re.match(r"\*\*Task (\d+) \(([\w-]+)\) — predict, try, check\.\*\* ", c.source)
            assert m, c.source[:80]
            n = int(m.group(1))
            answer = next(j for j in range(i, len(cells)) if tagged(cells[j], "answer")
                          and f'lessons.answer("{name[:2]}.{n}"' in cells[j].source)
            found.append((n, m.group(2), i, i + 1, answer))
    return found, cells


@pytest.mark.parametrize("name", OWNED)
def test_three_levels_each_task_with_a_prediction_and_a_hidden_answer(name):
    found, cells = tasks_of(name)
    assert 3 <= len(found) <= 4, (
        f"{name}: {len(found)} task cells; a notebook poses 3-4 tasks answered in sandbox/lessons/ "
        "(docs/adding.md), or is named in ANSWERED_ELSEWHERE in tests/test_tasks.py with the file "
        "that checks its tasks")
    assert [n for n, *_ in found] == list(range(1, len(found) + 1))
    levels = [level for _, level, *_ in found]
    assert levels[0] == "warm-up" and levels[-1] == "extension" and "core" in levels
    assert set(levels) <= set(lessons.LEVELS) and levels.count("extension") == 1
    for n, level, t, p, a in found:
        assert cells[p].cell_type == "markdown" and tagged(cells[p], "prediction")
        assert cells[p].source.startswith("Your prediction:")
        assert cells[a].cell_type == "code" and cells[a].metadata["jupyter"] == {"source_hidden": True}
        assert a > p and lessons.NOTES[f"{name[:2]}.{n}"].level == level
        if level == "extension":  # the extension changes code: its cell lies between prediction and answer
            assert any(tagged(cells[j], "extension") and cells[j].cell_type == "code" for j in range(p, a))
    answers = [a for *_, a in found]
    assert answers == sorted(answers)


@pytest.mark.parametrize("name", OWNED)
def test_the_evidence_comes_after_the_prediction(name):
    """Every cell tagged evidence-<nb>.<N> lies after task N's prediction and before its answer;
    no answer cell comes before its own prediction."""
    found, cells = tasks_of(name)
    places = {f"{name[:2]}.{n}": (p, a) for n, _, _, p, a in found}
    tagged_any = 0
    for i, c in enumerate(cells):
        for tag in c.get("metadata", {}).get("tags", []):
            if tag.startswith("evidence-"):
                p, a = places[tag.removeprefix("evidence-")]
                assert p < i < a, f"{name}: cell {i} ({tag}) is not between prediction {p} and answer {a}"
                tagged_any += 1
    assert tagged_any >= 2


def test_extensions_write_nothing_to_figures():
    """No extension cell names figures/ or writes a file; the student's own reading runs in
    memory (``try_reading`` leaves figures/ as it was)."""
    for name in OWNED:
        for c in nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4).cells:
            if tagged(c, "extension"):
                assert "figures" not in c.source and "open(" not in c.source and ".save" not in c.source, name


def test_every_answer_function_has_its_task_cell():
    """Every key of lessons.TASKS is asked by exactly one answer cell, in any notebook."""
    used = [m.group(1) for path in sorted(NOTEBOOKS.glob("*.ipynb"))
            for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code"
            for m in re.finditer(r'lessons\.answer\("([\d.]+)"', c.source)]
    assert sorted(used) == sorted(lessons.TASKS)


def test_the_notebooks_answered_elsewhere_exist_and_call_no_lessons_answer():
    """ANSWERED_ELSEWHERE is no stale list: each is a notebook on disk none of whose cells asks
    lessons.answer (else it belongs in OWNED)."""
    for name in ANSWERED_ELSEWHERE:
        cells = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4).cells
        assert not any("lessons.answer(" in c.source for c in cells), (
            f"{name} asks lessons.answer: drop it from ANSWERED_ELSEWHERE")
    assert len(OWNED) + len(ANSWERED_ELSEWHERE) == len(list(NOTEBOOKS.glob("*.ipynb"))) >= 10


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
        found, cells = tasks_of(name)
        for *_, a in found:
            tree = ast.parse(cells[a].source)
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


def t_quantile(p, df):
    """Student's t quantile by bisection on its cdf, the pdf integrated here (trapezoids)."""
    import math
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)

    def cdf(q):
        t = np.linspace(0, q, 40_001)
        f = c * (1 + t * t / df) ** (-(df + 1) / 2)
        return 0.5 + float(np.sum((f[1:] + f[:-1]) / 2 * np.diff(t)))
    lo, hi = 0.0, 100.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if cdf(mid) < p else (lo, mid)
    return (lo + hi) / 2


def welch(x, y, level=0.95):
    x, y = np.asarray(x, float), np.asarray(y, float)
    vx, vy = x.var(ddof=1) / len(x), y.var(ddof=1) / len(y)
    df = (vx + vy) ** 2 / (vx ** 2 / (len(x) - 1) + vy ** 2 / (len(y) - 1))
    d, half = x.mean() - y.mean(), t_quantile((1 + level) / 2, df) * np.sqrt(vx + vy)
    return d - half, d + half


def clear_from(x, y, minimum=3):
    clear = None
    for n in range(len(x), minimum - 1, -1):
        lo, hi = welch(x[:n], y[:n])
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
    """The best cell and those whose difference from it has a 95 % interval (normal, from the two
    cells' intervals) that includes 0: decided by the difference, not by overlap."""
    best = max(cells, key=lambda k: cells[k][0])
    z = 1.959963984540054
    ties = []
    for k, c in cells.items():
        if k == best:
            continue
        d = cells[best][0] - c[0]
        se = np.hypot((cells[best][2] - cells[best][1]) / (2 * z), (c[2] - c[1]) / (2 * z))
        if d - z * se <= 0 <= d + z * se:
            ties.append(k)
    return best, ties


def peak(counts, centre):
    per_col = counts.sum(axis=0)
    centres = -np.pi + (np.arange(len(per_col)) + 0.5) * 2 * np.pi / len(per_col)
    d = np.abs(np.angle(np.exp(1j * (centres - centre))))
    return per_col[d <= np.pi / 12 + 1e-9].sum() / per_col.sum()


# --------------------------------------------------------------------------- each answer

@pytest.mark.parametrize("task, x, y", [("00.2", "A", "Random"), ("04.2", "A", "A'"),
                                        ("06.2", "A", "A r_r=0.7")])
def test_trials_until_the_difference_is_clear(answers, claims, task, x, y):
    stage = stage2(claims)
    xs = np.array(stage["lock_in"][x]["final_cover_rate"])
    ys = (np.array(stage["verdicts"]["C2"]["description"]["arguments"]["y"]) if y == "Random"
          else np.array(stage["lock_in"][y]["final_cover_rate"]))
    assert answers[task].value == clear_from(xs, ys)
    assert f"from {answers[task].value} trials each on" in answers[task].text


def test_the_hand_checked_trial_counts(answers):
    """A − A′ needs most of the 30 seeds, r_r 0.3 − 0.7 nine; A − Random shows at the rule's
    minimum of 3 seeds, never at 2 (the old percentile bootstrap said 2)."""
    assert answers["04.2"].value == 25 and answers["00.2"].value == 3 and answers["06.2"].value == 9
    assert "from 3 trials each on, the smallest number the rule allows (3)" in answers["00.2"].text
    assert "first 1 seed: one seed cannot tell" in answers["06.2"].text


def test_the_small_n_rule_by_hand():
    """x = 0.5, 0.6, 0.7 and y = 0.2, 0.3, 0.4: d = 0.3, each variance 0.01, se = sqrt(0.02 / 3)
    = 0.08165, Welch df = 4, t(0.975, 4) = 2.7764 (tables): [0.0733, 0.5267]. One or two seeds:
    cannot tell, whatever the numbers."""
    from sandbox import voice

    d, lo, hi, df = intervals.t_interval([0.5, 0.6, 0.7], [0.2, 0.3, 0.4])
    assert df == pytest.approx(4.0) and d == pytest.approx(0.3)
    assert (lo, hi) == (pytest.approx(0.3 - 2.7764 * 0.081650, abs=2e-4), pytest.approx(0.3 + 2.7764 * 0.081650, abs=2e-4))
    for df, table in ((1, 12.706), (2, 4.303), (10, 2.228), (29, 2.045)):
        assert intervals.t_quantile(0.975, df) == pytest.approx(table, abs=1e-3)
    said = voice.say_few([0.5, 0.6, 0.7], [0.2, 0.3, 0.4], names=("x", "y"))
    assert said.verdict == "x higher" and "95 % t interval [+0.073, +0.527] (3 trials each)" in said.reason
    assert voice.say_few([0.9], [0.1]).verdict == "one seed cannot tell"
    two = voice.say_few([0.9, 0.91], [0.1, 0.11])
    assert two.verdict == "2 seeds cannot tell" and not two.differs  # a huge gap, still too few
    paired = intervals.t_interval([1.0, 2.0, 4.0], [0.0, 1.0, 2.0], paired=True)  # d = 1, 1, 2: sd 0.57735
    assert paired[3] == 2 and paired[1] == pytest.approx(4 / 3 - 4.3027 * 0.57735 / np.sqrt(3), abs=1e-3)


def test_two_means_are_decided_by_the_interval_of_their_difference():
    """0.50 [0.45, 0.55] and 0.42 [0.37, 0.47] overlap; se of each = 0.05 / 1.96, of the
    difference 0.0361; d = 0.08, interval [0.0093, 0.1507]: a difference, as the primer says."""
    from sandbox import voice

    said = voice.say_between(((0.50, 0.45, 0.55), (0.42, 0.37, 0.47)), names=("x", "y"))
    assert said.verdict == "x higher" and said.low == pytest.approx(0.0093, abs=1e-4)
    assert said.high == pytest.approx(0.1507, abs=1e-4)
    assert voice.say_between(((0.50, 0.45, 0.55), (0.46, 0.41, 0.51))).verdict == "no difference at this size"


@pytest.mark.parametrize("task, axis", [("00.3", "l_u"), ("06.3", "r_r")])
def test_which_grid_cell_finds_most(answers, task, axis):
    final = grid_final()
    if axis == "l_u":
        cells = {f"l_u = {lu}": final[f"A r_r=0.3 l_u={lu}"] for lu in (10, 25, 50, 75, 100)}
    else:
        cells = {f"r_r = {rr}": final[f"A r_r={rr} l_u=50"] for rr in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)}
    best, ties = best_and_ties(cells)
    assert answers[task].value == {"best": best, "not_separated": ties}
    assert f"20 × 10³ s: {best} ({cells[best][0]:.3f}" in answers[task].text
    assert "overlap" not in answers[task].text


def test_the_headline_and_the_extensions(answers, results, claims):
    a = np.array([s.final_cover_rate for s in results.main["A"]])
    r = np.array([s.final_cover_rate for s in results.main["Random"]])
    assert answers["00.1"].value == word(a, r, "A") == "A higher"
    assert f"A finds {a.mean() / r.mean():.1f} times as many" in answers["00.1"].text
    stage = stage2(claims)
    low, ref = (np.array(stage["lock_in"][k]["final_cover_rate"][:3]) for k in ("A r_r=0.1", "A"))
    lo, hi = welch(low, ref, level=0.90)
    assert answers["09.4"].value == {"three_inside_margin": bool(-0.03 < lo and hi < 0.03)}
    rnd = np.array(stage["verdicts"]["C2"]["description"]["arguments"]["y"][:3])
    lo, hi = welch(np.array(stage["lock_in"]["A"]["final_cover_rate"][:3]), rnd)
    assert answers["00.4"].value["three"] == ("A higher" if lo > 0 else "A lower" if hi < 0 else "no difference at this size")
    for task in ("01.3", "02.3", "03.3", "04.4", "05.3", "06.4", "07.3"):
        assert answers[task].lines and lessons.NOTES[task].level == "extension"


def test_try_reading_runs_a_students_rule_beside_a_s_own_and_writes_nothing(tmp_path, monkeypatch):
    from sandbox.readings import Discard

    class DropAtOnce(Discard):
        def drops(self, j, w, grace_plays, k):
            return True

    monkeypatch.chdir(tmp_path)
    before = sorted((p.name, p.stat().st_mtime_ns) for p in FIGURES.rglob("*"))
    got = lessons.try_reading(DropAtOnce(), seeds=(1, 2, 3), episodes=1, steps_per_reset=3000)
    assert list(got.rates) == ["DropAtOnce", "lifetime_rate"] and got.seeds == (1, 2, 3)
    assert all(n == 0 for n in got.kept["DropAtOnce"])  # it drops every judged fragment
    assert got.said.subject == "final r_s: DropAtOnce − lifetime_rate" and "(3 paired trials)" in got.said.reason
    again = lessons.try_reading(DropAtOnce(), seeds=(1, 2, 3), episodes=1, steps_per_reset=3000)
    assert np.array_equal(again.rates["DropAtOnce"], got.rates["DropAtOnce"])  # same seeds, same numbers
    assert sorted((p.name, p.stat().st_mtime_ns) for p in FIGURES.rglob("*")) == before
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="reading must be an instance"):
        lessons.try_reading(lambda j: True)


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
