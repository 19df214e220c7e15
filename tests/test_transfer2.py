"""Protocol 2 of the transfer study (docs/transfer.md, "Protocol 2"; issue 29): the start
distribution, the fair sets, the sizes, the verdict against an independent plain-numpy
bootstrap, the status before a verdict, and the command's bad options."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from sandbox.cli import main
from sandbox.experiment import DEFAULT_SETTING, setting
from sandbox.studies.transfer.study2 import (MIN_SOURCES, registered_size, sd_upper, PROTOCOL2, SETS2, SMOKE2, Plan2, compute2, decide,
                                             learning_jobs, pilot_summary, sets_for,
                                             sources_needed, status_doc)
from sandbox.studies.transfer.varied import StartDistribution, start_streams
from sandbox.verdicts import TestSpec

PARAMS = setting(DEFAULT_SETTING).world()


def test_starts_vary_stay_in_their_squares_and_never_overlap():
    dist = StartDistribution()
    rng = np.random.default_rng(0)
    starts = [dist.draw(rng, PARAMS) for _ in range(300)]
    robot = np.array([s.robot for s in starts])
    boxes = np.array([s.boxes for s in starts])
    assert np.all(np.abs(robot[:, :2] - 5.0) <= 0.25)
    built = np.array([(5.0, 6.0), (5 - math.sqrt(3) / 2, 4.5), (5 + math.sqrt(3) / 2, 4.5)])
    assert np.all(np.abs(boxes - built) <= 0.25 + 1e-12)
    assert robot[:, 2].min() < 0.3 and robot[:, 2].max() > 2 * math.pi - 0.3  # the whole circle
    r_robot, r_box = math.hypot(0.5, 0.4) / 2, 0.5 * math.sqrt(0.5)
    for s in starts:
        for b in s.boxes:
            assert math.dist(s.robot[:2], b) >= r_robot + r_box + 0.05
    # the same generator state gives the same start
    assert dist.draw(np.random.default_rng(7), PARAMS) == dist.draw(np.random.default_rng(7), PARAMS)


def test_start_distribution_rejects_a_bad_parameter():
    with pytest.raises(ValueError, match="robot_m"):
        StartDistribution(robot_m=-0.1)


def test_start_streams_are_the_same_for_every_set():
    a, b = start_streams(3)
    c, d = start_streams(3)
    assert a.random() == c.random() and b.random() == d.random()
    assert start_streams(3)[0].random() != start_streams(4)[0].random()


def _summary(lengths_plays):
    """A stand-in for a TrialSummary: fragments with ids, plays, credit v and actions."""
    return SimpleNamespace(fragments=[{"id": i, "plays": plays, "v": 1, "actions": np.full((n, 2), 0.1 * i)}
                                      for i, (n, plays) in enumerate(lengths_plays)])


def test_fair_sets_one_rule_for_a_and_aprime_and_random_matches_a_lengths():
    a = _summary([(20, 5), (35, 9), (50, 1), (12, 9)] + [(40, 2)] * 6)
    ap = _summary([(50, 3)] * 10)
    sets = sets_for(a, ap, 7200)
    got = sets[SETS2[0]]
    assert list(got.sources) == [1, 3, 0, 4, 5, 6, 7, 8]  # most played; ties: then lower id
    assert [len(f) for f in sets[SETS2[2]].fragments] == [len(f) for f in got.fragments]
    assert len(sets[SETS2[1]]) == 8
    again = sets_for(a, ap, 7200)[SETS2[2]]
    assert all(np.array_equal(x, y) for x, y in zip(again.fragments, sets[SETS2[2]].fragments))
    empty = sets_for(_summary([]), ap, 7201)
    assert empty[SETS2[0]] is None and len(empty[SETS2[2]]) == 8


def test_pilot_sizes():
    """Normal size plus the t correction at alpha 0.025 / 2 (Holm's first step), power 0.8."""
    assert sources_needed(0.3) == 89
    assert sources_needed(0.2) == 41
    # the size does give about 80 % power: a paired one-sided t test at 0.0125, simulated
    rng = np.random.default_rng(1)
    n, sd, t_crit = sources_needed(0.3), 0.3, 2.286  # t_(0.9875, 87)
    d = rng.normal(0.1, sd, (4000, n))
    t = d.mean(1) / (d.std(1, ddof=1) / math.sqrt(n))
    assert 0.77 < np.mean(t > t_crit) < 0.85
    # the pilot's sd at its 80 % upper bound: chi2_0.20(3) = 1.005; the floor of 40
    assert sd_upper(0.1, 4) == pytest.approx(0.1 * math.sqrt(3 / 1.005))
    assert registered_size([0.05, 0.06], 4) == MIN_SOURCES == 40
    assert registered_size([0.2, 0.1], 4) == sources_needed(0.2 * math.sqrt(3 / 1.005)) == 117
    summary = pilot_summary({"sources": [1, 2, 3], SETS2[0]: [0.5, 0.4, 0.6], SETS2[1]: [0.3, 0.4, 0.2],
                             SETS2[2]: [0.5, 0.5, 0.5]})
    assert summary["comparisons"][0]["sd"] == pytest.approx(0.1)
    assert summary["comparisons"][1]["mean"] == pytest.approx(0.2)


def _plain_bootstrap(x, y, n_boot=10_000, seed=99):
    """An independent paired centred bootstrap in plain numpy: (effect, p_greater, p_less)."""
    d = np.asarray(x) - np.asarray(y)
    rng = np.random.default_rng(seed)
    reps = d[rng.integers(0, len(d), (n_boot, len(d)))].mean(1)
    effect = d.mean()
    return effect, (1 + np.sum(reps - effect >= effect)) / (n_boot + 1), \
        (1 + np.sum(reps - effect <= effect)) / (n_boot + 1)


def _holm2(p):
    lo, hi = sorted(p)
    adjusted = {lo: min(1, 2 * lo)}
    adjusted[hi] = max(adjusted[lo], hi)
    return [adjusted[v] for v in p]


@pytest.mark.parametrize("shift_r, shift_p", [(0.25, 0.2), (0.25, -0.02), (-0.3, 0.0)])
def test_verdict_matches_an_independent_bootstrap(shift_r, shift_p):
    rng = np.random.default_rng(5)
    n = 40
    base = rng.uniform(0.2, 0.8, n)
    a = base + rng.normal(0, 0.15, n)
    values = {"sources": list(range(n)), SETS2[0]: list(a),
              SETS2[1]: list(a - shift_p + rng.normal(0, 0.15, n)),
              SETS2[2]: list(a - shift_r + rng.normal(0, 0.15, n))}
    doc = decide(values)
    ours = [_plain_bootstrap(values[SETS2[0]], values[SETS2[i]]) for i in (2, 1)]
    greater = _holm2([o[1] for o in ours])
    less = _holm2([o[2] for o in ours])
    for part, o, g, l in zip(doc["comparisons"], ours, greater, less):
        assert part["effect"] == pytest.approx(o[0], abs=1e-12)
        assert part["p_greater_holm"] == pytest.approx(g, abs=0.01)
        assert part["p_less_holm"] == pytest.approx(l, abs=0.01)
        expected = "holds" if g <= 0.025 else "fails" if l <= 0.025 else "undecided"
        assert part["verdict"] == expected
    assert doc["sentences"][0].startswith(doc["comparisons"][0]["verdict"] + ":")
    assert [p["verdict"] for p in doc["comparisons"]] == {
        (0.25, 0.2): ["holds", "holds"], (0.25, -0.02): ["holds", "undecided"],
        (-0.3, 0.0): ["fails", "undecided"]}[(shift_r, shift_p)]


def test_no_verdict_until_every_source_seed_is_done(tmp_path):
    plan = Plan2(PROTOCOL2, tmp_path, 1, False)
    values = {"sources": [7200, 7201], SETS2[0]: [0.9, 0.8], SETS2[1]: [0.1, 0.2], SETS2[2]: [0.1, 0.1]}
    doc = status_doc(plan, values)
    assert doc["state"] == "running" and doc["n_sources"] == 2 and doc["of"] == len(PROTOCOL2.source_seeds)
    assert "comparisons" not in doc and "sentences" not in doc


def test_protocol2_seeds_are_disjoint_and_new():
    assert not set(PROTOCOL2.pilot_seeds) & set(PROTOCOL2.source_seeds)
    first_study = set(range(7000, 7008))
    assert not (set(PROTOCOL2.pilot_seeds) | set(PROTOCOL2.source_seeds)) & first_study


def test_a_learning_run_is_reproducible():
    a = _summary([(30, 3)] * 8)
    sets = {(name, 1): fs for name, fs in sets_for(a, a, 1).items()}
    job = learning_jobs(SMOKE2, sets, (0,))[0]
    one, two = compute2(job), compute2(job)
    assert np.array_equal(one.scores, two.scores) and one.episodes == two.episodes
    assert job.identity()["protocol"] == 2 and job.identity()["reset"] == "World.reset_in_place"


@pytest.mark.parametrize("argv, words", [
    (["transfer", "--protocol", "2", "--deep"], "--deep would do nothing with --protocol 2"),
    (["transfer", "--pilot"], "--pilot belongs to --protocol 2"),
    (["transfer", "--protocol", "2", "--status", "--workers", "1"], "--workers would do nothing"),
])
def test_bad_options_give_one_line(argv, words, capsys):
    assert main(argv) != 0
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err


def test_status_runs_nothing(tmp_path, capsys):
    main(["transfer", "--protocol", "2", "--status", "--store", str(tmp_path)])
    out = capsys.readouterr().out
    assert f"0 of {len(PROTOCOL2.source_seeds)} source seeds done" in out
    assert not any(tmp_path.iterdir())


def test_a_smoke_study_runs_stores_and_resumes(tmp_path, capsys):
    from sandbox.studies.transfer.study2 import Plan2, run2, status2
    plan = Plan2(SMOKE2, tmp_path, 1, False)
    doc = run2(plan, log=lambda *_: None)
    assert doc["state"] == "done" and doc["n_sources"] == 1  # one source seed: no verdict from 1 value
    assert "comparisons" not in doc
    stored = sorted(p.name for p in (tmp_path / "study" / "runs").glob("*.npz"))
    assert len(stored) == 3 * len(SMOKE2.tasks) * len(SMOKE2.learning_seeds)
    assert json.loads((tmp_path / "study" / "verdict.json").read_text())["values"] == doc["values"]
    capsys.readouterr()
    run2(plan, log=lambda *_: None)  # resumes: nothing left to compute
    err = capsys.readouterr().err
    assert "trials: 2 of 2 stored, 0 to run" in err and "6 of 6 stored, 0 to run" in err
    assert status2(plan)[0].startswith("source trials: 2 of 2 stored")


def test_the_equivalence_branch_reads_the_97_5_percent_interval():
    rng = np.random.default_rng(2)
    n = 60
    a = rng.uniform(0.3, 0.6, n)
    values = {"sources": list(range(n)), SETS2[0]: list(a), SETS2[1]: list(a + rng.normal(0, 0.05, n)),
              SETS2[2]: list(a + rng.normal(0, 0.3, n))}
    without, with_margin = decide(values), decide(values, margin=0.1)
    assert [p["verdict"] for p in without["comparisons"]] == ["undecided", "undecided"]
    near, far = with_margin["comparisons"][1], with_margin["comparisons"][0]
    assert -0.1 < near["ci_low"] and near["ci_high"] < 0.1 and near["verdict"] == "fails"
    assert far["verdict"] == "undecided" and (far["ci_low"] < -0.1 or far["ci_high"] > 0.1)


def _finished_doc(n=40, seed=3):
    rng = np.random.default_rng(seed)
    a = rng.uniform(0.1, 0.5, n)
    values = {"sources": list(range(7200, 7200 + n)), SETS2[0]: list(a),
              SETS2[1]: list(a + rng.normal(0.05, 0.1, n)), SETS2[2]: list(a + rng.normal(-0.2, 0.1, n))}
    return {**decide(values), "state": "done", "of": n}


def test_the_verdict_files_are_the_decision_and_redraw_byte_identically(tmp_path):
    from sandbox.manifest import read
    from sandbox.studies.transfer.outputs2 import OUTPUTS2, write_outputs2
    from sandbox.studies.transfer.study2 import COMPARISONS
    doc = _finished_doc()
    said = []
    pairs = [(i, j) for _, i, j in COMPARISONS]
    first = write_outputs2(tmp_path / "one", doc, pairs, log=said.append)
    second = write_outputs2(tmp_path / "two", doc, pairs, log=lambda *_: None)
    assert [p.name for p in first] == list(OUTPUTS2)
    assert json.loads(first[0].read_text()) == doc
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(first, second))
    made = read(tmp_path / "one")
    assert {made[name].kind for name in OUTPUTS2} == {"transfer-protocol2"}
    # one sentence per comparison, in the one voice, the verdict first
    assert [s.split(":")[0] for s in said] == [p["verdict"] for p in doc["comparisons"]]
    assert doc["comparisons"][0]["verdict"] == "holds" and "transfers better" in said[0]


