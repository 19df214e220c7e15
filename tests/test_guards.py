"""Issue 28: every write guard compares RESOLVED paths, finds the MANIFEST.json of a folder's
parents, checks --store and --cache, and resolves default folders from the repository; a
file of the committed figures/ is replaced only by its documented command at full scale; a
MANIFEST is read against a schema. Each attempt runs as a real process in a private copy of
the repository, and ``git status`` of that copy must stay clean (sandbox/manifest.py)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LONG = "n" * 250  # a name of 250 bytes: the temporary file beside it would pass NAME_MAX


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    """A private copy of the package and figures/ as a git repository, with runs/fl ->
    ../figures and runs/fltrials -> ../figures/data/trials."""
    root = tmp_path_factory.mktemp("clone") / "repo"
    root.mkdir()
    for name in ("sandbox", "figures"):
        shutil.copytree(ROOT / name, root / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", root)
    git = ["git", "-c", "user.email=t@t", "-c", "user.name=t"]
    subprocess.run([*git, "init", "-q"], cwd=root, check=True)
    subprocess.run([*git, "add", "-A"], cwd=root, check=True)
    subprocess.run([*git, "commit", "-qm", "copy"], cwd=root, check=True)
    return root


@pytest.fixture
def clean(repo):
    """The copy as committed, with the symlinks of the issue; reset after the test."""
    (repo / "runs").mkdir()
    (repo / "runs" / "fl").symlink_to("../figures")
    (repo / "runs" / "fltrials").symlink_to("../figures/data/trials")
    (repo / "runs" / "lq").mkdir()
    (repo / "runs" / "lq" / "data").symlink_to("../../figures/data")  # a subfolder that leads in
    yield repo
    subprocess.run(["git", "checkout", "-q", "--", "."], cwd=repo, check=True)
    subprocess.run(["git", "clean", "-qfdx"], cwd=repo, check=True)


def sandbox(repo: Path, *args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(repo)}  # the copy's package, wherever it runs from
    return subprocess.run([sys.executable, "-m", "sandbox", *args], capture_output=True, text=True,
                          cwd=cwd or repo, env=env, timeout=120)


def status(repo: Path, where: str = "figures") -> str:
    return subprocess.run(["git", "status", "--porcelain", "--ignored", where], cwd=repo,
                          capture_output=True, text=True, check=True).stdout


def in_process(args) -> int:
    """``python -m sandbox ARGS`` inside this process: its exit code (argparse exits)."""
    from sandbox.cli import main
    try:
        return main(args)
    except SystemExit as stop:
        return stop.code


def one_line(done: subprocess.CompletedProcess, code: int = 2) -> str:
    err = done.stderr.strip()
    assert done.returncode == code and len(err.splitlines()) == 1, (done.returncode, done.stderr)
    assert "Traceback" not in err
    return err


TINY = ["--resets", "1", "--steps-per-reset", "10"]
COMMITTED = [
    ["run", "--algorithm", "random", *TINY, "--out", "runs/../figures/x"],
    ["run", "--algorithm", "random", *TINY, "--out", "runs/fl/x"],
    ["run", "--algorithm", "random", *TINY, "--out", "runs/fltrials"],
    ["sweep", "--grid", "r_r=0.5", *TINY, "--out", "runs/../figures/sw"],
    ["actions", "--from", "figures/data/trials", "--out", "runs/../figures/new.json"],
    ["gif", "--learned-episodes", "0", "--seconds", "0.1", "--out", "figures/new.gif"],
    ["gif", "--learned-episodes", "0", "--seconds", "0.1", "--out", "figures/gif_A_learned.GIF"],
    ["gif", "--learned-episodes", "0", "--seconds", "0.1", "--out", "runs/fl/gif_A_learned.gif"],
    ["reproduce", "--scale", "quick", "--out", "figures/sub"],
    ["reproduce", "--scale", "paper", "--out", "figures/data"],
    ["reproduce", "--scale", "quick", "--out", "runs/fl", "--replace"],
    ["reproduce", "--scale", "quick", "--out", "runs/lq"],
    ["slider-grid", "--scale", "quick", "--out", "figures"],
    ["slider-grid", "--scale", "quick", "--out", "figures", "--replace"],
    ["transfer", "--scale", "quick", "--store", "figures/store"],
    ["claims", "--store", "figures/data/trials"],
    ["slider-grid", "--scale", "quick", "--store", "figures/st"],
    ["downstream", "--scale", "quick", "--cache", "figures/cache"],
    ["downstream", "--scale", "quick", "--cache", "runs/fl/cache"],
    # --replace never lets a smaller run replace a committed file
    ["gif", "--all", "--out", "figures", "--seconds", "0.1", "--dpi", "10", "--replace"],
    ["gif", "--side-by-side", "--learned-episodes", "0", "--seconds", "0.1", "--dpi", "10",
     "--replace", "--out", "figures/gif_A_vs_random.gif"],
    ["downstream", "--scale", "quick", "--seeds", "1000", "--episodes", "100000", "--out", "figures",
     "--replace"],
]


@pytest.mark.parametrize("args", COMMITTED, ids=lambda a: " ".join(a[:1] + a[-3:]))
def test_no_spelling_reaches_the_committed_figures(clean, args):
    err = one_line(sandbox(clean, *args))
    assert ("whose files come only from the commands its MANIFEST.json names" in err
            or "would replace it" in err or "differs only in case" in err
            or "a link into" in err), err
    assert status(clean) == ""


def test_default_folders_are_the_repositorys_wherever_the_command_runs(clean):
    """`cd figures && reproduce --scale quick` wrote figures/runs/quick-figures/. Its default
    folder is the repository's runs/quick-figures: a file there stops it, which shows where
    it looked, and nothing is written below figures/."""
    (clean / "runs" / "quick-figures").write_text("a file where the default folder belongs")
    err = one_line(sandbox(clean, "reproduce", "--scale", "quick", cwd=clean / "figures"))
    assert f"{clean / 'runs' / 'quick-figures'}" in err and "is in the way" in err
    assert status(clean) == ""


@pytest.mark.parametrize("edit, why", [
    (lambda d: {"files": 5}, 'it must be an object with "files"'),
    (lambda d: [d], 'it must be an object with "files"'),
    (lambda d: d["files"]["summary.json"].update(size="big"), "the size of 'summary.json' has the wrong type"),
    (lambda d: d["files"]["summary.json"].update(size=float("nan")), "must be a finite number >= 0, got nan"),
    (lambda d: d["files"].update({"../x.png": d["files"]["summary.json"]}), "'../x.png' is not a name inside"),
    (lambda d: d["files"]["summary.json"].pop("kind") and None, "lacks kind"),
], ids=["files-5", "list", "size-big", "size-nan", "outside", "no-kind"])
def test_a_manifest_edited_by_hand_is_one_line_and_nothing_is_written(clean, edit, why):
    """`"size": NaN` let a quick reproduction rewrite 116 committed files; "big" or
    {"files": 5} gave a traceback. A quick reproduction's own folder is read the same way."""
    quick = clean / "runs" / "q"
    quick.mkdir()
    for folder in (clean / "figures", quick):
        doc = json.loads((ROOT / "figures" / "MANIFEST.json").read_text())
        changed = edit(doc)
        (folder / "MANIFEST.json").write_text(json.dumps(doc if changed is None else changed))
    for out in ("figures", "runs/q") if "nan" in why else ("runs/q",):
        err = one_line(sandbox(clean, "reproduce", "--scale", "quick", "--out", out, "--replace"))
        assert "MANIFEST.json cannot be read (" in err and why in err, err
    assert sorted(p.name for p in quick.iterdir()) == ["MANIFEST.json"]
    assert set(status(clean).split()) <= {"M", "figures/MANIFEST.json"}  # only the edit itself


