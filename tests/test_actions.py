"""The base action set (sandbox/studies/actions/): effects measured right, grouped, named, stored exactly."""

import json
import math
import subprocess
import sys

import numpy as np
import pymunk
import pytest

from sandbox.studies.actions import (ActionSetParams, BaseAction, BaseActionSet, Effect, FragmentSet,
                             action_set_gif, base_action_set, empty_field, format_table,
                             group_effects, load_trials, measure_effect, measure_effects,
                             name_effect, trial_files)
from sandbox.cli import main
from sandbox.experiment import Config, TrialResult
from sandbox.world import WorldParams

P = WorldParams()
L = 50  # steps: 1 s, the length l_u of an extracted fragment


def constant(left, right, steps=L):
    return np.tile([float(left), float(right)], (steps, 1))


def straight_distance(u, steps=L, p=P):
    """Forward travel for (u, u): the wheels push with F_max each until the robot reaches
    |u| v_max, so a = 2 F_max / m for t_r = |u| v_max / a, then cruise:
    d = V T - V^2 / (2 a)."""
    v, a, t = abs(u) * p.max_wheel_speed, 2 * p.wheel_max_force / p.robot_mass, steps * p.dt
    return math.copysign(v * t - v * v / (2 * a), u)


def turn_angle(u, steps=L, p=P):
    """Turn for (-u, +u): omega = 2 u v_max / track. The wheel forces +-F_max at +-track/2
    give a torque F_max * track on the moment I of the robot's box, alpha = F_max track / I,
    for t_r = omega / alpha, then steady: angle = omega T - omega^2 / (2 alpha)."""
    moment = pymunk.moment_for_box(p.robot_mass, (p.robot_length, p.robot_width))
    omega = 2 * u * p.max_wheel_speed / p.wheel_track
    alpha = p.wheel_max_force * p.wheel_track / moment
    t = steps * p.dt
    return math.copysign(abs(omega) * t - omega * omega / (2 * alpha), u)


# ------------------------------------------------------------------ measuring
@pytest.mark.parametrize("u", [1.0, 0.5, -0.7])
def test_equal_wheel_commands_go_straight_by_the_ramped_distance(u):
    e = measure_effect(constant(u, u))
    assert abs(e.sideways_m) < 1e-6 and abs(e.turn_rad) < 1e-6
    assert e.forward_m == pytest.approx(straight_distance(u), rel=0.03)
    # the ramp matters: the naive u v_max T is clearly further
    assert abs(e.forward_m) < 0.97 * abs(u) * P.max_wheel_speed * L * P.dt
    assert e.duration_s == pytest.approx(L * P.dt) and e.steps == L and not e.obstructed
    assert name_effect(e).startswith("forward " if u > 0 else "backward ")


def test_opposite_wheel_commands_turn_in_place_left_and_right():
    u = 0.16  # about a quarter turn in 1 s
    left, right = measure_effects([constant(-u, u), constant(u, -u)])
    assert left.turn_rad > 0 > right.turn_rad  # right wheel forward = counter-clockwise = left
    assert left.turn_rad == pytest.approx(turn_angle(u), rel=0.03)
    assert right.turn_rad == pytest.approx(-left.turn_rad, rel=1e-9)
    for e in (left, right):
        assert e.distance_m < 1e-4
    assert name_effect(left) == f"turn left {abs(left.turn_deg):.0f}°"
    assert name_effect(right) == f"turn right {abs(right.turn_deg):.0f}°"
    assert 85 < left.turn_deg < 95


def test_turn_is_unwrapped_and_matches_the_ramped_angle_at_full_speed():
    e = measure_effect(constant(-1, 1))  # omega = 10 rad/s: more than one and a half turns
    assert e.turn_rad > 2 * math.pi
    assert e.turn_rad == pytest.approx(turn_angle(1.0), rel=0.03)


