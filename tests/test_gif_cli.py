"""``python -m sandbox gif``: a valid animated GIF with the promised number of frames; bad input
is one line and exit code 2."""

import math
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from sandbox import gifs
from sandbox.cli import main
from sandbox.experiment import record_episode

FAST = ["--learned-episodes", "0", "--dpi", "30"]


def frames(path) -> int:
    with Image.open(path) as im:
        assert im.format == "GIF"
        return im.n_frames


def test_gif_has_one_frame_per_every_steps(tmp_path, capsys):
    out = tmp_path / "robot.gif"
    assert main(["gif", "--algorithm", "random", "--seconds", "1", "--every", "5", *FAST,
                 "--out", str(out)]) == 0
    assert frames(out) == 10  # 1 s = 50 steps, every 5
    assert capsys.readouterr().out.strip() == str(out)
    with Image.open(out) as im:
        assert im.is_animated and im.info["loop"] == 0 and im.info["duration"] == 50  # 20 fps


def test_gif_after_learning_and_odd_sizes(tmp_path):
    out = tmp_path / "sub" / "learned.gif"
    assert main(["gif", "--algorithm", "A", "--seed", "3", "--seconds", "0.5", "--every", "3",
                 "--fps", "10", "--learned-episodes", "1", "--steps-per-reset", "500",
                 "--dpi", "30", "--out", str(out)]) == 0
    assert frames(out) == math.ceil(25 / 3)
    with Image.open(out) as im:
        assert im.info["duration"] == 100


def test_base_actions_plays_the_fragments_in_U_I(tmp_path):
    out = tmp_path / "base.gif"
    args = dict(seed=3, learned_resets=1, steps_per_reset=3000)
    assert main(["gif", "--algorithm", "A'", "--seconds", "0.1", "--every", "5", "--base-actions",
                 "--seed", "3", "--learned-episodes", "1", "--steps-per-reset", "3000",
                 "--dpi", "30", "--out", str(out)]) == 0
    kept = record_episode("A'", steps=5, **args).fragments
    assert kept, "the test needs a trial that keeps a fragment"
    # each fragment: 16 frames of its title card, ceil(l / every) frames, then 10 frames of
    # pause (render.fragment_gif)
    assert frames(out) == sum(16 + math.ceil(len(f["actions"]) / 5) + 10 for f in kept)


def _replays(*actions):
    from sandbox.effects import empty_field
    from sandbox.episodes import play_from_rest
    world = empty_field()
    return world, play_from_rest([np.asarray(a, float) for a in actions], world)


def test_base_action_captions_are_the_replays_measured_effect():
    """The caption names what the replay did, measured here from its start and end pose: a
    straight run forward by its displacement, a spin by its heading change."""
    straight, spin = np.full((50, 2), 0.8), np.tile([[-0.6, 0.6]], (40, 1))
    world, played = _replays(straight, spin)
    chosen = [{"id": 4, "u": 104_371, "v": 513, "plays": 2089, "actions": straight},
              {"id": 9, "u": 0, "v": 0, "plays": 0, "actions": spin}]
    labels, cards = gifs.base_action_captions(chosen, played, world)
    (x0, y0, h0), (x1, y1, h1) = played[0].path[0], played[0].path[-1]
    forward = (x1 - x0) * math.cos(h0) + (y1 - y0) * math.sin(h0)
    assert forward > 0.5 and labels[0] == f"base action 1/2: forward {forward:.1f} m (I_4, played 2,089x)"
    turn = math.degrees(played[1].path[-1][2] - played[1].path[0][2])
    assert turn > 15 and labels[1].startswith(f"base action 2/2: turn left {turn:.0f}°")
    assert cards[0].splitlines() == ["base action 1 of 2", f"forward {forward:.1f} m",
                                     "I_4, played 2,089 times",
                                     "w_i = v_i / u_i = 513 / 104,371 = 0.0049"]
    assert cards[1].endswith("w_i = v_i / u_i: not played yet")


