"""Parameter sweeps: one algorithm over a grid of its parameters, many seeds, resumable.

A researcher's question ("how does the final cover rate, eq 20, depend on r_r and l_u?")
as one call::

    from sandbox.sweep import sweep
    result = sweep({"r_r": [0.1, 0.3, 0.5], "l_u": [25, 50]}, seeds=range(3),
                   algorithm="A", resets=20, steps_per_reset=50_000, out="runs/sweep-rr-lu")
    result.cells   # one row per grid cell: the parameters, n, mean, std of the final cover rate

Every combination of the grid's values (a cell) runs with every seed. Every config is built
(and so validated by ExplorerParams) before anything runs. Each trial is stored in
``out/trials`` (a ``store.Store``) the moment it finishes, so an interrupted sweep resumes
where it stopped and recomputes nothing finished; the tables are then written atomically:

    out/sweep.csv        one row per (cell, seed): name, the parameters, seed,
                         final_cover_rate, n_fragments (n(U_I) at the end)
    out/sweep_cells.csv  one row per cell: name, the parameters, n, mean, std (ddof = 1,
                         empty with a single seed)
    out/sweep.json       both tables and the sweep's definition (grid, seeds, size)

Trials run in local worker processes, or on any ``concurrent.futures.Executor``: ``connect``
gives one on a Dask cluster (optional extra ``dask``; only this module imports dask, and only
inside ``connect``). A trial depends only on its config and seed, so the tables are the same
wherever they ran.

A cell's name is the algorithm and its parameters sorted by name ("A l_u=25 r_r=0.1", as
``python -m sandbox run`` names them); it is part of the trial's key in the store, so the
same cell in two sweeps (in any grid order) shares its stored trials.
"""

from __future__ import annotations

import csv
import dataclasses
import gc
import io
import itertools
import json
import logging
import math
import socket
import sys
import threading
import time
from concurrent.futures import Executor, Future
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from .params import ExplorerParams, preset
from .analysis import TrialSummary
from .experiment import DEFAULT_SETTING, Config, as_config, setting, validate_run_size
from .files import atomic_write_text
from .files import remove_stale_tmp
from .limits import MAX_SEED, MAX_SWEEP_CELLS, MAX_TRIALS, check_int, check_seed, check_workers, is_int, is_real
from .manifest import STORE, may_write
from .records import Job
from .store import Store
from .workers import WORKER_TIMEOUT_S, ClusterError

__all__ = ["SweepPlan", "SweepResult", "plan_sweep", "run_sweep", "sweep", "parse_grid",
           "trial_seeds", "format_cells", "connect", "executor_for", "ClusterError", "PARAMETERS", "DASK_HINT"]

