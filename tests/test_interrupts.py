"""Stopped, killed, full or busy: every way a run ends early leaves a folder that resumes, one
line of explanation, and no lock files or workers behind (issue 19, items 8 and 12-16).

Each case runs the CLI as a real process, as a user would meet it."""

import contextlib
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from sandbox.cli import _COMMANDS, _ON_INTERRUPT
from sandbox.locks import EntryLocks

SMALL_RUN = ["run", "--algorithm", "A", "--resets", "2", "--steps-per-reset", "500"]
# about 2 s per trial on one core: long enough to stop a run between two trials
SLOW_RUN = ["run", "--algorithm", "A", "--resets", "8", "--steps-per-reset", "50000", "--workers", "1"]


def _sandbox(*args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sandbox", *args], capture_output=True, text=True,
                          timeout=600, **kwargs)


def _start(args) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "sandbox", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, timeout_s: float = 300.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} never appeared"
        time.sleep(0.05)


def _stamps(folder: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in folder.glob("*_seed*")}


def _workers_gone(parent_pid: int) -> bool:
    """No process left whose parent was ``parent_pid`` (Linux: /proc)."""
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            if re.search(rf"^PPid:\s+{parent_pid}$", status.read_text(), re.M):
                return False
        except OSError:
            continue
    return True


def test_every_command_says_what_an_interrupt_leaves():
    assert set(_ON_INTERRUPT) == set(_COMMANDS)
    for command in ("gif", "bench", "actions", "demo"):  # they store no trials
        assert "trials are saved" not in _ON_INTERRUPT[command]


@pytest.mark.parametrize("how", ["SIGTERM", "SIGKILL"])
def test_a_stopped_run_resumes_without_recomputing_and_leaves_no_lock(tmp_path, how):
    out = tmp_path / "out"
    args = [*SLOW_RUN, "--trials", "3", "--out", str(out)]
    process = _start(args)
    _wait_for(out / "A_seed0.job.json")
    os.kill(process.pid, getattr(signal, how))
    _, stderr = process.communicate(timeout=60)
    if how == "SIGTERM":  # like Ctrl-C: one line, and the lock is released
        assert process.returncode == 143
        assert stderr.strip().splitlines()[-1] == ("sandbox run: terminated; finished trials are saved "
                                                   "(run the same command again to resume)")
        assert not list(out.glob("*.lock"))
    else:
        assert process.returncode == -signal.SIGKILL
        assert (out / "run.lock").exists()  # kill -9 leaves it; the next run clears it
    time.sleep(1.5)  # a worker notices a dead parent within a second
    assert _workers_gone(process.pid)
    finished = _stamps(out)
    assert {"A_seed0.job.json", "A_seed0.npz", "A_seed0.json"} <= set(finished)
    resumed = _sandbox(*args)
    assert resumed.returncode == 0, resumed.stderr
    done = len(finished) // 3
    assert f"{done} of 3 trials already in {out}/, {3 - done} to run" in resumed.stderr
    after = _stamps(out)
    assert all(after[name] == finished[name] for name in finished)  # nothing finished rewritten
    assert len(after) == 9 and not list(out.glob("*.lock"))


def test_a_damaged_trial_is_moved_aside_and_computed_again(tmp_path):
    out = tmp_path / "out"
    args = [*SMALL_RUN, "--trials", "2", "--out", str(out)]
    assert _sandbox(*args).returncode == 0
    arrays = dict(np.load(out / "A_seed0.npz"))
    arrays["discoveries"] = arrays["discoveries"] * 0  # an array rewritten: a valid file
    np.savez_compressed(out / "A_seed0.npz", **arrays)
    refused = _sandbox("actions", "--from", str(out), "--out", str(tmp_path / "set.json"))
    assert refused.returncode == 2 and "A_seed0.npz is damaged (its sha256 differs" in refused.stderr
    assert not (tmp_path / "set.json").exists()
    (out / "A_seed1.json").write_text("garbage")

    rerun = _sandbox(*args)
    assert rerun.returncode == 0, rerun.stderr
    assert "trials 2/2" in rerun.stderr and "already" not in rerun.stderr  # both computed again
    assert len(list((out / "damaged").iterdir())) == 6  # both entries kept, nothing deleted
    again = _sandbox(*args)  # the same run: all found, none computed
    assert "2 of 2 trials already" in again.stderr
    assert _sandbox("actions", "--from", str(out), "--out", str(tmp_path / "set.json")).returncode == 0