def test_base_actions_are_replayed_in_the_empty_field(monkeypatch, tmp_path):
    """The replay's world has no box near the robot, so no caption claims a push that the
    picture (which draws no boxes) does not show."""
    from sandbox import render
    from sandbox.effects import empty_field
    seen = {}

    def capture(played, fragments, path, *, params, labels, **kwargs):
        seen.update(params=params, played=played, labels=labels)
        return path

    monkeypatch.setattr(render, "fragment_gif", capture)
    kept = [{"id": k, "u": 100, "v": 1, "plays": 2, "actions": np.full((50, 2), 1.0)} for k in range(3)]
    gifs.fragments_gif(kept, tmp_path / "b.gif")
    assert seen["params"] == empty_field()
    assert not any(p.touched_a_box for p in seen["played"])
    assert not any("box" in label for label in seen["labels"])


def test_the_front_door_plays_U_I_most_played_first_and_arrays_as_given(monkeypatch, tmp_path):
    """gifs.fragments_gif, the one door for GIFs of fragments: U_I entries are sorted by u_i
    (ties by id), cut to max_fragments and replayed in the empty field; actuator arrays keep
    their order, their world and their labels."""
    from sandbox import render
    from sandbox.effects import empty_field
    from sandbox.world import WorldParams
    seen = {}

    def capture(played, fragments, path, *, params, labels, cards, **kwargs):
        seen.update(params=params, fragments=fragments, labels=labels, cards=cards, **kwargs)
        return path

    monkeypatch.setattr(render, "fragment_gif", capture)
    kept = [{"id": k, "u": u, "v": 1, "plays": 2, "actions": np.full((5 + k, 2), 0.5)}
            for k, u in enumerate((10, 30, 30, 20))]
    gifs.fragments_gif(kept, tmp_path / "u.gif", max_fragments=3, every=2, pause=4)
    assert [len(a) for a in seen["fragments"]] == [6, 7, 8]  # ids 1, 2 (u 30), then 3 (u 20)
    assert seen["params"] == empty_field() and seen["every"] == 2 and seen["pause"] == 4
    assert [label.split(":")[0] for label in seen["labels"]] == [f"base action {k}/3" for k in (1, 2, 3)]
    world = WorldParams(field_size=8.0)
    arrays = [np.full((4, 2), -0.5), np.full((3, 2), 0.5)]
    gifs.fragments_gif(arrays, tmp_path / "a.gif", params=world, labels=["x", "y"])
    assert seen["params"] == world and seen["labels"] == ["x", "y"] and seen["cards"] is None
    assert [len(a) for a in seen["fragments"]] == [4, 3]
    with pytest.raises(gifs.EmptyBaseActions):
        gifs.fragments_gif([], tmp_path / "e.gif")
    with pytest.raises(ValueError, match="max_fragments"):
        gifs.fragments_gif(arrays, tmp_path / "e.gif", max_fragments=0)


def test_side_by_side_records_A_and_Random_in_the_same_window(tmp_path, capsys):
    """One GIF, two panels; the window opens 5 s before the first discovery, and up to it A
    played exactly Random's pieces (the same seed: A draws no r_r number while U_I is empty)."""
    out = tmp_path / "pair.gif"
    assert main(["gif", "--side-by-side", "--seed", "0", "--learned-episodes", "0", "--start",
                 "discovery", "--seconds", "8", "--every", "40", "--steps-per-reset", "10000",
                 "--dpi", "30", "--out", str(out)]) == 0
    assert frames(out) == 10
    with Image.open(out) as im:
        assert im.size == (round(10.4 * 30), round(6.0 * 30))
    request = gifs.GifRequest(seed=0, learned_episodes=0, steps_per_reset=10_000, seconds=8,
                              side_by_side=True, start="discovery")
    a = record_episode("A", 0, steps=10_000)
    r = record_episode("random", 0, steps=10_000)
    first = min(int(a.discoveries[0]), int(r.discoveries[0]))
    assert gifs.window(request, [a, r]) == (first - 250, first + 150)
    np.testing.assert_array_equal(a.actions[:first + 1], r.actions[:first + 1])
    assert "warning" not in capsys.readouterr().err  # A plays I_0 soon after the discovery