PARAMETERS = tuple(f.name for f in dataclasses.fields(ExplorerParams))  # what a grid may vary
DASK_HINT = "install the dask extra: pip install -e .[dask]"
_WATCH_S = 0.5  # how often a Dask executor with unfinished work looks at its cluster
_CLOSE_S = 5.0  # at most this long to close a client whose cluster went away
_FORMAT = "sandbox.Sweep/1"


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep: every config exists before anything runs."""

    algorithm: str  # the preset's label: "A", "A'" or "Random"
    grid: dict  # parameter -> tuple of values (as ExplorerParams stores them), in the given order
    cells: tuple[Config, ...]  # one per combination; the last parameter varies fastest
    seeds: tuple[int, ...]
    resets: int  # episodes per trial (paper: 200)
    steps_per_reset: int  # steps of 0.02 s per episode (paper: 50,000)
    workers: int | None  # local worker processes (None: one per core); an executor wins
    out: Path

    @property
    def jobs(self) -> list[Job]:
        """Every trial, cell by cell, seed by seed (the order of the tables' rows)."""
        return [Job(c, s, self.resets, self.steps_per_reset) for c in self.cells for s in self.seeds]

    def values(self, cell: Config) -> dict:
        """The grid parameters of one cell: {name: value} in grid order."""
        return {name: getattr(cell.explorer, name) for name in self.grid}


@dataclass
class SweepResult:
    """What ``run_sweep`` did: the two tables, the stored summaries, and what it computed."""

    plan: SweepPlan
    rows: list[dict]  # one per (cell, seed): name, the parameters, seed, final_cover_rate, n_fragments
    cells: list[dict]  # one per cell: name, the parameters, n, mean, std (nan with one seed)
    summaries: list[TrialSummary]  # in the order of ``rows``
    computed: list[str]  # keys of the trials computed by this call (the rest came from the store)
    out: Path


# ------------------------------------------------------------------------- validation

def _is_values(values) -> bool:
    return isinstance(values, Iterable) and not isinstance(values, (str, bytes, Mapping))


def plan_sweep(grid: Mapping[str, Sequence], seeds: Iterable[int], *, algorithm: str = "A",
               resets: int = 200, steps_per_reset: int = 50_000, workers: int | None = None,
               out: "str | Path", setting_name: str = DEFAULT_SETTING) -> SweepPlan:
    """Validate everything and build every config; raise ValueError naming the parameter.

    setting_name: the world and eq 14 reading (experiment.SETTINGS) every cell runs on."""
    chosen = setting(setting_name)  # ValueError: setting must be one of ...
    world = chosen.world()
    base = chosen.explorer(preset(algorithm), world)  # ValueError: algorithm must be one of ...
    label = as_config(algorithm).name
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(f"grid must map parameter names to lists of values "
                         f"(allowed names: {', '.join(PARAMETERS)}), got {grid!r}")
    values: dict[str, tuple] = {}
    for name, given in grid.items():
        if name not in PARAMETERS:
            raise ValueError(f"grid parameter {name!r} is not a parameter of the explorer; "
                             f"allowed: {', '.join(PARAMETERS)}")
        if not _is_values(given):
            raise ValueError(f"grid[{name!r}] must be a list of values, got {given!r}")
        given = tuple(given)
        if not given:
            raise ValueError(f"grid[{name!r}] must hold at least one value, got an empty list")
        values[name] = given
    seeds = _check_seeds(seeds)
    n_cells = math.prod(len(v) for v in values.values())  # bounded before anything is built
    if n_cells > MAX_SWEEP_CELLS:
        raise ValueError(f"grid must have at most {MAX_SWEEP_CELLS:,} cells (the product of the "
                         f"numbers of values), got {n_cells:,}")
    if n_cells * len(seeds) > MAX_TRIALS:
        raise ValueError(f"cells x seeds must be at most {MAX_TRIALS:,} trials, got "
                         f"{n_cells:,} x {len(seeds):,}")
    cells, seen = [], {}
    for index in itertools.product(*(range(len(v)) for v in values.values())):
        overrides = {k: values[k][i] for k, i in zip(values, index)}
        try:
            params = dataclasses.replace(base, **overrides)
        except ValueError as error:
            where = ", ".join(f"{k}={v!r}" for k, v in overrides.items())
            raise ValueError(f"{error} (grid cell {where})") from None
        cell = {k: getattr(params, k) for k in values}  # as stored: 1 -> 1.0 for r_r
        key = tuple(sorted(cell.items()))
        if key in seen:  # two values of one parameter are the same (e.g. r_r 1 and 1.0)
            name, i, j = next((k, i, j) for k, i, j in zip(values, seen[key], index) if i != j)
            a, b = values[name][i], values[name][j]
            raise ValueError(f"grid[{name!r}] lists the same value twice ({a!r} and {b!r} are both "
                             f"{cell[name]!r}); every value of a parameter must be different")
        seen[key] = index
        name = " ".join([label, *(f"{k}={v}" for k, v in key)])
        cells.append(Config(explorer=params, world=world, name=name))
    normalized = {k: tuple(dict.fromkeys(getattr(c.explorer, k) for c in cells)) for k in values}
    validate_run_size(resets, steps_per_reset)
    check_workers(workers)
    out = Path(out)
    may_write(out, producer=STORE)  # a store: writable, never through a link into figures/
    return SweepPlan(label, normalized, tuple(cells), seeds, int(resets), int(steps_per_reset),
                     workers, out)


def _check_seeds(seeds) -> tuple[int, ...]:
    message = f"seeds must be distinct integers >= 0 (and <= {MAX_SEED:,}), at least one"
    if not _is_values(seeds):
        raise ValueError(f"{message}, got {seeds!r}")
    seeds = tuple(seeds)
    in_range = all(is_int(s) and 0 <= s <= MAX_SEED for s in seeds)
    if not seeds or not in_range or len(set(seeds)) != len(seeds):
        raise ValueError(f"{message}, got {list(seeds)!r}")
    return tuple(int(s) for s in seeds)


def trial_seeds(trials: int, seed: int = 0) -> range:
    """The seeds of ``trials`` trials from ``seed`` on (``--trials`` / ``--seed`` of the CLI)."""
    check_int("trials", trials, 1, MAX_TRIALS)
    check_seed(seed, trials)
    return range(int(seed), int(seed) + int(trials))


_KINDS = MappingProxyType({f.name: type(f.default) for f in dataclasses.fields(ExplorerParams)})  # int, float, bool, str
_BOOLS = MappingProxyType({"true": True, "false": False, "1": True, "0": False, "yes": True, "no": False})


def parse_grid(specs: Sequence[str]) -> dict:
    """``["r_r=0.1,0.3,0.5", "l_u=25,50"]`` -> ``{"r_r": [0.1, 0.3, 0.5], "l_u": [25, 50]}``.

    Values are read as the parameter's type (int, float, true/false, text); their ranges are
    checked by ``plan_sweep``. ValueError names the parameter.
    """
    grid: dict[str, list] = {}
    for spec in specs:
        name, sep, text = str(spec).partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"grid must be given as NAME=V1,V2,... (allowed names: "
                             f"{', '.join(PARAMETERS)}), got {spec!r}")
        if name not in _KINDS:
            raise ValueError(f"grid parameter {name!r} is not a parameter of the explorer; "
                             f"allowed: {', '.join(PARAMETERS)}")
        if name in grid:
            raise ValueError(f"grid parameter {name!r} is given twice; list all its values once: "
                             f"{name}=V1,V2,...")
        grid[name] = [_parse_value(name, item.strip()) for item in text.split(",")]
    return grid


