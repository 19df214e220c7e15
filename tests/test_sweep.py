"""Sweeps over a parameter grid: a tidy table, resumable, and the same on a Dask cluster.

The Dask tests need the optional extra (``pip install -e .[dask]``) and are skipped without
it; every other test here runs without dask.
"""

import csv
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

import pytest

from sandbox.params import preset
from sandbox.analysis import summarize
from sandbox.experiment import DEFAULT_SETTING, Config, run_trial, run_trials, setting
from sandbox.sweep import DASK_HINT, connect, parse_grid, plan_sweep, sweep, trial_seeds

SIZE = dict(resets=2, steps_per_reset=4_000)  # 160 s of robot time: ~50 ms a trial
GRID = {"l_max": [30, 50], "r_r": [0.1, 0.5]}  # l_max changes the very first random fragments
SEEDS = range(2)
CELLS = ["A l_max=30 r_r=0.1", "A l_max=30 r_r=0.5", "A l_max=50 r_r=0.1", "A l_max=50 r_r=0.5"]
TABLES = ("sweep.csv", "sweep_cells.csv", "sweep.json")


class Interrupt(Exception):
    pass


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    """The reference: the grid run in local worker processes."""
    return sweep(GRID, SEEDS, out=tmp_path_factory.mktemp("sweep"), workers=2, **SIZE)


