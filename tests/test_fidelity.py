"""The pre-registered protocol's machinery (docs/protocol.md): the rules that freeze the world
and the discard reading, the heat-map contrast, and claims.json at quick scale."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from sandbox.studies import protocols
from sandbox.claims import contrast, evaluate_claims
from sandbox.studies.protocols import CRITERIA, choose_reading, choose_setting, plan_claims, run_claims
from sandbox.motion import MAG_BINS, THETA_BINS, share_within


def row(name, theta, wall, travel=4.0, disc=2.0):
    from sandbox.experiment import setting
    r = {"setting": name, **setting(name).choices(), "theta_share_within_90deg": theta,
         "share_episodes_box_near_wall": wall, "box_travel_m_per_episode": travel,
         "discoveries_per_episode": disc}
    r["R1"] = theta >= CRITERIA["R1_theta_share_min"]
    r["R2"] = wall >= CRITERIA["R2_near_wall_episodes_min"]
    r["R3"] = travel >= 3.0 and disc >= 1.5
    r["passes"] = r["R1"] and r["R2"] and r["R3"]
    return r


def test_choose_setting_prefers_fewest_changes_then_the_largest_share():
    rows = [row("original", 0.99, 0.9),  # the reference is never chosen
            row("seconds-positive-dc", 0.97, 0.9),  # 3 changes
            row("periods-positive-speed", 0.91, 0.6),  # 1 change
            row("periods-symmetric-dc", 0.93, 0.6)]  # 1 change, larger share
    choice = choose_setting(rows)
    assert choice == {"setting": "periods-symmetric-dc", "passes": True, "reason": choice["reason"]}


def test_choose_setting_without_a_pass_takes_the_closest_and_says_so():
    rows = [row("periods-positive-speed", 0.70, 0.6), row("steps-positive-dc", 0.95, 0.6, travel=1.0),
            row("seconds-positive-speed", 0.80, 0.2)]
    choice = choose_setting(rows)
    assert choice["setting"] == "periods-positive-speed" and not choice["passes"]
    assert "no candidate passes" in choice["reason"]
    rows = [row("steps-positive-dc", 0.95, 0.6, travel=1.0), row("seconds-positive-speed", 0.80, 0.2)]
    assert choose_setting(rows)["setting"] == "seconds-positive-speed"  # meets R3 only


def reading_row(name, mean, median):
    return {"reading": name, "final_cover_rate_mean": mean, "median_final_n_fragments": median}


def test_choose_reading_needs_a_kept_set_then_the_best_cover_rate_with_a_tie_margin():
    rows = [reading_row("after_plays", 0.30, 4), reading_row("after_window", 0.20, 9),
            reading_row("base_rate k=3", 0.25, 6), reading_row("base_rate k=10", 0.254, 12)]
    assert choose_reading(rows)["reading"] == "base_rate k=3"  # 0.254 is within 0.005
    rows[3]["final_cover_rate_mean"] = 0.26
    assert choose_reading(rows)["reading"] == "base_rate k=10"
    rows = [reading_row("after_plays", 0.3, 1), reading_row("after_window", 0.2, 3)]
    choice = choose_reading(rows)
    assert choice["reading"] == "after_window" and not choice["keeps_a_set"]


def heatmap(theta_deg_weights: dict) -> np.ndarray:
    counts = np.zeros((MAG_BINS, THETA_BINS))
    centres = np.degrees(-np.pi + (np.arange(THETA_BINS) + 0.5) * 2 * np.pi / THETA_BINS)
    for col, c in enumerate(centres):
        counts[5, col] = theta_deg_weights.get(round(c, 1), 10.0)
    return counts


def test_contrast_of_a_peak_and_of_a_flat_map():
    flat = heatmap({})
    assert contrast(flat, 0.0) == pytest.approx(0.0)
    peak = heatmap({87.5: 110.0, 92.5: 110.0})  # two of the six inner columns at 110
    inner, flank = (4 * 10 + 2 * 110) / 6 + 0.5, 10.5
    assert contrast(peak, np.pi / 2) == pytest.approx(math.log(inner / flank))
    # the backward centre wraps around +-pi: columns 177.5 and -177.5 are inside
    back = heatmap({177.5: 70.0, -177.5: 70.0})
    assert contrast(back, np.pi) == pytest.approx(math.log(((4 * 10 + 2 * 70) / 6 + 0.5) / 10.5))
    assert share_within(peak) == pytest.approx((35 * 10 + 110) / (70 * 10 + 2 * 110))  # 87.5 in, 92.5 out


def test_bad_arguments_name_the_parameter(tmp_path):
    with pytest.raises(ValueError, match="scale must be one of medium, quick"):
        plan_claims("paper", tmp_path, None)
    with pytest.raises(ValueError, match="until must be one of calibrate, select, claims, map"):
        plan_claims("quick", tmp_path, None, until="figures")
    with pytest.raises(ValueError, match=re.escape("workers must be an integer in [1, 256]")):
        plan_claims("quick", tmp_path, None, workers=0)


@pytest.fixture(scope="module")
def quick_claims(quick_reproduction):
    return quick_reproduction.out, quick_reproduction.claims


def test_quick_claims_write_every_stage_and_field(quick_claims):
    out, doc = quick_claims
    stored = json.loads((out / "claims.json").read_text())
    assert stored["stages_done"] == ["calibrate", "select", "claims", "map"]
    assert {r["setting"] for r in stored["calibration"]["rows"]} == {"original", *protocols.CANDIDATES}
    assert stored["setting"] == stored["calibration"]["choice"]["setting"]
    assert stored["reading"] == stored["selection"]["choice"]["reading"]
    assert {r["reading"] for r in stored["selection"]["rows"]} == set(protocols.READINGS)
    verdicts = stored["claims"]["verdicts"]
    assert sorted(verdicts) == [f"C{i}" for i in range(1, 8)]
    for item in verdicts.values():
        v = item["verdict"]
        assert v["verdict"] in ("holds", "fails", "undecided")
        assert {"statistic", "test", "rule", "effect", "ci_low", "ci_high", "n"} <= set(v)
        assert item["description"]["kind"] and item["text"]
    assert len(stored["claims"]["lock_in"]["A"]["top_lineage_share"]) == 3
    m = stored["map"]
    assert len(m["cells"]) == len(m["settings"]) * len(m["columns"])
    assert m["columns"][-1] == "A'" and m["settings"][0] == "original"
    for cell in m["cells"]:
        assert sorted(cell["verdicts"]) == sorted(verdicts)
    assert (out / "claims_map.png").stat().st_size > 10_000
    assert (out / "calibration_random.png").stat().st_size > 10_000


def test_every_stored_verdict_is_recomputed_from_its_per_trial_values(quick_claims):
    out, _ = quick_claims
    stored = json.loads((out / "claims.json").read_text())
    descriptions = {cid: item["description"] for cid, item in stored["claims"]["verdicts"].items()}
    again = evaluate_claims(descriptions)
    for cid, item in stored["claims"]["verdicts"].items():
        assert again[cid].to_dict() == item["verdict"], cid


def test_a_rerun_recomputes_nothing_and_gives_the_same_verdicts(quick_claims):
    out, doc = quick_claims
    before = {p.name: p.stat().st_mtime_ns for p in (out / "store" / "trials").iterdir()}
    again = run_claims(plan_claims("quick", out, None, workers=1))
    after = {p.name: p.stat().st_mtime_ns for p in (out / "store" / "trials").iterdir()}
    assert before == after
    assert again["claims"]["verdicts"] == doc["claims"]["verdicts"]
    assert again["map"]["cells"] == doc["map"]["cells"]


def test_the_table_of_stages_and_the_one_selection():
    """Both protocols' stages come from one table, in the registered order; one selection_jobs
    serves both, each with its own readings (in order: the tie-break) and seeds."""
    assert protocols.stage_names(1) == ("calibrate", "select", "claims", "map")
    assert protocols.stage_names(2) == ("select", "claims", "map")
    assert [s.key for s in protocols.STAGE_TABLE if s.protocol == 1] == [
        "calibration", "selection", "claims", "map"]
    for protocol, readings, seed0 in ((1, protocols.READINGS, 2000), (2, protocols.READINGS_2, 5000)):
        scale = protocols.SCALES[protocol]["quick"]
        jobs = protocols.selection_jobs(scale, "seconds-symmetric-speed", protocol)
        assert list(jobs) == list(readings)
        for reading, js in jobs.items():
            assert [j.seed for j in js] == list(range(seed0, seed0 + scale.selection_trials))
            assert {j.resets for j in js} == {scale.selection_resets}
            assert all(j.config.explorer.discard == readings[reading]["discard"] for j in js)
