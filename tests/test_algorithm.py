"""Tests of sandbox/algorithm.py against hand-computed expectations (paper section 2, eqs 1-19).

Most Explorer tests use one sensor with values 1..5 and script the sensor values directly, so
every discovery, extraction and credit below can be worked out on paper. Steps are counted
from 0 within an episode; "steps 3..4" are inclusive.
"""

import json
import math

import numpy as np
import pytest

from sandbox.algorithm import Explorer, bin_index, f_rnd
from sandbox.fragments import ActionFragment, ExtractedFragment, kept_record
from sandbox.params import A_READING, PRESETS, ExplorerParams, preset
from sandbox.readings import DISCARD_READINGS


# --------------------------------------------------------------------------- helpers

def scripted(discard="never", l_u=3, length=4, w=0.0, **kw):
    """Explorer that always replays U_I when it can (r_r = 0), with pieces of a fixed length.

    n_k = 0 makes every random piece constant, so pieces are easy to tell apart.
    """
    params = ExplorerParams(l_u=l_u, r_r=0.0, w=w, l_min=length, l_max=length, n_k=0,
                            discard=discard, **kw)
    return Explorer(params, n_sensors=1, n_values=5, rng=np.random.default_rng(0),
                    max_episode_steps=100)


def play(ex, values):
    """Draw a piece, play len(values) steps of it with these scripted sensor values."""
    piece = ex.next_piece()
    found = ex.observe(np.array(values, dtype=np.int64).reshape(-1, 1))
    return piece, found.tolist()


class DriftWorld:
    """A fake world: two points on [0, 1) pushed by the two actuators; sensor = cell 1..n."""

    def __init__(self, n_values=6):
        self.n_values = n_values

    def reset(self):
        self.x = np.array([0.5, 0.5])
        return self._sensors()

    def _sensors(self):
        return (1 + np.floor(self.x * self.n_values)).astype(np.int64)

    def run(self, actions):
        rows = []
        for a in actions:
            self.x = np.clip(self.x + 0.03 * a, 0.0, 0.999)
            rows.append(self._sensors())
        return np.array(rows, dtype=np.int64).reshape(-1, 2)


def run_trial(params, seed, episodes=2, steps=600):
    """Drive an Explorer on DriftWorld; return the piece stream, discoveries and the explorer."""
    world = DriftWorld()
    ex = Explorer(params, n_sensors=2, n_values=6, rng=np.random.default_rng(seed),
                  max_episode_steps=steps)
    pieces, discoveries = [], []
    for _ in range(episodes):
        ex.start_episode(world.reset())
        while ex.episode_step < steps:
            piece = ex.next_piece()
            k = min(len(piece), steps - ex.episode_step)
            step0 = ex.total_steps
            found = ex.observe(world.run(piece.actions[:k]))
            pieces.append((piece.source, piece.actions[:k].copy()))
            discoveries.extend(step0 + found)
    return pieces, discoveries, ex


# --------------------------------------------------------------------------- eqs 1-13

def frag(sensors, actions):
    return ActionFragment(np.array(sensors), np.array(actions, dtype=float))


def test_fragment_sum_concatenates_in_time_eqs_10_to_12():
    fa = frag([[1, 2], [3, 4]], [[0.1], [0.2]])
    fb = frag([[5, 6]], [[0.3]])
    fc = fa + fb
    assert fc.l == 3 == fa.l + fb.l
    np.testing.assert_array_equal(fc.sensors, [[1, 2], [3, 4], [5, 6]])
    np.testing.assert_array_equal(fc.actions, [[0.1], [0.2], [0.3]])
    # the order matters: F_B + F_A starts with F_B
    np.testing.assert_array_equal((fb + fa).sensors[0], [5, 6])


def test_fragment_sum_needs_same_sensors_and_actuators():
    fa = frag([[1, 2]], [[0.1]])
    with pytest.raises(ValueError, match="sensors and actuators must match"):
        fa + frag([[1]], [[0.1]])
    with pytest.raises(ValueError, match="sensors and actuators must match"):
        fa + frag([[1, 2]], [[0.1, 0.2]])


def test_fragment_slice_is_eq_13_with_te_excluded():
    f = frag([[1], [2], [3], [4]], [[0.0], [0.1], [0.2], [0.3]])
    sub = f[1:3]
    np.testing.assert_array_equal(sub.sensors, [[2], [3]])
    np.testing.assert_array_equal(sub.actions, [[0.1], [0.2]])
    assert f[2:2].l == 0 and f[2:2].m == 1 and f[2:2].n == 1
    assert f[:2] + f[2:] == f
    with pytest.raises(TypeError):
        f[1]


