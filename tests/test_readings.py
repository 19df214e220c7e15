"""The discard readings, by hand: A's own rule (in algorithm.py) and the alternatives of
readings.py, the P(A) spans, and protocol 2's gate ("A keeps judging": a fragment that stops
paying off leaves U_I, docs/protocol.md addendum)."""

import numpy as np
import pytest

from sandbox.algorithm import Explorer
from sandbox.params import ExplorerParams
from sandbox.readings import (COEFFICIENTS, DISCARD_READINGS, DISCARDS, OWN_COEFFICIENTS,
                               OWN_DISCARD, OWN_TIME_BASE, SPANS, TIME_AXES, TIME_BASES, Own, Rate)

RATE_READINGS = ("base_rate", "lifetime_rate", "window_rate", "noise_rate")


class Seen:
    """A Judgement with the numbers given (readings.Judgement)."""

    def __init__(self, w_i, u_i, p_a, judged=1):
        self.w_i, self.u_i, self.judged, self._p_a = w_i, u_i, judged, p_a

    def p_a(self, span):
        return self._p_a[span]


@pytest.mark.parametrize("span", SPANS)
def test_a_rate_reading_drops_below_p_a_once_the_evidence_reaches_k(span):
    rates = {s: 0.9 for s in SPANS} | {span: 0.1}  # only its own span counts
    rule = Rate(span)
    assert rule.drops(Seen(0.05, 30, rates), threshold=0, grace_plays=3, k=3)        # 30 * 0.1 = 3 >= 3
    assert not rule.drops(Seen(0.05, 29, rates), threshold=0, grace_plays=3, k=3)    # 2.9 < 3: too early
    assert not rule.drops(Seen(0.10, 100, rates), threshold=0, grace_plays=3, k=3)   # w_i = P(A): kept
    assert not rule.drops(Seen(0.0, 10**6, {s: 0.0 for s in SPANS}), threshold=0, grace_plays=3, k=3)


def test_the_readings_table_names_each_span_once():
    """The alternatives' spans; A's own (lifetime) is named by an entry that holds no rule."""
    alternatives = [name for name in RATE_READINGS if name != OWN_DISCARD]
    assert {name: DISCARDS[name].span for name in alternatives} == {
        "base_rate": "trial", "window_rate": "window", "noise_rate": "noise"}
    assert isinstance(DISCARDS["lifetime_rate"], Own) and DISCARD_READINGS == tuple(DISCARDS)
    with pytest.raises(NotImplementedError, match="algorithm.Explorer._judge"):
        DISCARDS[OWN_DISCARD].drops(Seen(0.0, 10, {"lifetime": 0.5}), 0.0, 3, 3.0)
    assert DISCARDS["never"].when == "never" and DISCARDS["literal"].when == "play"
    assert DISCARDS["birth_credit"].birth_credit


def test_a_s_own_readings_are_the_defaults_and_the_menus_hold_them_once():
    p = ExplorerParams()
    assert (p.discard, p.time_base, p.coefficients) == (OWN_DISCARD, OWN_TIME_BASE, OWN_COEFFICIENTS)
    assert TIME_BASES == ("periods", "seconds", "steps") and COEFFICIENTS == ("symmetric", "positive")
    assert OWN_TIME_BASE not in TIME_AXES                     # written in f_rnd, not here


@pytest.mark.parametrize("k", [0.3, 3.0])
def test_a_s_rule_in_place_is_the_rate_rule_over_the_lifetime_bit_for_bit(k):
    """_judge's in-place rule decides as Rate("lifetime") would, on every judged play."""
    own, _ = run_scripted("lifetime_rate", pays_for=20, k=k)
    ex = scripted("lifetime_rate", r_r=0.5, base_rate_k=k)
    as_rate, _ = run_scripted(None, pays_for=20, k=k, explorer=Explorer(
        ex.params, n_sensors=1, n_values=2000, rng=np.random.default_rng(0),
        max_episode_steps=10_000, discard=Rate("lifetime")))
    assert len(own.discarded) > 10
    assert [(f.id, f.discarded_step, f.judged) for f in own.all_fragments] == \
        [(f.id, f.discarded_step, f.judged) for f in as_rate.all_fragments]


def scripted(discard, r_r=0.0, **kw):
    """One sensor with 2000 values; l_u = 2; random pieces of 3 steps."""
    params = ExplorerParams(l_u=2, r_r=r_r, l_min=3, l_max=3, n_k=0, discard=discard, **kw)
    return Explorer(params, n_sensors=1, n_values=2000, rng=np.random.default_rng(0),
                    max_episode_steps=10_000)


def observe(ex, values):
    piece = ex.next_piece()
    ex.observe(np.array(values, dtype=np.int64).reshape(-1, 1))
    return piece