@pytest.fixture(scope="module")
def dask_client():
    """A local Dask cluster of two single-threaded worker processes (about 1-2 s to start); its
    dashboard on a free port, so a test running beside it on another xdist worker cannot collide."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster, set_as_default=False) as client:
        yield client


@pytest.fixture(params=["local processes", "dask"])
def executor(request):
    """None (the sweep's own worker processes) or the executor of the local Dask cluster."""
    if request.param == "dask":
        return request.getfixturevalue("dask_client").get_executor()
    return None


def _snapshot(folder: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in folder.iterdir()}


# --------------------------------------------------------------------------- the table

def test_one_row_per_cell_and_seed_and_one_aggregate_per_cell(local_sweep):
    rows, cells = local_sweep.rows, local_sweep.cells
    assert [(r["name"], r["seed"]) for r in rows] == [(c, s) for c in CELLS for s in SEEDS]
    assert list(rows[0]) == ["name", "l_max", "r_r", "seed", "final_cover_rate", "n_fragments"]
    assert [(r["l_max"], r["r_r"]) for r in rows[::2]] == [(30, 0.1), (30, 0.5), (50, 0.1), (50, 0.5)]
    assert len({r["final_cover_rate"] for r in rows}) > 1  # the parameters do change the result
    # a row is the trial run by hand
    direct = summarize(run_trial(setting(DEFAULT_SETTING).config(preset("A", l_max=50, r_r=0.1)), 1,
                                 **SIZE))
    assert rows[5]["final_cover_rate"] == direct.final_cover_rate
    np.testing.assert_array_equal(local_sweep.summaries[5].discoveries, direct.discoveries)
    assert [c["name"] for c in cells] == CELLS
    for c in cells:
        rates = [r["final_cover_rate"] for r in rows if r["name"] == c["name"]]
        assert (c["n"], c["mean"], c["std"]) == (2, np.mean(rates), np.std(rates, ddof=1))
    assert sorted(local_sweep.computed) == sorted(job.key for job in local_sweep.plan.jobs)


def test_the_csv_and_json_hold_the_same_tables(local_sweep):
    out = local_sweep.out
    with open(out / "sweep.csv", newline="") as f:
        assert list(csv.DictReader(f)) == [{k: str(v) for k, v in r.items()} for r in local_sweep.rows]
    with open(out / "sweep_cells.csv", newline="") as f:
        assert list(csv.DictReader(f)) == [{k: str(v) for k, v in c.items()} for c in local_sweep.cells]
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["trials"] == local_sweep.rows and doc["cells"] == local_sweep.cells
    assert doc["grid"] == GRID and doc["seeds"] == list(SEEDS) and doc["algorithm"] == "A"
    assert (doc["resets"], doc["steps_per_reset"], doc["duration_s"]) == (2, 4_000, 160.0)
    assert not list(out.glob(".*.tmp"))  # atomic writes leave nothing behind


def test_a_single_seed_has_no_std(tmp_path):
    result = sweep({"r_r": [0.2]}, [3], out=tmp_path, resets=1, steps_per_reset=500, workers=1)
    assert result.cells[0]["n"] == 1 and np.isnan(result.cells[0]["std"])
    with open(tmp_path / "sweep_cells.csv", newline="") as f:
        assert next(csv.DictReader(f))["std"] == ""
    assert json.loads((tmp_path / "sweep.json").read_text())["cells"][0]["std"] is None


# --------------------------------------------------------------------------- resuming

def test_an_interrupted_sweep_resumes_without_recomputing(tmp_path, local_sweep, executor):
    out, stored = tmp_path / "resumed", []

    def stop_after_three(job, summary):
        stored.append(job)
        if len(stored) == 3:
            raise Interrupt

    with pytest.raises(Interrupt):
        sweep(GRID, SEEDS, out=out, executor=executor, workers=2, on_trial=stop_after_three, **SIZE)
    assert not any((out / name).exists() for name in TABLES)
    trials = out / "trials"
    before = _snapshot(trials)
    first = {job.key for job in stored}
    assert {name.split(".")[0] for name in before} == first and len(first) == 3

    resumed = sweep(GRID, SEEDS, out=out, executor=executor, workers=2, **SIZE)
    assert first.isdisjoint(resumed.computed) and len(resumed.computed) == 8 - 3
    for name, (mtime, data) in before.items():
        assert (trials / name).stat().st_mtime_ns == mtime and (trials / name).read_bytes() == data, name
    assert resumed.rows == local_sweep.rows and resumed.cells == local_sweep.cells
    for name in TABLES:
        assert (out / name).read_bytes() == (local_sweep.out / name).read_bytes(), name

    everything = _snapshot(trials)
    again = sweep(GRID, SEEDS, out=out, executor=executor, workers=2, **SIZE)
    assert again.computed == [] and _snapshot(trials) == everything
    assert again.rows == local_sweep.rows


def test_stored_trials_are_shared_whatever_the_grid_order(tmp_path, local_sweep):
    out = tmp_path / "copy"
    shutil.copytree(local_sweep.out, out)
    reordered = {"r_r": [0.5, 0.1], "l_max": [50]}  # another order, a part of the grid
    result = sweep(reordered, SEEDS, out=out, workers=2, **SIZE)
    assert result.computed == []
    assert [c["name"] for c in result.cells] == ["A l_max=50 r_r=0.5", "A l_max=50 r_r=0.1"]
    assert list(result.rows[0])[:3] == ["name", "r_r", "l_max"]


# --------------------------------------------------------------------------- validation

@pytest.mark.parametrize("grid, seeds, kwargs, must_name", [
    ({"rr": [0.1]}, SEEDS, {}, "grid parameter 'rr' is not a parameter of the explorer; allowed: l_u, r_r"),
    ({"r_r": [0.1, 1.5]}, SEEDS, {}, "r_r must be in [0, 1], got 1.5 (grid cell r_r=1.5)"),
    ({"r_r": [0.1], "l_u": [25, 0]}, SEEDS, {}, "l_u must be an integer in [1, 1,000], got 0"),
    ({"l_u": [25.5]}, SEEDS, {}, "l_u must be an integer in [1, 1,000], got 25.5"),
    ({"l_min": [60], "l_max": [100, 50]}, SEEDS, {}, "l_min must be <= l_max (got l_min=60, l_max=50)"),
    ({"discard": ["never", "sometimes"]}, SEEDS, {}, "discard must be one of never, literal"),
    ({"r_r": 0.3}, SEEDS, {}, "grid['r_r'] must be a list of values, got 0.3"),
    ({"discard": "never"}, SEEDS, {}, "grid['discard'] must be a list of values"),
    ({"r_r": []}, SEEDS, {}, "grid['r_r'] must hold at least one value"),
    ({"r_r": [1, 1.0]}, SEEDS, {}, "grid['r_r'] lists the same value twice"),
    ({}, SEEDS, {}, "grid must map parameter names to lists of values"),
    ({"r_r": [0.1]}, [], {}, "seeds must be distinct integers >= 0"),
    ({"r_r": [0.1]}, [0, 0], {}, "seeds must be distinct integers >= 0"),
    ({"r_r": [0.1]}, [-1], {}, "seeds must be distinct integers >= 0"),
    ({"r_r": [0.1]}, SEEDS, {"algorithm": "B"}, "algorithm must be one of random, A, A'"),
    ({"r_r": [0.1]}, SEEDS, {"resets": 0}, "resets must be an integer in [1, 10,000]"),
    ({"r_r": [0.1]}, SEEDS, {"steps_per_reset": 0}, "steps_per_reset must be an integer in [1, 1,000,000]"),
    ({"r_r": [0.1]}, SEEDS, {"workers": 0}, "workers must be an integer in [1, 256]"),
])
def test_bad_input_raises_naming_the_parameter_before_anything_runs(tmp_path, grid, seeds, kwargs,
                                                                    must_name):
    with pytest.raises(ValueError) as error:
        sweep(grid, seeds, out=tmp_path / "out", **{**SIZE, **kwargs})
    assert must_name in str(error.value)
    assert not (tmp_path / "out" / "trials").exists()


def test_an_unwritable_out_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(ValueError, match="--out must be a writable folder"):
        plan_sweep({"r_r": [0.1]}, SEEDS, out=blocker / "sub", **SIZE)


def test_parse_grid_reads_each_parameter_as_its_type():
    grid = parse_grid(["r_r=0.1,0.3", "l_u=25, 50", "extract=true,false", "discard=never,after_plays"])
    assert grid == {"r_r": [0.1, 0.3], "l_u": [25, 50], "extract": [True, False],
                    "discard": ["never", "after_plays"]}
    assert type(grid["l_u"][0]) is int and type(grid["r_r"][0]) is float


@pytest.mark.parametrize("specs, must_name", [
    (["r_r"], "grid must be given as NAME=V1,V2,..."),
    (["=0.1"], "grid must be given as NAME=V1,V2,..."),
    (["rr=0.1"], "grid parameter 'rr' is not a parameter of the explorer; allowed: l_u, r_r"),
    (["l_u=25", "l_u=50"], "grid parameter 'l_u' is given twice"),
    (["l_u=2.5"], "grid parameter l_u: every value must be an integer, got '2.5'"),
    (["r_r=0.1,,0.3"], "grid parameter r_r: every value must be a number, got ''"),
    (["extract=maybe"], "grid parameter extract: every value must be true or false"),
])
def test_parse_grid_errors_name_the_parameter(specs, must_name):
    with pytest.raises(ValueError) as error:
        parse_grid(specs)
    assert must_name in str(error.value)


def test_trial_seeds():
    assert trial_seeds(3, 5) == range(5, 8)
    with pytest.raises(ValueError, match=re.escape("trials must be an integer in [1, 10,000], got 0")):
        trial_seeds(0)
    with pytest.raises(ValueError, match=re.escape("seed must be an integer in [0, 4,294,967,294]")):
        trial_seeds(2, -1)


# --------------------------------------------------------------------------- Dask

def test_connect_without_dask_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # as if dask were not installed
    with pytest.raises(ImportError) as error:
        connect("tcp://127.0.0.1:8786")
    assert DASK_HINT in str(error.value) and "pip install -e .[dask]" in str(error.value)


@pytest.mark.parametrize("address, kwargs, must_name", [
    ("", {}, "scheduler must be an address like tcp://host:8786"),
    (None, {}, "scheduler must be an address like tcp://host:8786"),
    ("tcp://127.0.0.1:8786", {"timeout": 0}, "timeout must be a number of seconds > 0"),
])
def test_connect_rejects_a_bad_address_before_importing_dask(address, kwargs, must_name):
    with pytest.raises(ValueError, match=must_name):
        connect(address, **kwargs)


def test_the_core_package_never_imports_dask():
    """Only sandbox/sweep.py imports dask, and only inside connect()."""
    code = ("import sys, sandbox.cli, sandbox.reproduce, sandbox.sweep, sandbox.experiment, "
            "sandbox.store, sandbox.analysis; "
            "print(any(m == 'dask' or m.startswith(('dask.', 'distributed')) for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[1], check=True)
    assert out.stdout.strip() == "False"


def test_run_trials_on_dask_is_bit_identical_to_local_processes(dask_client):
    configs = [Config(preset("A"), name="A"), Config(preset("A", l_max=30), name="A l_max=30")]
    finished = []
    on_dask = run_trials(configs, SEEDS, executor=dask_client.get_executor(), on_result=finished.append,
                         **SIZE)
    local = run_trials(configs, SEEDS, workers=2, **SIZE)
    assert sorted((r.config.name, r.seed) for r in finished) == [(c.name, s) for c in configs for s in SEEDS]
    assert [(r.config, r.seed) for r in on_dask] == [(r.config, r.seed) for r in local]
    for d, p in zip(on_dask, local):
        for name in ("discoveries", "initial_bins", "poses", "box_travel", "box_wall_distance", "ui_size"):
            np.testing.assert_array_equal(getattr(d, name), getattr(p, name), err_msg=name)
        assert [f["id"] for f in d.fragments] == [f["id"] for f in p.fragments]
        for fd, fp in zip(d.fragments, p.fragments):
            np.testing.assert_array_equal(fd["actions"], fp["actions"])
    assert not np.array_equal(on_dask[0].poses, on_dask[2].poses)  # the configs differ


def test_a_sweep_on_dask_equals_the_local_sweep(tmp_path, dask_client, local_sweep):
    on_dask = sweep(GRID, SEEDS, out=tmp_path, executor=dask_client.get_executor(), **SIZE)
    assert on_dask.rows == local_sweep.rows and on_dask.cells == local_sweep.cells
    for name in TABLES:
        assert (tmp_path / name).read_bytes() == (local_sweep.out / name).read_bytes(), name
    for d, p in zip(on_dask.summaries, local_sweep.summaries):
        np.testing.assert_array_equal(d.discoveries, p.discoveries)
        np.testing.assert_array_equal(d.sample_trajectory, p.sample_trajectory)
        np.testing.assert_array_equal(d.heatmaps[50], p.heatmaps[50])


def test_connect_gives_an_executor_that_closes_its_client(dask_client):
    with connect(dask_client.scheduler.address) as executor:
        result, = run_trials(["random"], [4], resets=1, steps_per_reset=1_000, executor=executor)
    assert executor.client.status == "closed"
    np.testing.assert_array_equal(result.poses, run_trial("random", 4, 1, 1_000).poses)