def test_empty_and_length_one_fragments():
    f = frag([[7, 8]], [[0.5, -0.5]])
    e = ActionFragment.empty(2, 2)
    assert e.l == 0 and e.sensors.shape == (0, 2) and e.actions.shape == (0, 2)
    assert e + f == f and f + e == f
    assert (f + f).l == 2
    assert f[0:1] == f and f[1:].l == 0


def test_fragment_is_immutable_and_owns_its_data():
    sensors = np.array([[1], [2]])
    f = ActionFragment(sensors, np.array([[0.1], [0.2]]))
    sensors[0, 0] = 99                       # the caller's array changing does not matter
    assert f.sensors[0, 0] == 1
    with pytest.raises(ValueError):
        f.actions[0, 0] = 1.0
    with pytest.raises(AttributeError):
        f.sensors = np.zeros((2, 1))


def test_kept_record_is_i_i_as_the_results_keep_it():
    actions = np.ones((4, 2))
    actions.setflags(write=False)
    f = ExtractedFragment(id=np.int64(3), actions=actions, born_step=np.int64(9), u=8, v=2, plays=5)
    r = kept_record(f)
    assert list(r) == ["id", "actions", "u", "v", "plays", "born_step"]
    assert [r[k] for k in ("id", "u", "v", "plays", "born_step")] == [3, 8, 2, 5, 9]
    assert all(type(r[k]) is int for k in ("id", "u", "v", "plays", "born_step"))
    np.testing.assert_array_equal(r["actions"], actions)
    assert not np.shares_memory(r["actions"], actions) and r["actions"].flags.writeable


def test_fragment_rejects_mismatched_lengths():
    with pytest.raises(ValueError, match="same length"):
        frag([[1], [2]], [[0.1]])


# --------------------------------------------------------------------------- eq 14

def test_f_rnd_follows_eq_14_with_whole_periods():
    l, n_k = 8, 2
    got = f_rnd(l, np.random.default_rng(3), n_actuators=2, n_k=n_k, time_base="periods")
    coeffs = np.random.default_rng(3).uniform(-1, 1, size=(1 + 2 * n_k, 2))
    b, c, d = coeffs[0], coeffs[1:1 + n_k], coeffs[1 + n_k:]
    expected = np.empty((l, 2))
    for tau in range(l):
        t = 2 * math.pi * tau / l
        for j in range(2):
            a = b[j] + sum(c[k - 1, j] * math.cos(k * t) + d[k - 1, j] * math.sin(k * t)
                           for k in range(1, n_k + 1))
            expected[tau, j] = min(1.0, max(-1.0, a))
    np.testing.assert_allclose(got, expected, atol=1e-12)


@pytest.mark.parametrize("time_base, coefficients", [("seconds", "positive"), ("steps", "symmetric"),
                                                     ("periods", "positive")])
def test_f_rnd_time_bases_and_coefficient_ranges(time_base, coefficients):
    """Eq 14 with t = tau * 0.02 s or t = tau (steps), coefficients from U(0, 1) or U(-1, 1)."""
    l, n_k = 12, 3
    got = f_rnd(l, np.random.default_rng(5), n_actuators=2, n_k=n_k, time_base=time_base,
                coefficients=coefficients)
    low = 0.0 if coefficients == "positive" else -1.0
    coeffs = np.random.default_rng(5).uniform(low, 1, size=(1 + 2 * n_k, 2))
    b, c, d = coeffs[0], coeffs[1:1 + n_k], coeffs[1 + n_k:]
    for tau in range(l):
        t = {"seconds": tau * 0.02, "steps": float(tau), "periods": 2 * math.pi * tau / l}[time_base]
        for j in range(2):
            a = b[j] + sum(c[k - 1, j] * math.cos(k * t) + d[k - 1, j] * math.sin(k * t)
                           for k in range(1, n_k + 1))
            assert got[tau, j] == pytest.approx(min(1.0, max(-1.0, a)), abs=1e-12)
    if time_base == "seconds":  # at tau = 0 the sum is b + sum c >= 0: it starts forward
        assert (got[0] >= 0).all()


