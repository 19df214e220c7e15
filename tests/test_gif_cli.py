"""``python -m sandbox gif``: a valid animated GIF with the promised number of frames; bad input
is one line and exit code 2."""

import math
import subprocess
import sys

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
    # each fragment: ceil(l / every) frames, then 10 frames of pause (render.fragment_gif)
    assert frames(out) == sum(math.ceil(len(f["actions"]) / 5) + 10 for f in kept)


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
