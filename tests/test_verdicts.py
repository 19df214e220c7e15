"""verdicts.py: the pre-registered decision rules on synthetic data with known answers."""

import json
import math

import numpy as np
import pytest

from sandbox import bootstrap as bs
from sandbox import verdicts as vd

SPEC = vd.TestSpec(n_boot=2000)  # B = 2000 keeps the file fast
A = SPEC.alpha


def normal(seed, mean, sd, shape):
    return np.random.default_rng(seed).normal(mean, sd, shape)


def made(verdict, claim="C"):
    """A hand-made Verdict in a given state (for combine)."""
    return vd.Verdict(claim, verdict, "s", "t", "r", 1.0, 0.5, 1.5, 0.95, (30, 30))


# --------------------------------------------------------------------------- primitives

def test_holm_hand_computed_and_in_input_order():
    # sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 = 0.02, 0.03, 0.06, 0.04; running max
    # 0.02, 0.03, 0.06, 0.06; back in input order:
    np.testing.assert_allclose(bs.holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02],
                               rtol=1e-12)
    np.testing.assert_allclose(bs.holm([0.2, 0.9, 0.6]), [0.6, 1.0, 1.0])  # capped at 1
    assert bs.holm([0.037]).tolist() == [0.037]


def test_pvalues_on_hand_made_replicates():
    # d = 1, d* = [0, 1, 2, 3]: d* - d = [-1, 0, 1, 2]; two are >= 1, three are <= 1
    p_greater, p_less = bs.bootstrap_pvalues(1.0, [0.0, 1.0, 2.0, 3.0])
    assert p_greater == pytest.approx(3 / 5) and p_less == pytest.approx(4 / 5)
    # d = -1, d* = [-2, -1, 0]: d* - d = [-1, 0, 1]; all three >= -1, one <= -1
    p_greater, p_less = bs.bootstrap_pvalues(-1.0, [-2.0, -1.0, 0.0])
    assert p_greater == pytest.approx(4 / 4) and p_less == pytest.approx(2 / 4)
    # column-wise for (B, K) replicates
    p_greater, p_less = bs.bootstrap_pvalues([1.0, -1.0], [[0.0, -2.0], [1.0, -1.0],
                                                           [2.0, 0.0], [3.0, 5.0]])
    np.testing.assert_allclose(p_greater, [3 / 5, 5 / 5])
    np.testing.assert_allclose(p_less, [4 / 5, 2 / 5])


def test_percentile_ci_is_the_linear_quantile_interval():
    low, high = bs.percentile_ci(np.arange(101.0), 0.9)
    assert (low, high) == pytest.approx((5.0, 95.0))
    low, high = bs.percentile_ci(np.arange(11.0), 0.95)
    assert (low, high) == pytest.approx((0.25, 9.75))


def test_bootstrap_diff_shapes_and_pairing():
    rng = np.random.default_rng(0)
    x = normal(1, 0.0, 1.0, 20)
    # paired with y = x - 0.25: every resample has the same difference of means
    paired = bs.bootstrap_diff(x, x - 0.25, paired=True, n_boot=500, rng=rng)
    assert paired.shape == (500,)
    np.testing.assert_allclose(paired, 0.25, atol=1e-12)
    unpaired = bs.bootstrap_diff(x, x - 0.25, paired=False, n_boot=500, rng=rng)
    assert unpaired.std() > 0.1  # independent resamples do not cancel
    two_d = bs.bootstrap_diff(normal(2, 0, 1, (20, 3)), normal(3, 0, 1, (15, 3)), paired=False,
                              n_boot=400, rng=rng)
    assert two_d.shape == (400, 3)
    medians = bs.bootstrap_diff(x, x, np.median, paired=True, n_boot=100, rng=rng)
    np.testing.assert_array_equal(medians, 0.0)