def test_explorer_draws_its_random_pieces_with_the_setting_of_eq_14():
    params = ExplorerParams(r_r=1.0, l_min=20, l_max=20, time_base="steps", coefficients="positive")
    ex = Explorer(params, n_sensors=1, n_values=5, rng=np.random.default_rng(4), max_episode_steps=99)
    ex.start_episode(np.array([1]))
    rng = np.random.default_rng(4)
    assert int(rng.integers(20, 21)) == 20  # l_g (U_I is empty: no draw of eq 17's choice)
    expected = f_rnd(20, rng, time_base="steps", coefficients="positive")
    np.testing.assert_array_equal(ex.next_piece().actions, expected)


def test_f_rnd_shape_range_and_fresh_coefficients():
    rng = np.random.default_rng(1)
    a, b = f_rnd(50, rng), f_rnd(50, rng)
    assert a.shape == (50, 2) and a.dtype == np.float64
    assert a.min() >= -1.0 and a.max() <= 1.0
    assert np.abs(a).max() == 1.0            # sums of 7 U(-1, 1) terms do get clipped
    assert not np.array_equal(a, b)          # new b, c, d every call
    np.testing.assert_array_equal(f_rnd(30, np.random.default_rng(9), 3),
                                  f_rnd(30, np.random.default_rng(9), 3))


def test_f_rnd_with_no_fourier_terms_is_the_constant_b():
    a = f_rnd(20, np.random.default_rng(2), n_actuators=2, n_k=0)
    b = np.random.default_rng(2).uniform(-1, 1, size=(1, 2))
    np.testing.assert_allclose(a, np.repeat(b, 20, axis=0))


def test_f_rnd_length_one_and_bad_length():
    a = f_rnd(1, np.random.default_rng(0))
    assert a.shape == (1, 2)
    with pytest.raises(ValueError, match="l must be an integer >= 1"):
        f_rnd(0, np.random.default_rng(0))


def test_random_piece_is_f_rnd_of_a_uniform_length():
    params = ExplorerParams(l_min=10, l_max=12, n_k=3)
    ex = Explorer(params, n_sensors=1, n_values=3, rng=np.random.default_rng(5))
    ex.start_episode(np.array([1]))
    piece = ex.next_piece()
    rng = np.random.default_rng(5)
    l_g = rng.integers(10, 13)
    assert piece.source == -1
    np.testing.assert_array_equal(piece.actions, f_rnd(int(l_g), rng, 2, 3))
    assert not piece.actions.flags.writeable
    lengths = set()
    for _ in range(200):
        lengths.add(len(ex.next_piece()))
    assert lengths == {10, 11, 12}           # l_min and l_max both included


# --------------------------------------------------------------------------- histogram bins

def test_bin_index_is_row_major_with_s1_most_significant():
    assert bin_index(np.array([1, 1, 1]), 9) == 0
    assert bin_index(np.array([2, 1, 1]), 9) == 81
    assert bin_index(np.array([1, 2, 3]), 9) == 11
    assert bin_index(np.array([9, 9, 9]), 9) == 728
    np.testing.assert_array_equal(bin_index(np.array([[4, 7, 2], [1, 1, 2]]), 9),
                                  [3 * 81 + 6 * 9 + 1, 1])


def test_bin_index_rejects_values_out_of_range():
    with pytest.raises(ValueError, match=r"\[1, 9\]"):
        bin_index(np.array([0, 1, 1]), 9)
    with pytest.raises(ValueError, match=r"\[1, 9\]"):
        bin_index(np.array([[1, 10, 1]]), 9)


# --------------------------------------------------------------------------- discoveries

def test_reset_state_is_counted_but_never_a_discovery():
    ex = scripted()
    ex.start_episode(np.array([1]))
    assert ex.n_discovered == 1 and ex.n_fragments == 0
    np.testing.assert_array_equal(ex.histogram, [1, 0, 0, 0, 0])
    _, found = play(ex, [1, 2, 2, 3])
    # value 1 was seen at the reset; 2 is new at offset 1 and only there; 3 is new at offset 3
    assert found == [1, 3]
    assert ex.n_discovered == 3 and ex.n_bins == 5
    assert ex.cover_rate == pytest.approx(3 / 5)
    np.testing.assert_array_equal(ex.histogram, [2, 2, 1, 0, 0])
    assert ex.episode_step == 4 and ex.total_steps == 4