@pytest.mark.parametrize("args", [
    ["run", "--algorithm", "A", "--out", f"runs/{LONG}"],
    ["reproduce", "--out", f"runs/{LONG}"],
    ["sweep", "--grid", "r_r=0.5", "--out", f"runs/{LONG}"],
    ["gif", "--out", f"runs/{LONG}.gif"],
    ["actions", "--from", f"runs/{LONG}", "--out", "runs/a.json"],
    ["downstream", "--scale", "quick", "--cache", f"runs/{LONG}"],
    ["transfer", "--scale", "quick", "--store", f"runs/{LONG}"],
    ["claims", "--out", f"runs/{LONG}"],
    ["slider-grid", "--scale", "quick", "--store", f"runs/{LONG}/s"],
    ["export", "--out", f"runs/{LONG}"],
], ids=lambda a: a[0])
def test_a_name_over_255_bytes_is_one_line(clean, args, capsys, monkeypatch):
    """ENAMETOOLONG was a traceback in all 11 commands (two as processes, all in one)."""
    monkeypatch.chdir(clean)
    if args[0] in ("run", "gif"):
        err = one_line(sandbox(clean, *args))
    else:
        assert in_process(args) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "a file name may have at most 241 bytes (the system's 255" in err


@pytest.mark.parametrize("args, message", [
    (["slider-grid", "--scale", "quick", "--workers", "0"], "--workers must be an integer in [1, 256], got 0"),
    (["slider-grid", "--scale", "quick", "--workers", str(10**22)], "--workers must be an integer in [1, 256]"),
    (["run", "--algorithm", "A", *TINY, "--worker-timeout", "nan", "--out", "runs/w"],
     "--worker-timeout would do nothing without --scheduler"),
    (["reproduce", "--worker-timeout", "-5"], "--worker-timeout would do nothing without --scheduler"),
    (["transfer", "--status", "--scheduler", "tcp://x:1"], "--scheduler would do nothing with --status"),
    (["transfer", "--status", "--replace"], "--replace would do nothing with --status"),
    (["gif", "--max-fragments", "3", "--out", "runs/x.gif"], "--max-fragments would do nothing without --base-actions"),
    (["gif", "--all", "--algorithm", "A'", "--out", "runs/g"], "--algorithm would do nothing with --all"),
], ids=lambda a: " ".join(a[:2]) if isinstance(a, list) else None)
def test_options_that_do_nothing_or_out_of_range_are_refused(clean, args, message, capsys, monkeypatch):
    """slider-grid --workers 0 was a traceback (checked after the CLI's error mapping); the
    others were accepted and did nothing. The first runs as a process, the rest in one."""
    monkeypatch.chdir(clean)
    if args[:4] == ["slider-grid", "--scale", "quick", "--workers"] and args[-1] == "0":
        err = one_line(sandbox(clean, *args))
    else:
        assert in_process(args) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1
    assert message in err
    assert not (clean / "runs" / "w").exists()