def test_the_field_is_empty_near_the_centre_and_a_long_run_is_flagged():
    q = empty_field(P)
    assert q.box_start_radius > 4.5 and q.robot_mass == P.robot_mass and q.dt == P.dt
    # a quarter turn left, then 1 s straight north: in the default world this runs into the
    # box 1 m north of the centre (bearing 90°); in the empty field it meets nothing
    path = np.vstack([constant(-0.16, 0.16), constant(1, 1)])
    e = measure_effect(path)
    assert not e.obstructed and e.turn_deg > 80 and e.sideways_m > 1.0
    assert measure_effect(constant(1, 1, 150)).obstructed  # 4.8 m east: into the wall


def test_bad_actions_are_rejected():
    with pytest.raises(ValueError, match=r"shape \(l, 2\)"):
        measure_effect(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        measure_effect(constant(2, 2, 5))


# ------------------------------------------------------------------ grouping
def test_identical_and_perturbed_fragments_group_together_different_ones_apart():
    rng = np.random.default_rng(1)
    fwd = constant(0.8, 0.8)
    noisy = np.clip(fwd + rng.normal(0, 0.02, fwd.shape), -1, 1)
    arrays = [fwd, fwd.copy(), noisy, constant(-0.8, -0.8), constant(-0.16, 0.16),
              constant(0.16, -0.16), constant(0.4, 0.8)]
    effects = measure_effects(arrays)
    groups = group_effects(effects)
    assert groups == [[0, 1, 2], [3], [4], [5], [6]]
    assert group_effects(effects) == groups  # deterministic
    backwards = group_effects(effects[::-1])
    n = len(effects)
    assert sorted(sorted(n - 1 - i for i in g) for g in backwards) == sorted(groups)


def effect(forward=0.0, sideways=0.0, turn_deg=0.0):
    return Effect(forward, sideways, math.radians(turn_deg), 1.0, 50)


def test_grouping_uses_the_documented_scales_around_a_leader_not_a_grid():
    assert group_effects([effect(0.0), effect(0.24)]) == [[0, 1]]
    assert group_effects([effect(0.0), effect(0.26)]) == [[0], [1]]
    assert group_effects([effect(turn_deg=0), effect(turn_deg=29)]) == [[0, 1]]
    assert group_effects([effect(turn_deg=0), effect(turn_deg=31)]) == [[0], [1]]
    # 0.24 and 0.26 m straddle a 0.25 m cell edge, but lie 0.02 m apart: one group
    assert group_effects([effect(0.24), effect(0.26)]) == [[0, 1]]
    # a member joins its nearest leader, not the first one in reach
    assert group_effects([effect(0.0), effect(0.4), effect(0.22)]) == [[0], [1, 2]]
    wide = ActionSetParams(forward_scale_m=1.0)
    assert group_effects([effect(0.0), effect(0.9)], wide) == [[0, 1]]


def test_rules_are_validated():
    with pytest.raises(ValueError, match="turn_scale_deg must be a finite number > 0"):
        ActionSetParams(turn_scale_deg=0)
    with pytest.raises(ValueError, match="stay_m"):
        ActionSetParams(stay_m=float("nan"))


# ------------------------------------------------------------------ naming
@pytest.mark.parametrize("e, name", [
    (effect(0.05, 0.02, 3), "stay"),
    (effect(1.23, 0.05, 2), "forward 1.2 m"),
    (effect(-0.8, 0.0, -5), "backward 0.8 m"),
    (effect(1.0, 0.4, 0), "forward 1.0 m, 0.4 m left"),
    (effect(0.02, 0.01, 88), "turn left 88°"),
    (effect(0.1, -0.1, -95), "turn right 95°"),
    (effect(0.5, 0.33, 45), "arc left 0.6 m / 45°"),
    (effect(-0.5, 0.33, -45), "backward arc right 0.6 m / 45°"),
    (effect(0.0, 0.0, 400), "turn left 400°"),
])
def test_names_follow_the_documented_thresholds(e, name):
    assert name_effect(e) == name


# ------------------------------------------------------------------ the set
def fake_trial(fragments, seed=0, name="A'"):
    """A TrialResult holding only a final U_I (the rest is empty)."""
    frags = [{"id": i, "actions": a, "u": u, "v": v, "plays": plays, "born_step": 10 * i}
             for i, (a, u, v, plays) in enumerate(fragments)]
    return TrialResult(config=Config(name=name), seed=seed, resets=1, steps_per_reset=100,
                       sample_every=10, discoveries=np.zeros((0, 2), np.int64),
                       initial_bins=np.zeros(1, np.int64), poses=np.zeros((1, 10, 3), np.float32),
                       box_travel=np.zeros((1, 3)), box_wall_distance=np.zeros((1, 3)),
                       ui_size=np.zeros((1, 2), np.int64), fragments=frags, n_discarded=0)


def test_base_action_set_counts_credit_and_plays_per_group():
    fwd = constant(0.8, 0.8)
    trial = fake_trial([(fwd, 250, 10, 5),                    # id 0
                        (constant(-0.16, 0.16), 350, 0, 7),  # id 1: turn left
                        (fwd.copy(), 100, 30, 2),            # id 2: forward again
                        (constant(-0.8, -0.8), 50, 60, 1)])  # id 3: backward, most credit
    s = base_action_set(trial)
    assert [b.count for b in s] == [1, 2, 1]
    assert [b.credit_share for b in s] == [0.6, 0.4, 0.0]  # most credit first
    back, forward, turn = s.base_actions
    assert forward.plays == 7 and forward.u == 350 and forward.v == 40
    assert forward.members == ((0, 0), (0, 2))  # the most played (id 0) represents it
    assert back.name.startswith("backward") and turn.name.startswith("turn left")
    assert measure_effect(forward.actions) == forward.effect
    assert s.sources[0]["seed"] == 0 and s.sources[0]["n_fragments"] == 4
    assert s.sources[0]["measured_in"]["box_start_radius"] == empty_field().box_start_radius
    table = format_table(s)
    assert len(table.splitlines()) == 1 + 2 + 3 + 1
    assert "60.0%" in table and forward.name in table


def test_two_trials_pool_and_names_are_unique():
    a = fake_trial([(constant(0.8, 0.8), 10, 1, 3)], seed=0)
    b = fake_trial([(constant(0.8, 0.8), 10, 1, 4), (constant(0.8, 0.9), 10, 0, 1)], seed=1)
    s = base_action_set([a, b], rules=ActionSetParams(turn_scale_deg=1.0))
    assert len(s.sources) == 2 and s.base_actions[0].members[0] == (1, 0)  # 4 plays lead
    assert len(set(s.names)) == len(s)
    assert s.get(s.names[0]) is s.base_actions[0]
    with pytest.raises(KeyError):
        s.get("fly")


def test_an_empty_u_i_gives_an_empty_set():
    s = base_action_set(fake_trial([]))
    assert len(s) == 0 and "no base actions" in format_table(s)


def test_the_set_as_a_fragment_set_is_its_representatives():
    fwd = constant(0.8, 0.8)
    trial = fake_trial([(fwd, 250, 10, 5), (constant(-0.16, 0.16), 350, 0, 7),
                        (fwd.copy(), 100, 30, 2), (constant(-0.8, -0.8), 50, 60, 1)])
    s = base_action_set(trial)
    fs = s.fragment_set("A")
    assert isinstance(fs, FragmentSet) and fs.name == "A" and len(fs) == len(s) == 3
    assert fs.labels == tuple(s.names)
    assert fs.sources == (3, 0, 1)  # backward (id 3), forward led by id 0, turn (id 1)
    assert all(np.array_equal(a, b.actions) for a, b in zip(fs.fragments, s))
    assert all(not a.flags.writeable for a in fs.fragments)
    assert FragmentSet.of(s).sources == fs.sources  # the one conversion, whatever comes in
    assert FragmentSet.of(fs) is fs
    with pytest.raises(ValueError, match="holds no fragment"):
        base_action_set(fake_trial([])).fragment_set()


def test_fragment_set_of_lists_dicts_and_trials():
    a, b = constant(0.1, 0.2, 3), constant(-1, 1, 5)
    fs = FragmentSet.of([a, b])
    assert fs.lengths.tolist() == [3, 5] and fs.sources == (-1, -1)
    assert fs.labels == ("fragment 0", "fragment 1")
    assert FragmentSet.of(fake_trial([(a, 1, 0, 1), (b, 1, 0, 1)])).sources == (0, 1)
    assert FragmentSet.of([{"id": 7, "actions": b}]).sources == (7,)
    with pytest.raises(TypeError, match="single"):
        FragmentSet.of(a)
    for bad, what in (([], "holds no fragment"), ([np.zeros((0, 2))], "fragment 0 must have shape"),
                      ([a, np.full((2, 2), 1.5)], "fragment 1: wheel commands")):
        with pytest.raises(ValueError, match=what):
            FragmentSet.of(bad)


def test_json_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(7)
    arrays = [np.clip(rng.normal(0, 0.5, (L, 2)), -1, 1) for _ in range(5)]
    for a in arrays:
        a[0, 0] = -0.0
        a[3] = [1 / 3, math.nextafter(0.5, 1)]
    trial = fake_trial([(a, 50 * (i + 1), 7 * i, i + 1) for i, a in enumerate(arrays)])
    s = base_action_set(trial)
    path = s.save(tmp_path / "sub" / "actions.json")
    loaded = BaseActionSet.load(path)
    assert loaded == s
    for b, c in zip(s, loaded):
        assert c.actions.dtype == np.float64 and c.actions.tobytes() == b.actions.tobytes()
        assert c.effect == b.effect and c.members == b.members and c.name == b.name
        assert np.signbit(c.actions[0, 0]) and c.actions[3, 1] == math.nextafter(0.5, 1)
    assert loaded.save(tmp_path / "again.json").read_text() == path.read_text()
    assert json.loads(path.read_text())["format"] == "sandbox.BaseActionSet/1"
    assert not [p for p in (tmp_path / "sub").iterdir() if p.name != "actions.json"]  # no temp left


def test_equality_sees_one_ulp():
    b = base_action_set(fake_trial([(constant(0.5, 0.5, 10), 10, 1, 1)])).base_actions[0]
    a = b.actions.copy()
    a[4, 1] = np.nextafter(a[4, 1], 1.0)
    other = BaseAction(**{**{f: getattr(b, f) for f in b.__dataclass_fields__}, "actions": a})
    assert other != b
    with pytest.raises(ValueError):
        b.actions[0, 0] = 1.0  # read-only


def test_loading_something_else_is_a_clear_error(tmp_path):
    (tmp_path / "x.json").write_text('{"format": "sandbox.TrialResult/1"}')
    with pytest.raises(ValueError, match="not a base action set"):
        BaseActionSet.load(tmp_path / "x.json")


def test_gif_of_the_set(tmp_path):
    from PIL import Image
    s = base_action_set(fake_trial([(constant(0.8, 0.8, 10), 10, 1, 2),
                                    (constant(-0.5, 0.5, 10), 10, 1, 1)]))
    path = action_set_gif(s, tmp_path / "set.gif", every=5, dpi=30)
    with Image.open(path) as gif:
        assert gif.n_frames == 2 * (16 + 2 + 10)  # a 16-frame title card, ceil(10 / 5) frames, 10 of pause


# ------------------------------------------------------------------ command line
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    assert main(["run", "--algorithm", "A'", "--resets", "2", "--steps-per-reset", "3000",
                 "--trials", "1", "--workers", "1", "--out", str(out)]) == 0
    return out


def test_cli_prints_the_table_and_writes_the_json(tiny_run, capsys):
    capsys.readouterr()
    out = tiny_run / "actions.json"
    assert main(["actions", "--from", str(tiny_run), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    s = BaseActionSet.load(out)
    trial = TrialResult.load(tiny_run / "A__seed0")
    assert sum(b.count for b in s) == len(trial.fragments)
    assert s.sources[0]["file"] == str(tiny_run / "A__seed0") and s.sources[0]["name"] == "A'"
    assert printed.startswith(format_table(s))
    assert f"from {len(trial.fragments)} kept fragment(s)" in printed and str(out) in printed
    for b in s:
        assert b.name in printed
    # again, with actions.json now in the folder: it is not taken for a trial
    assert main(["actions", "--from", str(tiny_run), "--seed", "0", "--out", str(out)]) == 0
    assert BaseActionSet.load(out) == s


@pytest.mark.parametrize("case, must_name", [
    ("missing", "--from must be a folder of trial results"),
    ("empty", "--from must hold trial results"),
    ("seed", "--seed 5 matches no trial"),
    ("unwritable", "--out must be a writable file path"),
    ("folder", "--out must be a file path, got the folder"),
])
def test_cli_bad_input_exits_2_with_one_line(tiny_run, tmp_path, capsys, case, must_name):
    source, out, extra = tiny_run, tmp_path / "actions.json", []
    if case == "missing":
        source = tmp_path / "nowhere"
    elif case == "empty":
        source = tmp_path / "empty"
        source.mkdir()
        (source / "notes.json").write_text("{}")
    elif case == "seed":
        extra = ["--seed", "5"]
    elif case == "unwritable":
        (tmp_path / "file").write_text("not a folder")
        out = tmp_path / "file" / "actions.json"
    elif case == "folder":
        out = tmp_path
    capsys.readouterr()
    assert main(["actions", "--from", str(source), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert must_name in err and err.startswith("sandbox actions: error:")
    assert len(err.strip().splitlines()) == 1, err
    assert case == "folder" or not out.exists()


def test_cli_no_traceback_from_a_real_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sandbox", "actions", "--from", str(tmp_path / "x"),
                           "--out", str(tmp_path / "a.json")], capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"sandbox actions: error: --from must be a folder of trial results, "
        f"got {str(tmp_path / 'x')!r} (no such folder)"]


def test_a_store_of_summaries_rebuilds_the_same_set_as_the_trials(tmp_path):
    """The compact summaries keep the final U_I, so `actions --from figures/data/trials`
    gives the set the full results give; only config "A" of A's reading is pooled from a store."""
    from sandbox.analysis import summarize
    from sandbox.experiment import run_trial, setting
    from sandbox.records import Job
    from sandbox.store import Store
    store = Store(tmp_path / "trials")
    configs = [setting("original").config("A", name="A"), setting("original").config("random")]
    results = {}
    for config in configs:
        result = run_trial(config, 3, resets=1, steps_per_reset=3000)
        store.save(Job(config, 3, 1, 3000), summarize(result))
        results[config.name] = result
    assert results["A"].fragments, "the trial should keep fragments"
    files = trial_files(tmp_path / "trials")
    assert len(files) == 1
    from_store = base_action_set(load_trials(files))
    direct = base_action_set(results["A"])
    assert [b.name for b in from_store] == [b.name for b in direct]
    for a, b in zip(from_store, direct):
        np.testing.assert_array_equal(a.actions, b.actions)


def test_a_store_never_pools_a_trials_of_two_readings(tmp_path):
    """A store holds A under its reading and under protocol 1's (both named "A"): `actions`
    takes A's reading unless ``--discard`` names another, and names a reading it lacks."""
    from sandbox.analysis import summarize
    from sandbox.experiment import run_trial, setting
    from sandbox.records import Job
    from sandbox.store import Store
    store = Store(tmp_path / "trials")
    for discard in ("lifetime_rate", "base_rate"):
        config = setting("original").config("A", name="A", discard=discard)
        store.save(Job(config, 3, 1, 3000), summarize(run_trial(config, 3, resets=1, steps_per_reset=3000)))
    readings = {d: [json.loads(f.with_name(f.name + ".json").read_text())["explorer"]["discard"]
                    for f in trial_files(store.folder, discard=d)] for d in (None, "base_rate")}
    assert readings == {None: ["lifetime_rate"], "base_rate": ["base_rate"]}
    with pytest.raises(ValueError, match=r"--discard noise_rate: .* holds no A trial of that reading "
                                         r"\(it holds: base_rate, lifetime_rate\)"):
        trial_files(store.folder, discard="noise_rate")


# ------------------------------------------------------------------ damaged or mixed trials
def copy_trial(src_stem, dst_stem):
    import shutil
    for suffix in (".json", ".npz"):
        shutil.copy(f"{src_stem}{suffix}", f"{dst_stem}{suffix}")


def actions_error(source, tmp_path, capsys):
    capsys.readouterr()
    code = main(["actions", "--from", str(source), "--out", str(tmp_path / "actions.json")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("sandbox actions: error:") and "--from" in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "actions.json").exists()
    return err


@pytest.mark.parametrize("damage", ["json garbage", "npz truncated", "npz missing"])
def test_cli_a_damaged_trial_is_one_line_naming_the_file(tiny_run, tmp_path, capsys, damage):
    source = tmp_path / "run"
    source.mkdir()
    copy_trial(tiny_run / "A__seed0", source / "A__seed0")
    copy_trial(tiny_run / "A__seed0", source / "A__seed1")  # a second, sound trial
    if damage == "json garbage":
        bad = source / "A__seed1.json"
        bad.write_text('{"format": "sandbox.TrialResult/1", "seed"')
    elif damage == "npz truncated":
        bad = source / "A__seed1.npz"
        bad.write_bytes(bad.read_bytes()[:100])
    else:
        bad = source / "A__seed1.npz"
        bad.unlink()
    assert str(bad.name) in actions_error(source, tmp_path, capsys)


def test_cli_an_edited_stored_summary_is_caught_by_its_checksum(tmp_path, capsys):
    from sandbox.analysis import summarize
    from sandbox.experiment import run_trial, setting
    from sandbox.records import Job
    from sandbox.store import Store
    store = Store(tmp_path / "trials")
    config = setting("original").config("A", name="A")
    job = Job(config, 3, 1, 3000)
    store.save(job, summarize(run_trial(config, 3, resets=1, steps_per_reset=3000)))
    npz = store.folder / f"{job.key}.npz"
    with np.load(npz) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["fragment_actions"] = -arrays["fragment_actions"]  # a valid file, other moves
    np.savez_compressed(npz, **arrays)
    assert npz.name in actions_error(store.folder, tmp_path, capsys)


def test_cli_actions_refuses_to_pool_trials_of_different_sizes(tiny_run, tmp_path, capsys):
    from sandbox.experiment import run_trial
    source = tmp_path / "run"
    source.mkdir()
    copy_trial(tiny_run / "A__seed0", source / "A__seed0")  # 2 x 3000
    trial = TrialResult.load(tiny_run / "A__seed0")
    run_trial(trial.config, 1, resets=1, steps_per_reset=3000).save(source / "A__seed1")
    err = actions_error(source, tmp_path, capsys)
    assert "different sizes" in err and "2 x 3000" in err and "1 x 3000" in err


def test_cli_run_refuses_to_overwrite_a_trial_of_another_size_before_computing(
        tiny_run, tmp_path, capsys, monkeypatch):
    import sandbox.reproduce
    out = tmp_path / "run"
    out.mkdir()
    copy_trial(tiny_run / "A__seed0", out / "A__seed0")
    before = (out / "A__seed0.npz").read_bytes()

    def no_computing(*args, **kwargs):
        raise AssertionError("run computed before refusing")
    monkeypatch.setattr(sandbox.reproduce, "run_trials", no_computing)
    capsys.readouterr()
    assert main(["run", "--algorithm", "A'", "--resets", "1", "--steps-per-reset", "3000",
                 "--trials", "1", "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "--out" in err and str(out / "A__seed0.json") in err
    assert "2 x 3000" in err and "1 x 3000" in err
    assert (out / "A__seed0.npz").read_bytes() == before


def test_cli_run_removes_stale_temporary_files(tmp_path):
    import os
    import time
    out = tmp_path / "run"
    out.mkdir()
    stale = out / ".A__seed0.npz.x1y2z3w4.tmp"
    stale.write_bytes(b"half")
    os.utime(stale, (time.time() - 3600,) * 2)
    assert main(["run", "--algorithm", "random", "--resets", "1", "--steps-per-reset", "200",
                 "--trials", "1", "--workers", "1", "--out", str(out)]) == 0
    assert not stale.exists() and (out / "Random_seed0.json").exists()
