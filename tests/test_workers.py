"""Worker processes die with their parent; Ctrl-C gives one clean line (sandbox/workers.py).

The process tests read /proc (Linux); they run the CLI of the tree this file belongs to.
"""

import contextlib
import ctypes
import multiprocessing.connection
import os
import random
import selectors
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from sandbox.workers import local_pool

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "sandbox"]
linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc, uses prctl")


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # even if this runner ignores it (`pytest &`)


def _start(args: list[str], **kwargs) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(args, cwd=ROOT, env=env, text=True, preexec_fn=_default_sigint, **kwargs)


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) of a process, or None if it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    state, ppid = text[text.rindex(")") + 2:].split()[:2]
    return state, int(ppid)


def _children(pid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            stat = _stat(int(entry.name))
            if stat is not None and stat[1] == pid:
                found.add(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"


def _wait_gone(pids, seconds: float) -> set[int]:
    """Wait up to ``seconds`` for the processes to end; those still alive (then killed)."""
    deadline = time.monotonic() + seconds
    while (alive := {p for p in pids if _alive(p)}) and time.monotonic() < deadline:
        time.sleep(0.05)
    for pid in alive:  # never leave orphans burning the cores
        os.kill(pid, signal.SIGKILL)
    return alive


def _worker_state() -> tuple[bool, int]:
    """Worker side: (SIGINT ignored, PR_GET_PDEATHSIG)."""
    death = ctypes.c_int()
    ctypes.CDLL(None).prctl(2, ctypes.byref(death), 0, 0, 0)
    return signal.getsignal(signal.SIGINT) == signal.SIG_IGN, death.value


# ---------------------------------------------------------------- dying with the parent

@linux
def test_workers_exit_when_the_cli_is_killed(tmp_path):
    cli = _start(CLI + ["run", "--algorithm", "random", "--resets", "50", "--steps-per-reset", "50000",
                        "--trials", "2", "--workers", "2", "--out", str(tmp_path / "out")],
                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while len(workers := _children(cli.pid)) < 2:
            assert cli.poll() is None and time.monotonic() < deadline, "the workers never started"
            time.sleep(0.05)
        time.sleep(0.5)  # they run their trials
    finally:
        cli.kill()
        cli.wait()
    assert not _wait_gone(workers, 5.0), "workers outlived their killed parent"


@linux
def test_workers_forked_off_the_main_thread_live_on_with_the_parent_and_die_with_it():
    """PR_SET_PDEATHSIG would kill them with their forking thread: the parent watch does it."""
    script = textwrap.dedent("""
        import threading, time
        from sandbox.workers import local_pool
        pools = []
        def start():
            pools.append(local_pool(2))
            for _ in range(2):
                pools[0].submit(time.sleep, 60)
        thread = threading.Thread(target=start)
        thread.start()
        thread.join()
        print(*pools[0]._processes, flush=True)
        time.sleep(60)
    """)
    parent = _start([sys.executable, "-c", script], stdout=subprocess.PIPE)
    try:
        workers = {int(p) for p in parent.stdout.readline().split()}
        assert len(workers) == 2
        time.sleep(0.5)
        assert all(_alive(p) for p in workers), "the workers died with the thread that forked them"
    finally:
        parent.kill()
        parent.wait()
        parent.stdout.close()
    assert not _wait_gone(workers, 5.0), "workers outlived their killed parent"


@linux
def test_workers_ignore_ctrl_c_and_die_with_the_parent():
    with local_pool(2) as pool:
        states = [pool.submit(_worker_state).result() for _ in range(4)]
    assert all(state == (True, signal.SIGKILL) for state in states)


def test_leaving_a_pool_by_an_exception_kills_its_workers_at_once():
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        with local_pool(2) as pool:
            for _ in range(2):
                pool.submit(time.sleep, 60)
            sentinels = [process.sentinel for process in pool._processes.values()]
            raise KeyboardInterrupt
    assert sentinels and _all_ended_by(sentinels, started + 5)


def test_have_exited_says_no_for_a_running_worker_and_yes_once_it_is_killed():
    from sandbox.workers import have_exited
    context = multiprocessing.get_context("fork")
    process = context.Process(target=time.sleep, args=(60,))
    process.start()
    try:
        assert not have_exited([process], timeout=0.0)
        assert not have_exited([process], timeout=0.2)
        process.kill()
        assert have_exited([process], timeout=10.0)
        assert have_exited([], timeout=0.0)
    finally:
        process.kill()
        process.join()


def _all_ended_by(sentinels: list, deadline: float) -> bool:
    """Whether every worker's sentinel is readable (the worker has exited) by ``deadline``
    (time.monotonic). The sentinels, not is_alive() or join(): the pool's own thread reaps
    the workers at the same time, and the thread that loses that race is told "alive"."""
    sentinels = list(sentinels)
    while sentinels and time.monotonic() < deadline:
        for ended in multiprocessing.connection.wait(sentinels, timeout=0.1):
            sentinels.remove(ended)
    return not sentinels


# ---------------------------------------------------------------- Ctrl-C

@linux
def test_ctrl_c_gives_one_line_and_130_at_any_moment(tmp_path):
    """Ctrl-C reaches the whole process group (a new session here): in-process and pool runs,
    at moments spread over the first 4 s (one in each eighth of [0.5, 4] s, its place in the
    eighth and the order drawn), so that loading, starting workers and stepping are all hit."""
    rng = random.Random(161)
    moments = [0.5 + (k + rng.random()) * 3.5 / 8 for k in range(8)]
    rng.shuffle(moments)
    for i, delay in enumerate(moments):
        pool = i % 3 == 2
        size = ["--trials", "2", "--workers", "2"] if pool else ["--trials", "1", "--workers", "1"]
        cli = _start(CLI + ["run", "--algorithm", "A", "--resets", "100", "--steps-per-reset", "20000",
                            *size, "--out", str(tmp_path / f"out{i}")],
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        try:
            time.sleep(delay)
            assert cli.poll() is None, "the run ended before the interrupt"
            os.killpg(cli.pid, signal.SIGINT)
            started = time.monotonic()
            _, err = cli.communicate(timeout=15)
            took = time.monotonic() - started
        finally:
            with contextlib.suppress(ProcessLookupError):  # the run and any worker left behind
                os.killpg(cli.pid, signal.SIGKILL)
            cli.communicate()
        lines = err.splitlines()
        where = f"run {i} ({'pool' if pool else 'in-process'}), SIGINT after {delay:.2f} s"
        assert cli.returncode == 130 and len(lines) == 1 and "interrupted" in lines[0], f"{where}:\n{err}"
        assert took < 5, f"{where}: took {took:.1f} s to stop"


_CTRL_C_WHILE_LOADING = textwrap.dedent("""
    import runpy, sys

    class CtrlC:
        \"\"\"Ctrl-C arrives while pymunk is being imported (the first ~0.3 s of a command).\"\"\"
        def find_spec(self, name, path=None, target=None):
            if name == "pymunk":
                raise KeyboardInterrupt
            return None

    sys.meta_path.insert(0, CtrlC())
    sys.argv = ["sandbox", "demo"]
    runpy.run_module("sandbox", run_name="__main__")
""")


def test_ctrl_c_while_the_libraries_load_is_one_line_too():
    done = subprocess.run([sys.executable, "-c", _CTRL_C_WHILE_LOADING], capture_output=True,
                          text=True, timeout=60, cwd=Path(__file__).resolve().parent.parent)
    assert done.returncode == 130 and done.stderr.splitlines() == [
        "sandbox: interrupted before anything started"], done.stderr


CALLBACKS = textwrap.dedent("""
    import contextlib, sys
    import pymunk
    from sandbox.workers import interrupt_safely

    space = pymunk.Space()  # a probe crossing a static circle at every step: a callback a step
    body = pymunk.Body(1, 1)
    probe = pymunk.Circle(body, 1.0)
    probe.sensor, probe.collision_type = True, 1
    zone = pymunk.Circle(space.static_body, 1.0)
    zone.collision_type = 2
    space.add(body, probe, zone)

    def crossed(arbiter, space, data):
        for _ in range(3000):  # Python work inside the cffi callback, where interrupts land
            pass

    space.on_collision(1, 2, begin=crossed, separate=crossed)
    with interrupt_safely() if sys.argv[1] == "guarded" else contextlib.nullcontext():
        print("ready", flush=True)
        step = 0
        while True:
            try:
                while True:
                    body.position = (0.0, 0.0) if step % 2 else (5.0, 0.0)
                    step += 1
                    space.step(0.01)
            except KeyboardInterrupt:
                print("caught", flush=True)
""")


@linux
@pytest.mark.parametrize("guard", ["guarded", "unguarded"])
def test_ctrl_c_inside_a_collision_callback_is_neither_lost_nor_printed(guard):
    """40 interrupts of a loop that spends most of its time in a pymunk collision callback.

    Unguarded (the control), some are swallowed by cffi and printed as "Exception ignored";
    with interrupt_safely every one arrives as a KeyboardInterrupt, and stderr stays empty.
    """
    loop = _start([sys.executable, "-c", CALLBACKS, guard], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    rng, caught, lost = random.Random(0), 0, 0
    try:
        with selectors.DefaultSelector() as selector:
            selector.register(loop.stdout, selectors.EVENT_READ)
            assert loop.stdout.readline() == "ready\n"
            for _ in range(40):
                time.sleep(rng.uniform(0.002, 0.02))
                loop.send_signal(signal.SIGINT)
                if selector.select(timeout=2.0 if guard == "guarded" else 0.3):
                    assert loop.stdout.readline() == "caught\n"
                    caught += 1
                elif guard == "unguarded" and (lost := lost + 1) == 3:  # enough for the control
                    break
    finally:
        loop.kill()
        _, err = loop.communicate()
    if guard == "guarded":
        assert (caught, err) == (40, "")
    else:
        assert lost == 3 and "Exception ignored from cffi callback" in err


_HALF_SENT = """
import sys, time, traceback
from sandbox.workers import local_pool, stop_pool

def big(n):
    return b"x" * n  # a result of n bytes, sent back through the result pipe

def receiving(pool):  # is the pool's manager thread inside Connection._recv?
    frame = sys._current_frames().get(pool._executor_manager_thread.ident)
    return frame is not None and "_recv" in [f.name for f in traceback.extract_stack(frame)]

if __name__ == "__main__":
    pool = local_pool(1)
    future = pool.submit(big, 600_000_000)
    started = time.time()
    while not receiving(pool) and time.time() - started < 30:
        time.sleep(0.001)
    time.sleep(0.02)  # half of the result is through
    stop_pool(pool)
    print("stopped", flush=True)
"""


def test_a_worker_killed_while_sending_its_result_does_not_hang_the_exit(tmp_path):
    """Half a result in the pipe kept the pool's manager thread, and so Python's exit,
    waiting forever (seen once at the end of the test suite; this script hung every time
    with the old stop_pool, which only killed and shut down)."""
    script = tmp_path / "half_sent.py"
    script.write_text(_HALF_SENT)
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "stopped", proc.stderr


def test_pool_for_kills_its_own_pool_on_an_error_and_leaves_a_given_one_alone():
    """A failed block must not wait for a long trial; an executor handed in is the caller's."""
    from sandbox.workers import pool_for
    for _ in range(20):  # is_alive() said "alive" after this block in 23 of 200 tries
        started = time.monotonic()
        with pytest.raises(KeyError):
            with pool_for(None, 1) as pool:
                pool.submit(time.sleep, 60)
                sentinels = [process.sentinel for process in pool._processes.values()]
                raise KeyError("a failed trial")
        assert sentinels and _all_ended_by(sentinels, started + 20)  # not the 60 s of the task
    with local_pool(1) as given:
        with pool_for(given, 1) as pool:
            assert pool is given
        assert given.submit(abs, -3).result(timeout=60) == 3  # still open