def test_p_a_over_each_span_by_hand():
    """Steps 0..2 (f_rnd) find value 2 at step 1: window 0..1, I_0 born after step 2 with
    counters (T, W, T_rnd, W_rnd) = (3, 2, 3, 2). I_0's play (steps 3..4) finds 3 at step 3:
    window 2..3 adds step 2 (f_rnd) and step 3 (I_0): (5, 4, 3, 3)."""
    ex = scripted("lifetime_rate", rate_window=1)
    ex.start_episode(np.array([1]))
    assert observe(ex, [1, 2, 2]).source == -1
    i0 = ex.fragments[0]
    assert i0.mark == (3, 2, 3, 2)
    assert observe(ex, [3, 3]).source == 0
    assert ex.p_a("trial") == pytest.approx(4 / 5)
    assert ex.p_a("lifetime", i0) == pytest.approx((4 - 2) / (5 - 3))
    assert ex.p_a("noise", i0) == 0.0          # no f_rnd step since I_0's birth
    assert ex.p_a("window") == pytest.approx(4 / 5)
    ex.start_episode(np.array([1]))            # rate_window = 1: the new episode alone
    assert ex.p_a("window") == 0.0
    observe(ex, [1, 1])
    assert ex.p_a("window") == 0.0 and ex.p_a("trial") == pytest.approx(4 / 7)


def run_scripted(discard, pays_for, steps=6000, k=0.3, explorer=None):
    """r_r = 0.5, k = 0.3. Every third f_rnd piece finds a new value at its last step (so
    U_I stays small); I_0 finds one at its last step on its first ``pays_for`` plays, then
    never; every other fragment never does. Returns the explorer and I_0's plays."""
    ex = explorer or scripted(discard, r_r=0.5, base_rate_k=k)
    ex.start_episode(np.array([1]))
    fresh = iter(range(2, 2000))
    observe(ex, [1, 1, next(fresh)])           # I_0: the steps 1..2 before value 2
    plays = randoms = 0
    while ex.total_steps < steps:
        piece = ex.next_piece()
        randoms += piece.source == -1
        finds = (piece.source == -1 and randoms % 3 == 0) or (piece.source == 0 and plays < pays_for)
        values = [1] * (len(piece) - 1) + [next(fresh) if finds else 1]
        ex.observe(np.array(values, dtype=np.int64).reshape(-1, 1))
        plays += piece.source == 0
    return ex, plays


@pytest.mark.parametrize("discard", RATE_READINGS)
def test_a_fragment_that_stops_paying_off_leaves_u_i(discard):
    """Protocol 2's gate. I_0 finds something on each of its first 20 plays (w_0 = 1, above
    any rate), then nothing: w_0 falls, and once below P(A) it leaves U_I."""
    ex, plays = run_scripted(discard, pays_for=20)
    i0 = ex.all_fragments[0]
    assert plays > 20 and i0.v == 2 * 20 and i0.discarded_step > 0
    # it left only after it stopped paying: more steps than its 20 credited plays' 40
    assert i0.u > 40 and i0.w_i < 1.0


@pytest.mark.parametrize("discard", RATE_READINGS)
def test_a_fragment_that_keeps_paying_off_stays(discard):
    """The same run with I_0 paying on every play: w_0 = 1 and it stays to the end, while
    the fragments that never pay leave."""
    ex, plays = run_scripted(discard, pays_for=10**9)
    i0 = ex.all_fragments[0]
    assert plays > 100 and i0.w_i == 1.0 and i0.discarded_step == -1 and i0 in ex.fragments
    assert len(ex.discarded) > 100
    assert all(f.v == 0 for f in ex.discarded)


def test_rate_window_is_bounded():
    with pytest.raises(ValueError, match=r"rate_window must be an integer in \[1, 10,000\], got 0"):
        ExplorerParams(rate_window=0)


def test_a_reading_object_in_place_of_its_name_gives_the_same_trial_bit_for_bit():
    """run_trial(discard=...) (a student's own rule, notebook 03) with A's own reading object
    is the named reading's trial exactly; a non-reading is refused by name."""
    from sandbox.experiment import run_trial
    from sandbox.params import preset
    from sandbox.readings import DISCARDS
    config = preset("A")
    named = run_trial(config, 3, resets=2, steps_per_reset=3_000)
    given = run_trial(config, 3, resets=2, steps_per_reset=3_000,
                      discard=DISCARDS[config.discard])
    assert np.array_equal(named.cover_rate_curve()[1], given.cover_rate_curve()[1])
    assert np.array_equal(named.poses, given.poses) and len(named.fragments) == len(given.fragments)
    never = run_trial(config, 3, resets=2, steps_per_reset=3_000, discard=DISCARDS["never"])
    assert never.n_discarded == 0
    assert isinstance(DISCARDS[config.discard], Own)           # A's own, named by its entry
    with pytest.raises(TypeError, match="discard must be a readings.Discard"):
        run_trial(config, 3, resets=1, steps_per_reset=100, discard="lifetime_rate")
