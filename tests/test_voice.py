"""The one voice (sandbox/voice.py): registered verdicts read from the committed claims.json
with reasons that quote the stored interval and the branch of the rule, checked by hand
against the stored numbers; descriptions that state a difference only when the 95 %
bootstrap interval excludes 0."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from sandbox import voice
from sandbox.voice import NO_DIFFERENCE, say

CLAIMS = json.loads((Path(__file__).resolve().parent.parent / "figures" / "claims.json").read_text())


def parts(protocol, cid):
    stage = CLAIMS["claims"] if protocol == 1 else CLAIMS["protocol_2"]["claims"]
    return stage["verdicts"][cid]["verdict"]


def test_c1_of_protocol_1_fails_through_the_equivalence_rule_with_0_inside_its_interval():
    v = parts(1, "C1")
    assert v["ci_low"] < 0 < v["ci_high"]  # [-0.019, 0.003]: not behind
    said = say(claims=CLAIMS, claim="C1", protocol=1)
    assert said.verdict == "fails" and said.registered
    level = [p["label"] for p in v["parts"] if -0.03 < p["equiv_ci_low"] and p["equiv_ci_high"] < 0.03]
    assert level == [f"A - A' at {t}e3 s" for t in (10, 20, 30, 40)]  # by hand from the parts
    assert said.text.startswith("fails: A is not ahead of A′; their difference stays within ±0.03 "
                                "with 90 % confidence at 10, 20, 30 and 40 × 10³ s")
    assert "(the equivalence rule)" in said.text
    first = v["parts"][0]
    assert f"[{voice.num(first['equiv_ci_low'])}, {voice.num(first['equiv_ci_high'])}]" in said.text
    assert said.text.count(";") == 1  # one sentence


def test_c1_of_protocol_2_holds_and_names_its_smallest_lead():
    said = say(claims=CLAIMS, claim="C1", protocol=2)
    assert said.verdict == "holds" and said.source.startswith("protocol 2, 30 trials")
    weakest = parts(2, "C1")["parts"][0]
    assert weakest["label"] == "A - A' at 10e3 s" and weakest["p_greater_holm"] == pytest.approx(0.0331, abs=1e-4)
    assert "the smallest is A − A′ at 10 × 10³ s = +0.010, 90 % interval [+0.001, +0.019], one-sided p = 0.033" in said.text
    assert "all 10 comparisons lie above 0 (one-sided test at 5 %, Holm over 10)" in said.text


def test_the_other_registered_verdicts_by_hand():
    assert say(claims=CLAIMS, claim="C2", protocol=2).text.startswith("holds: the difference lies above 0")
    assert "A − Random = +0.165" in say(claims=CLAIMS, claim="C2", protocol=2).text
    c3 = say(claims=CLAIMS, claim="C3", protocol=2)
    assert c3.verdict == "undecided" and f"std A′ / std A = {math.exp(0.04540617703978489):.2f}" in c3.text
    c4 = say(claims=CLAIMS, claim="C4", protocol=2)
    assert c4.verdict == "fails" and "C4a fails: A's right peak κ is not above flat" in c4.text
    assert "C4b fails: Random's share of motion vectors within ±90° is 0.566, below the 0.9 asked" in c4.text
    c6 = say(claims=CLAIMS, claim="C6", protocol=2)
    assert c6.verdict == "undecided" and c6.text.startswith("undecided: C6a holds; C6b undecided: A at r_r = 0.1 − A at r_r = 0.3 = −0.065")
    assert say(claims=CLAIMS, claim="C6", protocol=1).verdict == "fails"


def test_every_stored_verdict_is_said_as_stored():
    for protocol in (1, 2):
        for cid in CLAIMS["claims_text"]:
            said = say(claims=CLAIMS, claim=cid, protocol=protocol)
            assert said.verdict == parts(protocol, cid)["verdict"]
            assert said.markdown().startswith(f"{cid} **{voice.label(said.verdict)}**: ")


def test_a_map_cell_says_it_keeps_no_interval():
    said = say(claims=CLAIMS, claim="C1", setting="original", column="after_plays")
    assert said.verdict == "fails" and "keeps no interval" in said.reason
    assert say(claims=CLAIMS, claim="C1", setting="nowhere", column="x").verdict == "not run"


def test_sensitivity_is_labelled_not_pre_registered():
    said = say(claims=CLAIMS, claim="C1", protocol=1, sensitivity=True)
    assert said.verdict == "undecided" and "not pre-registered" in said.source


def test_a_description_states_a_difference_only_outside_0():
    same = say(x=[1.0, 2.0, 3.0], y=[1.0, 2.0, 3.0], names=("A", "B"))
    assert same.verdict == NO_DIFFERENCE and "which includes 0" in same.text and not same.differs
    shifted = say(x=[1.5, 2.5, 3.5, 4.5], y=[1.0, 2.0, 3.0, 4.0], paired=True, names=("A", "B"))
    assert (shifted.low, shifted.high) == pytest.approx((0.5, 0.5))  # every paired difference is 0.5
    assert shifted.verdict == "A higher" and shifted.differs
    far = say(x=[10.0, 11.0, 12.0], y=[1.0, 2.0, 3.0], names=("A", "B"))
    assert far.verdict == "A higher" and far.effect == pytest.approx(9.0)
    below = say(x=[1.0, 2.0, 3.0], y=[10.0, 11.0, 12.0], names=("A", "B"))
    assert below.verdict == "A lower"
    one = say(x=[1.0], y=[5.0], names=("A", "B"))
    assert one.verdict == NO_DIFFERENCE and "no interval" in one.reason and not one.differs
    assert say(x=[1.0, float("nan")], y=[1.0, 2.0]).verdict == NO_DIFFERENCE


def test_a_description_is_the_same_twice():
    rng = np.random.default_rng(3)
    x, y = rng.normal(0.1, 1, 12), rng.normal(0, 1, 9)
    assert say(x=x, y=y) == say(x=x, y=y)


def test_stored_differences_and_means():
    assert say(diff=(0.08, 0.05, 0.10), names=("A", "Random")).verdict == "A higher"
    assert say(diff=(0.01, -0.02, 0.04), names=("A", "Random")).verdict == NO_DIFFERENCE
    assert say(means=((0.5, 0.45, 0.55), (0.4, 0.35, 0.44)), names=("p", "q")).verdict == "p higher"
    touching = say(means=((0.5, 0.44, 0.55), (0.4, 0.35, 0.45)), names=("p", "q"))
    assert touching.verdict == NO_DIFFERENCE and "the intervals overlap" in touching.text


@pytest.mark.parametrize("kwargs, message", [
    ({}, "say needs"), ({"claims": CLAIMS}, "claim must name"),
    ({"claims": CLAIMS, "claim": "C9"}, "claim must be one of"),
    ({"claims": CLAIMS, "claim": "C1", "protocol": 4}, "protocol must be 1, 2, 3 or None"),
    ({"claims": {"claims": {}}, "claim": "C1", "protocol": 3}, "holds no protocol 3 stage")])
def test_bad_input_is_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        say(**kwargs)


def test_the_readme_and_the_decisive_test_page_quote_the_one_voice():
    """What README.md and docs/decisive-test.md say about the verdicts is the one voice's
    output on the committed claims.json: a change of the data or the words shows here."""
    root = Path(__file__).resolve().parent.parent
    readme = (root / "README.md").read_text()
    latest = 3 if "protocol_3" in CLAIMS else 2  # the README's headline takes the latest protocol
    for cid in ("C1", "C4", "C6"):
        assert f"- **{cid}** {say(claims=CLAIMS, claim=cid, protocol=latest).text}." in readme
    page = (root / "docs" / "decisive-test.md").read_text()
    for protocol in (1, 2, 3) if "protocol_3" in CLAIMS else (1, 2):
        for cid in CLAIMS["claims_text"]:
            assert say(claims=CLAIMS, claim=cid, protocol=protocol).markdown(with_subject=False) in page


def test_a_verdict_that_meets_both_branches_says_so_and_names_the_other_order():
    """Protocol 2's C1 and C6 (C6a) meet "holds" and "fails" at once (docs/protocol.md,
    deviation 5): their sentence says which order the verdict took and what the other says."""
    c1 = say(claims=CLAIMS, claim="C1", protocol=2).text
    assert ('Both branches of the rule are met (the lead is shown, and an interval lies inside the '
            'margin): this verdict takes "holds" first') in c1
    assert c1.endswith('taken "fails" first it reads "fails"') and "never wrote down" in c1
    assert 'met by C6a (' in say(claims=CLAIMS, claim="C6", protocol=2).text
    for protocol in (1, 2):  # no other verdict depends on the order
        for cid in ("C2", "C3", "C4", "C5", "C7"):
            assert "Both branches" not in say(claims=CLAIMS, claim=cid, protocol=protocol).text
    assert "Both branches" not in say(claims=CLAIMS, claim="C1", protocol=1).text