def test_extraction_takes_the_last_l_u_actions_clipped_at_the_reset():
    ex = scripted(l_u=3, length=4)
    ex.start_episode(np.array([1]))
    p1, found = play(ex, [1, 2, 2, 3])
    assert found == [1, 3]
    i0, i1 = ex.fragments
    # discovery at step 1: only steps 0..1 exist in this episode
    assert (i0.id, i0.born_step, len(i0.actions)) == (0, 1, 2)
    np.testing.assert_array_equal(i0.actions, p1.actions[0:2])
    # discovery at step 3: steps 1..3
    assert (i1.id, i1.born_step, len(i1.actions)) == (1, 3, 3)
    np.testing.assert_array_equal(i1.actions, p1.actions[1:4])
    assert not i1.actions.flags.writeable
    assert (i0.u, i0.v, i0.plays) == (0, 0, 0) and math.isnan(i0.w_i)


def test_new_episode_buffers_restart_and_old_bins_stay_known():
    ex = scripted(l_u=3, length=4)
    ex.start_episode(np.array([1]))
    play(ex, [1, 2, 2, 3])                     # I_0, I_1 extracted; values 1, 2, 3 known
    p2 = ex.next_piece()                       # a copy of I_0 or I_1 ends the episode
    assert p2.source in (0, 1)
    assert ex.observe(np.ones((len(p2), 1), dtype=np.int64)).tolist() == []

    ex.start_episode(np.array([2]))
    assert ex.episode_step == 0 and ex.total_steps == 4 + len(p2)
    p3 = ex.next_piece()
    found = ex.observe(np.array([[3], [4]] + [[4]] * (len(p3) - 2))[:len(p3)])
    # 3 was seen in episode 1: not new again; 4 is new at episode step 1
    assert found.tolist() == [1]
    i2 = ex.fragments[2]
    assert i2.born_step == ex.total_steps - len(p3) + 1
    np.testing.assert_array_equal(i2.actions, p3.actions[0:2])   # clipped to this episode
    # the window 0..1 credits p3's two steps, and never the previous episode's p2
    by_id = {f.id: f for f in ex.fragments}
    assert by_id[p3.source].v == 2
    if p2.source != p3.source:
        assert by_id[p2.source].v == 0


def test_extract_false_finds_values_but_keeps_no_fragments():
    ex = Explorer(ExplorerParams(extract=False, r_r=0.0), 1, 5, np.random.default_rng(0))
    ex.start_episode(np.array([1]))
    piece = ex.next_piece()
    assert ex.observe(np.array([[2]] * len(piece))).tolist() == [0]
    assert ex.n_fragments == 0 and ex.next_piece().source == -1


def test_eq_17_mixes_random_and_extracted_pieces_at_rate_r_r():
    params = ExplorerParams(l_u=3, r_r=0.3, l_min=4, l_max=4, discard="never")
    ex = Explorer(params, 1, 5, np.random.default_rng(7))
    ex.start_episode(np.array([1]))
    ex.next_piece()
    ex.observe(np.array([[1], [2], [1], [3]]))   # two discoveries: I_0 and I_1 in U_I
    assert ex.n_fragments == 2
    sources = np.array([ex.next_piece().source for _ in range(4000)])  # unobserved: dropped
    # probabilities r_r for f_rnd and (1 - r_r) / n(U_I) = 0.35 for each I_k
    assert np.mean(sources == -1) == pytest.approx(0.3, abs=0.03)
    assert np.mean(sources == 0) == pytest.approx(0.35, abs=0.03)
    assert np.mean(sources == 1) == pytest.approx(0.35, abs=0.03)


# --------------------------------------------------------------------------- u_i, v_i, w_i

def test_credit_u_v_and_each_step_credited_once():
    ex = scripted(l_u=3, length=4)
    ex.start_episode(np.array([1]))
    p1, _ = play(ex, [1, 1, 1, 2])             # discovery at step 3 -> I_0 = steps 1..3
    (i0,) = ex.fragments
    np.testing.assert_array_equal(i0.actions, p1.actions[1:4])

    p2, found = play(ex, [1, 1, 1])            # steps 4..6, a copy of I_0 (the only one)
    assert p2.source == 0 and found == []
    assert (ex.fragments[0].u, ex.fragments[0].v, ex.fragments[0].plays) == (3, 0, 1)

    p3, found = play(ex, [3, 4, 4])            # steps 7..9, I_0 again
    assert p3.source == 0 and found == [0, 1]
    i0, i1, i2 = ex.fragments
    # step 7: window 5..7, all three are I_0 steps -> v = 3
    # step 8: window 6..8, steps 6 and 7 already credited -> only step 8 -> v = 4
    assert (i0.u, i0.v, i0.plays) == (6, 4, 2)
    assert i0.w_i == pytest.approx(4 / 6)
    a = i0.actions
    np.testing.assert_array_equal(i1.actions, a[[1, 2, 0]])      # steps 5..7
    np.testing.assert_array_equal(i2.actions, a[[2, 0, 1]])      # steps 6..8
    assert (i1.born_step, i2.born_step) == (7, 8)