def test_warns_in_one_line_when_U_I_gives_no_step(tmp_path, capsys):
    out = tmp_path / "first.gif"
    assert main(["gif", "--algorithm", "A", "--seconds", "1", *FAST, "--out", str(out)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: A's U_I is empty in the recorded window")
    assert frames(out) == 10  # it still writes the GIF
    assert main(["gif", "--algorithm", "A", "--seconds", "1", "--learned-episodes", "1",
                 "--steps-per-reset", "10000", "--dpi", "30", "--out", str(tmp_path / "l.gif")]) == 0
    assert capsys.readouterr().err == ""  # seed 0 holds I_0 after its first 200 s
    assert main(["gif", "--algorithm", "random", "--seconds", "1", *FAST,
                 "--out", str(tmp_path / "r.gif")]) == 0
    assert capsys.readouterr().err == ""  # Random has no U_I to warn about


def test_empty_U_I_is_one_line_exit_1(tmp_path, capsys):
    out = tmp_path / "none.gif"
    assert main(["gif", "--algorithm", "A", "--seconds", "0.1", "--base-actions", *FAST,
                 "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "U_I is empty" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_all_writes_the_three_figure_gifs(tmp_path):
    assert main(["gif", "--all", "--seconds", "0.2", "--every", "5", "--learned-episodes", "1",
                 "--steps-per-reset", "20000", "--seed", "4", "--dpi", "30",
                 "--out", str(tmp_path)]) == 0
    for name in gifs.FIGURE_GIFS:
        assert frames(tmp_path / name) >= 2


def test_python_api_matches_the_cli(tmp_path):
    request = gifs.GifRequest("random", seconds=0.4, every=4, learned_episodes=0, dpi=30)
    assert request.steps == 20
    assert frames(gifs.make_gif(request, tmp_path / "api.gif")) == 5


@pytest.mark.parametrize("args, must_name", [
    (["--seconds", "0"], "seconds must be in [0.02, 600]"),
    (["--seconds", "nan"], "seconds must be"),
    (["--every", "0"], "every must be an integer in [1, 1,000]"),
    (["--fps", "0"], "fps must be an integer in [1, 100]"),
    (["--dpi", "5000"], "dpi must be in [10, 300]"),
    (["--learned-episodes", "-1"], "learned_episodes must be an integer in [0, 10,000]"),
    (["--steps-per-reset", "0"], "steps_per_reset must be an integer in [1, 1,000,000]"),
    (["--seed", "-2"], "seed must be an integer in [0, 4,294,967,295]"),
    (["--max-fragments", "0"], "max_fragments must be an integer in [1, 100]"),
    (["--algorithm", "random", "--base-actions"], "base_actions needs an algorithm that extracts"),
    (["--algorithm", "B"], "invalid choice: 'B'"),
    (["--every", "many"], "invalid int value: 'many'"),
    (["--start", "later"], "must be a time in s or 'discovery'"),
    (["--start", "-1"], "start must be in [0, 970]"),
    (["--start", "1", "--steps-per-reset", "100"], "seconds must be <= one episode (2 s"),
    (["--side-by-side", "--algorithm", "random"], "side_by_side puts A or A' beside Random"),
    (["--side-by-side", "--all"], "--side-by-side writes one GIF"),
])
def test_bad_arguments_exit_2_with_one_line(tmp_path, capsys, args, must_name):
    out = tmp_path / "bad.gif"
    with pytest.raises(SystemExit) as stop:
        raise SystemExit(main(["gif", *args, "--out", str(out)]))
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert must_name in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_out_must_be_writable_and_a_file(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["gif", "--out", str(blocker / "x.gif")]) == 2
    assert main(["gif", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("--out must be" in line for line in err)


def test_no_traceback_from_a_real_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sandbox", "gif", "--every", "-3",
                           "--out", str(tmp_path / "x.gif")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip() == "sandbox gif: error: every must be an integer in [1, 1,000], got -3"
