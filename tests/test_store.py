"""The trial store and the trial files (sandbox/store.py, sandbox/files.py): nothing lost,
nothing silently wrong. Damaged entries are moved aside and recomputed, old records are
upgraded in place, a full disk keeps what was stored, two processes share one store."""

import errno
import json
import os
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from sandbox.analysis import TrialSummary
from sandbox.experiment import Config, as_config
from sandbox.files import (DamagedFile, WriteError, atomic_write_text, remove_stale_tmp,
                           sha256_of)
from sandbox.records import Job
from sandbox.store import Store

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = ROOT / "figures" / "data" / "trials"


def tiny_jobs(n=2):
    """Random trials of one episode of 200 steps: a fraction of a second each."""
    return [Job(as_config("random"), seed, resets=1, steps_per_reset=200) for seed in range(n)]


@pytest.fixture
def store(tmp_path):
    store = Store(tmp_path / "trials")
    assert len(store.run_missing(tiny_jobs(), workers=1)) == 2
    return store


def entry(store, job, suffix):
    return store.folder / f"{job.key}{suffix}"


def err_lines(capsys):
    return [line for line in capsys.readouterr().err.splitlines() if "damaged" in line]


# ------------------------------------------------------------------ damage
def truncate(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def garbage(path):
    path.write_bytes(b"{not json at all")


def edit_npz(path):
    """A valid .npz with one value changed: only the checksum can tell."""
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["initial_bins"] = arrays["initial_bins"] + 1
    np.savez_compressed(path, **arrays)


@pytest.mark.parametrize("suffix, damage", [(".npz", truncate), (".npz", edit_npz),
                                            (".json", garbage), (".job.json", garbage)])
def test_a_damaged_entry_is_moved_aside_in_one_line_and_recomputed(store, capsys, suffix, damage):
    jobs = tiny_jobs()
    before = store.load(jobs[0])
    damaged = entry(store, jobs[0], suffix)
    damage(damaged)
    old_bytes = damaged.read_bytes()
    capsys.readouterr()

    assert store.run_missing(jobs, workers=1) == [jobs[0].key]  # only the damaged one
    lines = err_lines(capsys)
    assert len(lines) == 1 and str(damaged) in lines[0], lines
    aside = list((store.folder / "damaged").iterdir())
    assert len(aside) == 3  # the whole entry, nothing deleted
    assert [p.read_bytes() for p in aside if p.name.endswith("_" + damaged.name)] == [old_bytes]
    again = store.load(jobs[0])
    assert again.final_cover_rate == before.final_cover_rate
    np.testing.assert_array_equal(again.discoveries, before.discoveries)
    assert store.run_missing(jobs, workers=1) == []


def test_a_missing_file_of_an_entry_is_damage_too(store, capsys):
    job = tiny_jobs()[1]
    entry(store, job, ".npz").unlink()
    capsys.readouterr()
    assert store.load(job) is None
    lines = err_lines(capsys)
    assert len(lines) == 1 and str(entry(store, job, ".npz")) in lines[0]
    assert not entry(store, job, ".job.json").exists()


def test_the_record_holds_both_checksums_beside_the_unchanged_key(store):
    job = tiny_jobs()[0]
    record = json.loads(entry(store, job, ".job.json").read_text())
    assert record.pop("sha256") == {"npz": sha256_of(entry(store, job, ".npz")),
                                    "json": sha256_of(entry(store, job, ".json"))}
    assert record == json.loads(json.dumps(job.identity()))


def committed_entries(n=3):
    records = sorted(COMMITTED.glob("*.job.json"))[:n]
    if len(records) < n:
        pytest.skip("no committed store in figures/data/trials")
    return records


def job_of(record: dict) -> Job:
    return Job(Config.from_dict(record["config"]), record["seed"], record["resets"],
               record["steps_per_reset"], record["sample_every"])


def test_records_written_before_checksums_stay_as_they_are_until_upgraded_on_purpose(tmp_path):
    """Issue 19, item 3: resuming a committed store rewrote its records; now only
    ``add_checksums`` does, and nothing is recomputed."""
    folder = tmp_path / "trials"
    folder.mkdir()
    jobs, summaries = [], {}
    for record_path in committed_entries():
        key = record_path.name[: -len(".job.json")]
        for suffix in (".job.json", ".npz", ".json"):
            shutil.copy2(COMMITTED / f"{key}{suffix}", folder)
        record = json.loads(record_path.read_text())
        if "sha256" in record:  # the committed store was upgraded already: take it back
            del record["sha256"]
            (folder / record_path.name).write_text(json.dumps(record, indent=1, sort_keys=True))
        job = job_of(record)
        assert job.key == key  # the committed store keeps being found
        jobs.append(job)
        summaries[key] = (folder / f"{key}.npz").read_bytes(), (folder / f"{key}.json").read_bytes()
    store = Store(folder)
    old = {p.name: p.read_bytes() for p in folder.glob("*.job.json")}
    assert all(store.load(j) is not None for j in jobs)  # reading alone changes nothing
    assert {p.name: p.read_bytes() for p in folder.glob("*.job.json")} == old

    assert store.run_missing(jobs, workers=1) == []  # resuming: nothing computed, nothing rewritten
    assert {p.name: p.read_bytes() for p in folder.glob("*.job.json")} == old
    assert sorted(store.add_checksums(jobs)) == sorted(j.key for j in jobs)
    for job in jobs:
        record = json.loads((folder / f"{job.key}.job.json").read_text())
        npz, js = folder / f"{job.key}.npz", folder / f"{job.key}.json"
        assert record.pop("sha256") == {"npz": sha256_of(npz), "json": sha256_of(js)}
        assert record == json.loads(json.dumps(job.identity()))
        assert (npz.read_bytes(), js.read_bytes()) == summaries[job.key]
    edit_npz(folder / f"{jobs[0].key}.npz")  # now an edit is caught
    assert store.load(jobs[0]) is None


# ------------------------------------------------------------------ full disk
def full_disk(monkeypatch):
    """np.savez_compressed writes a little, then the disk is full."""
    def write(f, **arrays):
        f.write(b"PK\x03\x04 half a zip")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(np, "savez_compressed", write)


def test_a_full_disk_loses_nothing_stored_and_ends_in_one_line(store, monkeypatch):
    job = tiny_jobs()[0]
    summary = store.load(job)
    files = {p: p.read_bytes() for p in store.folder.iterdir() if p.is_file()}
    full_disk(monkeypatch)
    with pytest.raises(WriteError) as caught:
        store.save(job, summary)  # rewriting an entry that was there
    message = str(caught.value)
    assert caught.value.errno == errno.ENOSPC and isinstance(caught.value, OSError)
    assert str(entry(store, job, ".npz")) in message and len(message.splitlines()) == 1
    assert {p: p.read_bytes() for p in store.folder.iterdir() if p.is_file()} == files
    assert not list(store.folder.glob(".*.tmp"))


def test_a_full_disk_during_run_missing_leaves_no_half_entry(store, monkeypatch):
    jobs = tiny_jobs(3)
    full_disk(monkeypatch)
    with pytest.raises(WriteError, match=jobs[2].key):
        store.run_missing(jobs, workers=1)
    monkeypatch.undo()
    assert not list(store.folder.glob(".*.tmp"))
    assert store.run_missing(jobs, workers=1) == [jobs[2].key]


def test_atomic_write_names_the_file_and_keeps_the_old_one(tmp_path):
    path = tmp_path / "table.csv"
    atomic_write_text(path, "old")

    def fail(f):
        f.write(b"new, but only half")
        raise OSError(errno.ENOSPC, "No space left on device")
    from sandbox.files import atomic_write
    with pytest.raises(WriteError, match="cannot write .*table.csv: No space left on device"):
        atomic_write(path, fail)
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["table.csv"]


# ------------------------------------------------------------------ stale temporary files
def test_stale_temporary_files_are_removed_and_nothing_else(tmp_path):
    folder = tmp_path / "trials"
    folder.mkdir()
    old, fresh = folder / ".abc.npz.k2x_9qz1.tmp", folder / ".fig07.png.a1b2c3d4.tmp"
    others = [folder / "notes.tmp", folder / ".hidden.tmp", folder / "abc.npz"]
    for p in [old, fresh, *others]:
        p.write_bytes(b"x")
    long_ago = time.time() - 3600
    for p in [old, *others]:
        os.utime(p, (long_ago, long_ago))
    Store(folder).run_missing([], workers=1)
    assert not old.exists() and fresh.exists() and all(p.exists() for p in others)
    assert remove_stale_tmp(folder, min_age_s=0) == [fresh]


# ------------------------------------------------------------------ two processes, one store
RUNNER = textwrap.dedent("""
    import json, sys, time
    from pathlib import Path
    from sandbox.experiment import as_config
    from sandbox.records import Job
    from sandbox.store import Store
    folder, me = Path(sys.argv[1]), sys.argv[2]
    jobs = [Job(as_config("random"), seed, resets=1, steps_per_reset=200) for seed in range(4)]
    (folder.parent / f"ready_{me}").touch()
    while not (folder.parent / "go").exists():  # both start together
        time.sleep(0.005)
    print(json.dumps(Store(folder).run_missing(jobs, workers=1)))
""")


def test_two_processes_on_one_store_compute_each_entry_once(tmp_path):
    script = tmp_path / "runner.py"
    script.write_text(RUNNER)
    folder = tmp_path / "trials"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    procs = [subprocess.Popen([sys.executable, str(script), str(folder), me], env=env, text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE) for me in "ab"]
    deadline = time.time() + 60
    while not all((tmp_path / f"ready_{me}").exists() for me in "ab") and time.time() < deadline:
        time.sleep(0.01)
    (tmp_path / "go").touch()
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outs]
    computed = [key for out, _ in outs for key in json.loads(out.strip().splitlines()[-1])]
    jobs = [Job(as_config("random"), seed, 1, 200) for seed in range(4)]
    assert sorted(computed) == sorted(j.key for j in jobs)  # every entry, each exactly once
    assert all(Store(folder).load(j) is not None for j in jobs)
    assert not list(folder.glob("*.lock"))  # a lock file lives only while it is held


