"""A sweep on a real Dask cluster that goes away: one clear ClusterError, never a hang.

A scheduler and a worker run as separate processes on loopback (``dask scheduler`` and
``dask worker``, as a researcher starts them), so killing one is what happens on a real
cluster. Skipped without the dask extra.
"""

import json
import os
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from sandbox.store import Store  # noqa: E402
from sandbox.sweep import ClusterError, connect, plan_sweep, run_sweep  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GRID, SEEDS = {"r_r": [0.1, 0.3]}, [0, 1]
SIZE = dict(resets=1, steps_per_reset=100_000)  # about 1 s a trial: 4 in turn on one worker thread


@dataclass
class Cluster:
    address: str
    scheduler: subprocess.Popen
    worker: subprocess.Popen


def _start(args: list[str], log) -> subprocess.Popen:
    return subprocess.Popen(args, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                            stdout=log, stderr=subprocess.STDOUT)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler on a free loopback port and one single-threaded worker, without nanny."""
    from distributed import Client
    file, log = tmp_path / "scheduler.json", open(tmp_path / "cluster.log", "w")
    scheduler = _start([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                        "--port", "0", "--no-dashboard", "--scheduler-file", str(file)], log)
    worker = None
    try:
        deadline = time.monotonic() + 30
        while not file.exists() or not file.read_text().strip():
            assert scheduler.poll() is None and time.monotonic() < deadline, "no scheduler"
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        worker = _start([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                         "--no-nanny", "--no-dashboard"], log)
        with Client(address, timeout=10, set_as_default=False) as client:
            client.wait_for_workers(1, timeout=30)
        yield Cluster(address, scheduler, worker)
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.kill()
                process.wait()
        log.close()


def _sweep_until_killed(plan, executor, victim: subprocess.Popen) -> tuple[BaseException | None, float]:
    """Run the sweep, killing ``victim`` once the first trial is stored: (what it raised, s after
    the kill). Fails instead of hanging."""
    killed, outcome = [], []

    def kill_after_first(job, summary):
        if not killed:
            victim.kill()
            killed.append(time.monotonic())

    def target():
        try:
            run_sweep(plan, executor=executor, on_trial=kill_after_first)
            outcome.append(None)
        except BaseException as error:
            outcome.append(error)

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(60)
    assert outcome, "the sweep hangs after the cluster went away"
    assert killed, "the sweep ended before the kill"
    return outcome[0], time.monotonic() - killed[0]


def _stored(plan) -> int:
    store = Store(plan.out / "trials")
    return sum(job in store for job in plan.jobs)


def test_no_worker_for_worker_timeout_stops_the_sweep_and_a_rerun_resumes(cluster, tmp_path):
    plan = plan_sweep(GRID, SEEDS, out=tmp_path / "sweep", workers=1, **SIZE)
    executor = connect(cluster.address, worker_timeout=3)
    try:
        error, took = _sweep_until_killed(plan, executor, cluster.worker)
    finally:
        executor.shutdown(wait=False)
    assert isinstance(error, ClusterError), repr(error)
    message = str(error)
    assert "\n" not in message and message.startswith(f"no Dask worker for 3 s at {cluster.address}: ")
    assert "unfinished" in message and "run the same command again" in message
    assert 3 <= took < 8
    stored = _stored(plan)
    assert 1 <= stored < len(plan.jobs)
    resumed = run_sweep(plan)  # locally: only what is missing
    assert len(resumed.computed) == len(plan.jobs) - stored


def test_a_dead_scheduler_is_one_clear_cluster_error(cluster, tmp_path):
    plan = plan_sweep(GRID, SEEDS, out=tmp_path / "sweep", **SIZE)
    executor = connect(cluster.address, worker_timeout=60)
    try:
        error, took = _sweep_until_killed(plan, executor, cluster.scheduler)
    finally:
        executor.shutdown(wait=False)
    assert isinstance(error, ClusterError), repr(error)
    message = str(error)
    assert "\n" not in message and message.startswith(f"the Dask scheduler at {cluster.address} went away: ")
    assert took < 5
    assert 1 <= _stored(plan) < len(plan.jobs)


def test_the_cli_says_what_happened_in_one_line_and_exits_1(cluster, tmp_path):
    cli = subprocess.Popen([sys.executable, "-m", "sandbox", "sweep", "--grid", "r_r=0.1,0.3", "--trials", "2",
                            "--resets", "1", "--steps-per-reset", "100000", "--scheduler", cluster.address,
                            "--out", str(tmp_path / "sweep")],
                           cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, text=True,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        lines = []
        while not any(line.startswith("  trials 1/") for line in lines):
            line = cli.stderr.readline()
            assert line, "".join(lines)
            lines.append(line)
        cluster.scheduler.kill()
        _, rest = cli.communicate(timeout=20)
    finally:
        if cli.poll() is None:
            cli.kill()
            cli.communicate()
    err = "".join(lines) + rest
    assert cli.returncode == 1, err
    assert "Traceback" not in err and "distributed" not in err, err
    last = err.splitlines()[-1]
    assert last.startswith("sandbox sweep: ") and "went away" in last, err
