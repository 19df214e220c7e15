"""The protocol of ``python -m sandbox transfer``: scales, plan, jobs, and the whole run.

``TransferScale`` / ``SCALES`` (paper: docs/transfer.md's sizes; quick: a smoke test),
``plan_transfer`` (every option checked before anything runs or is created), ``study_sets``
(the sets of every source seed), ``tabular_jobs`` / ``deep_jobs``, ``compute`` (one job, in a
worker) and ``run_transfer`` (source trials, learning runs, values, verdicts, figures, GIFs,
manifest).
"""

from __future__ import annotations

import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...experiment import DEFAULT_SETTING
from ...files import remove_stale_tmp
from ...limits import check_workers
from ...manifest import STORE, Destinations, Producer, configuration, may_write
from ...manifest import record as manifest_record
from ...scales import ScaleTable
from ...store import Store
from ...verdicts import TestSpec
from .pose_task import PoseTask
from .learner import BudgetParams, TransferRun, tabular_run
from .records import LEARNING_RUNS, LearnJob
from .sets import SET_NAMES, a_set, aprime_set, hand_set, random_set_for, source_jobs
from .tasks import BOX_TASKS, NOVELTY, TASKS, TransferTask

__all__ = ["TransferScale", "SCALES", "TransferPlan", "plan_transfer", "study_sets",
           "tabular_jobs", "deep_jobs", "compute", "run_transfer", "FOLDERS"]


@dataclass(frozen=True)
class TransferScale:
    """How big the study is. source_seeds: A and A' trials of source_resets x source_steps;
    learning_seeds: runs per set; budget: the learner's budget and evaluations; tasks: the
    tabular study's; deep_tasks / deep_sources: the deep-learner subset (task names, source
    seeds); spec: the bootstrap; gif_dpi: resolution of the policy GIFs."""

    name: str
    source_seeds: tuple[int, ...]
    source_resets: int
    source_steps: int
    learning_seeds: tuple[int, ...]
    budget: BudgetParams
    tasks: tuple[TransferTask, ...]
    deep_tasks: tuple[str, ...]
    deep_sources: tuple[int, ...]
    spec: TestSpec = TestSpec()
    gif_dpi: float = 60.0


SCALES = ScaleTable({
    "paper": TransferScale("paper", tuple(range(7000, 7008)), 200, 50_000, tuple(range(10)),
                           BudgetParams(), TASKS, ("box1-north",), tuple(range(7000, 7005)), gif_dpi=80.0),
    # quick: seeds whose 4 x 10,000-step A trial keeps fragments; two of everything
    "quick": TransferScale("quick", (2, 15), 4, 10_000, (0, 1),
                           BudgetParams(budget_s=240.0, eval_every_s=120.0, eval_episodes=1),
                           (BOX_TASKS[0], NOVELTY), ("box1-north",), (2, 15),
                           TestSpec(n_boot=1000), gif_dpi=40.0),
}, about={"paper": "5 tasks x 25 sets x 10 seeds (tabular; about 40 min on 2 free cores)",
          "quick": "a smoke test"})
FOLDERS = Destinations("transfer", full="paper", out="figures", quick_out="runs/quick-transfer",
                       store="runs/transfer", quick_store="store", store_option="--store")


@dataclass(frozen=True)
class TransferPlan:
    """A validated ``python -m sandbox transfer``."""

    scale: TransferScale
    out: Path
    store: Path
    deep: bool
    workers: int | None


def producer(sc: TransferScale, deep: bool) -> Producer:
    """Sized by the scale's rank; a run with the deep subset is larger than one without."""
    base = Producer.of_scale("transfer", f"python -m sandbox transfer --scale {sc.name}"
                             f"{' --deep' if deep else ''}", sc.name)
    return Producer(base.kind, base.command, base.scale + (" with the deep subset" if deep else ""),
                    base.size + (0.5 if deep else 0.0),
                    configuration(DEFAULT_SETTING, sc.name, sc))  # --deep: sized above, same config


def plan_transfer(scale: str = "paper", out=None, store=None, *, deep: bool = False,
                  workers: int | None = None, replace: bool = False, status: bool = False) -> TransferPlan:
    """Validate everything before anything runs or is created (ValueError naming the option;
    ImportError when --deep lacks the [deep] extra). A quick run never writes into figures/.
    ``status``: a read-only query (``stored_status``), so no folder needs to be writable."""
    sc = SCALES.pick(scale)
    check_workers(workers, "--workers")
    if deep:
        from .deep import require_deep
        require_deep()
    out, store = FOLDERS.resolve(scale, out, store, producer(sc, deep), replace, read_only=status)
    if not status:  # a file where a store's folder belongs: refused now, not after a computation
        for part in ("trials", "runs"):
            may_write(store / part, option="--store", producer=STORE)
    return TransferPlan(sc, out, store, bool(deep), workers)


