"""The command line: bad input is one clear line and exit code 2; a run writes what it prints."""

import subprocess
import sys

import numpy as np
import pytest

from sandbox.cli import main
from sandbox.experiment import TrialResult, run_trial, setting

TINY = ["--resets", "2", "--steps-per-reset", "1500"]


@pytest.mark.parametrize("args, must_name", [
    (["--algorithm", "A", "--rr", "1.5"], "r_r must be in [0, 1]"),
    (["--algorithm", "A", "--rr", "-0.1"], "r_r must be in [0, 1]"),
    (["--algorithm", "A", "--lu", "0"], "l_u must be"),
    (["--algorithm", "A", "--lmin", "60"], "l_min must be <= l_max"),
    (["--algorithm", "A", "--w", "2"], "w must be in [0, 1]"),
    (["--algorithm", "A", "--resets", "0"], "resets must be an integer in [1, 10,000]"),
    (["--algorithm", "A", "--steps-per-reset", "-5"], "steps_per_reset must be an integer in [1, 1,000,000]"),
    (["--algorithm", "A", "--trials", "0"], "trials must be an integer in [1, 10,000]"),
    (["--algorithm", "A", "--workers", "0"], "workers must be an integer in [1, 256]"),
    (["--algorithm", "B"], "invalid choice: 'B'"),
    (["--algorithm", "A", "--discard", "sometimes"], "invalid choice: 'sometimes'"),
    (["--algorithm", "A", "--rr", "lots"], "invalid float value: 'lots'"),
    (["--algorithm", "A", "--setting", "fast"], "setting must be one of original, "),
])
def test_bad_arguments_exit_2_with_one_line(tmp_path, capsys, args, must_name):
    with pytest.raises(SystemExit) as stop:
        code = main(["run", *args, "--out", str(tmp_path / "out")])
        raise SystemExit(code)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert must_name in err
    assert len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_unwritable_out_is_a_clear_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["run", "--algorithm", "A", *TINY, "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err
    assert "--out must be a writable folder" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("command", [["reproduce", "--scale", "quick"],
                                     ["sweep", "--grid", "r_r=0.1"],
                                     ["run", "--algorithm", "A"]])
def test_every_command_with_a_setting_rejects_an_unknown_one(tmp_path, capsys, command):
    assert main([*command, "--setting", "moon", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "setting must be one of original" in err and len(err.strip().splitlines()) == 1


def test_run_on_a_named_setting_stores_its_world(tmp_path):
    out = tmp_path / "o"
    assert main(["run", "--algorithm", "random", *TINY, "--setting", "periods-positive-dc",
                 "--out", str(out)]) == 0
    saved = TrialResult.load(out / "Random_seed0")
    assert saved.config.world.motor == "dc" and saved.config.world.solver_iterations == 5
    assert saved.config.explorer.coefficients == "positive"
    again = run_trial(setting("periods-positive-dc").config("random"), 0, resets=2, steps_per_reset=1500)
    np.testing.assert_array_equal(saved.poses, again.poses)


def test_no_traceback_from_a_real_process(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "sandbox", "run", "--algorithm", "A", "--rr", "7",
                           "--out", str(tmp_path)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "r_r must be in [0, 1], got 7" in proc.stderr


def test_run_writes_results_that_match_the_python_api(tmp_path, capsys):
    out = tmp_path / "runs"
    assert main(["run", "--algorithm", "random", *TINY, "--trials", "2", "--seed", "5",
                 "--workers", "2", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "Random: final cover rate" in printed and "mean" in printed and "world (Random only)" in printed
    saved = TrialResult.load(out / "Random_seed6")
    again = run_trial("random", seed=6, resets=2, steps_per_reset=1500)
    np.testing.assert_array_equal(saved.poses, again.poses)
    np.testing.assert_array_equal(saved.discoveries, again.discoveries)
    assert f"{again.final_cover_rate:.4f}" in printed


def _help(*command: str) -> str:
    import os
    return subprocess.run([sys.executable, "-m", "sandbox", *command, "--help"], capture_output=True,
                          text=True, env={**os.environ, "COLUMNS": "400"}, check=True).stdout


def test_help_says_what_runs_not_how_the_code_is_split():
    top = _help()
    assert "Parsing only" not in top and "only parses" not in top
    assert "Random, A and A'" in _help("demo")
    assert "about 28 min on 2 cores" in _help("reproduce")  # docs/results.md's measured 1663 s
    assert "(default 200, the paper's)" in _help("run")


def test_reproduce_prints_where_it_wrote_on_stdout(redrawn_reproduction):
    assert redrawn_reproduction.code == 0
    assert redrawn_reproduction.stdout.strip() == f"figures, Table 2 and summary.json written to {redrawn_reproduction.out}/"


def test_a_full_disk_is_one_line_and_exit_1(tmp_path, capsys, monkeypatch):
    import errno

    import sandbox.files as files

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(files.tempfile, "mkstemp", full)
    assert main(["run", "--algorithm", "random", *TINY, "--workers", "1", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "No space left on device" in err[0] and "Random_seed0" in err[0] and "sandbox run: error:" in err[0]