def test_random_steps_earn_no_credit_and_prefix_counts_in_u():
    ex = scripted(l_u=3, length=4)
    ex.start_episode(np.array([1]))
    play(ex, [1, 1, 1, 2])                     # I_0 (3 steps)
    p2 = ex.next_piece()
    ex.observe(np.array([[1], [1]]))           # only a prefix of 2 of its 3 steps is played
    assert p2.source == 0 and ex.fragments[0].u == 2 and ex.fragments[0].plays == 1
    assert ex.episode_step == 6


# --------------------------------------------------------------------------- discard readings

def discard_scenario(discard, w=0.0, **kw):
    """l_u = 2, pieces of 3 steps: I_0 = steps 0..1 of the first random piece."""
    ex = scripted(discard=discard, l_u=2, length=3, w=w, **kw)
    ex.start_episode(np.array([1]))
    _, found = play(ex, [1, 2, 2])
    assert found == [1] and ex.n_fragments == 1 and len(ex.fragments[0].actions) == 2
    return ex


def test_after_window_waits_for_the_window_then_discards_a_fragment_without_credit():
    ex = discard_scenario("after_window")
    p2, _ = play(ex, [2, 2])                   # steps 3..4; a discovery at step 5 could credit 4
    assert p2.source == 0 and ex.n_fragments == 1 and ex.fragments[0].judged == 0
    p3 = ex.next_piece()
    ex.observe(np.array([[2]]))                # step 5: the window of steps 3..4 is now closed
    assert p3.source == 0
    assert ex.n_fragments == 0
    (gone,) = ex.discarded
    assert (gone.id, gone.u, gone.v, gone.plays, gone.judged) == (0, 3, 0, 2, 1)
    assert gone.discarded_step == 6
    assert ex.next_piece().source == -1        # U_I is empty again


def test_after_window_keeps_a_play_credited_by_a_later_discovery():
    ex = discard_scenario("after_window")
    play(ex, [2, 2])                           # steps 3..4, no credit yet
    p3, found = play(ex, [3, 3])               # step 5 is new: window 4..5 credits 4 and 5
    assert p3.source == 0 and found == [0]
    i0 = ex.fragments[0]
    assert (i0.u, i0.v, i0.judged) == (4, 2, 1)   # judged at w = 0.5 > 0: kept
    np.testing.assert_array_equal(ex.fragments[1].actions, i0.actions[[1, 0]])


def test_literal_reading_judges_at_once():
    # with the paper's w = 0 nothing is ever discarded (that is A')
    ex = discard_scenario("literal", w=0.0)
    for _ in range(5):
        play(ex, [2, 2])
    assert ex.n_fragments == 1 and ex.fragments[0].u == 10 and ex.discarded == []
    # with w > 0 it judges a play before a later discovery can credit it
    ex = discard_scenario("literal", w=0.6)
    p2, _ = play(ex, [2, 2])
    assert p2.source == 0 and ex.n_fragments == 0 and ex.discarded[0].w_i == 0.0
    assert ex.next_piece().source == -1


def test_never_keeps_everything():
    ex = discard_scenario("never")
    for _ in range(5):
        play(ex, [2, 2])
    ex.start_episode(np.array([1]))
    assert ex.n_fragments == 1 and ex.discarded == []
    assert (ex.fragments[0].u, ex.fragments[0].v, ex.fragments[0].judged) == (10, 0, 0)


def test_end_of_episode_closes_the_window():
    ex = discard_scenario("after_window")
    play(ex, [2, 2])
    assert ex.n_fragments == 1
    ex.start_episode(np.array([1]))
    assert ex.n_fragments == 0 and ex.discarded[0].judged == 1


