"""motion.py and analysis.py: eq 21 on hand-made trajectories, heat-map binning, eq 20 on
summaries, storage."""

import math

import numpy as np
import pytest

from sandbox import analysis as an
from sandbox import motion
from sandbox.analysis import TrialSummary, cover_rate_band, final_std, group, summarize
from sandbox.experiment import TrialResult, run_trial
from sandbox.motion import MAG_BINS, THETA_BINS, heatmap_counts, mag_max_for, motion_vectors, peak_mass
from sandbox.world import WorldParams

SE = 10  # sample_every


def samples_from_corners(corners, stride):
    """Positions sampled every SE steps along straight segments between corners, ``stride``
    samples per segment, the last one on the corner: so p(t') = corners[1], p(2t') = corners[2] ...
    """
    corners = np.asarray(corners, dtype=float)
    rows = []
    for c0, c1 in zip(corners[:-1], corners[1:]):
        for j in range(1, stride + 1):
            rows.append(c0 + (c1 - c0) * j / stride)
    return np.array(rows)


def polygon(n_sides, side, turn, start_heading=0.0):
    """Corners of a path of n_sides segments of length ``side``, turning by ``turn`` rad each."""
    pts = [np.zeros(2)]
    for k in range(n_sides):
        h = start_heading + k * turn
        pts.append(pts[-1] + side * np.array([math.cos(h), math.sin(h)]))
    return np.array(pts)


# --------------------------------------------------------------------------- eq 21

def test_straight_line_at_constant_speed():
    """0.003 m per step (0.15 m/s at dt = 0.02 s): |q| = 0.003 * t' = 0.15 m at t' = 50, theta = 0."""
    xy = np.column_stack([0.003 * SE * np.arange(1, 101), np.full(100, 2.0)])  # after steps 10 .. 1000
    theta, mag = motion_vectors(xy, 50, SE)
    # p(t) at t = 50, 100, ..., 1000: 20 positions, 19 vectors, 18 angles
    assert len(theta) == 18
    np.testing.assert_allclose(theta, 0.0, atol=1e-12)
    np.testing.assert_allclose(mag, 0.15)
    theta20, mag20 = motion_vectors(xy, 20, SE)  # 50 positions, 48 angles, |q| = 0.06 m
    assert len(theta20) == 48
    np.testing.assert_allclose(mag20, 0.06)


def test_square_with_left_turns_every_t_prime_is_plus_half_pi():
    xy = samples_from_corners(polygon(12, 1.0, math.pi / 2), stride=5)
    theta, mag = motion_vectors(xy, 50, SE)
    assert len(theta) == 10  # 12 corners after the start, 11 vectors, 10 angles
    np.testing.assert_allclose(theta, math.pi / 2)
    np.testing.assert_allclose(mag, 1.0)


def test_right_turns_are_minus_half_pi():
    xy = samples_from_corners(polygon(8, 0.5, -math.pi / 2, start_heading=1.0), stride=5)
    theta, mag = motion_vectors(xy, 50, SE)
    np.testing.assert_allclose(theta, -math.pi / 2)
    np.testing.assert_allclose(mag, 0.5)


def test_reversing_is_plus_pi_never_minus_pi():
    """East then west then east ...: both kinds of reversal give exactly +pi (range (-pi, pi])."""
    corners = [[0, 0], [1, 0], [0, 0], [1, 0], [0, 0], [1, 0], [0, 0]]
    theta, mag = motion_vectors(samples_from_corners(corners, 5), 50, SE)
    assert len(theta) == 4
    assert np.all(theta == np.pi)
    corners_y = [[3, 3], [3, 4], [3, 3], [3, 4], [3, 3]]  # north / south
    theta_y, _ = motion_vectors(samples_from_corners(corners_y, 5), 50, SE)
    assert np.all(theta_y == np.pi)


def test_theta_is_counter_clockwise_from_q_before_to_q_now():
    """Heading east, then 30 degrees to the left (north of east): theta = +30 degrees."""
    corners = [[-1, 0], [0, 0], [1, 0], [2, 0], [2 + math.cos(math.pi / 6), math.sin(math.pi / 6)]]
    theta, mag = motion_vectors(samples_from_corners(corners, 5), 50, SE)
    np.testing.assert_allclose(theta, [0.0, math.pi / 6], atol=1e-12)
    np.testing.assert_allclose(mag, [1.0, 1.0])


