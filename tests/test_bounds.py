"""Every size a user types is bounded: a slip is one line and exit 2, in a small process,
before anything is allocated, computed or created (sandbox/limits.py)."""

import os
import resource
import subprocess
import sys
import time

import pytest

from sandbox.experiment import run_trial
from sandbox.limits import MAX_SEED, check_seed

# Each of these allocated, ran or wrote before it failed (or did not fail at all).
SLIPS = [
    (["run", "--algorithm", "A", "--seed", "-1", "--out", "{o}"], "seed must be an integer in [0,"),
    (["run", "--algorithm", "A", "--resets", "99999999999999", "--out", "{o}"],
     "resets must be an integer in [1, 10,000]"),
    (["run", "--algorithm", "A", "--steps-per-reset", "1000000000000", "--out", "{o}"],
     "steps_per_reset must be an integer in [1, 1,000,000]"),
    (["run", "--algorithm", "A", "--trials", "100000000000", "--out", "{o}"],
     "trials must be an integer in [1, 10,000]"),
    (["run", "--algorithm", "A", "--lmax", "5000", "--out", "{o}"], "l_max must be an integer in [1, 1,000]"),
    (["run", "--algorithm", "A", "--resets", "10000", "--steps-per-reset", "1000000", "--out", "{o}"],
     "resets x steps_per_reset must be <= 100,000,000"),
    (["gif", "--seconds", "1e9", "--out", "{o}/x.gif"], "seconds must be in [0.02, 600]"),
    (["downstream", "--scale", "quick", "--episodes", "100000000000", "--out", "{o}", "--cache", "{o}/c"],
     "--episodes must be an integer in [1, 100,000]"),
    (["downstream", "--scale", "quick", "--seeds", "100000000000", "--out", "{o}", "--cache", "{o}/c"],
     "--seeds must be an integer in [1, 1,000]"),
    (["run", "--algorithm", "A", "--out", ""], "argument --out: must not be empty"),
    (["reproduce", "--out", ""], "argument --out: must not be empty"),
    (["gif", "--out", "{o}/x.png"], "--out must be a file ending in .gif"),
    (["reproduce", "--out", "{o}", "--scheduler", "nowhere"], "scheduler must be an address"),
    (["downstream", "--scale", "quick", "--out", "{o}", "--cache", "/dev/null/c"],
     "--cache must be a writable folder"),
    (["claims", "--out", "{o}", "--store", "/dev/null/s"], "--store must be a writable folder"),
    (["run", "--algorithm", "A", "--workers", "99999", "--out", "{o}"], "workers must be an integer in [1, 256]"),
    (["demo", "--workers", "0"], "workers must be an integer in [1, 256]"),
    # issue 19: sizes a sweep, a GIF or a swept field could still reach
    (["sweep", "--grid", "n_k=100000000", "--out", "{o}"], "n_k must be an integer in [0, 100]"),
    (["sweep", "--grid", "grace_plays=1000000000", "--out", "{o}"],
     "grace_plays must be an integer in [1, 10,000]"),
    (["sweep", "--grid", "r_r=" + ",".join(f"{i / 1000:g}" for i in range(1001)),
      "--grid", "l_u=" + ",".join(map(str, range(1, 1001))), "--out", "{o}"],
     "grid must have at most 10,000 cells (the product of the numbers of values), got 1,001,000"),
    (["sweep", "--grid", "l_u=" + ",".join(map(str, range(1, 101))), "--trials", "1000", "--out", "{o}"],
     "cells x seeds must be at most 10,000 trials, got 100 x 1,000"),
    (["gif", "--learned-episodes", "0", "--seconds", "600", "--every", "1", "--dpi", "300",
      "--out", "{o}/x.gif"], "frames x pixels must be <= 1,000,000,000"),
    (["run", "--algorithm", "A", "--setting", "", "--out", "{o}"], "setting must be one of original,"),
    (["run", "--algorithm", "random", "--rr", "0.5", "--out", "{o}"],
     "--rr would do nothing for --algorithm random (it never extracts): leave it out"),
    (["run", "--algorithm", "A'", "--discard", "base_rate", "--out", "{o}"],
     "--discard would do nothing for --algorithm A' (it never discards): leave it out"),
    (["run", "--algorithm", "A", "--w", "-inf", "--out", "{o}"], "w must be in [0, 1], got -inf"),
    # issue 19, item 10: a bad --from leaves no folder of --out behind
    (["actions", "--from", "{o}/none", "--out", "{o}/deep/new/a.json"], "--from must be a folder of trial results"),
]