def _parse_value(name: str, text: str):
    kind = _KINDS[name]
    try:
        if not text:
            raise ValueError
        if kind is bool:
            return _BOOLS[text.lower()]
        return kind(text)
    except (ValueError, KeyError):
        what = {int: "an integer", float: "a number", bool: "true or false", str: "a word"}[kind]
        raise ValueError(f"grid parameter {name}: every value must be {what}, got {text!r}") from None


# ------------------------------------------------------------------------- running

def run_sweep(plan: SweepPlan, *, executor: Executor | None = None,
              on_trial: Callable[[Job, TrialSummary], None] | None = None) -> SweepResult:
    """Run (or resume) the plan; store every trial as it finishes; write the tables.

    Trials already in ``plan.out/trials`` for exactly the same job are reused. ``executor``
    (e.g. ``connect(address)``) wins over ``plan.workers``; ``on_trial`` is called after each
    trial is stored.
    """
    remove_stale_tmp(plan.out)  # the tables' .tmp files of a run killed while writing them
    store = Store(plan.out / "trials")
    jobs = plan.jobs
    print(f"sweep {plan.algorithm} over {', '.join(plan.grid)}: {len(plan.cells)} cells x "
          f"{len(plan.seeds)} seeds = {len(jobs)} trials", file=sys.stderr, flush=True)
    computed = store.run_missing(jobs, workers=plan.workers, executor=executor, on_trial=on_trial)
    summaries = [store.load(j) for j in jobs]
    rows = [{"name": j.config.name, **plan.values(j.config), "seed": j.seed,
             "final_cover_rate": s.final_cover_rate, "n_fragments": int(s.n_fragments)}
            for j, s in zip(jobs, summaries)]
    cells = []
    for cell in plan.cells:
        rates = np.array([r["final_cover_rate"] for r in rows if r["name"] == cell.name])
        cells.append({"name": cell.name, **plan.values(cell), "n": len(rates),
                      "mean": float(rates.mean()),
                      "std": float(rates.std(ddof=1)) if len(rates) > 1 else math.nan})
    result = SweepResult(plan, rows, cells, summaries, computed, plan.out)
    _write_tables(result)
    return result