@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    """The folder of ``SMALL_RUN``, finished (a real process), for the tests that only read it."""
    out = tmp_path_factory.mktemp("small-run") / "out"
    done = _sandbox(*SMALL_RUN, "--out", str(out))
    assert done.returncode == 0, done.stderr
    return out


@pytest.mark.parametrize("second, why", [
    (["run", "--algorithm", "A", "--resets", "3", "--steps-per-reset", "500"],
     "2 x 500 steps (resets x steps_per_reset); this run is 3 x 500"),
    ([*SMALL_RUN, "--setting", "original"], "another configuration"),
], ids=["size", "setting"])
def test_a_folder_holds_one_run(tmp_path, second, why, small_run):
    out = tmp_path / "out"
    shutil.copytree(small_run, out)  # the folder of one finished run, made once for both cases
    before = _stamps(out)
    refused = _sandbox(*second, "--out", str(out))
    assert refused.returncode == 2
    assert refused.stderr.count("\n") == 1 and why in refused.stderr
    assert _stamps(out) == before


def test_a_second_process_writing_into_the_same_folder_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with EntryLocks(out) as locks:
        assert locks.take("run", wait=False)
        busy = _sandbox(*SMALL_RUN, "--out", str(out))
    assert busy.returncode == 1
    assert busy.stderr.strip() == (f"sandbox run: another run is writing into {out}/ (it holds "
                                   f"run.lock): wait for it or choose another --out")
    assert not list(out.glob("*_seed*"))


def test_stale_lock_files_are_cleared_and_held_ones_kept(tmp_path):
    (tmp_path / "dead.lock").write_text("")  # what kill -9 leaves
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time
        from sandbox.locks import EntryLocks
        locks = EntryLocks({str(tmp_path)!r}); locks.take("alive", wait=False)
        print("held", flush=True); time.sleep(60)""")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        assert EntryLocks(tmp_path).clear_stale() == ["dead"]
        assert sorted(p.name for p in tmp_path.glob("*.lock")) == ["alive.lock"]
    finally:
        holder.kill()
        holder.wait()


# mkdir and the lock file fail as on a tmpfs with no inodes left
_NO_INODES = textwrap.dedent("""
    import errno, os, pathlib, sys
    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    pathlib.Path.mkdir = full
    real_open = os.open
    os.open = lambda path, flags, *a: full() if str(path).endswith(".lock") else real_open(path, flags, *a)
    from sandbox.cli import main
    sys.argv[0] = "sandbox"
    raise SystemExit(main(sys.argv[1:]))
""")


@pytest.mark.parametrize("args", [
    [*SMALL_RUN, "--out", "{o}/new"],
    ["sweep", "--grid", "r_r=0.5", "--resets", "1", "--steps-per-reset", "100", "--out", "{o}/new"],
    ["reproduce", "--scale", "quick", "--out", "{o}/new"],
    ["claims", "--scale", "quick", "--out", "{o}/new"],
    ["slider-grid", "--scale", "quick", "--out", "{o}/new"],
], ids=lambda a: a[0])
def test_a_folder_that_cannot_be_made_is_one_line(tmp_path, args):
    done = subprocess.run([sys.executable, "-c", _NO_INODES, *[a.format(o=tmp_path) for a in args]],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith(f"sandbox {args[0]}: error: cannot write ") and "No space left on device" in last
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "new").exists()


_INTERRUPTED_MAP = textwrap.dedent("""
    import signal, sys, time
    from sandbox.workers import map_in_order, pool_for

    def slow(x):
        time.sleep(0.4)
        return x

    def ctrl_c(*_):
        raise KeyboardInterrupt

    signal.signal(signal.SIGALRM, ctrl_c)
    signal.setitimer(signal.ITIMER_REAL, 0.2)  # while the first of five jobs runs
    try:
        with pool_for(None, 1) as pool:
            if sys.argv[1] == "Executor.map":
                list(pool.map(slow, range(5)))
            else:
                map_in_order(pool, slow, range(5))
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
    time.sleep(0.5)  # the pool's manager thread has died, or not, by now
