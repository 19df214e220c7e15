"""The stored grid behind the slider panel: aggregates equal what the trials say, the file
round-trips, a rerun recomputes nothing, and the sliders snap to the grid."""

import ast
import json
import subprocess
import sys

from pathlib import Path

import numpy as np
import pytest

from sandbox.cli import main
from sandbox.slider_grid import GRID_FILE, SliderGrid
from sandbox.studies.slider_grid_maker import GRID_SCALES, grid_plans, make_grid
from sandbox.store import Store
from sandbox.sweep import parse_grid, plan_sweep, trial_seeds


@pytest.fixture(scope="module")
def quick_grid(tmp_path_factory):
    out = tmp_path_factory.mktemp("grid")
    return make_grid("quick", out, workers=1), out


def _cell_summaries(out, r_r, l_u):
    spec = GRID_SCALES["quick"]
    a, random = grid_plans(spec, out / "store")
    store = Store(out / "store" / "A" / "trials")
    jobs = [j for j in a.jobs if (j.config.explorer.r_r, j.config.explorer.l_u) == (r_r, l_u)]
    return store.load_all(jobs), Store(out / "store" / "random" / "trials").load_all(random.jobs)


def test_each_cell_is_the_aggregate_of_its_own_trials(quick_grid):
    grid, out = quick_grid
    runs, random_runs = _cell_summaries(out, 0.3, 50)
    cover = np.array([s.cover_rate_at(grid.times_s) for s in runs])
    cell = grid.cell(0.3, 50)
    np.testing.assert_allclose(cell.cover[0], cover.mean(axis=0), rtol=1e-6)
    np.testing.assert_allclose(cell.cover[3:], np.quantile(cover, [0.025, 0.975], axis=0), rtol=1e-6)
    assert (cell.cover[1] <= cell.cover[0] + 1e-7).all() and (cell.cover[0] <= cell.cover[2] + 1e-7).all()
    assert cell.final[0] == pytest.approx(np.mean([s.final_cover_rate for s in runs]))
    assert (cell.heat[0] == sum(s.heatmaps[grid.t_primes[0]] for s in runs)).all()
    ui = np.array([s.ui_size_at(grid.times_s) for s in runs])
    np.testing.assert_allclose(cell.ui[0], ui.mean(axis=0), rtol=1e-6)
    diff = cell.final[0] - np.mean([s.final_cover_rate for s in random_runs])
    assert grid.criterion["diff"] == pytest.approx(diff)
    assert grid.criterion["excludes_zero"] == (grid.criterion["lo"] > 0 or grid.criterion["hi"] < 0)
    assert grid.times_s[0] == 0 and grid.times_s[-1] == pytest.approx(2 * 2000 * 0.02)


def test_the_file_round_trips_and_a_rerun_recomputes_nothing(quick_grid):
    grid, out = quick_grid
    before = (out / f"{GRID_FILE}.npz").read_bytes()
    again = make_grid("quick", out, workers=1)
    assert again.meta["trials_computed"] == 0
    assert (out / f"{GRID_FILE}.npz").read_bytes() == before  # same bytes, whatever the workers
    loaded = SliderGrid.load(out)
    assert loaded.spec == grid.spec and loaded.t_primes == grid.t_primes
    for i in range(len(grid.spec.r_r)):
        for j in range(len(grid.spec.l_u)):
            np.testing.assert_allclose(loaded.a[i][j].cover, grid.a[i][j].cover, rtol=1e-6)
            assert (loaded.a[i][j].heat == grid.a[i][j].heat).all()
    assert loaded.random.label == "Random" and loaded.provenance_line() == grid.provenance_line()


def test_sliders_snap_to_the_nearest_grid_value(quick_grid):
    grid, _ = quick_grid
    assert grid.snap(0.24, 40) == (1, 1) and grid.snap(0.0, 0) == (0, 0) and grid.snap(0.9, 1000) == (1, 1)
    assert grid.cell(0.26, 49) is grid.a[1][1] is grid.reference


def test_a_damaged_grid_is_named_and_a_missing_one_says_how_to_make_it(tmp_path, quick_grid):
    with pytest.raises(FileNotFoundError, match="python -m sandbox slider-grid"):
        SliderGrid.load(tmp_path)
    _, out = quick_grid
    for name in (f"{GRID_FILE}.npz", f"{GRID_FILE}.json"):
        (tmp_path / name).write_bytes((out / name).read_bytes())
    (tmp_path / f"{GRID_FILE}.npz").write_bytes(b"truncated")
    with pytest.raises(ValueError, match="slider grid in .* cannot be read"):
        SliderGrid.load(tmp_path)


def test_the_paper_grid_reuses_the_trials_of_the_documented_sweep_commands(tmp_path):
    """grid_plans must name exactly the jobs of the two `sweep` command lines of docs/notebooks.md
    ("The grid panel"; docs/slider_grid.md), so trials computed either way are found by the other."""
    spec = GRID_SCALES["paper"]
    a, random = grid_plans(spec, tmp_path)
    kw = dict(resets=20, steps_per_reset=50_000, workers=None)
    cli_a = plan_sweep(parse_grid(["r_r=0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9", "l_u=10,25,50,75,100"]),
                       trial_seeds(10, 4000), algorithm="A", out=tmp_path / "A", **kw)
    cli_random = plan_sweep(parse_grid(["l_u=50"]), trial_seeds(10, 4000), algorithm="random",
                            out=tmp_path / "random", **kw)
    assert sorted(j.key for j in a.jobs) == sorted(j.key for j in cli_a.jobs)
    assert [j.key for j in random.jobs] == [j.key for j in cli_random.jobs]
    assert len(a.jobs) == 450 and len(random.jobs) == 10


def test_the_command_line_refuses_a_quick_grid_over_a_paper_one(tmp_path, quick_grid, capsys):
    _, out = quick_grid
    paper = tmp_path / "data"
    paper.mkdir()
    (paper / f"{GRID_FILE}.json").write_text("{}")
    (paper / "MANIFEST.json").write_text(json.dumps({"files": {f"{GRID_FILE}.json": {
        "kind": "slider-grid", "command": "python -m sandbox slider-grid --scale paper",
        "scale": "paper scale", "size": 2}}}))
    assert main(["slider-grid", "--scale", "quick", "--out", str(paper)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--out" in err and "paper scale" in err
    assert not (paper / "store").exists()


def test_the_reader_loads_no_sweep_store_or_dask_code():
    """The panels' half of the grid (``slider_grid``) is the format and a cell only: imported in
    a fresh process it brings no sweep, trial store, run folder, Dask or studies module; the
    grid panel's own imports name the reader and never the maker."""
    code = ("import sys, sandbox.slider_grid; print(' '.join(sorted(m for m in sys.modules if "
            "m.split('.')[0] in ('dask', 'distributed') or m in ('sandbox.sweep', 'sandbox.store', "
            "'sandbox.records', 'sandbox.locks') or m.startswith('sandbox.studies'))))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert loaded.stdout.split() == []
    panel = ast.parse((Path(__file__).parent.parent / "sandbox" / "widgets" / "grid.py").read_text())
    modules = {node.module for node in ast.walk(panel) if isinstance(node, ast.ImportFrom)}
    assert "slider_grid" in modules
    assert not modules & {"sweep", "store", "studies.slider_grid_maker", "studies"}