# ------------------------------------------------------------------ the downstream cache
def test_a_damaged_downstream_source_trial_is_moved_aside_and_run_again(tmp_path, capsys):
    from sandbox.studies.transfer.downstream_run import DownstreamScale, source_trial
    from sandbox.studies.transfer.learner import LearnerParams
    scale = DownstreamScale("tiny", 1, 300, seeds=1, source_seed=0,
                            learner=LearnerParams(episodes=1, eval_every=1, eval_episodes=0))
    first = source_trial("A", scale, tmp_path)
    npz = tmp_path / "A_seed0_1x300.npz"
    truncate(npz)
    capsys.readouterr()
    again = source_trial("A", scale, tmp_path)
    lines = err_lines(capsys)
    assert len(lines) == 1 and str(npz) in lines[0], lines
    assert len(list((tmp_path / "damaged").iterdir())) == 3  # the record, .npz and .json of the entry
    np.testing.assert_array_equal(again.discoveries, first.discoveries)
    assert npz.exists() and source_trial("A", scale, tmp_path).final_cover_rate == first.final_cover_rate


def test_a_damaged_comparison_is_an_error_naming_the_file(tmp_path):
    from sandbox.studies.transfer.sensor_comparison import Comparison
    z = np.zeros((1, 1, 2))
    c = Comparison(["set"], np.array([2]), np.array([0]), z, z, np.array([1, 2]), z, z, {}, {}, 0.5)
    c.save(tmp_path / "c")
    assert Comparison.load(tmp_path / "c").names == ["set"]
    truncate(tmp_path / "c.npz")
    with pytest.raises(DamagedFile, match="c.npz"):
        Comparison.load(tmp_path / "c")
    (tmp_path / "c.json").write_text("[1, 2")
    with pytest.raises(DamagedFile, match="c.json"):
        Comparison.load(tmp_path / "c")


def test_a_damaged_summary_file_is_an_error_naming_it(store):
    job = tiny_jobs()[0]
    garbage(entry(store, job, ".json"))
    with pytest.raises(DamagedFile, match=f"{job.key}.json"):
        TrialSummary.load(store.folder / job.key)
