"""Protocol 3 (docs/protocol.md, addendum 3): the order of the rule's branches by hand, the
stored verdicts under both orders, the power calculation's determinism, fresh seeds, and
claims.json at quick scale with protocols 1 and 2 left exactly as they were."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sandbox.studies import protocols
from sandbox.studies.protocol3 import (CLAIM3_SEED0, PROTOCOL3_SCALES, plan_protocol3, power,
                               run_protocol3, verdicts_in_both_orders)
from sandbox.studies.slider_grid_maker import GRID_SCALES
from sandbox.studies.transfer.study import SCALES as TRANSFER_SCALES
from sandbox.studies.transfer.tasks import REACH_SEEDS
from sandbox.verdicts import branch_verdicts, greater_family

CLAIMS = Path(__file__).resolve().parent.parent / "figures" / "claims.json"


def family(p_greater_holm, p_less_holm, equiv, margin=0.03):
    """A stored "greater_family" description and verdict with the parts given by hand."""
    parts = [{"p_greater_holm": g, "p_less_holm": l, "equiv_ci_low": lo, "equiv_ci_high": hi}
             for g, l, (lo, hi) in zip(p_greater_holm, p_less_holm, equiv)]
    return {"kind": "greater_family", "arguments": {"margin": margin}}, {"verdict": "?", "parts": parts}


def test_a_lead_shown_inside_the_margin_meets_both_branches_and_the_order_decides():
    # both Holm p <= 0.05 (holds), and the first 90 % CI [0.001, 0.019] is inside +-0.03 (fails)
    d, v = family([0.033, 0.001], [1.0, 1.0], [(0.001, 0.019), (0.05, 0.09)])
    assert branch_verdicts(d, v) == {"holds_first": "holds", "fails_first": "fails", "both_met": True}
    # the same interval, but the lead not shown (p 0.08): fails under either order
    d, v = family([0.08, 0.001], [1.0, 1.0], [(-0.002, 0.019), (0.05, 0.09)])
    assert branch_verdicts(d, v) == {"holds_first": "fails", "fails_first": "fails", "both_met": False}
    # no interval inside the margin: holds under either order
    d, v = family([0.033, 0.001], [1.0, 1.0], [(0.001, 0.031), (0.05, 0.09)])
    assert branch_verdicts(d, v) == {"holds_first": "holds", "fails_first": "holds", "both_met": False}
    # no margin (the sensitivity families): the equivalence branch is off
    d, v = family([0.033], [1.0], [(0.001, 0.019)], margin=None)
    assert branch_verdicts(d, v)["fails_first"] == "holds"
    # neither branch: undecided
    d, v = family([0.2], [0.6], [(-0.04, 0.05)])
    assert branch_verdicts(d, v) == {"holds_first": "undecided", "fails_first": "undecided",
                                     "both_met": False}


def test_a_combination_takes_its_sub_claims_in_the_same_order():
    a_d, a_v = family([0.01], [1.0], [(0.011, 0.026)])  # C6a: both met
    b = ({"kind": "equivalent", "arguments": {}}, {"verdict": "undecided", "parts": []})  # C6b
    d = {"kind": "combine", "arguments": {"verdicts": [a_d, b[0]]}}
    v = {"verdict": "undecided", "parts": [a_v, b[1]]}
    assert branch_verdicts(d, v) == {"holds_first": "undecided", "fails_first": "fails", "both_met": True}


def test_the_branches_agree_with_the_rule_itself_on_real_data():
    rng = np.random.default_rng(3)
    x, y = 0.1 + 0.02 * rng.standard_normal(100), 0.09 + 0.02 * rng.standard_normal(100)
    v = greater_family("C", [("x - y", x, y, False)], margin=0.03, statistic="s").to_dict()
    d = {"kind": "greater_family", "arguments": {"margin": 0.03}}
    assert branch_verdicts(d, v)["holds_first"] == v["verdict"] == "holds"
    assert branch_verdicts(d, v)["fails_first"] == "fails"  # the 90 % CI is inside +-0.03


@pytest.fixture(scope="module")
def stored():
    return json.loads(CLAIMS.read_text())


def test_reported_verdicts_of_protocols_1_and_2_are_the_holds_first_reading(stored):
    for claims in (stored["claims"], stored["protocol_2"]["claims"]):
        for cid, both in verdicts_in_both_orders(claims).items():
            assert both["holds_first"] == claims["verdicts"][cid]["verdict"]["verdict"], cid


def test_only_protocol_2s_c1_and_c6_depend_on_the_order(stored):
    first = verdicts_in_both_orders(stored["claims"])
    second = verdicts_in_both_orders(stored["protocol_2"]["claims"])
    assert not any(v["both_met"] for v in first.values())
    assert {c for c, v in second.items() if v["both_met"]} == {"C1", "C6"}
    assert (second["C1"]["holds_first"], second["C1"]["fails_first"]) == ("holds", "fails")
    assert (second["C6"]["holds_first"], second["C6"]["fails_first"]) == ("undecided", "fails")


def test_the_power_calculation_is_deterministic_and_fails_first_never_holds_c1(stored):
    c1 = stored["protocol_2"]["claims"]["verdicts"]["C1"]["description"]
    one = power(c1, 40, simulations=6, n_boot=300)
    assert one == power(c1, 40, simulations=6, n_boot=300)
    assert one["holds_fails_first"] == 0.0 and one["both_met"] == one["holds_holds_first"]


def test_protocol_3_seeds_are_fresh():
    scale = PROTOCOL3_SCALES["medium"]
    seeds = set(range(CLAIM3_SEED0, CLAIM3_SEED0 + scale.claim_trials))
    assert len(seeds) == 100 and scale.claim_resets == 50
    used = set(range(10)) | set(REACH_SEEDS) | set(GRID_SCALES["paper"].seeds)
    for seed0, n in ((protocols.CALIBRATION_SEED0, 10), (protocols.SELECTION_SEED0, 10),
                     (protocols.CLAIM_SEED0, 30), (protocols.SELECTION2_SEED0, 10),
                     (protocols.CLAIM2_SEED0, 30)):
        used |= set(range(seed0, seed0 + n))
    used |= set(TRANSFER_SCALES["paper"].source_seeds)
    assert not seeds & used


def test_quick_run_adds_protocol_3_and_leaves_protocols_1_and_2_as_they_were(tmp_path, stored):
    (tmp_path / "claims.json").write_text(CLAIMS.read_text())
    doc = run_protocol3(plan_protocol3("quick", tmp_path, tmp_path / "store", workers=1))
    written = json.loads((tmp_path / "claims.json").read_text())
    assert written == doc
    assert {k: v for k, v in written.items() if k != "protocol_3"} == {
        k: v for k, v in stored.items() if k not in ("protocol_3",)}
    p3 = written["protocol_3"]
    assert p3["order"] == "holds_first" and p3["claims"]["seeds"] == [9000, 9001, 9002]
    assert set(p3["orders"]) == {"protocol_1", "protocol_2", "protocol_3"}
    for cid, both in p3["orders"]["protocol_3"].items():
        assert both["holds_first"] == p3["claims"]["verdicts"][cid]["verdict"]["verdict"]


def test_protocol_3_needs_protocol_2_in_its_folder(tmp_path):
    (tmp_path / "claims.json").write_text(json.dumps({"claims": {}}))
    with pytest.raises(ValueError, match="no claims.json with protocol 2"):
        plan_protocol3("quick", tmp_path, tmp_path / "store")
    with pytest.raises(ValueError, match="--scale"):
        plan_protocol3("paper", tmp_path, tmp_path / "store")


def test_until_is_refused_with_protocol_3_in_one_line(capsys):
    from sandbox.cli import main
    assert main(["claims", "--protocol", "3", "--scale", "quick", "--until", "select"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "sandbox claims: error: --until would do nothing with --protocol 3 (one stage): leave it out"
