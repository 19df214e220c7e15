"""The maker of the stored r_r / l_u grid (docs/slider_grid.md), behind
``python -m sandbox slider-grid``: Algorithm A over r_r x l_u and Random beside it, many
seeds per cell, run by the sweep machinery (``sweep.py``: resumable, Dask-ready) and reduced
to per-cell aggregates on a common time grid, stored in the reader's format
(``slider_grid.SliderGrid``; the panels import only that reader).

Sizes are a ``GridScale`` of ``GRID_SCALES``: ``paper`` is the pre-registered grid,
``quick`` a smoke test. The aggregates' intervals are percentile bootstraps (B = 10,000,
seed 20261216, 95 %); single trials' ranges are their 2.5 / 97.5 % quantiles. The trials stay
in ``runs/slider-grid/`` (not committed); about 40 min on 2 cores from an empty store,
seconds from a full one.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import Executor
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..analysis import TrialSummary
from ..bootstrap import bootstrap_diff, bootstrap_stat, percentile_ci
from ..files import provenance, remove_stale_tmp
from ..manifest import Destinations, Producer, configuration
from ..manifest import record as manifest_record
from ..scales import ScaleTable
from ..slider_grid import GRID_FILE, Cell, GridScale, SliderGrid
from ..sweep import SweepPlan, plan_sweep, run_sweep

__all__ = ["GRID_SCALES", "grid_plans", "build_grid", "check_grid", "make_grid"]

_BOOT = MappingProxyType({"B": 10_000, "seed": 20261216, "level": 0.95})  # docs/slider_grid.md
_QUANTILES = (0.025, 0.975)  # the range where single trials fall

FOLDERS = Destinations("slider-grid", full="paper", out="figures/data", quick_out="runs/quick-slider-grid",
                       store="runs/slider-grid")
GRID_SCALES = ScaleTable({
    "paper": GridScale(),
    "quick": GridScale("quick", r_r=(0.1, 0.3), l_u=(25, 50), seeds=(4000, 4001, 4002), resets=2,
                      steps_per_reset=2_000, n_times=21),
}, about={"paper": "46 cells x 10 seeds x 20 episodes (about 40 min on 2 cores)", "quick": "a smoke test"})


def grid_plans(spec: GridScale, store: "str | Path", workers: int | None = None) -> tuple[SweepPlan, SweepPlan]:
    """The two sweeps of the grid: A over r_r x l_u, and Random as one cell (its l_u is
    unused: Random extracts nothing). Trials in ``store``/A/trials and ``store``/random/trials."""
    store = Path(store)
    kw = dict(resets=spec.resets, steps_per_reset=spec.steps_per_reset, workers=workers,
              setting_name=spec.setting)
    a = plan_sweep({"r_r": spec.r_r, "l_u": spec.l_u}, spec.seeds, algorithm="A", out=store / "A", **kw)
    random = plan_sweep({"l_u": (50,)}, spec.seeds, algorithm="random", out=store / "random", **kw)
    return a, random


def _aggregate(label: str, runs: list[TrialSummary], times: np.ndarray, t_primes: tuple,
               rng: np.random.Generator) -> Cell:
    cover = np.array([s.cover_rate_at(times) for s in runs])  # (n, T)
    ui = np.array([s.ui_size_at(times) for s in runs], dtype=float)
    boot = bootstrap_stat(cover, n_boot=_BOOT["B"], rng=rng)  # (B, T)
    lo, hi = percentile_ci(boot, _BOOT["level"])
    q_lo, q_hi = np.quantile(cover, _QUANTILES, axis=0, method="linear")
    u_lo, u_hi = np.quantile(ui, _QUANTILES, axis=0, method="linear")
    return Cell(label, cover=np.stack([cover.mean(axis=0), lo, hi, q_lo, q_hi]),
                ui=np.stack([ui.mean(axis=0), u_lo, u_hi]),
                final=np.array([cover[:, -1].mean(), lo[-1], hi[-1]]),
                heat=np.stack([sum(s.heatmaps[t] for s in runs) for t in t_primes]).astype(np.int32),
                n=len(runs), final_seeds=cover[:, -1].copy())


def build_grid(spec: GridScale, a_runs: dict, random_runs: list[TrialSummary], meta: dict | None = None
               ) -> SliderGrid:
    """Reduce the trials to the grid. ``a_runs[(r_r, l_u)]``: the cell's summaries."""
    rng = np.random.default_rng(_BOOT["seed"])
    first = random_runs[0]
    times = np.linspace(0.0, spec.resets * spec.steps_per_reset * first.dt, spec.n_times)
    t_primes = tuple(sorted(first.heatmaps))
    rows = tuple(tuple(_aggregate(f"A r_r={r} l_u={l}", a_runs[(r, l)], times, t_primes, rng)
                       for l in spec.l_u) for r in spec.r_r)
    random = _aggregate("Random", random_runs, times, t_primes, rng)
    ref = np.array([s.final_cover_rate for s in a_runs[spec.reference]])
    base = np.array([s.final_cover_rate for s in random_runs])
    lo, hi = percentile_ci(bootstrap_diff(ref, base, paired=False, n_boot=_BOOT["B"], rng=rng), _BOOT["level"])
    criterion = {"what": f"final r_s(A r_r={spec.reference[0]} l_u={spec.reference[1]}) - r_s(Random)",
                 "diff": float(ref.mean() - base.mean()), "lo": float(lo), "hi": float(hi),
                 "excludes_zero": bool(lo > 0 or hi < 0), "bootstrap": dict(_BOOT)}
    return SliderGrid(spec, times, t_primes, tuple(first.mag_max(t) for t in t_primes), rows, random,
                      criterion, dict(meta or {}))


