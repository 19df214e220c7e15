"""Issue 28, the stores: the learning-run store locks its entries as the trial store does, a
status query moves nothing, damaged/ never leads outside its store, and downstream deletes
only the base-action GIFs a downstream run made (sandbox/studies/transfer/records.py, store.py,
files.py, transfer/downstream_run.py, manifest.py)."""

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from sandbox import manifest
from sandbox.files import WriteError, move_aside, sha256_of
from sandbox.store import Store
from sandbox.studies.transfer import LEARNING_RUNS, BOX_TASKS, BudgetParams, LearnJob, TransferRun, hand_set

ROOT = Path(__file__).resolve().parents[1]


def _job(seed: int = 0) -> LearnJob:
    return LearnJob("tabular", BOX_TASKS[0], hand_set(), seed, -1, BudgetParams())


def _run(wall_s: float = 1.5) -> TransferRun:
    return TransferRun(np.array([0.0, 1.0]), np.array([0.0, 1.0]), np.array([0.0, 1.0]), 3, wall_s)


def test_a_job_another_process_holds_is_waited_for_and_read_back(tmp_path):
    """Two computations of one job differ in bytes (wall_s), so a reader that checked one
    against the other's record moved a fresh entry aside. Now the job is locked while it
    runs: this process waits for the holder and reads its run, computing nothing."""
    job = _job()
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import time
        from pathlib import Path
        import numpy as np
        from sandbox.locks import EntryLocks
        from sandbox.store import Store
        from sandbox.studies.transfer import LEARNING_RUNS, BOX_TASKS, BudgetParams, LearnJob, TransferRun, hand_set
        job = LearnJob("tabular", BOX_TASKS[0], hand_set(), 0, -1, BudgetParams())
        folder = Path({str(tmp_path)!r})
        with EntryLocks(folder) as locks:
            assert locks.take(job.key, wait=False)
            (folder / "held").write_text("")
            time.sleep(1.0)
            Store(folder, LEARNING_RUNS).save(job, TransferRun(np.zeros(2), np.zeros(2), np.array([0.0, 7.0]), 3, 9.0))
        """)], env={**os.environ, "PYTHONPATH": str(ROOT)})
    deadline = time.monotonic() + 120
    while not (tmp_path / "held").exists():
        assert time.monotonic() < deadline and holder.poll() is None
        time.sleep(0.05)

    def never(job):  # the job is the holder's: it must not be computed here
        raise AssertionError("computed twice")

    assert Store(tmp_path, LEARNING_RUNS).run_missing([job], never, workers=1) == []
    assert holder.wait(timeout=60) == 0
    assert Store(tmp_path, LEARNING_RUNS).load(job).scores.tolist() == [0.0, 7.0]
    assert not (tmp_path / "damaged").exists() and not list(tmp_path.glob("*.lock"))


def test_the_record_holds_the_checksum_of_the_bytes_written(tmp_path):
    store, job = Store(tmp_path, LEARNING_RUNS), _job()
    store.save(job, _run())
    record = json.loads((tmp_path / f"{job.key}.job.json").read_text())
    assert record["sha256"] == sha256_of(tmp_path / f"{job.key}.npz")  # the format it always had
    assert store.load(job).wall_s == 1.5


@pytest.mark.parametrize("damage", ["garbage", "folder"])
def test_a_status_query_moves_nothing_and_counts_only_real_runs(tmp_path, damage, capsys):
    """transfer --status counted garbage and folders as stored runs."""
    store, job = Store(tmp_path, LEARNING_RUNS), _job()
    record = tmp_path / f"{job.key}.job.json"
    if damage == "garbage":
        record.write_text("garbage")
    else:
        record.mkdir()
    assert store.load(job, read_only=True) is None
    assert record.exists() and not (tmp_path / "damaged").exists() and capsys.readouterr().err == ""
    assert store.load(job) is None  # a run, not a query: moved aside, one line
    assert not record.exists() and "damaged stored learning run" in capsys.readouterr().err


def test_damaged_as_a_link_is_refused_and_nothing_moves(tmp_path):
    """A damaged/ symlink into figures/ made a resume move damaged files there."""
    elsewhere = tmp_path / "figures"
    elsewhere.mkdir()
    store = tmp_path / "store"
    store.mkdir()
    (store / "damaged").symlink_to(elsewhere)
    bad = store / "k.job.json"
    bad.write_text("garbage")
    with pytest.raises(WriteError, match="damaged/ is a link or a file"):
        move_aside([bad], "not JSON")
    assert bad.read_text() == "garbage" and not any(elsewhere.iterdir())


def test_downstream_deletes_only_the_base_action_gifs_a_downstream_run_made(tmp_path):
    """It deleted every gif_base_action_<k>.gif with k above its set's size, another
    command's and the user's own among them."""
    from sandbox.studies.transfer.downstream_run import DOWNSTREAM_SCALES, _base_action_gifs, _producer
    from sandbox.studies.transfer.sensor_task import TaskParams
    names = [f"gif_base_action_{k}.gif" for k in (1, 2, 3)]
    for name in names:
        (tmp_path / name).write_bytes(b"GIF89a")
    manifest.record(tmp_path, _producer(DOWNSTREAM_SCALES["quick"]), [tmp_path / names[0]])
    manifest.record(tmp_path, manifest.Producer("gif", "python -m sandbox gif", "x", 0.0), [tmp_path / names[1]])
    plan = SimpleNamespace(out=tmp_path, scale=DOWNSTREAM_SCALES["quick"], task=TaskParams())
    assert _base_action_gifs(plan, []) == []
    assert sorted(p.name for p in tmp_path.glob("gif_base_action_*.gif")) == names[1:]


def test_below_a_manifest_folder_a_command_writes_only_its_own_store(tmp_path):
    """Outside figures/: a MANIFEST in a parent counts (`run --out q/data/trials` into a quick
    reproduction's store was allowed); a command's own store inside its out is fine."""
    out = tmp_path / "q"
    out.mkdir()
    maker = manifest.Producer.of_scale("reproduce", "python -m sandbox reproduce --scale quick", "quick")
    (out / "summary.json").write_text("{}")
    manifest.record(out, maker, [out / "summary.json"])
    with pytest.raises(ValueError, match="whose files come only from the commands its MANIFEST.json names"):
        manifest.may_write(out / "data" / "trials")  # run, sweep, actions: no producer
    with pytest.raises(ValueError, match="is inside"):
        manifest.may_write(out / "sub", producer=maker)
    manifest.may_write(out / "store", producer=maker, within=out, guard_files=False)
    manifest.may_write(out, producer=maker)
    link = tmp_path / "link"
    link.symlink_to(out)
    with pytest.raises(ValueError, match="is in"):
        manifest.may_write(link / ".." / "q" / "x")