@pytest.mark.parametrize("t_prime", [25, 5, 0, -50, 50.0])
def test_t_prime_not_a_multiple_of_sample_every_names_t_prime(t_prime):
    with pytest.raises(ValueError, match="t_prime"):
        motion_vectors(np.zeros((100, 2)), t_prime, SE)


def test_t_prime_50_uses_every_fifth_sample_from_the_fifth():
    """Only samples 4, 9, 14, ... (after steps 50, 100, 150, ...) may matter: scramble the others."""
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 10, size=(60, 2))
    xy[4::5] = np.column_stack([0.4 * np.arange(1, 13), np.zeros(12)])  # a straight line at those
    theta, mag = motion_vectors(xy, 50, SE)
    assert len(theta) == 10
    np.testing.assert_allclose(theta, 0.0, atol=1e-12)
    np.testing.assert_allclose(mag, 0.4)
    # with t' = 100 only samples 9, 19, ... matter: those are the even points of the same line
    theta100, mag100 = motion_vectors(xy, 100, SE)
    np.testing.assert_allclose(theta100, 0.0, atol=1e-12)
    np.testing.assert_allclose(mag100, 0.8)


def test_a_standstill_has_no_angle_and_is_dropped():
    corners = [[0, 0], [1, 0], [2, 0], [2, 0], [3, 0], [4, 0], [5, 0]]  # p(2t') = p(3t')
    theta, mag = motion_vectors(samples_from_corners(corners, 5), 50, SE)
    # q(3t') = 0: the angles at t = 3t' and 4t' use it and are dropped; 5t' and 6t' remain
    np.testing.assert_allclose(theta, [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(mag, [1.0, 1.0])
    assert len(motion_vectors(samples_from_corners(corners, 5), 50, SE, min_length=1.0)[0]) == 0


def test_pose_arrays_with_heading_and_too_short_episodes():
    xy = samples_from_corners(polygon(6, 1.0, math.pi / 2), 5)
    poses = np.column_stack([xy, np.full(len(xy), 7.0)])  # heading column is ignored
    np.testing.assert_allclose(motion_vectors(poses, 50, SE)[0], math.pi / 2)
    for j in (0, 1, 14):  # fewer than 3 positions p(t): no angle, no error
        assert motion_vectors(np.zeros((j, 2)), 50, SE)[0].shape == (0,)


# --------------------------------------------------------------------------- heat maps

def test_mag_max_is_the_farthest_the_robot_can_go_in_t_prime():
    p = WorldParams()
    assert mag_max_for(p, 50) == pytest.approx(p.max_wheel_speed * 50 * p.dt)
    assert mag_max_for(p.to_dict(), 150) == pytest.approx(p.max_wheel_speed * 3.0)


def test_known_vector_lands_in_its_bin():
    """Turning by 1.0 rad with |q| = 0.55 m on [0, 2] m: column floor((1 + pi) / 5 deg) = 47,
    row floor(0.55 / 0.05) = 11."""
    xy = samples_from_corners(polygon(7, 0.55, 1.0), 5)
    counts = heatmap_counts(xy[None], 50, SE, mag_max=2.0)
    assert counts.shape == (MAG_BINS, THETA_BINS) == (40, 72)
    assert counts.sum() == 5
    assert counts[11, 47] == 5


def test_bins_at_the_edges_of_the_grid():
    reverse = samples_from_corners([[0, 0], [1, 0], [0, 0], [1, 0], [0, 0], [1, 0]], 5)  # theta = pi
    right = samples_from_corners(polygon(5, 3.0, -math.pi / 2 - 0.01), 5)  # |q| = 3 > mag_max
    counts = heatmap_counts(np.stack([reverse, right]), 50, SE, mag_max=2.0)
    assert counts[20, THETA_BINS - 1] == 3  # |q| = 1 m: row 20; pi: the last column (pi - 5 deg, pi]
    col = int((math.pi - math.pi / 2 - 0.01) // (2 * math.pi / THETA_BINS))  # 17
    assert col == 17 and counts[MAG_BINS - 1, col] == 3  # above mag_max: the last row
    assert counts.sum() == 6


def test_total_is_the_number_of_vectors_and_episodes_never_join():
    rng = np.random.default_rng(1)
    walks = np.cumsum(rng.normal(0, 0.05, size=(3, 200, 2)), axis=1) + 5
    counts = heatmap_counts(walks, 50, SE, mag_max=2.0)
    assert counts.sum() == sum(len(motion_vectors(w, 50, SE)[0]) for w in walks) == 3 * 38
    # episode 0 drives east, episode 1 north from far away: a vector across the reset would
    # turn; inside each episode every angle is 0
    east = np.column_stack([0.1 * np.arange(1, 51), np.ones(50)])
    north = np.column_stack([np.full(50, 9.0), 0.1 * np.arange(1, 51)])
    both = heatmap_counts(np.stack([east, north]), 50, SE, mag_max=2.0)
    assert both.sum() == 2 * 8
    assert both[:, 35:37].sum() == 16  # theta = 0 is the edge of columns 35 | 36
    assert both[10].sum() == 16  # |q| = 0.5 m: row 10


def test_episodes_selection():
    left = samples_from_corners(polygon(6, 1.0, math.pi / 2), 5)
    straight = samples_from_corners(polygon(6, 1.0, 0.0), 5)
    poses = np.stack([straight, left, straight])
    only_left = heatmap_counts(poses, 50, SE, 2.0, episodes=[1])
    assert only_left.sum() == 4 and only_left[:, THETA_BINS * 3 // 4 - 1:THETA_BINS * 3 // 4 + 1].sum() == 4
    assert heatmap_counts(poses, 50, SE, 2.0, episodes=slice(0, 1)).sum() == 4
    np.testing.assert_array_equal(heatmap_counts(poses, 50, SE, 2.0, episodes=np.array([0, 2])),
                                  2 * heatmap_counts(poses, 50, SE, 2.0, episodes=[0]))
    np.testing.assert_array_equal(heatmap_counts(poses, 50, SE, 2.0),
                                  heatmap_counts(poses, 50, SE, 2.0, episodes=[0, 1, 2]))


def test_peak_mass_on_a_synthetic_heat_map_wraps_at_pi():
    counts = np.zeros((MAG_BINS, THETA_BINS))
    counts[3, 0] = 10  # column centre -pi + 2.5 deg: "go backward", by the wrap
    counts[5, 71] = 10  # pi - 2.5 deg
    counts[0, 36] = 20  # +2.5 deg: forward
    counts[7, 54] = 15  # 92.5 deg: left
    counts[7, 57] = 5  # 107.5 deg: beyond 15 deg from pi/2
    counts[2, 10] = 40  # -127.5 deg: none of the four
    m = peak_mass(counts)
    assert m[0.0] == pytest.approx(0.2)
    assert m[np.pi / 2] == pytest.approx(0.15)
    assert m[-np.pi / 2] == 0.0
    assert m[np.pi] == pytest.approx(0.2)
    assert peak_mass(counts, centres=(-np.pi,))[-np.pi] == pytest.approx(0.2)
    uniform = peak_mass(np.ones((MAG_BINS, THETA_BINS)))  # 6 columns of 72 within +-15 deg
    assert all(v == pytest.approx(6 / 72) for v in uniform.values())
    assert all(math.isnan(v) for v in peak_mass(np.zeros((4, 72))).values())


# --------------------------------------------------------------------------- summaries

@pytest.fixture(scope="module")
def trial():
    return run_trial("A", seed=3, resets=2, steps_per_reset=3000)


@pytest.fixture(scope="module")
def summary(trial):
    return summarize(trial)


def test_summary_keeps_the_cover_rate_of_the_trial(trial, summary):
    for got, want in zip(summary.cover_rate_curve(), trial.cover_rate_curve()):
        np.testing.assert_array_equal(got, want)
    times = np.linspace(-1, 200, 57)
    np.testing.assert_array_equal(summary.cover_rate_at(times), trial.cover_rate_at(times))
    assert summary.final_cover_rate == trial.final_cover_rate
    assert (summary.n_bins, summary.dt, summary.t_max_s) == (trial.n_bins, trial.dt, 120.0)
    assert summary.name == "A" and summary.seed == 3 and summary.explorer["l_u"] == 50
    assert summary.config == trial.config and summary.world_params == trial.config.world


def test_summary_keeps_the_final_u_i_of_the_trial(trial, summary, tmp_path):
    trial.save(tmp_path / "trial")
    summary.save(tmp_path / "summary")
    assert len(trial.fragments) > 0
    for kept in (summary.fragments, TrialResult.load(tmp_path / "trial").fragments,
                 TrialSummary.load(tmp_path / "summary").fragments):
        assert [list(f) for f in kept] == [list(f) for f in trial.fragments]
        for got, want in zip(kept, trial.fragments, strict=True):
            assert {k: got[k] for k in want if k != "actions"} == {k: want[k] for k in want if k != "actions"}
            np.testing.assert_array_equal(got["actions"], want["actions"])


def test_summary_heat_maps_are_those_of_the_poses(trial, summary):
    assert sorted(summary.heatmaps) == list(motion.T_PRIMES)
    for t_prime in motion.T_PRIMES:
        want = heatmap_counts(trial.poses, t_prime, SE, mag_max_for(trial.config.world, t_prime))
        np.testing.assert_array_equal(summary.heatmaps[t_prime], want)
    # 2 episodes of 300 samples at t' = 50: 60 positions -> 58 angles each (no standstills)
    assert summary.heatmaps[50].sum() == 116
    np.testing.assert_array_equal(summary.quarter_heatmaps.sum(axis=0), summary.heatmaps[50])


def test_quarters_are_quarters_of_the_run_time():
    """With 4 episodes each quarter is one episode; with 1 episode its quarters split it in time."""
    four = run_trial("A'", seed=1, resets=4, steps_per_reset=1500)
    s = summarize(four)
    mag_max = mag_max_for(four.config.world, 50)
    for k in range(4):
        np.testing.assert_array_equal(s.quarter_heatmaps[k],
                                      heatmap_counts(four.poses, 50, SE, mag_max, episodes=[k]))
    one = run_trial("A'", seed=1, resets=1, steps_per_reset=2000)  # 40 p(t): t = 50 .. 2000
    q = summarize(one).quarter_heatmaps.sum(axis=(1, 2))
    # angles at t = 150 .. 2000 (38); quarter k holds t in (500 k, 500 (k+1)]
    assert q.tolist() == [8, 10, 10, 10]


def test_summary_save_load_is_an_exact_round_trip(tmp_path, summary):
    path = summary.save(tmp_path / "A_seed3")
    assert path.name == "A_seed3.json"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["A_seed3.json", "A_seed3.npz"]
    back = TrialSummary.load(tmp_path / "A_seed3")
    assert back == summary
    assert back.heatmaps[50].dtype == np.int32 and back.sample_trajectory.dtype == np.float32
    np.testing.assert_array_equal(back.cover_rate_curve()[1], summary.cover_rate_curve()[1])
    assert TrialSummary.load(tmp_path / "A_seed3.npz") == summary


def test_names_with_dots_do_not_collide(tmp_path, summary):
    summary.save(tmp_path / "A_r_r=0.3_seed0")
    summary.save(tmp_path / "A_r_r=0.5_seed0")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "A_r_r=0.3_seed0.json", "A_r_r=0.3_seed0.npz", "A_r_r=0.5_seed0.json", "A_r_r=0.5_seed0.npz"]


def test_summary_equality_sees_a_changed_count(summary):
    other = summarize(run_trial("A", seed=3, resets=2, steps_per_reset=3000))
    assert other != summary  # the computing time differs ...
    other.wall_time_s = summary.wall_time_s
    assert other == summary  # ... and nothing else
    other.heatmaps[20] = other.heatmaps[20].copy()
    other.heatmaps[20][0, 0] += 1
    assert other != summary


def test_summary_is_compact_and_its_size_does_not_grow_with_episode_length(tmp_path):
    short = summarize(run_trial("random", seed=0, resets=2, steps_per_reset=1500))
    long = summarize(run_trial("random", seed=0, resets=2, steps_per_reset=12_000))
    grid = (len(motion.T_PRIMES) + 4) * MAG_BINS * THETA_BINS * 4
    for s in (short, long):
        heat = sum(h.nbytes for h in s.heatmaps.values()) + s.quarter_heatmaps.nbytes
        assert heat == grid  # 8 fixed grids of 40 x 72 int32
    # the trajectory stretch is capped at 200 s = 1000 samples (12,000 steps give 1,200)
    assert len(long.sample_trajectory) == 1000 and len(short.sample_trajectory) == 150
    assert long.trajectory_episode == 1
    np.testing.assert_array_equal(long.sample_trajectory, run_trial(
        "random", seed=0, resets=2, steps_per_reset=12_000).poses[1, :1000, :2])
    long.save(tmp_path / "long")
    on_disk = sum(p.stat().st_size for p in tmp_path.iterdir())
    assert on_disk < 60_000  # the poses alone of this trial would be 28.8 kB, of a full one 8 MB
    assert long.nbytes < grid + 20_000


def test_summarize_rejects_t_prime_the_samples_cannot_give(trial):
    with pytest.raises(ValueError, match="t_prime"):
        summarize(trial, t_primes=(20, 35))


# --------------------------------------------------------------------------- statistics

def fake(discoveries, resets=1, steps=1000, name="A", ui_size=((0, 0),)):
    """A TrialSummary with the given discoveries ([global step, bin]); dt = 0.02 s, 729 bins."""
    return TrialSummary(
        name=name, seed=0, explorer={"r_r": 0.3, "l_u": 50}, world=WorldParams().to_dict(),
        resets=resets, steps_per_reset=steps, sample_every=SE,
        discoveries=np.array(discoveries, dtype=np.int64).reshape(-1, 2),
        initial_bins=np.zeros(resets, dtype=np.int64),
        ui_size=np.array(ui_size, dtype=np.int64).reshape(-1, 2),
        heatmaps={50: np.zeros((MAG_BINS, THETA_BINS), np.int64)},
        quarter_heatmaps=np.zeros((4, MAG_BINS, THETA_BINS), np.int64),
        n_fragments=0, n_discarded=0, wall_time_s=0.0, sample_trajectory=np.zeros((0, 2), np.float32))


def test_cover_rate_band_hand_computed():
    """Trial a finds bins at steps 9 and 99 (t = 0.2 s, 2 s), trial b at step 49 (t = 1 s);
    both start with one bin (the reset state)."""
    a, b = fake([[9, 100], [99, 7]]), fake([[49, 3]])
    times = [0.0, 0.5, 1.0, 2.0, 20.0]
    mean, std = cover_rate_band([a, b], times)
    np.testing.assert_allclose(mean * 729, [1, 1.5, 2, 2.5, 2.5])
    np.testing.assert_allclose(std * 729, np.array([0, 1, 0, 1, 1]) / math.sqrt(2))  # ddof = 1
    assert final_std([a, b]) == pytest.approx(1 / math.sqrt(2) / 729)
    assert an.final_mean([a, b]) == pytest.approx(2.5 / 729)
    c = fake([[9, 100], [19, 1], [29, 2]])
    assert final_std([a, b, c]) == pytest.approx(np.std([3, 2, 4], ddof=1) / 729)


def test_one_trial_has_no_spread():
    mean, std = cover_rate_band([fake([[9, 100]])], [0.0, 1.0])
    np.testing.assert_allclose(mean * 729, [1, 2])
    assert np.isnan(std).all() and math.isnan(final_std([fake([])]))
    with pytest.raises(ValueError, match="at least one trial"):
        cover_rate_band([], [0.0])


def test_ui_size_over_time():
    s = fake([], ui_size=[[0, 0], [9, 1], [99, 2], [199, 1]])
    np.testing.assert_array_equal(s.ui_size_at([0.0, 0.19, 0.2, 1.99, 2.0, 4.0, 100.0]),
                                  [0, 0, 1, 1, 2, 1, 1])
    mean, std = an.ui_size_band([s, fake([])], [0.0, 2.0])
    np.testing.assert_allclose(mean, [0, 1])


def test_group_keeps_order_and_accepts_results(trial):
    s = [fake([], name="Random"), fake([], name="A"), fake([], name="Random"), fake([], name="A'")]
    g = group(s)
    assert list(g) == ["Random", "A", "A'"] and g["Random"] == [s[0], s[2]]
    assert list(group([trial])) == ["A"] and isinstance(group([trial])["A"][0], TrialSummary)
    assert an.as_summary(s[0]) is s[0]
    with pytest.raises(TypeError):
        an.as_summary("A")
    assert isinstance(trial, TrialResult)