""")


@pytest.mark.parametrize("how, races", [("Executor.map", True), ("map_in_order", False)])
def test_an_interrupted_pool_stops_without_a_thread_traceback(how, races):
    """The race behind downstream's ``InvalidStateError: CANCELLED``, made deterministic: the
    interrupt arrives while the pool still holds four pending jobs. ``Executor.map`` shows
    the traceback (so the test can see it); ``map_in_order``, which downstream uses, does not."""
    done = subprocess.run([sys.executable, "-c", _INTERRUPTED_MAP, how], capture_output=True,
                          text=True, timeout=60)
    assert "interrupted" in done.stderr
    assert ("InvalidStateError" in done.stderr) is races


def test_no_module_maps_on_a_pool():
    """``pool.map`` has the race above: every module uses ``workers.map_in_order``."""
    sandbox = Path(__file__).resolve().parent.parent / "sandbox"
    offenders = [str(p) for p in sandbox.rglob("*.py") if re.search(r"\bpool\.map\(", p.read_text())]
    assert offenders == []


# --------------------------------------------------------------------------- export (issue 28)
def _pack_repo(tmp_path: Path, notebooks: dict) -> Path:
    """A repository of tiny notebooks (name -> code, or bytes written as they are, or None:
    a folder named like a notebook) for ``export``, which finds it from the working folder."""
    import nbformat
    root = tmp_path / "repo"
    (root / "notebooks").mkdir(parents=True)
    (root / "pyproject.toml").write_text((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    for name, source in notebooks.items():
        path = root / "notebooks" / name
        if source is None:
            path.mkdir()
        elif isinstance(source, bytes):
            path.write_bytes(source)
        else:
            nb = nbformat.v4.new_notebook()
            nb.cells = [nbformat.v4.new_markdown_cell(f"# {name}\nA tiny notebook."),
                        nbformat.v4.new_code_cell(source)]
            nbformat.write(nb, path)
    return root


def _export(root: Path, out: Path, **kwargs):
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    return subprocess.Popen([sys.executable, "-m", "sandbox", "export", "--out", str(out)], cwd=root,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def test_export_skips_a_bad_notebook_in_one_line_and_exports_the_rest(tmp_path):
    """A notebook that is not JSON, a binary one or a folder named x.ipynb aborted the whole
    export with a traceback: later notebooks got no page and there was no index."""
    root = _pack_repo(tmp_path, {"b_garbage.ipynb": b"garbage", "c_binary.ipynb": bytes(range(200, 256)),
                                 "d_folder.ipynb": None, "e_last.ipynb": "print(2)"})
    out = tmp_path / "pack"
    _, err = (process := _export(root, out)).communicate(timeout=300)
    assert process.returncode == 1 and "Traceback" not in err, err
    lines = err.strip().splitlines()
    for name in ("b_garbage", "c_binary", "d_folder"):
        assert sum(f"sandbox export: {name}.ipynb: not a readable notebook (" in ln for ln in lines) == 1
    assert lines[-1].startswith("sandbox export: 3 of 4 notebooks failed")
    pages = sorted(p.name for p in out.glob("*.html"))
    assert "e_last.html" in pages and "index.html" in pages
    assert not any(p.name.startswith(("b_", "c_", "d_")) for p in out.rglob("*"))  # no page of theirs
    assert (out / "teacher" / "e_last.html").exists() and (out / "worksheet.html").exists()


@pytest.mark.parametrize("how", ["SIGTERM", "Ctrl-C x3"])
def test_a_stopped_export_says_so_in_one_line_and_keeps_every_page(tmp_path, how):
    """Ctrl-C and SIGTERM did not stop it: it went on, printed an asyncio traceback, exited 1
    and deleted the earlier page of the notebook it was running."""
    running = tmp_path / "running"
    root = _pack_repo(tmp_path, {"b_slow.ipynb": f"import time\nopen({str(running)!r}, 'w').close()\n"
                                                 f"time.sleep(120)"})
    out = tmp_path / "pack"
    out.mkdir()
    (out / "b_slow.html").write_text("the page of an earlier export")
    process = _export(root, out, start_new_session=True)
    _wait_for(running, 120)  # its kernel runs the cell
    if how == "SIGTERM":
        os.kill(process.pid, signal.SIGTERM)
    else:  # the terminal sends SIGINT to the whole process group, the kernel included
        for _ in range(3):
            os.killpg(process.pid, signal.SIGINT)
            time.sleep(0.1)
    try:
        _, err = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:  # it hung: leave no export (nor its kernel) behind
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        pytest.fail(f"the export did not stop within 60 s of {how}")
    code, word = (143, "terminated") if how == "SIGTERM" else (130, "interrupted")
    assert process.returncode == code, err
    assert "Traceback" not in err and err.strip().splitlines()[-1] == (
        f"sandbox export: {word}; the pages written so far are kept (the same command writes them all again)")
    assert (out / "b_slow.html").read_text() == "the page of an earlier export"
    time.sleep(1.5)
    assert _workers_gone(process.pid)