def test_after_plays_waits_for_grace_plays():
    ex = discard_scenario("after_plays", grace_plays=2)
    play(ex, [2, 2])                           # play 1: steps 3..4, closes at step 5
    play(ex, [2, 2])                           # play 2: steps 5..6, play 1 judged: 1 < 2, kept
    assert ex.n_fragments == 1 and ex.fragments[0].judged == 1
    play(ex, [2])                              # play 3: step 7, play 2 judged: discarded
    assert ex.n_fragments == 0
    gone = ex.discarded[0]
    assert (gone.judged, gone.u, gone.discarded_step) == (2, 5, 8)


def test_base_rate_discards_a_fragment_below_p_a_only_after_enough_plays():
    """I_0 never earns credit; P(A) = 2 window steps / steps played. With k = 1.5 a play is
    judged once its window closes, and I_0 goes only when u_0 P(A) >= 1.5: judged after
    plays 2..5 with u P = 4*2/7, 6*2/9, 8*2/11 (< 1.5, kept), then 10*2/13 = 1.54 (gone)."""
    ex = discard_scenario("base_rate", base_rate_k=1.5)
    assert ex.p_a("trial") == pytest.approx(2 / 3)
    for plays in range(1, 5):
        p, _ = play(ex, [2, 2])
        assert p.source == 0 and ex.n_fragments == 1 and ex.fragments[0].judged == plays - 1
    play(ex, [2, 2])                           # play 5: play 4 judged at u = 10, P = 2/13
    assert ex.n_fragments == 0
    gone = ex.discarded[0]
    assert (gone.u, gone.v, gone.judged, gone.discarded_step) == (10, 0, 4, 13)
    assert ex.p_a("trial") == pytest.approx(2 / 13)


def test_base_rate_keeps_a_fragment_above_p_a_and_drops_one_below():
    """Hand-followed run (k = 0.5, seed 0): after 18 steps P(A) = 2/18; I_0's first play finds
    value 3 (window 17..18), I_1's finds 4 (window 19..20): 5 window steps. Then 14 plays
    without discovery: at 50 steps P(A) = 5/50 = 0.1. I_0 (v = 2 of u = 16, w = 0.125 >= 0.1)
    stays; I_1 (w = 1/8 below P(A) = 0.139 when judged) and I_2 (never credited) went."""
    ex = scripted(discard="base_rate", l_u=2, length=3, base_rate_k=0.5)
    ex.start_episode(np.array([1]))
    for _ in range(5):
        play(ex, [1, 1, 1])
    assert play(ex, [1, 1, 2])[1] == [2] and ex.p_a("trial") == pytest.approx(2 / 18)
    assert play(ex, [3, 3])[0].source == 0
    assert play(ex, [4, 4])[0].source == 1
    for _ in range(14):
        play(ex, [4, 4])
    assert ex.total_steps == 50 and ex.p_a("trial") == pytest.approx(0.1)
    (kept,) = ex.fragments
    assert (kept.id, kept.u, kept.v) == (0, 16, 2) and kept.w_i >= ex.p_a("trial")
    assert [f.id for f in ex.discarded] == [1, 2]
    assert ex.discarded[0].w_i < 0.139
    assert [f.parent for f in ex.all_fragments] == [-1, 0, 1]  # I_1 cut from I_0's copy ...


def test_birth_credit_starts_with_u_equal_v():
    ex = discard_scenario("birth_credit", w=0.3)
    i0 = ex.fragments[0]
    assert (i0.u, i0.v, i0.w_i) == (2, 2, 1.0)
    play(ex, [2, 2])                           # u = 4, v = 2
    play(ex, [2, 2])                           # u = 6; play 1 judged: 2/6 >= 0.3, kept
    assert ex.n_fragments == 1 and ex.fragments[0].judged == 1
    play(ex, [2])                              # u = 7; play 2 judged: 2/7 < 0.3, discarded
    assert ex.n_fragments == 0 and ex.discarded[0].u == 7


def test_a_and_a_prime_differ_only_in_discard():
    _, _, a = run_trial(preset("A", l_u=10, l_min=5, l_max=10, discard="after_plays"), seed=4)
    _, _, a_prime = run_trial(preset("A'", l_u=10, l_min=5, l_max=10), seed=4)
    assert a_prime.discarded == [] and a_prime.n_fragments > 0
    assert len(a.discarded) > 0
    for f in a.discarded:                      # every discard met after_plays: w_i <= w = 0
        assert f.v == 0 and f.judged >= 1
    for f in a.fragments + a.discarded + a_prime.fragments:
        assert 0 <= f.v <= f.u


# --------------------------------------------------------------------------- protocol errors