def test_bootstrap_diff_unpaired_has_the_right_spread():
    """sd of the bootstrap mean difference ~ sqrt(s_x^2 / n_x + s_y^2 / n_y)."""
    x, y = normal(4, 0, 1.0, 40), normal(5, 0, 2.0, 60)
    reps = bs.bootstrap_diff(x, y, paired=False, n_boot=4000, rng=np.random.default_rng(1))
    expected = math.sqrt(x.var() / 40 + y.var() / 60)
    assert reps.std() == pytest.approx(expected, rel=0.06)
    assert reps.mean() == pytest.approx(x.mean() - y.mean(), abs=0.05)


# --------------------------------------------------------------------------- greater

def test_planted_difference_is_found_and_reversed_fails():
    x, y = normal(11, 0.5, 0.1, 30), normal(12, 0.3, 0.1, 30)
    v = vd.greater("C1", x, y, margin=0.03, statistic="mean r_s", spec=SPEC)
    assert v.verdict == "holds"
    assert v.effect == pytest.approx(x.mean() - y.mean())
    assert v.ci_low < v.effect < v.ci_high and v.ci_low > 0.1 and v.level == 0.95
    assert v.n == (30, 30) and len(v.parts) == 1
    assert v.parts[0]["p_greater"] == pytest.approx(1 / (SPEC.n_boot + 1))
    reverse = vd.greater("C1", y, x, margin=0.03, statistic="mean r_s", spec=SPEC)
    assert reverse.verdict == "fails"
    assert reverse.parts[0]["p_less_holm"] <= A


def test_no_difference_small_noisy_samples_is_undecided():
    x, y = normal(2, 0, 1, (2, 8))  # seed chosen so that the sample is unremarkable
    v = vd.greater("C", x, y, margin=0.03, statistic="s", spec=SPEC)
    part = v.parts[0]
    assert v.verdict == "undecided"
    assert part["p_greater"] > A and part["p_less"] > A
    assert part["equiv_ci_high"] - part["equiv_ci_low"] > 0.06  # far too wide to be equivalent


def test_tiny_but_precise_difference_holds_not_equivalent():
    """Both a 'holds' and the equivalence 'fails' condition are met: holds wins."""
    x, y = normal(6, 0.31, 0.001, 30), normal(7, 0.30, 0.001, 30)
    v = vd.greater("C", x, y, margin=0.03, statistic="s", spec=SPEC)
    part = v.parts[0]
    assert -0.03 < part["equiv_ci_low"] and part["equiv_ci_high"] < 0.03
    assert v.verdict == "holds"


def test_paired_detects_what_unpaired_cannot():
    """Large between-trial spread shared by x and y: only pairing sees the +0.05 shift."""
    base = normal(8, 0, 1, 20)
    x, y = base + 0.05 + normal(9, 0, 0.01, 20), base
    assert vd.greater("C", x, y, margin=None, statistic="s", spec=SPEC,
                      paired=True).verdict == "holds"
    assert vd.greater("C", x, y, margin=None, statistic="s", spec=SPEC).verdict == "undecided"


# --------------------------------------------------------------------------- families

def throughout_data(shift_last):
    y = normal(21, 0.3, 0.1, (30, 5))
    x = normal(22, 0.3, 0.1, (30, 5)) + np.array([0.2, 0.2, 0.2, 0.2, shift_last])
    return x, y


def test_greater_throughout_needs_every_checkpoint():
    labels = [f"{t}e3 s" for t in (10, 20, 30, 40, 50)]
    x, y = throughout_data(shift_last=0.0)
    v = vd.greater_throughout("C2", x, y, margin=None, statistic="r_s", spec=SPEC,
                              labels=labels)
    assert v.verdict != "holds"
    assert [p["p_greater_holm"] <= A for p in v.parts] == [True] * 4 + [False]
    assert v.parts[4]["label"] == "50e3 s"
    assert v.effect == v.parts[4]["effect"]  # the weakest comparison is reported
    # with a margin, the last checkpoint's 90 % CI inside +-0.1 shows equivalence: fails
    with_margin = vd.greater_throughout("C2", x, y, margin=0.1, statistic="r_s", spec=SPEC)
    assert with_margin.verdict == "fails"
    x, y = throughout_data(shift_last=0.2)
    v = vd.greater_throughout("C2", x, y, margin=0.1, statistic="r_s", spec=SPEC)
    assert v.verdict == "holds" and "all 5 Holm-adjusted" in v.rule and "Holm over 5" in v.test
    assert len(v.parts) == 5 and v.parts[0]["label"] == "column 0"