def test_fails_says_behind_in_plain_words():
    from sandbox.voice import say_transfer2
    part = {"label": "A − A′", "verdict": "fails", "level": 0.975, "effect": -0.1, "ci_low": -0.15,
            "ci_high": -0.05, "p_greater_holm": 1.0, "p_less_holm": 0.0002}
    text = say_transfer2(part, 40).text
    assert text.startswith("fails: A's set transfers worse than A′'s (it is behind): A − A′ = ")
    assert "−0.100 AUC" in text and "97.5 % interval" in text


def test_only_the_registered_study_writes_its_files_into_figures(tmp_path):
    from sandbox.manifest import COMMITTED
    from sandbox.studies.transfer.study2 import plan2
    assert plan2(tmp_path / "store", tmp_path / "out").out == tmp_path / "out"
    with pytest.raises(ValueError, match="--out"):  # a store elsewhere: not the documented study
        plan2(tmp_path / "store", COMMITTED)
    with pytest.raises(ValueError, match="--out would do nothing with --pilot"):
        plan2(tmp_path / "store", tmp_path / "out", pilot=True)
    assert plan2(tmp_path / "store", pilot=True).out is None


def test_the_committed_verdict_is_what_an_independent_bootstrap_decides():
    """figures/transfer2_verdict.json, the registered study's verdict, recomputed from its own
    per-source-seed values by the plain-numpy bootstrap and Holm above (another seed, so the
    p-values agree to Monte Carlo error, the words exactly)."""
    from pathlib import Path
    doc = json.loads((Path(__file__).resolve().parent.parent / "figures" / "transfer2_verdict.json").read_text())
    assert doc["state"] == "done" and doc["n_sources"] == len(PROTOCOL2.source_seeds) == 40
    assert doc["sources"] == list(PROTOCOL2.source_seeds)
    values = doc["values"]
    ours = [_plain_bootstrap(values[SETS2[0]], values[SETS2[i]]) for i in (2, 1)]
    greater, less = _holm2([o[1] for o in ours]), _holm2([o[2] for o in ours])
    for part, o, g, l in zip(doc["comparisons"], ours, greater, less):
        assert part["effect"] == pytest.approx(o[0], abs=1e-12)
        assert part["p_greater_holm"] == pytest.approx(g, abs=0.01)
        assert part["p_less_holm"] == pytest.approx(l, abs=0.01)
        assert part["verdict"] == ("holds" if g <= 0.025 else "fails" if l <= 0.025 else "undecided")
    again = decide({"sources": doc["sources"], **values}, PROTOCOL2.spec)
    assert [p["verdict"] for p in again["comparisons"]] == [p["verdict"] for p in doc["comparisons"]]
    assert again["sentences"] == doc["sentences"]