def test_protocol_errors():
    ex = scripted(length=4)
    with pytest.raises(RuntimeError, match="start_episode"):
        ex.next_piece()
    ex.start_episode(np.array([1]))
    with pytest.raises(RuntimeError, match="next_piece"):
        ex.observe(np.array([[1]]))
    ex.next_piece()
    with pytest.raises(ValueError, match="5 sensor rows for a piece of 4"):
        ex.observe(np.ones((5, 1), dtype=np.int64))
    with pytest.raises(ValueError, match=r"\[1, 5\]"):
        ex.observe(np.array([[6]]))
    with pytest.raises(ValueError, match="int array"):
        ex.observe(np.array([[1.0]]))
    ex.observe(np.ones((4, 1), dtype=np.int64))  # the piece survives a rejected call
    with pytest.raises(RuntimeError):
        ex.observe(np.ones((1, 1), dtype=np.int64))
    with pytest.raises(ValueError, match="sensors0"):
        ex.start_episode(np.array([1, 1]))


def test_episode_cannot_outgrow_its_buffers():
    ex = Explorer(ExplorerParams(l_min=4, l_max=4), 1, 5, np.random.default_rng(0),
                  max_episode_steps=6)
    ex.start_episode(np.array([1]))
    ex.next_piece()
    ex.observe(np.ones((4, 1), dtype=np.int64))
    ex.next_piece()
    with pytest.raises(ValueError, match="max_episode_steps=6"):
        ex.observe(np.ones((4, 1), dtype=np.int64))
    ex.observe(np.ones((2, 1), dtype=np.int64))  # a prefix fits


# --------------------------------------------------------------------------- parameters

def test_table_1_defaults():
    p = ExplorerParams()
    assert (p.l_u, p.r_r, p.w, p.l_min, p.l_max) == (50, 0.3, 0.0, 10, 50)
    assert p.discard == A_READING["discard"] and p.extract
    assert (p.time_base, p.coefficients, p.step_s) == ("seconds", "symmetric", 0.02)  # frozen setting


@pytest.mark.parametrize("field, value, message", [
    ("l_u", 0, r"l_u must be an integer in \[1, 1,000\], got 0"),
    ("l_u", 2.5, r"l_u must be an integer in \[1, 1,000\], got 2.5"),
    ("r_r", 1.5, r"r_r must be in \[0, 1\], got 1.5"),
    ("r_r", float("nan"), r"r_r must be in \[0, 1\], got nan"),
    ("w", -0.1, r"w must be in \[0, 1\], got -0.1"),
    ("l_min", 0, r"l_min must be an integer in \[1, 1,000\], got 0"),
    ("l_min", 60, r"l_min must be <= l_max \(got l_min=60, l_max=50\)"),
    ("l_max", 0, r"l_max must be an integer in \[1, 1,000\], got 0"),
    ("n_k", -1, r"n_k must be an integer in \[0, 100\], got -1"),
    ("extract", 1, "extract must be True or False, got 1"),
    ("discard", "foo", "discard must be one of never, literal, after_window, after_plays, "
                       "birth_credit, base_rate, lifetime_rate, window_rate, noise_rate, got 'foo'"),
    ("grace_plays", 0, r"grace_plays must be an integer in \[1, 10,000\], got 0"),
])
def test_validation_names_the_parameter_and_its_range(field, value, message):
    with pytest.raises(ValueError, match=f"^{message}$"):
        ExplorerParams(**{field: value})


def test_params_are_frozen_and_round_trip_through_a_dict():
    p = ExplorerParams(r_r=0.1, discard="birth_credit", w=0.1)
    with pytest.raises(AttributeError):
        p.r_r = 0.5
    d = p.to_dict()
    assert d["r_r"] == 0.1 and d["discard"] == "birth_credit"
    assert ExplorerParams.from_dict(d) == p
    with pytest.raises(ValueError, match="unknown ExplorerParams field"):
        ExplorerParams.from_dict({"rr": 0.1})
    # numpy scalars are stored as plain numbers, so the dict is JSON-able
    q = ExplorerParams(l_u=np.int64(20), r_r=np.float64(0.5), extract=np.bool_(True))
    assert json.loads(json.dumps(q.to_dict())) == q.to_dict()
    assert type(q.l_u) is int and type(q.extract) is bool