def sweep(grid: Mapping[str, Sequence], seeds: Iterable[int], *, out: "str | Path",
          algorithm: str = "A", resets: int = 200, steps_per_reset: int = 50_000,
          workers: int | None = None, executor: Executor | None = None,
          on_trial: Callable[[Job, TrialSummary], None] | None = None) -> SweepResult:
    """Run ``algorithm`` for every cell of ``grid`` with every seed; resumable.

    Args:
        grid: parameter of ExplorerParams -> list of values, e.g. ``{"r_r": [0.1, 0.5]}``.
        seeds: the trials' seeds, distinct integers >= 0 (the same for every cell).
        out: folder for ``trials/`` (the store), ``sweep.csv``, ``sweep_cells.csv``, ``sweep.json``.
        algorithm: the preset the grid modifies: "A", "A'" or "random".
        resets, steps_per_reset: each trial's size (paper: 200 and 50,000).
        workers: local worker processes (default: one per core).
        executor: any ``concurrent.futures.Executor`` (e.g. ``connect(address)``); wins over workers.
        on_trial: called with (job, summary) after each trial is stored.

    Raises ValueError naming the parameter before anything runs if any input is bad.
    """
    plan = plan_sweep(grid, seeds, algorithm=algorithm, resets=resets,
                      steps_per_reset=steps_per_reset, workers=workers, out=out)
    return run_sweep(plan, executor=executor, on_trial=on_trial)


# ------------------------------------------------------------------------- tables

def _plain(value):
    """A table value for CSV and JSON: nan becomes None (empty in CSV, null in JSON)."""
    return None if isinstance(value, float) and math.isnan(value) else value


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows({k: ("" if _plain(v) is None else v) for k, v in r.items()} for r in rows)
    return buffer.getvalue()


def _write_tables(result: SweepResult) -> None:
    plan, first = result.plan, result.summaries[0]
    atomic_write_text(plan.out / "sweep.csv", _csv(result.rows))
    atomic_write_text(plan.out / "sweep_cells.csv", _csv(result.cells))
    document = {
        "format": _FORMAT, "algorithm": plan.algorithm,
        "grid": {k: list(v) for k, v in plan.grid.items()}, "seeds": list(plan.seeds),
        "resets": plan.resets, "steps_per_reset": plan.steps_per_reset, "dt_s": first.dt,
        "duration_s": first.t_max_s, "n_bins": first.n_bins,
        "trials": [{k: _plain(v) for k, v in r.items()} for r in result.rows],
        "cells": [{k: _plain(v) for k, v in c.items()} for c in result.cells],
    }
    atomic_write_text(plan.out / "sweep.json", json.dumps(document, indent=1, allow_nan=False))


def format_cells(result: SweepResult) -> str:
    """The per-cell table as text: the parameters, mean +- std of the final cover rate, n."""
    plan, first = result.plan, result.summaries[0]
    names = list(plan.grid)
    lines = [f"{plan.algorithm}: final cover rate after {first.t_max_s:,.0f} s (eq 20, {first.n_bins} bins), "
             f"mean +- std over {len(plan.seeds)} seeds"]
    width = [max(len(n), *(len(str(c[n])) for c in result.cells)) for n in names]
    lines.append("  " + "  ".join(n.ljust(w) for n, w in zip(names, width)) + "    mean     std   n")
    for c in result.cells:
        std = "    -" if math.isnan(c["std"]) else f"{c['std']:.4f}"
        lines.append("  " + "  ".join(str(c[n]).ljust(w) for n, w in zip(names, width))
                     + f"  {c['mean']:.4f}  {std}  {c['n']}")
    return "\n".join(lines)