def test_greater_family_holm_over_all_pairs():
    x, y = throughout_data(shift_last=0.2)
    pairs = [(f"A>A' {k}", x[:, k], y[:, k], False) for k in range(5)]
    pairs += [(f"A'>R {k}", y[:, k], y[:, k] - 0.1, True) for k in range(5)]
    v = vd.greater_family("C3", pairs, margin=0.03, statistic="r_s", spec=SPEC)
    assert v.verdict == "holds" and len(v.parts) == 10
    assert "Holm over 10 comparisons" in v.test and "paired where stated" in v.test
    assert "all 10 Holm-adjusted" in v.rule and "+-0.03" in v.rule
    raw = [p["p_greater"] for p in v.parts]
    np.testing.assert_allclose([p["p_greater_holm"] for p in v.parts], bs.holm(raw))
    # one pair going the other way makes the claim fail
    flipped = pairs[:9] + [("A'>R 4", y[:, 4] - 0.1, y[:, 4], True)]
    assert vd.greater_family("C3", flipped, margin=None, statistic="r_s",
                             spec=SPEC).verdict == "fails"


def test_sd_greater():
    wide, narrow = normal(31, 0.5, 0.15, 30), normal(32, 0.5, 0.02, 30)
    v = vd.sd_greater("C4", [("sd", wide, narrow)], margin=math.log(1.25), statistic="sd",
                      spec=SPEC)
    assert v.verdict == "holds"
    assert v.effect == pytest.approx(math.log(wide.std(ddof=1) / narrow.std(ddof=1)))
    assert "sd ratio within 1/1.25 .. 1.25" in v.rule
    # unequal group sizes: the ddof = 1 factors no longer cancel
    small = vd.sd_greater("C4", [("sd", wide[:10], narrow)], margin=None, statistic="sd",
                          spec=SPEC)
    assert small.effect == pytest.approx(math.log(wide[:10].std(ddof=1) / narrow.std(ddof=1)),
                                         rel=1e-9)
    reverse = vd.sd_greater("C4", [("sd", narrow, wide)], margin=math.log(1.25),
                            statistic="sd", spec=SPEC)
    assert reverse.verdict == "fails"


# --------------------------------------------------------------------------- equivalent, at_least

def test_equivalent_inside_and_outside_the_margin():
    x, y = normal(41, 0.3, 0.01, 30), normal(42, 0.3, 0.01, 30)
    v = vd.equivalent("C5", x, y, margin=0.03, statistic="r_s", spec=SPEC)
    assert v.verdict == "holds" and v.level == pytest.approx(0.9)
    assert -0.03 < v.ci_low < v.ci_high < 0.03
    assert "90 % CI" in v.rule and "95 % CI" in v.rule
    shifted = vd.equivalent("C5", x + 0.1, y, margin=0.03, statistic="r_s", spec=SPEC)
    assert shifted.verdict == "fails" and shifted.parts[0]["outer_ci_low"] > 0.03
    # a noisy difference near the margin is neither
    noisy = vd.equivalent("C5", normal(43, 0.03, 0.05, 10), normal(44, 0.0, 0.05, 10),
                          margin=0.03, statistic="r_s", spec=SPEC)
    assert noisy.verdict == "undecided"


def test_at_least():
    high = normal(51, 0.95, 0.01, 30)
    v = vd.at_least("C6", high, 0.9, statistic="share", spec=SPEC)
    assert v.verdict == "holds" and v.ci_low >= 0.9 and v.n == (30,)
    assert v.effect == pytest.approx(high.mean())
    low = normal(52, 0.6, 0.01, 30)
    assert vd.at_least("C6", low, 0.9, statistic="share", spec=SPEC).verdict == "fails"
    near = normal(53, 0.9, 0.05, 10)
    assert vd.at_least("C6", near, 0.9, statistic="share", spec=SPEC).verdict == "undecided"


# --------------------------------------------------------------------------- combine

