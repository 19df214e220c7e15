"""The trial loop: determinism, bookkeeping of discoveries and cover rate, storage."""

import json
import re

import numpy as np
import pytest

from sandbox.algorithm import bin_index

from sandbox.params import preset
from sandbox.experiment import Config, TrialResult, as_config, record_episode, run_trial, run_trials

SMALL = dict(resets=2, steps_per_reset=3_000)


def _assert_same(a: TrialResult, b: TrialResult) -> None:
    for name in ("discoveries", "initial_bins", "poses", "box_travel", "box_wall_distance", "ui_size"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert [f["id"] for f in a.fragments] == [f["id"] for f in b.fragments]
    for fa, fb in zip(a.fragments, b.fragments):
        np.testing.assert_array_equal(fa["actions"], fb["actions"])
        assert (fa["u"], fa["v"], fa["plays"], fa["born_step"]) == (fb["u"], fb["v"], fb["plays"], fb["born_step"])
    assert a.n_discarded == b.n_discarded


@pytest.fixture(scope="module")
def trial_a():
    return run_trial("A", seed=3, **SMALL)


def test_same_seed_is_bit_identical(trial_a):
    _assert_same(trial_a, run_trial("A", seed=3, **SMALL))


def test_different_seeds_differ(trial_a):
    other = run_trial("A", seed=4, **SMALL)
    assert not np.array_equal(trial_a.poses, other.poses)


def test_workers_do_not_change_results():
    """Same config and seed give bit-identical results with 1 or 2 worker processes."""
    configs = ["random", "A"]
    one = run_trials(configs, [0, 1], workers=1, **SMALL)
    two = run_trials(configs, [0, 1], workers=2, **SMALL)
    assert [(r.config.name, r.seed) for r in one] == [("Random", 0), ("Random", 1), ("A", 0), ("A", 1)]
    for a, b in zip(one, two):
        _assert_same(a, b)


def test_discoveries_are_new_bins_in_time_order(trial_a):
    steps, bins = trial_a.discoveries.T
    assert np.all(np.diff(steps) > 0)
    assert len(np.unique(bins)) == len(bins)
    assert not np.isin(bins, trial_a.initial_bins).any()
    assert trial_a.initial_bins.tolist() == [int(bin_index(np.array([5, 5, 5]), 9))] * SMALL["resets"]


def test_cover_rate_curve_hand_computed():
    """eq 20 on a made-up record: reset state at t=0, discoveries at steps 9 and 99 (dt = 0.02 s)."""
    r = _fake_result(discoveries=[[9, 100], [99, 7]], resets=1, steps=1000)
    times, rates = r.cover_rate_curve()
    np.testing.assert_allclose(times, [0.0, 0.2, 2.0, 20.0])
    np.testing.assert_allclose(rates, np.array([1, 2, 3, 3]) / 729)
    np.testing.assert_allclose(r.cover_rate_at([0.0, 0.19, 0.2, 1.0, 30.0]), np.array([1, 1, 2, 2, 3]) / 729)
    assert r.final_cover_rate == pytest.approx(3 / 729)


def test_discoveries_per_episode_hand_computed():
    r = _fake_result(discoveries=[[9, 1], [999, 2], [1000, 3], [2500, 4]], resets=3, steps=1000)
    assert r.discoveries_per_episode().tolist() == [2, 1, 1]


def test_save_load_round_trip_is_exact(tmp_path, trial_a):
    json_path = trial_a.save(tmp_path / "trial")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trial.json", "trial.npz"]  # no temp files left
    meta = json.loads(json_path.read_text())
    assert meta["seed"] == 3 and meta["config"]["explorer"]["r_r"] == 0.3
    back = TrialResult.load(tmp_path / "trial")
    _assert_same(trial_a, back)
    assert back.config == trial_a.config
    np.testing.assert_array_equal(back.cover_rate_curve()[1], trial_a.cover_rate_curve()[1])


def test_random_keeps_no_fragments_and_a_extracts():
    random = run_trial("random", seed=0, **SMALL)
    assert random.fragments == [] and random.ui_size.tolist() == [[0, 0]]
    a = run_trial(Config(preset("A'"), name="A'"), seed=0, **SMALL)
    n_disc = len(a.discoveries)
    assert len(a.fragments) == n_disc  # A' keeps every extracted I_i
    assert a.ui_size[-1, 1] == n_disc


def test_poses_are_sampled_inside_the_field(trial_a):
    assert trial_a.poses.shape == (2, 300, 3)
    assert np.all((trial_a.poses[:, :, :2] > 0) & (trial_a.poses[:, :, :2] < 10))


@pytest.mark.parametrize("kwargs, message", [
    (dict(resets=0), "resets must be an integer in [1, 10,000]"),
    (dict(steps_per_reset=0), "steps_per_reset must be an integer in [1, 1,000,000]"),
])
def test_bad_run_size_is_a_clear_error(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        run_trial("A", seed=0, **{**SMALL, **kwargs})


def test_as_config_accepts_names_and_params():
    assert as_config("A'").explorer.discard == "never"
    assert as_config(preset("A", r_r=0.5)).explorer.r_r == 0.5
    with pytest.raises(ValueError, match="algorithm must be one of"):
        as_config("B")


def _fake_result(discoveries, resets, steps) -> TrialResult:
    return TrialResult(
        config=Config(), seed=0, resets=resets, steps_per_reset=steps, sample_every=10,
        discoveries=np.array(discoveries, dtype=np.int64), initial_bins=np.zeros(resets, dtype=np.int64),
        poses=np.zeros((resets, steps // 10, 3), np.float32), box_travel=np.zeros((resets, 3)),
        box_wall_distance=np.zeros((resets, 3)), ui_size=np.zeros((1, 2), np.int64),
        fragments=[], n_discarded=0,
    )


def test_record_episode_continues_the_trial_exactly():
    """record_episode(learned_resets=r) replays episode r of run_trial with the same seed."""
    trial = run_trial("A'", seed=2, resets=2, steps_per_reset=3_000)
    record = record_episode("A'", seed=2, steps=2_000, learned_resets=1, steps_per_reset=3_000)
    np.testing.assert_array_equal(record.robot[9::10].astype(np.float32), trial.poses[1, :200])
    in_episode = trial.discoveries[(trial.discoveries[:, 0] >= 3_000) & (trial.discoveries[:, 0] < 5_000)]
    np.testing.assert_array_equal(record.discoveries, in_episode[:, 0] - 3_000)
    for window in record.extracted:  # each I_i ends at a discovery of this episode, l_u long at most
        assert window["end"] in record.discoveries
        assert 0 <= window["start"] <= window["end"] and window["end"] - window["start"] < 50
    assert record.piece_start[0] and record.source.shape == (2_000,)
    starts = np.flatnonzero(record.piece_start)
    assert all(len(set(record.source[a:b])) == 1 for a, b in zip(starts, [*starts[1:], 2_000]))


def test_names_with_dots_keep_their_files_apart(tmp_path):
    """"A r_r=0.5_seed0" must not be cut at its dot (Path.with_suffix would)."""
    a = _fake_result(discoveries=[[9, 100]], resets=1, steps=100)
    b = _fake_result(discoveries=[[19, 7]], resets=1, steps=100)
    a.save(tmp_path / "A r_r=0.5_seed0")
    b.save(tmp_path / "A r_r=0.7_seed0")
    assert TrialResult.load(tmp_path / "A r_r=0.5_seed0").discoveries.tolist() == [[9, 100]]
    assert TrialResult.load(tmp_path / "A r_r=0.7_seed0").discoveries.tolist() == [[19, 7]]


def test_one_label_per_preset_and_trials_are_named_by_it():
    from sandbox.experiment import DEFAULT_SETTING, PRESET_LABELS, preset_label, setting
    for name, label in PRESET_LABELS.items():
        preset(name)  # every key is a preset
        assert preset_label(name.upper()) == preset_label(name.lower()) == label
        assert setting(DEFAULT_SETTING).config(name).name == label
    assert preset_label("A r_r=0.5") == "A r_r=0.5"