# ------------------------------------------------------------------------- Dask

class _DaskExecutor(Executor):
    """Runs calls on a Dask client and watches the cluster while any call is unfinished.

    Each ``submit`` returns a plain concurrent.futures.Future that ends with the call's
    result or error, or with ClusterError when the scheduler goes away or no worker is
    connected for ``worker_timeout`` s, so the usual ``as_completed`` loops stop instead of
    hanging. ``shutdown`` also closes the client.
    """

    def __init__(self, client, address: str, worker_timeout: float):
        self.client, self.address, self.worker_timeout = client, address, worker_timeout
        self._lock = threading.Lock()
        self._unfinished: dict[Future, object] = {}  # our future -> its Dask future
        self._failure: str | None = None
        self._closing = False
        self._stop = threading.Event()
        self._watchdog = threading.Thread(target=self._watch, name="sandbox-dask-watchdog", daemon=True)
        self._watchdog.start()

    def submit(self, fn, /, *args, **kwargs):
        if self._closing:
            raise RuntimeError("cannot schedule new futures after shutdown")
        if self._failure is None and self.client.status != "running":
            self._fail(f"the Dask scheduler at {self.address} went away")
        if self._failure is not None:
            raise ClusterError(self._failure)
        future, task = Future(), self.client.submit(fn, *args, pure=False, **kwargs)
        with self._lock:
            self._unfinished[future] = task
        task.add_done_callback(lambda task: self._settle(future, task))
        return future

    def _settle(self, future: Future, task) -> None:
        """Dask's callback thread: hand the task's outcome to ``future``."""
        if task.status == "cancelled" and not self._closing:  # the client lost the scheduler
            self._fail(f"the Dask scheduler at {self.address} went away")
            return
        outcome, error = None, None
        if task.status != "cancelled":
            try:
                outcome = task.result()
            except BaseException as raised:  # the call's own error, or the cluster's while fetching
                if task.status != "error" and self.client.status != "running":
                    self._fail(f"the Dask scheduler at {self.address} went away")
                    return
                error = raised
        with self._lock:
            if self._unfinished.pop(future, None) is None:
                return  # already failed
        if task.status == "cancelled":  # by shutdown
            future.cancel()
            future.set_running_or_notify_cancel()  # wakes as_completed / wait
        elif error is not None:
            future.set_exception(error)
        else:
            future.set_result(outcome)

    def _fail(self, reason: str) -> None:
        """End every unfinished future with one ClusterError, refuse new work, close the client."""
        with self._lock:
            unfinished, self._unfinished = self._unfinished, {}
            first = self._failure is None
            if first:
                n = len(unfinished)
                self._failure = (f"{reason}: {n} trial{'s' * (n != 1)} unfinished" if n else reason) \
                    + "; run the same command again to resume"
        error = ClusterError(self._failure)
        for future in unfinished:
            future.set_exception(error)
        if first:  # nothing left to wait for: cancel the queued tasks, stop reconnecting
            self._stop.set()
            self._close_quietly(list(unfinished.values()))

    def _close_quietly(self, tasks: list) -> None:
        """Close the client without Dask logging its reconnect loop's tracebacks to stderr."""
        loggers = [logging.getLogger(name) for name in list(logging.Logger.manager.loggerDict)
                   if name == "distributed" or name.startswith("distributed.")]
        disabled = [logger.disabled for logger in loggers]
        for logger in loggers:
            logger.disabled = True
        try:
            if tasks and self.client.status == "running":
                self.client.cancel(tasks)
            self.client.close(timeout=_CLOSE_S)
        except Exception:  # the process ends anyway; Dask cleans up at exit
            pass
        finally:
            for logger, was in zip(loggers, disabled):
                logger.disabled = was

    def _watch(self) -> None:
        """Every ``_WATCH_S`` while work is unfinished: is the scheduler there, has it a worker?"""
        no_worker_since = None
        while not self._stop.wait(_WATCH_S):
            if not self._unfinished:
                no_worker_since = None
                continue
            if self.client.status != "running":  # "connecting" after a lost scheduler, "closed"
                self._fail(f"the Dask scheduler at {self.address} went away")
                continue
            try:
                workers = len(self.client.scheduler_info()["workers"])
            except Exception:  # the status says what happened on the next round
                continue
            now = time.monotonic()
            if workers:
                no_worker_since = None
            elif no_worker_since is None:
                no_worker_since = now
            elif now - no_worker_since >= self.worker_timeout:
                self._fail(f"no Dask worker for {self.worker_timeout:g} s at {self.address}")

    def shutdown(self, wait=True, *, cancel_futures=False):
        if wait and not cancel_futures:
            with self._lock:
                unfinished = list(self._unfinished)
            wait_futures(unfinished)  # ends too if the cluster goes away meanwhile
        self._closing = True
        self._stop.set()
        with self._lock:
            tasks = list(self._unfinished.values())
        if self._failure is None and self.client.status == "running":
            if tasks:
                self.client.cancel(tasks)
            self.client.close()
        else:
            self._close_quietly([])


