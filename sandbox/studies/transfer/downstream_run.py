"""The protocol of ``python -m sandbox downstream``: scales, plan, source trials, run.

``DOWNSTREAM_SCALES`` (paper, quick), ``plan_downstream`` (validates everything before
anything runs), ``source_trial`` (the A and A' trials, cached), ``best_seed``,
``greedy_record`` (one greedy episode for the GIF) and ``run_downstream`` (the whole
experiment: figure, GIFs, stored comparisons, summary, manifest).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..actions import FragmentSet, empty_field
from ...params import preset
from ...episodes import EpisodeRecord, record_fragments
from ...experiment import DEFAULT_SETTING, Config, TrialResult, as_config, run_trial
from ...files import atomic_write, atomic_write_text, remove_stale_tmp
from ...limits import (MAX_EPISODES, MAX_LEARNING_SEEDS, MAX_RESETS, MAX_SEED, MAX_STEPS_PER_RESET,
                      check_int, check_real, check_workers)
from ...manifest import Destinations, Producer, configuration
from ...manifest import read as manifest_read
from ...manifest import record as manifest_record
from ...plots.learning import learning_figure
from ...records import RUN_TRIALS, Entry, Job, Kind
from ...scales import ScaleTable
from ...store import Store
from ...workers import local_pool
from .sensor_comparison import Comparison, compare, comparison_key, results_table
from .learner import LearnerParams, greedy_action
from .sets import build_sets
from .sensor_task import BoxTask, TaskParams


def greedy_record(task: TaskParams, fragment_set: FragmentSet, q: np.ndarray,
                  rng: np.random.Generator, config: Config | None = None) -> tuple[EpisodeRecord, bool]:
    """Record one episode of the greedy policy of ``q`` (random tie-breaks from ``rng``), every
    step, as an ``episodes.EpisodeRecord`` for ``render.save_gif`` (``episodes.record_fragments``).
    ``source`` of a step is the id of the extracted fragment I_i played
    (``FragmentSet.sources``; -1 if it is none), so the GIF's caption names it. The record
    ends at the goal step. ``config`` labels the record (default: a placeholder, preset A in
    the task's world, named after the set). Returns (record, success).
    """
    env = BoxTask(task, fragment_set, sample_every=1)

    def greedy(sensor: np.ndarray, last: int) -> int:
        return greedy_action(q[env.state(sensor, last)], rng)

    config = config or Config(explorer=preset("A"), world=task.world, name=fragment_set.name)
    return record_fragments(env.world, fragment_set.fragments, greedy, task.time_limit_steps,
                            config, goal=env.goal.reached, sources=fragment_set.sources)


# --------------------------------------------------------------------------- the protocol

@dataclass(frozen=True)
class DownstreamScale:
    """How big ``run_downstream`` is.

    name: "paper" (the source trials at the paper's size) or "quick" (a smoke test).
    source_resets, source_steps: episodes x steps of the A and A' source trials (paper: 200 x
        50,000 steps of 0.02 s); source_seed: their seed.
    seeds: learning runs per action set (seeds 0 .. seeds-1).
    learner: the Q-learner (episodes, alpha, gamma, epsilon, evaluation).
    random_seed: seed of the generator that draws the random set.
    block: episodes per point of the training curves.
    gif_dpi: resolution of the GIFs (60: each well under 1 MB).
    """

    name: str
    source_resets: int
    source_steps: int
    seeds: int
    learner: LearnerParams
    source_seed: int = 0
    random_seed: int = 0
    block: int = 20
    gif_dpi: float = 60.0

    def __post_init__(self):
        for n, low, high in (("source_resets", 1, MAX_RESETS), ("source_steps", 1, MAX_STEPS_PER_RESET),
                             ("seeds", 1, MAX_LEARNING_SEEDS), ("source_seed", 0, MAX_SEED),
                             ("random_seed", 0, MAX_SEED), ("block", 1, MAX_EPISODES)):
            check_int(n, getattr(self, n), low, high)
        if not isinstance(self.learner, LearnerParams):
            raise TypeError("learner must be a LearnerParams")
        check_real("gif_dpi", self.gif_dpi, 10.0, 300.0)


FOLDERS = Destinations("downstream", full="paper", out="figures", quick_out="runs/quick-downstream",
                       store="runs/downstream", quick_store="cache", store_option="--cache")
DOWNSTREAM_SCALES = ScaleTable({
    # paper: the source trials are seed 0 of the reproduction's (protocol 2's reading keeps a
    # set; under protocol 1's, base_rate, seeds 0-3 kept none and seed 4 was taken)
    "paper": DownstreamScale("paper", 200, 50_000, seeds=10, source_seed=0,
                             learner=LearnerParams(episodes=400)),
    # quick: seed 7 is a seed whose short A trial keeps fragments (most keep none that early)
    "quick": DownstreamScale("quick", 4, 10_000, seeds=2, source_seed=7, block=5, gif_dpi=40.0,
                             learner=LearnerParams(episodes=20, eval_every=10, eval_episodes=2)),
}, about={"paper": "source trials of 200 x 1000 s (cached), 10 seeds", "quick": "a smoke test"})


def source_trial(algorithm: str, scale: DownstreamScale, cache: "str | os.PathLike",
                 log=None) -> TrialResult:
    """``run_trial(preset(algorithm), source_seed, source_resets, source_steps)``, cached.

    The result is stored in ``cache`` as ``<A|Aprime>_seed<s>_<resets>x<steps>.json/.npz``
    (``TrialResult.save``) and read back from there the next time; a trial depends only on
    its config and seed, so the cache holds exactly what a rerun would compute. A cached trial
    whose stored config differs from today's preset and WorldParams is run again (a change
    of the code's physics is not detected: delete the cache folder after one). A damaged one
    is moved into ``cache/damaged/`` with one line on stderr (``files.move_aside``) and run again.
    """
    if algorithm not in ("A", "A'"):
        raise ValueError(f"algorithm must be 'A' or \"A'\", got {algorithm!r}")
    label = "Aprime" if algorithm == "A'" else "A"
    stem = f"{label}_seed{scale.source_seed}_{scale.source_resets}x{scale.source_steps}"
    entry = Entry(stem, Job(as_config(algorithm), scale.source_seed, scale.source_resets,
                            scale.source_steps).identity())
    store = Store(cache, _CACHED_TRIALS, option="--cache")
    cached = store.load(entry)
    if cached is not None and cached.config.to_dict() == as_config(algorithm).to_dict():
        return cached  # else absent, damaged, or the parameters changed since it was stored
    if log:
        log(f"running the source trial {algorithm} seed {scale.source_seed}: {scale.source_resets} x "
            f"{scale.source_steps} steps (cached in {Path(cache) / stem}.json/.npz) ...")
    result = run_trial(algorithm, scale.source_seed, scale.source_resets, scale.source_steps)
    store.save(entry, result)
    return result


# The cache's entries (the one store's record format): named, and read back also when they
# were written before records existed (then checked by what they hold, as before).
_CACHED_TRIALS = dataclasses.replace(RUN_TRIALS, what="cached trial", stem=lambda e: e.key,
                                     unrecorded=True, replaced=True)
_COMPARISONS = Kind("cached comparison", ("npz", "json"), lambda stem: Comparison.load(stem),
                    lambda c, stem: c.save(stem), unrecorded=True, replaced=True)


@dataclass(frozen=True)
class DownstreamPlan:
    """A validated ``python -m sandbox downstream``."""

    scale: DownstreamScale
    out: Path
    cache: Path
    workers: int | None
    task: TaskParams = field(default_factory=TaskParams)


def plan_downstream(scale: str = "paper", out=None, cache=None, *,
                    seeds: int | None = None, episodes: int | None = None,
                    workers: int | None = None, replace: bool = False) -> DownstreamPlan:
    """Validate everything before anything runs or is created; a ValueError names the option
    and its range. ``out``/``cache`` default to figures/ and runs/downstream/ at paper scale,
    and to runs/quick-downstream/ (figures and cache) at any smaller scale: a quick run never
    writes into figures/."""
    sc = DOWNSTREAM_SCALES.pick(scale)
    if seeds is not None:
        sc = dataclasses.replace(sc, seeds=check_int("--seeds", seeds, 1, MAX_LEARNING_SEEDS))
    if episodes is not None:
        sc = dataclasses.replace(sc, learner=dataclasses.replace(sc.learner, episodes=check_int("--episodes", episodes, 1,
                                                                          MAX_EPISODES)))
    check_workers(workers, "--workers")
    out, cache = FOLDERS.resolve(scale, out, cache, _producer(sc), replace)
    return DownstreamPlan(sc, out, cache, workers)


def _producer(sc: DownstreamScale) -> Producer:
    """Sized by the computation: learning runs x episodes x the source trial's steps."""
    base = DOWNSTREAM_SCALES[sc.name]
    options = "".join(f" --{name} {mine}" for name, mine, theirs in
                      (("seeds", sc.seeds, base.seeds), ("episodes", sc.learner.episodes, base.learner.episodes))
                      if mine != theirs)
    return Producer("downstream", f"python -m sandbox downstream --scale {sc.name}{options}",
                    f"{sc.name} scale: {sc.seeds} seeds x {sc.learner.episodes} episodes",
                    float(sc.seeds * sc.learner.episodes * sc.source_resets * sc.source_steps),
                    configuration(DEFAULT_SETTING, sc.name, sc))


def best_seed(c: Comparison, i: int = 0) -> tuple[int, float, float]:
    """The seed index whose greedy policy of set ``i`` did best at the last evaluation: highest
    success rate, then shortest time to goal, then first. Returns (index, success, time s)."""
    n = len(c.seeds)
    if not c.eval_success.shape[-1]:
        return 0, math.nan, math.nan
    success, t = c.eval_success[i, :, -1], c.eval_time_s[i, :, -1]
    j = int(np.lexsort((np.arange(n), t, -success))[0])
    return j, float(success[j]), float(t[j])


def _source_trials(sc: DownstreamScale, cache: Path, workers: int | None, log) -> list[TrialResult]:
    """A and A' (cached); the two run side by side when both are missing and workers allow."""
    if (workers or os.cpu_count() or 1) > 1:
        with local_pool(2) as pool:
            futures = [pool.submit(source_trial, name, sc, cache) for name in ("A", "A'")]
            if log:
                log(f"source trials A and A' seed {sc.source_seed}, {sc.source_resets} x "
                    f"{sc.source_steps} steps: read from or written to {cache}/")
            return [f.result() for f in futures]
    return [source_trial(name, sc, cache, log) for name in ("A", "A'")]


def _comparisons(plan: DownstreamPlan, sets: list[FragmentSet], tasks: list[TaskParams],
                 log=None) -> tuple[list[Comparison], list[Path]]:
    """One comparison per task (state reading), saved as comparison_<scale>_<state>; one
    already stored there from the same sets, task, learner and seeds is read back instead."""
    sc = plan.scale
    comparisons, stems = [], []
    for task in tasks:
        stem = plan.cache / f"comparison_{sc.name}_{'last_action' if task.last_action else 'sensor'}"
        key = comparison_key(sets, task, sc.learner, range(sc.seeds))
        # a stored key (the package's old name in it): kept as it is, so stored entries load
        entry = Entry(stem.name, {"format": "sandbox.studies.downstream.Comparison/1", "key": key})
        store = Store(plan.cache, _COMPARISONS, option="--cache")
        c = store.load(entry)
        if c is None or c.key != key:
            c = compare(sets, task, sc.learner, range(sc.seeds), plan.workers)
            store.save(entry, c)
        elif log:
            log(f"learning runs of state {task.state_label}: read from {stem}.json/.npz "
                f"(the same sets, task, learner and seeds)")
        comparisons.append(c)
        stems.append(stem)
    return comparisons, stems


def _base_action_gifs(plan: DownstreamPlan, a_set) -> list[Path]:
    """gif_base_action_<k>.gif, one per base action of A's set; those a downstream run made
    for a larger set go (MANIFEST.json says who made each; another command's or the user's
    own file stays)."""
    from ...gifs import fragments_gif  # matplotlib only when a GIF is asked for

    sc, field = plan.scale, empty_field(plan.task.world)
    gifs = []
    for k, b in enumerate(a_set, 1):
        label = f"base action {k}/{len(a_set)} of A: {b.name} ({100 * b.credit_share:.0f}% credit)"
        actions = np.asarray(b.actions, dtype=float).reshape(-1, 2)
        gifs.append(fragments_gif([actions], plan.out / f"gif_base_action_{k}.gif", params=field,
                                  labels=[label], every=2, fps=20, dpi=sc.gif_dpi))
    made = manifest_read(plan.out)  # only what a downstream run made goes, never another's file
    for stale in plan.out.glob("gif_base_action_*.gif"):  # left by a run with a larger set
        tail = stale.stem.rsplit("_", 1)[-1]
        if (tail.isdigit() and int(tail) > len(a_set) and stale.is_file()
                and made.get(stale.name) is not None and made[stale.name].kind == "downstream"):
            stale.unlink()
    return gifs


def _policy_gif(plan: DownstreamPlan, tasks: list[TaskParams], sets: list[FragmentSet],
                comparisons: list[Comparison], a_result: TrialResult):
    """gif_downstream_policy.gif: the greedy policy of A's set, the best seed of the state
    reading whose best seed does best (ties to the first). Returns (path, reading index v,
    seed, record, reached)."""
    from ...render import save_gif

    sc = plan.scale
    picks = [best_seed(c, 0) for c in comparisons]
    v = max(range(len(tasks)), key=lambda j: (np.nan_to_num(picks[j][1]), -j))
    j = picks[v][0]
    seed = int(comparisons[v].seeds[j])
    record, reached = greedy_record(tasks[v], sets[0], comparisons[v].q[0][j],
                                    np.random.default_rng(seed),
                                    Config(explorer=a_result.config.explorer, world=plan.task.world,
                                           name="greedy Q policy over A's set"))
    n = len(record.actions)
    every = max(5, math.ceil(n / 240))  # at most ~240 frames: well under 1 MB at dpi 60
    policy_gif = save_gif(record, plan.out / "gif_downstream_policy.gif", every=every, fps=20,
                          start=(n - 1) % every, dpi=sc.gif_dpi)  # the last frame: the goal step
    return policy_gif, v, seed, record, reached


def run_downstream(plan: DownstreamPlan, log=print) -> dict:
    """The whole experiment: the source trials (cached), the four sets, one comparison per
    state reading (s(t); s(t) + last action), the figure, the GIFs.

    Writes into ``plan.out``: downstream_learning.png, gif_base_action_<k>.gif (k = 1..K, one
    per base action of A's set) and gif_downstream_policy.gif (the greedy policy of A's set:
    the best seed of the state reading whose best seed does best, ties to s(t)); into
    ``plan.cache``: comparison_<scale>_<state>.json/.npz (read back by the next run with the
    same sets, task, learner and seeds: a redraw learns nothing again) and summary_<scale>.json.
    Returns {"figure", "policy_gif", "base_action_gifs", "comparisons", "tables", "timings_s"}.
    """
    from ... import render  # noqa: F401  matplotlib animation only here (imported first, as always)

    sc, timings = plan.scale, {}
    started = time.perf_counter()
    for folder in (plan.out, plan.cache):  # the .tmp files of a run killed while writing
        remove_stale_tmp(folder)
    a_result, aprime_result = _source_trials(sc, plan.cache, plan.workers, log)
    timings["source_trials_s"] = time.perf_counter() - started

    t0 = time.perf_counter()
    sets, a_set = build_sets(a_result, aprime_result, sc.random_seed, plan.task.world)
    timings["sets_s"] = time.perf_counter() - t0
    log("action sets: " + "; ".join(f"{fs.name}: K = {len(fs)}" for fs in sets))

    t0 = time.perf_counter()
    tasks = [replace(plan.task, last_action=False), replace(plan.task, last_action=True)]
    comparisons, stems = _comparisons(plan, sets, tasks, log)
    timings["learning_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    figure = plan.out / "downstream_learning.png"
    fig = learning_figure(comparisons, sc.block)
    atomic_write(figure, lambda f: fig.savefig(f, format="png", dpi=100))
    timings["figure_s"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    gifs = _base_action_gifs(plan, a_set)
    policy_gif, v, seed, record, reached = _policy_gif(plan, tasks, sets, comparisons, a_result)
    timings["gifs_s"] = time.perf_counter() - t0
    timings["total_s"] = time.perf_counter() - started

    tables = [results_table(c) for c in comparisons]
    policy = {"state": tasks[v].state_label, "seed": seed, "reached_goal": bool(reached),
              "seconds": len(record.actions) * plan.task.world.dt}
    summary = {"scale": sc.name, "task": plan.task.to_dict(), "learner": sc.learner.to_dict(),
               "seeds": sc.seeds, "source": {"seed": sc.source_seed, "resets": sc.source_resets,
                                             "steps_per_reset": sc.source_steps},
               "sets": {fs.name: list(fs.labels) for fs in sets}, "tables_markdown": tables,
               "policy_gif": policy, "timings_s": timings}
    atomic_write_text(plan.cache / f"summary_{sc.name}.json", json.dumps(summary, indent=1))
    manifest_record(plan.out, _producer(sc), [figure, policy_gif, *gifs])
    for table in tables:
        log(table + "\n")
    log(f"gif_downstream_policy.gif: greedy policy over A's set, state = {policy['state']}, seed "
        f"{seed}: {'reached the goal' if reached else 'did not reach the goal'} in "
        f"{policy['seconds']:.1f} s")
    log("timings (s): " + ", ".join(f"{k[:-2]} {v:.1f}" for k, v in timings.items()))
    return {"figure": figure, "policy_gif": policy_gif, "base_action_gifs": gifs,
            "comparisons": stems, "tables": tables, "timings_s": timings}