@pytest.mark.parametrize("args, message", SLIPS, ids=[" ".join(a[:3]) for a, _ in SLIPS])
def test_a_slip_is_one_line_in_a_small_quick_process(tmp_path, args, message):
    out = tmp_path / "out"
    argv = [a.replace("{o}", str(out)) for a in args]
    started = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", _MEASURED, sys.executable, "-m", "sandbox", *argv],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60)
    elapsed = time.perf_counter() - started
    *lines, peak_kb = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and message in lines[0], proc.stderr
    assert proc.stdout == ""
    assert os.listdir(tmp_path) == [], "created something before every input was checked"
    assert int(peak_kb) < 200_000, f"peak {peak_kb} KB"
    assert elapsed < 20  # generous: refused before any computation (the 2 s target: the notes)


# runs argv[1:] and prints the child's peak resident memory (KB) as the last line of stderr
_MEASURED = ("import resource, subprocess, sys; code = subprocess.run(sys.argv[1:]).returncode; "
             "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr); "
             "sys.exit(code)")


def test_run_trial_refuses_a_negative_seed():
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 4,294,967,295\], got -1"):
        run_trial("random", -1, resets=1, steps_per_reset=10)


def test_the_last_seed_of_many_trials_is_bounded_too():
    assert check_seed(MAX_SEED) == MAX_SEED
    check_seed(MAX_SEED - 2, trials=3)
    with pytest.raises(ValueError, match="the last of 3 trials"):
        check_seed(MAX_SEED - 1, trials=3)


@pytest.mark.parametrize("command, shown", [
    (["run"], ["1-10,000 (default 200", "1-1,000,000 (default 50,000", "0-4,294,967,295"]),
    (["sweep"], ["1-10,000 (default 200", "1-10,000 (default 3)"]),
    (["gif"], ["0.02-600 (default 30)", "0-10,000 (default 20)"]),
    (["downstream"], ["1-1,000 (default: paper 10", "1-100,000 (default: paper 400"]),
])
def test_help_shows_the_bounds_and_defaults(command, shown):
    text = subprocess.run([sys.executable, "-m", "sandbox", *command, "--help"], capture_output=True,
                          text=True, env={**os.environ, "COLUMNS": "400"}).stdout
    for piece in shown:
        assert piece in text, (piece, text)


def test_the_gym_env_bounds_its_picture():
    from sandbox.studies.gym import BoxPushEnv
    with pytest.raises(ValueError, match=r"render_size must be an integer in \[16, 4,096\], got 20000"):
        BoxPushEnv(render_mode="rgb_array", render_size=20_000)



@pytest.mark.parametrize("args", [
    ["run", "--algorithm", "A", "--resets", "1", "--steps-per-reset", "10", "--out", "figures/data/trials"],
    ["run", "--algorithm", "A", "--resets", "1", "--steps-per-reset", "10", "--out", "figures"],
    ["sweep", "--grid", "r_r=0.5", "--resets", "1", "--steps-per-reset", "10", "--out", "figures/data"],
    ["actions", "--from", "figures/data/trials", "--out", "figures/new_set.json"],
], ids=lambda a: f"{a[0]} {a[-1]}")
def test_commands_that_record_nothing_never_write_into_a_manifest_folder(args):
    """Issue 19: run, sweep and actions wrote new files into figures/ (its committed trial
    store among them). A folder with a MANIFEST.json takes files only from its makers."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    before = sorted(p for d, _, files in os.walk(os.path.join(root, "figures")) for p in files)
    done = subprocess.run([sys.executable, "-m", "sandbox", *args], capture_output=True, text=True,
                          timeout=120, cwd=root)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "whose files come only from the commands its MANIFEST.json names" in done.stderr
    assert sorted(p for d, _, files in os.walk(os.path.join(root, "figures")) for p in files) == before