def test_transfer_status_is_a_read_only_query(clean):
    """It was refused by the write guard at paper scale (its out is figures/); now it only
    reads, creates nothing, and says what is stored."""
    done = sandbox(clean, "transfer", "--status")
    assert done.returncode == 0, done.stderr
    assert "source trials: 16 of 16 not stored yet" in done.stdout
    assert sorted(p.name for p in (clean / "runs").iterdir()) == ["fl", "fltrials", "lq"]
    assert status(clean) == ""


def test_transfer_checks_its_store_before_computing(clean):
    """store/runs a file: it computed a learning run, then died with FileExistsError."""
    store = clean / "runs" / "st"
    store.mkdir()
    (store / "runs").write_text("a file where the learning runs belong")
    err = one_line(sandbox(clean, "transfer", "--scale", "quick", "--store", str(store),
                           "--out", "runs/tq"))
    assert "--store must be a writable folder" in err and "is in the way" in err
    assert not (store / "trials").exists() and not (clean / "runs" / "tq").exists()


def test_a_run_folder_holds_one_run(clean):
    """A', --rr 0.5 and another size with new seeds were all added to an A folder, and
    `actions --from` pooled them. Now each is refused in one line; more seeds of the same
    run are welcome."""
    out = "runs/a"
    assert sandbox(clean, "run", "--algorithm", "A", *TINY, "--out", out).returncode == 0
    for other in (["--algorithm", "A'", *TINY], ["--algorithm", "A", "--rr", "0.5", *TINY],
                  ["--algorithm", "A", "--resets", "2", "--steps-per-reset", "10", "--seed", "5"]):
        err = one_line(sandbox(clean, "run", *other, "--out", out))
        assert "a trial of another run" in err and "a folder holds one run" in err, err
    more = sandbox(clean, "run", "--algorithm", "A", *TINY, "--trials", "2", "--out", out)
    assert more.returncode == 0, more.stderr
    assert sorted(p.name for p in (clean / out).glob("*.job.json")) == ["A_seed0.job.json",
                                                                        "A_seed1.job.json"]