def check_grid(scale: str, out=None, store=None, replace: bool = False) -> tuple[GridScale, Path, Path]:
    """The spec and the folders of ``make_grid``; ValueError naming the option if one is bad
    or if ``out`` holds a grid of a larger scale or (unless ``replace``) of another
    configuration. Creates nothing."""
    spec = GRID_SCALES.pick(scale)
    out, store = FOLDERS.resolve(scale, out, store, _maker(spec), replace)
    return spec, out, store


def _maker(spec: GridScale) -> Producer:
    return FOLDERS.producer(spec.name, configuration(spec.setting, spec.name, spec))


def make_grid(scale: str = "paper", out: "str | Path | None" = None, store: "str | Path | None" = None, *,
              workers: int | None = None, executor: Executor | None = None,
              replace: bool = False) -> SliderGrid:
    """Run (or resume) the grid's trials and write the aggregate into ``out``.

    Defaults: paper scale into figures/data with its trials in runs/slider-grid; quick scale
    into runs/quick-slider-grid (never figures/). ValueError before anything runs if an
    argument is bad, or if ``out`` holds a grid made at a larger scale."""
    from ..params import A_READING
    spec, out, store = check_grid(scale, out, store, replace)
    plans = grid_plans(spec, store, workers)
    started = time.perf_counter()
    results = [run_sweep(plan, executor=executor) for plan in plans]
    n = len(spec.seeds)
    by_cell = {(cell.explorer.r_r, cell.explorer.l_u): results[0].summaries[k * n:(k + 1) * n]
               for k, cell in enumerate(plans[0].cells)}  # the jobs' order: cell by cell, seed by seed
    reading = ", ".join(f"{k} = {v}" for k, v in A_READING.items() if k != "discard")
    grid = build_grid(spec, by_cell, results[1].summaries,
                      {"setting": spec.setting, "a_reading": f"{A_READING['discard']} ({reading})",
                       "trials_computed": sum(len(r.computed) for r in results),
                       "store": str(store), **provenance(started)})
    remove_stale_tmp(out)
    written = grid.save(out)
    manifest_record(out, _maker(spec), written)
    print(f"slider grid written to {out}/{GRID_FILE}.npz/.json", file=sys.stderr)
    return grid