def test_presets_aliases_and_overrides():
    assert PRESETS == ("random", "A", "A'")
    assert set(DISCARD_READINGS) == {"never", "literal", "after_window", "after_plays",
                                     "birth_credit", "base_rate", "lifetime_rate", "window_rate",
                                     "noise_rate"}
    assert preset("A") == ExplorerParams() == ExplorerParams(**A_READING)
    assert preset("A'") == ExplorerParams(discard="never")
    rnd = preset("random")
    assert (rnd.r_r, rnd.extract, rnd.discard) == (1.0, False, "never")
    assert preset("a") == preset("A")
    assert preset("a'") == preset("A'")
    assert preset("Random") == rnd
    assert preset("A", r_r=0.5).r_r == 0.5 and preset("A", r_r=0.5).discard == A_READING["discard"]
    with pytest.raises(ValueError, match=r"algorithm must be one of random, A, A', got 'x'"):
        preset("x")
    with pytest.raises(ValueError, match="r_r must be in"):
        preset("A", r_r=2.0)
    with pytest.raises(ValueError, match="unknown ExplorerParams field"):
        preset("A", rr=0.5)


# --------------------------------------------------------------------------- whole trials

def test_same_seed_same_trial_different_seed_different_trial():
    params = preset("A", l_u=10, l_min=5, l_max=10)
    pieces_a, found_a, ex_a = run_trial(params, seed=11)
    pieces_b, found_b, ex_b = run_trial(params, seed=11)
    assert len(pieces_a) == len(pieces_b)
    for (sa, aa), (sb, ab) in zip(pieces_a, pieces_b):
        assert sa == sb
        np.testing.assert_array_equal(aa, ab)
    assert found_a == found_b and len(found_a) > 5
    np.testing.assert_array_equal(ex_a.histogram, ex_b.histogram)
    pieces_c, found_c, _ = run_trial(params, seed=12)
    assert not np.array_equal(pieces_a[0][1], pieces_c[0][1])


def test_histogram_counts_every_step_and_every_reset():
    _, _, ex = run_trial(preset("A'"), seed=1, episodes=3, steps=400)
    h = ex.histogram
    assert h.sum() == 3 * 400 + 3
    assert ex.n_discovered == np.count_nonzero(h)
    assert ex.total_steps == 1200 and ex.episode_step == 400 and ex.n_episodes == 3


def test_random_preset_never_extracts_nor_replays():
    pieces, found, ex = run_trial(preset("random"), seed=2)
    assert len(found) > 5                      # it does discover values
    assert {source for source, _ in pieces} == {-1}
    assert ex.n_fragments == 0 and ex.discarded == []


def test_algorithm_a_replays_extracted_fragments():
    pieces, _, ex = run_trial(preset("A'", l_u=10, l_min=5, l_max=10), seed=2)
    replayed = [source for source, _ in pieces if source >= 0]
    assert replayed and max(replayed) < len(ex.fragments)
    ids = [f.id for f in ex.fragments]
    assert ids == list(range(len(ids)))        # increasing, none reused


# --------------------------------------------------------------------------- eqs 15-16
def test_play_episode_strings_the_pieces_into_f_p_and_the_reset_cuts_the_last():
    """Eq 15: F'_p is the pieces in the order drawn; eq 16: F_p = F'_p[0 : l]. Pieces of 4
    steps into an episode of l = 10: 4 + 4 + the first 2 of the third; the hook sees each."""
    ex = scripted(discard="never", length=4)
    ex.start_episode(np.array([1]))
    played, seen = [], []

    def run(actions):
        played.append(np.array(actions))
        return np.ones((len(actions), 1), dtype=np.int64)

    ex.play_episode(run, 10, lambda piece, actions, sensors, found, start:
                    seen.append((len(piece), len(actions), start)))
    assert [len(a) for a in played] == [4, 4, 2] and ex.episode_step == 10
    assert seen == [(4, 4, 0), (4, 4, 4), (4, 2, 8)]
    ex.play_episode(run, 10)                       # the episode is full: nothing more is drawn
    assert len(played) == 3


def test_the_boundary_refuses_bad_input_before_any_state_changes():
    ex = scripted()
    with pytest.raises(RuntimeError, match="call start_episode"):
        ex.next_piece()
    ex.start_episode(np.array([1]))
    ex.next_piece()
    with pytest.raises(ValueError, match=r"sensor values must be integers in \[1, 5\]"):
        ex.observe(np.array([[6]]))
    assert ex.episode_step == 0 and ex.n_discovered == 1      # nothing was taken
    assert ex.observe(np.array([[2]])).tolist() == [0]        # the piece is still there