def study_sets(sc: TransferScale, summaries: dict) -> dict:
    """{(set name, source seed): FragmentSet or None}: A, A', random per source seed, and the
    hand-designed set at source -1. ``summaries``: {"A": [...], "A'": [...]} in seed order."""
    sets = {}
    for s, a, ap in zip(sc.source_seeds, summaries["A"], summaries["A'"]):
        discovered = a_set(a)
        sets[(SET_NAMES[0], s)] = discovered  # None: U_I empty, nothing to transfer
        for fs in (aprime_set(ap), random_set_for(s)):
            sets[(fs.name, s)] = fs
    hand = hand_set()
    sets[(hand.name, -1)] = hand
    return sets


def tabular_jobs(sc: TransferScale, sets: dict) -> list[LearnJob]:
    """Task by task (so a task's runs finish together), every set, every learning seed."""
    return [LearnJob("tabular", task, fs, seed, source, sc.budget)
            for task in sc.tasks for (name, source), fs in sets.items() if fs is not None
            for seed in sc.learning_seeds]


def deep_jobs(sc: TransferScale, sets: dict) -> list[LearnJob]:
    """The deep subset: DQN on deep_tasks x sets of deep_sources (+ hand) x seeds; PPO raw."""
    tasks = [t for t in sc.tasks if t.name in sc.deep_tasks]
    dqn = [LearnJob("dqn", task, fs, seed, source, sc.budget) for task in tasks
           for (name, source), fs in sets.items() if fs is not None
           and (source in sc.deep_sources or source == -1) for seed in sc.learning_seeds]
    ppo = [LearnJob("ppo", task, None, seed, -1, sc.budget) for task in tasks for seed in sc.learning_seeds]
    return dqn + ppo


def compute(job: LearnJob) -> TransferRun:
    """One learning run (worker side): tabular here, DQN / PPO in ``transfer.deep``."""
    started = time.perf_counter()
    if job.learner == "tabular":
        run, _ = tabular_run(PoseTask(job.task, job.fragment_set, job.grid), job.budget,
                             np.random.default_rng(job.seed))
    else:
        from .deep import deep_run
        run = deep_run(job)
    run.wall_s = time.perf_counter() - started
    return run


def source_summaries(plan: TransferPlan, executor: Executor | None = None) -> dict:
    """The A and A' source trials, run into ``plan.store/trials`` if missing."""
    sc = plan.scale
    jobs = source_jobs(sc.source_seeds, sc.source_resets, sc.source_steps)
    trials = Store(plan.store / "trials")
    trials.run_missing(jobs["A"] + jobs["A'"], workers=plan.workers, executor=executor)
    return {name: trials.load_all(js) for name, js in jobs.items()}


def run_transfer(plan: TransferPlan, executor: Executor | None = None, log=print) -> dict:
    """The whole study; returns the verdict document (``transfer.table.verdict_doc``)."""
    from .outputs import write_outputs

    started = time.perf_counter()
    for folder in (plan.out, plan.store):
        remove_stale_tmp(folder)
    sc = plan.scale
    sets = study_sets(sc, source_summaries(plan, executor))
    log("action sets: " + "; ".join(f"{n} (source {s}): K = {0 if fs is None else len(fs)}"
                                    for (n, s), fs in sets.items()))
    jobs = tabular_jobs(sc, sets) + (deep_jobs(sc, sets) if plan.deep else [])
    runs = Store(plan.store / "runs", LEARNING_RUNS)
    runs.run_missing(jobs, compute, workers=plan.workers, executor=executor, label="learning runs")
    results = [(job, runs.load(job)) for job in jobs]
    files, doc = write_outputs(plan, sets, results, log)
    manifest_record(plan.out, producer(sc, plan.deep), files)
    log(f"transfer: {len(jobs)} learning runs, {time.perf_counter() - started:,.0f} s")
    return doc


def stored_status(plan: TransferPlan) -> list[str]:
    """How far the study got, without running anything: per learner and task, the learning runs
    stored of those planned (lines of text). The source trials must be stored first."""
    sc = plan.scale
    jobs = source_jobs(sc.source_seeds, sc.source_resets, sc.source_steps)
    trials = Store(plan.store / "trials")
    missing = [j for js in jobs.values() for j in js if trials.load(j, read_only=True) is None]
    if missing:
        return [f"source trials: {len(missing)} of {sum(map(len, jobs.values()))} not stored yet in "
                f"{plan.store / 'trials'}"]
    sets = study_sets(sc, {name: [trials.load(j, read_only=True) for j in js] for name, js in jobs.items()})
    runs = Store(plan.store / "runs", LEARNING_RUNS)
    lines = ["source trials: all stored"]
    for label, group in (("tabular", tabular_jobs(sc, sets)), ("deep", deep_jobs(sc, sets))):
        for task in sc.tasks:
            mine = [j for j in group if j.task.name == task.name]
            if mine:
                done = sum(runs.load(j, read_only=True) is not None for j in mine)
                lines.append(f"{label:8s} {task.name:12s} {done:5d} of {len(mine):5d} learning runs stored")
    return lines