def test_every_documented_full_scale_command_may_still_write_figures(monkeypatch, tmp_path):
    """The guard lets each file's own maker through (MANIFEST's command at full scale, into
    its default folders), from any working folder; it creates nothing."""
    from sandbox.studies.transfer.downstream_run import plan_downstream
    from sandbox.gifs import GifRequest, check_out
    from sandbox.manifest import COMMITTED, read
    from sandbox.studies.protocols import plan_protocol2
    from sandbox.reproduce import check_reproduce
    from sandbox.studies.slider_grid_maker import check_grid
    from sandbox.studies.transfer.study import FOLDERS, SCALES, producer
    monkeypatch.chdir(tmp_path)
    assert check_reproduce("paper", None, None) == COMMITTED
    assert plan_downstream("paper").out == COMMITTED
    assert check_grid("paper")[1] == COMMITTED / "data"
    assert plan_protocol2("medium", None, None, "map", None).out == COMMITTED
    assert FOLDERS.resolve("paper", producer=producer(SCALES["paper"], True))[0] == COMMITTED
    check_out(COMMITTED, folder=True, request=GifRequest(title_card=True))
    made = read(COMMITTED)["gif_A_vs_random.gif"]
    assert made.command.endswith("--seconds 60 --every 8 --fps 20 --dpi 100 --side-by-side --title-card "
                                 "--start discovery")
    check_out(COMMITTED / "gif_A_vs_random.gif", request=GifRequest(
        "A", learned_episodes=0, seconds=60, every=8, dpi=100, side_by_side=True, start="discovery",
        title_card=True))
    with pytest.raises(ValueError):  # the same GIF without its title card is a smaller run
        check_out(COMMITTED / "gif_A_vs_random.gif", request=GifRequest(
            "A", learned_episodes=0, seconds=60, every=8, dpi=100, side_by_side=True, start="discovery"))
    assert not any(tmp_path.iterdir())


def test_a_folder_where_a_file_belongs_stops_before_anything_runs(clean):
    """`mkdir runs/q/summary.json` before `reproduce --out runs/q` ended in a traceback."""
    from sandbox import manifest
    from sandbox.reproduce import producer
    out = clean / "runs" / "q"
    out.mkdir()
    (out / "table2_std.md").write_text("x")
    manifest.record(out, producer("quick"), [out / "table2_std.md"])
    doc = json.loads((out / "MANIFEST.json").read_text())
    doc["files"]["summary.json"] = doc["files"]["table2_std.md"]
    (out / "MANIFEST.json").write_text(json.dumps(doc))
    (out / "summary.json").mkdir()
    err = one_line(sandbox(clean, "reproduce", "--scale", "quick", "--out", "runs/q"))
    assert "holds a folder summary.json where its file belongs" in err
    assert sorted(p.name for p in out.iterdir()) == ["MANIFEST.json", "summary.json", "table2_std.md"]


def test_actions_discard_on_a_run_folder_is_refused(clean, capsys, monkeypatch):
    """--discard picks a reading among a store's trials; a run folder holds one run."""
    assert sandbox(clean, "run", "--algorithm", "A", *TINY, "--out", "runs/a").returncode == 0
    monkeypatch.chdir(clean)
    assert in_process(["actions", "--from", "runs/a", "--discard", "never", "--out", "runs/s.json"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--discard would do nothing for a folder of 'sandbox run --out'" in err and len(err.splitlines()) == 1
    assert not (clean / "runs" / "s.json").exists()
    assert in_process(["actions", "--from", "runs/a", "--out", "runs/s.json"]) == 0