def executor_for(scheduler: str | None, worker_timeout: float = WORKER_TIMEOUT_S) -> Executor | None:
    """``connect(scheduler, worker_timeout=...)``, or None (local worker processes) without one."""
    return None if scheduler is None else connect(scheduler, worker_timeout=worker_timeout)


def connect(address: str, *, timeout: float = 10.0, worker_timeout: float = WORKER_TIMEOUT_S) -> Executor:
    """An executor that runs trials on the Dask scheduler at ``address`` ("tcp://host:8786").

    Pass it as ``executor=`` to ``sweep``, ``reproduce`` or ``run_trials``. Its ``shutdown``
    (or leaving a ``with connect(...) as executor:`` block) closes the connection; otherwise it
    closes when the process ends. Every worker needs this package installed, the same
    version. ImportError (with the pip command) if dask is not installed; ValueError naming
    the scheduler if the address is malformed or no scheduler answers within ``timeout`` s.
    While trials are unfinished, ClusterError (one line) ends them if the scheduler goes
    away, or if no worker is connected for ``worker_timeout`` s (``--worker-timeout``).
    """
    if not isinstance(address, str) or not address.strip():
        raise ValueError(f"scheduler must be an address like tcp://host:8786, got {address!r}")
    for name, value in (("timeout", timeout), ("worker_timeout", worker_timeout)):
        if not (is_real(value) and value > 0):
            raise ValueError(f"{name} must be a number of seconds > 0, got {value!r}")
    try:
        from dask.distributed import Client
        from distributed.comm import parse_address, parse_host_port
    except ImportError:
        raise ImportError(f"a Dask scheduler needs dask.distributed: {DASK_HINT}") from None
    try:
        scheme, location = parse_address(address)
        if scheme == "tcp":  # knock first: the common failure, without a half-made Client
            socket.create_connection(parse_host_port(location), timeout=timeout).close()
    except ValueError as error:
        raise ValueError(f"scheduler must be an address like tcp://host:8786, got {address!r} "
                         f"({error})") from None
    except OSError as error:
        raise ValueError(f"scheduler: nothing answers at {address!r} ({error.strerror or error})") from None
    failure = None
    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except Exception as error:  # timeout, something else listening there, TLS without settings...
        failure = f"scheduler: no Dask scheduler answered at {address!r}: {type(error).__name__}: {error}"
    if failure is not None:
        # the half-made Client closes itself when collected: let it while its event loop runs,
        # not at exit (20 s and a traceback)
        gc.collect()
        raise ValueError(failure[:300])
    return _DaskExecutor(client, address, float(worker_timeout))