def test_combine():
    states = lambda *s: vd.combine("C7", "both", [made(v, f"C7{i}") for i, v in enumerate(s)])
    assert states("holds", "holds").verdict == "holds"
    assert states("holds", "undecided").verdict == "undecided"
    assert states("holds", "fails").verdict == "fails"
    assert states("undecided", "fails").verdict == "fails"
    v = states("holds", "fails")
    assert v.parts == (made("holds", "C70").to_dict(), made("fails", "C71").to_dict())
    assert (v.effect, v.ci_low, v.ci_high, v.n) == (1.0, 0.5, 1.5, (30, 30))


# --------------------------------------------------------------------------- determinism, storage

def stored_cases():
    x, y = throughout_data(shift_last=0.0)
    wide, narrow = normal(31, 0.5, 0.15, 30), normal(32, 0.5, 0.02, 30)
    greater = {"claim": "C1", "x": x[:, 0], "y": y[:, 0], "margin": 0.03, "statistic": "r_s",
               "paired": False, "labels": None}
    return [
        ("greater", greater),
        ("greater_throughout", {"claim": "C2", "x": x, "y": y, "margin": None,
                                "statistic": "r_s", "labels": ["a", "b", "c", "d", "e"]}),
        ("greater_family", {"claim": "C3", "pairs": [("p0", x[:, 0], y[:, 0], False),
                                                     ("p1", x[:, 1], x[:, 1] - 0.01, True)],
                            "margin": 0.03, "statistic": "r_s"}),
        ("sd_greater", {"claim": "C4", "pairs": [("sd", wide, narrow)],
                        "margin": math.log(1.25), "statistic": "sd"}),
        ("equivalent", {"claim": "C5", "x": x[:, 4], "y": y[:, 4], "margin": 0.1,
                        "statistic": "r_s", "paired": False}),
        ("at_least", {"claim": "C6", "x": wide, "threshold": 0.4, "statistic": "share"}),
    ]


@pytest.mark.parametrize("kind, arguments", stored_cases(), ids=lambda c: str(c)[:20])
def test_deterministic_json_round_trip_and_re_evaluation(kind, arguments):
    direct = vd.KINDS[kind](**arguments, spec=SPEC)
    again = vd.KINDS[kind](**arguments, spec=SPEC)
    assert direct.to_dict() == again.to_dict()
    as_json = json.dumps(direct.to_dict(), allow_nan=False)
    assert vd.Verdict.from_dict(json.loads(as_json)).to_dict() == direct.to_dict()
    stored = json.loads(json.dumps(vd.describe(kind, arguments), allow_nan=False))
    assert vd.evaluate(stored["kind"], stored["arguments"], SPEC).to_dict() == direct.to_dict()
    # another seed gives other replicates (the seed is really used)
    other = vd.KINDS[kind](**arguments, spec=vd.TestSpec(n_boot=2000, seed=1))
    assert other.to_dict()["ci_low"] != direct.to_dict()["ci_low"]


def test_evaluate_combine_and_non_contiguous_input():
    x, y = throughout_data(shift_last=0.0)
    xf = np.asfortranarray(x)  # column views are strided: must not change a single bit
    first = vd.greater("C1", xf[:, 0], y[:, 0], margin=0.03, statistic="r_s", spec=SPEC)
    second = vd.at_least("C6", xf[:, 1], 0.4, statistic="share", spec=SPEC)
    direct = vd.combine("C8", "both", [first, second])
    stored = json.loads(json.dumps(vd.describe("combine", {
        "claim": "C8", "statistic": "both", "verdicts": [
            vd.describe("greater", {"claim": "C1", "x": x[:, 0], "y": y[:, 0], "margin": 0.03,
                                    "statistic": "r_s"}),
            vd.describe("at_least", {"claim": "C6", "x": x[:, 1], "threshold": 0.4,
                                     "statistic": "share"})]})))
    assert vd.evaluate("combine", stored["arguments"], SPEC).to_dict() == direct.to_dict()


