"""One results store (sandbox/store.py) over one record format (sandbox/records.py): every
committed entry loads through the reader with its old key, the reader moves nothing, old
caches without records stay readable, and the store writes into figures/ only for the
documented run."""

import ast
import json
from pathlib import Path

import pytest

from sandbox.experiment import Config, as_config
from sandbox.records import RECORD, RUN_TRIALS, TRIALS, Entry, Job, Kind, Reader
from sandbox.store import Store

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = ROOT / "figures" / "data" / "trials"


def _job_of(record: dict) -> Job:
    return Job(Config.from_dict(record["config"]), record["seed"], record["resets"],
               record["steps_per_reset"], record["sample_every"])


def test_every_committed_trial_loads_through_the_reader_under_its_old_key():
    records = sorted(COMMITTED.glob(f"*{RECORD}"))
    assert len(records) > 100  # the paper-scale reproduction and its studies
    reader = Reader(COMMITTED)
    for path in records:
        job = _job_of(json.loads(path.read_text()))
        assert job.key == path.name[: -len(RECORD)], path  # the key of an entry never changes
    for path in records[:: max(1, len(records) // 12)]:  # decoding all of them takes minutes
        job = _job_of(json.loads(path.read_text()))
        summary = reader.read(job)  # checksums checked; DamagedFile if not
        assert summary.seed == job.seed and summary.resets == job.resets


def test_the_reader_moves_nothing_and_the_store_moves_a_damaged_entry_aside(tmp_path, capsys):
    store = Store(tmp_path)
    job = Job(as_config("random"), 0, resets=1, steps_per_reset=100)
    store.run_missing([job], workers=1)
    npz = tmp_path / f"{job.key}.npz"
    npz.write_bytes(npz.read_bytes()[:50])
    assert Reader(tmp_path).load(job) is None and npz.exists()  # read only: left where it is
    assert not (tmp_path / "damaged").exists()
    assert store.load(job) is None and not npz.exists()
    assert len(list((tmp_path / "damaged").iterdir())) == 3  # record, .npz, .json: nothing deleted
    assert "damaged stored trial" in capsys.readouterr().err
    assert store.run_missing([job], workers=1) == [job.key]  # computed again


def test_a_cache_written_before_records_is_read_and_gets_a_record_on_its_next_save(tmp_path):
    kind = Kind("cached trial", RUN_TRIALS.parts, RUN_TRIALS.load, RUN_TRIALS.save,
                stem=lambda e: e.key, unrecorded=True, replaced=True)
    from sandbox.experiment import run_trial
    result = run_trial("random", 0, 1, 100)
    result.save(tmp_path / "A_seed0_1x100")  # what downstream's cache held: no record
    old = Entry("A_seed0_1x100", {"job": 1})
    store = Store(tmp_path, kind)
    assert store.load(old).final_cover_rate == result.final_cover_rate
    store.save(old, result)
    record = json.loads((tmp_path / f"A_seed0_1x100{RECORD}").read_text())
    assert record["job"] == 1 and set(record["sha256"]) == {"npz", "json"}
    # the same name for another job: an older result, computed again, never called damaged
    assert store.load(Entry("A_seed0_1x100", {"job": 2})) is None
    assert not (tmp_path / "damaged").exists()


def test_the_store_writes_into_the_committed_figures_only_for_the_documented_run(tmp_path):
    job = Job(as_config("random"), 0, resets=1, steps_per_reset=100)
    link = tmp_path / "through"
    link.symlink_to(ROOT / "figures")
    for folder in (ROOT / "figures" / "data" / "not-a-store", link / "data" / "not-a-store"):
        with pytest.raises(ValueError, match=r"--store .*\(the committed results\)"):
            Store(folder).save(job, None)
        with pytest.raises(ValueError, match=r"--store .*\(the committed results\)"):
            Store(folder).run_missing([job], workers=1)
    assert not (ROOT / "figures" / "data" / "not-a-store").exists()
    inside = tmp_path / "out"
    (inside / "data").mkdir(parents=True)
    (inside / "data" / "trials").symlink_to(ROOT / "figures" / "data", target_is_directory=True)
    with pytest.raises(ValueError, match="committed results"):  # a link below the folder
        Store(inside).save(job, None)


def test_one_store_class_writes_records():
    """No module but records.py names the record's file (a string in the code, not in words),
    and no class but the store has ``run_missing``."""
    namers, runners = [], []
    for path in sorted((ROOT / "sandbox").rglob("*.py")):
        tree = ast.parse(path.read_text())
        docs = {id(n.body[0].value) for n in ast.walk(tree) if isinstance(
            n, (ast.Module, ast.ClassDef, ast.FunctionDef)) and n.body and isinstance(n.body[0], ast.Expr)}
        if any(isinstance(n, ast.Constant) and isinstance(n.value, str) and ".job.json" in n.value
               and id(n) not in docs for n in ast.walk(tree)):
            namers.append(path.name)
        runners += [f"{path.name}:{c.name}" for c in ast.walk(tree) if isinstance(c, ast.ClassDef)
                    and any(isinstance(f, ast.FunctionDef) and f.name == "run_missing" for f in c.body)]
    assert namers == ["records.py"] and runners == ["store.py:Store"]
    job = Job(as_config("A"), 3, 2, 100)
    assert TRIALS.stem(job) == job.key and RUN_TRIALS.stem(job) == f"{job.config.name}_seed3"