def test_to_dict_nan_is_none_and_round_trips():
    v = vd.Verdict("C", "undecided", "s", "t", "r", math.nan, math.nan, 1.0, 0.95, (3, 4),
                   ({"label": "a", "effect": np.float64("nan"), "n": np.array([3, 4])},))
    d = v.to_dict()
    assert d["effect"] is None and d["ci_low"] is None and d["n"] == [3, 4]
    assert d["parts"] == [{"label": "a", "effect": None, "n": [3, 4]}]
    assert vd.Verdict.from_dict(json.loads(json.dumps(d))).to_dict() == d


# --------------------------------------------------------------------------- bad input

OK = normal(61, 0, 1, 10)


@pytest.mark.parametrize("call, message", [
    (lambda: vd.greater("C", [], OK, margin=None, statistic="s"), r"^x is empty"),
    (lambda: vd.greater("C", OK, [1.0, np.nan, 2.0], margin=None, statistic="s"),
     r"^y contains nan"),
    (lambda: vd.greater("C", [1.0], OK, margin=None, statistic="s"), r"^x needs at least 2"),
    (lambda: vd.greater("C", OK, OK[:5], margin=None, statistic="s", paired=True),
     r"^paired x and y .* 10 and 5"),
    (lambda: vd.greater("C", OK, OK, margin=-1.0, statistic="s"), r"^margin must be"),
    (lambda: vd.greater("C", OK, OK, margin=None, statistic="s", paired="yes"),
     r"^paired must be"),
    (lambda: vd.greater("", OK, OK, margin=None, statistic="s"), r"^claim must be"),
    (lambda: vd.greater_throughout("C", OK, OK, margin=None, statistic="s"),
     r"^x must be 2-D"),
    (lambda: vd.greater_throughout("C", np.ones((5, 3)), np.ones((5, 2)), margin=None,
                                   statistic="s"), r"^x and y must have the same number of"),
    (lambda: vd.greater_throughout("C", np.ones((5, 3)), np.ones((5, 3)), margin=None,
                                   statistic="s", labels=["a"]), r"^labels must be 3"),
    (lambda: vd.greater_family("C", [("a", OK, [np.inf, 1.0], False)], margin=None,
                               statistic="s"), r"^pairs\[0\] \(a\) y contains inf"),
    (lambda: vd.greater_family("C", [], margin=None, statistic="s"), r"^pairs must be"),
    (lambda: vd.greater_family("C", [("a", OK, OK)], margin=None, statistic="s"),
     r"^pairs\[0\] must be a tuple \(label, x, y, paired\)"),
    (lambda: vd.sd_greater("C", [("a", OK, np.ones(5))], margin=None, statistic="s"),
     r"^pairs\[0\] \(a\) y has zero standard deviation"),
    (lambda: vd.equivalent("C", OK, OK, margin=None, statistic="s"),
     r"^margin must be a number > 0"),
    (lambda: vd.at_least("C", OK, math.nan, statistic="s"), r"^threshold must be"),
    (lambda: vd.combine("C", "s", []), r"^verdicts must be"),
    (lambda: bs.holm([0.5, 1.5]), r"^pvalues must lie in"),
    (lambda: bs.holm([]), r"^pvalues must be a non-empty"),
    (lambda: bs.percentile_ci(OK, 1.0), r"^level must be in"),
    (lambda: vd.evaluate("bigger", {}), r"^kind must be one of"),
    (lambda: vd.evaluate("at_least", {"claim": "C", "x": OK}), r"^arguments of 'at_least'"),
    (lambda: vd.TestSpec(alpha=0.5), r"^alpha must be a number in \(0, 0.5\)"),
    (lambda: vd.TestSpec(n_boot=99), r"^n_boot must be an integer >= 100"),
    (lambda: vd.TestSpec(n_boot=1000.0), r"^n_boot must be an integer >= 100"),
    (lambda: vd.TestSpec(seed=-1), r"^seed must be an integer >= 0"),
    (lambda: vd.Verdict("C", "maybe", "s", "t", "r", 0, 0, 0, 0.95, (2,)), r"^verdict must be"),
])
def test_bad_input_names_the_argument(call, message):
    with pytest.raises(ValueError, match=message):
        call()
