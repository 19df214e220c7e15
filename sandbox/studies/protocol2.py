"""Protocol 2 (docs/protocol.md, addendum): A's discard reading chosen again, so A keeps a set.

Stages, each resumable (trials live in a ``store.Store``), added to protocol 1's claims.json
without touching what protocol 1 wrote:

select   A with each candidate reading, 10 seeds x 200 episodes; the criterion: a set kept
         (n(U_I) >= 1 at every episode end from 10 on) on the most seeds, then the highest
         mean final r_s.
claims   the five configurations of protocol 1 with the chosen reading on fresh seeds.
map      the chosen reading as a new column of protocol 1's claims map (the map's seeds).
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..analysis import TrialSummary
from ..claims import claim_descriptions, evaluate_claims
from ..experiment import DEFAULT_SETTING, LINEAGE_COLUMNS
from .fidelity import (CLAIM_SEED0, FIDELITY_SCALES, READINGS_2, FrozenChoiceError, checkpoints_s,
                       claim_configs, claim_jobs, claims_stage, draw_claims_figures, trial_config)
from .fidelity import maker as claims_maker
from ..files import atomic_write_text, provenance, read_json, remove_stale_tmp
from ..limits import check_choice, check_workers
from ..manifest import Destinations, Producer
from ..manifest import record as manifest_record
from ..params import A_READING
from ..records import Job
from ..store import Store

__all__ = ["Protocol2Scale", "PROTOCOL2_SCALES", "KEEP_FROM_EPISODE", "selection_jobs",
           "claim_jobs_2", "reading_row", "choose_reading", "select", "claims", "map_column",
           "Protocol2Plan", "plan_protocol2", "run_protocol2"]


@dataclass(frozen=True)
class Protocol2Scale:
    """Trials and episodes of each stage of protocol 2 (50,000 steps = one 1000 s episode)."""

    name: str
    steps_per_reset: int
    selection_trials: int  # A per candidate reading (protocol 2: 10 x 200)
    selection_resets: int
    claim_trials: int  # per configuration (30 x 50, as protocol 1)
    claim_resets: int
    map_trials: int  # per map cell (10, protocol 1's map seeds 3000-3009)


PROTOCOL2_SCALES = MappingProxyType({
    "medium": Protocol2Scale("medium", 50_000, 10, 200, 30, 50, 10),
    "quick": Protocol2Scale("quick", 2_000, 2, 12, 3, 5, 2),
})
SELECTION_SEED0, CLAIM2_SEED0 = 5000, 6000
KEEP_FROM_EPISODE = 10  # a seed keeps a set if n(U_I) >= 1 at the end of every episode from here
TIE_MARGIN = 0.005  # final r_s
REPORT_EPISODES = (10, 50, 100, 200)
_DISCARDED = LINEAGE_COLUMNS.index("discarded_step")  # -1 while in U_I


# --------------------------------------------------------------------------- select
def selection_jobs(scale: Protocol2Scale, setting_name: str) -> dict[str, list[Job]]:
    seeds = range(SELECTION_SEED0, SELECTION_SEED0 + scale.selection_trials)
    return {reading: [Job(trial_config(setting_name, "A", reading), seed, scale.selection_resets,
                          scale.steps_per_reset) for seed in seeds]
            for reading in READINGS_2}


def reading_row(reading: str, summaries: list[TrialSummary]) -> dict:
    """Every figure the addendum reports for one candidate, per seed and pooled."""
    sizes = np.array([s.ui_size_at_episode_ends() for s in summaries]).astype(int)  # (trials, R)
    first = min(KEEP_FROM_EPISODE, sizes.shape[1]) - 1
    keeps = (sizes[:, first:] >= 1).all(axis=1)
    half = [s.resets // 2 * s.steps_per_reset for s in summaries]
    rates = [s.final_cover_rate for s in summaries]
    at = {str(e): {"min": int(sizes[:, e - 1].min()), "median": float(np.median(sizes[:, e - 1])),
                   "max": int(sizes[:, e - 1].max())}
          for e in REPORT_EPISODES if e <= sizes.shape[1]}
    return {"reading": reading, **READINGS_2[reading], "seeds": [s.seed for s in summaries],
            "keeps_a_set": keeps.tolist(), "seeds_keeping": int(keeps.sum()),
            "n_fragments_at_episode_end": at,
            "max_held": [int(s.ui_size[:, 1].max()) if len(s.ui_size) else 0 for s in summaries],
            "discards_in_second_half": [int((s.lineage[:, _DISCARDED] >= h).sum())
                                        for s, h in zip(summaries, half)],
            "final_cover_rate": rates, "final_cover_rate_mean": float(np.mean(rates)),
            "final_cover_rate_std": float(np.std(rates, ddof=1)) if len(rates) > 1 else 0.0,
            "final_n_fragments": [s.n_fragments for s in summaries],
            "top_lineage_share": [s.top_lineage_share() for s in summaries]}


def choose_reading(rows: list[dict]) -> dict:
    """The addendum's rule: the readings keeping a set on the most seeds (all, if any does),
    then the highest mean final r_s (within 0.005: the first listed)."""
    most = max(r["seeds_keeping"] for r in rows)
    keeping = [r for r in rows if r["seeds_keeping"] == most]
    top = max(r["final_cover_rate_mean"] for r in keeping)
    best = next(r for r in keeping if r["final_cover_rate_mean"] >= top - TIE_MARGIN)
    n = len(rows[0]["seeds"])
    return {"reading": best["reading"], "keeps_on_every_seed": most == n,
            "reason": f"{len(keeping)} of {len(rows)} readings keep a set on {most} of {n} seeds "
                      f"(n(U_I) >= 1 at every episode end from {KEEP_FROM_EPISODE}); the highest "
                      f"mean final r_s (ties within {TIE_MARGIN}: the first listed)"}


def select(scale: Protocol2Scale, store: Store, setting_name: str, *,
           workers: int | None = None, executor: Executor | None = None) -> dict:
    """Stage select: A with every candidate reading on the new seeds; the chosen reading."""
    jobs = selection_jobs(scale, setting_name)
    print(f"protocol 2 select: A with {len(jobs)} readings on {setting_name}", file=sys.stderr, flush=True)
    store.run_missing([j for js in jobs.values() for j in js], workers=workers, executor=executor)
    rows = [reading_row(r, store.load_all(js)) for r, js in jobs.items()]
    return {"scale": scale.name, "setting": setting_name, "rows": rows, "choice": choose_reading(rows)}


# --------------------------------------------------------------------------- claims, map
def claim_jobs_2(scale: Protocol2Scale, setting_name: str, reading: str) -> dict[str, list[Job]]:
    """The five groups with ``reading`` on the fresh seeds 6000-6029."""
    return claim_jobs(scale, claim_configs(setting_name, reading), scale.claim_trials, CLAIM2_SEED0)


def claims(scale: Protocol2Scale, store: Store, setting_name: str, reading: str, *,
           workers: int | None = None, executor: Executor | None = None) -> dict:
    """Stage claims: protocol 1's claims stage, on seeds 6000-6029."""
    return claims_stage(scale, store, setting_name, reading, workers=workers, executor=executor,
                        seed0=CLAIM2_SEED0)


def map_column(scale: Protocol2Scale, store: Store, settings: list[str], reading: str, *,
               workers: int | None = None, executor: Executor | None = None) -> list[dict]:
    """Stage map: one cell per setting for ``reading``, on protocol 1's map seeds."""
    cells_jobs = {s: claim_jobs(scale, claim_configs(s, reading), scale.map_trials, CLAIM_SEED0)
                  for s in settings}
    all_jobs = [j for cell in cells_jobs.values() for js in cell.values() for j in js]
    print(f"protocol 2 map: {len(settings)} settings, {len({j.key for j in all_jobs})} trials",
          file=sys.stderr, flush=True)
    store.run_missing(all_jobs, workers=workers, executor=executor)
    times = checkpoints_s(scale)
    cells = []
    for s, jobs in cells_jobs.items():
        verdicts = evaluate_claims(claim_descriptions({g: store.load_all(js) for g, js in jobs.items()},
                                                      times))
        cells.append({"setting": s, "column": reading,
                      "verdicts": {c: v.verdict for c, v in verdicts.items()},
                      "effects": {c: v.to_dict()["effect"] for c, v in verdicts.items()}})
    return cells


# --------------------------------------------------------------------------- the command
STAGES = ("select", "claims", "map")
FOLDERS = Destinations("claims", full="medium", out="figures", quick_out="runs/quick-claims",
                       store="runs/fidelity2")


@dataclass(frozen=True)
class Protocol2Plan:
    """A validated ``python -m sandbox claims --protocol 2``."""

    scale: Protocol2Scale
    out: Path  # holds protocol 1's claims.json; protocol 2 is added to it
    store: Path
    until: str
    workers: int | None


def maker(scale: "Protocol2Scale") -> Producer:
    """The maker MANIFEST records for protocol 2's files at ``scale``: protocol 1's
    configuration at the same scale (protocol 2 adds to its claims.json), its own command."""
    first = claims_maker(FIDELITY_SCALES[scale.name])
    return Producer.of_scale("claims", f"python -m sandbox claims --protocol 2 --scale {scale.name}",
                             scale.name, first.config)


def plan_protocol2(scale: str, out, store, until: str = "map", workers: int | None = None,
                   replace: bool = False) -> Protocol2Plan:
    """Validate; protocol 1's claims.json must be in ``out`` (its verdicts stay on record)."""
    check_choice("--scale", scale, tuple(PROTOCOL2_SCALES))
    check_choice("--until", until, STAGES + ("calibrate",))  # calibrate: protocol 1's, done
    check_workers(workers)
    out, store = FOLDERS.resolve(scale, out, store, maker(PROTOCOL2_SCALES[scale]), replace)
    if not (out / "claims.json").exists():
        raise ValueError(f"--out {str(out)!r} holds no claims.json: protocol 2 adds to protocol 1's "
                         f"(run `python -m sandbox claims --scale {scale}` there first)")
    return Protocol2Plan(PROTOCOL2_SCALES[scale], out, store, "select" if until == "calibrate" else until,
                         workers)


def run_protocol2(plan: Protocol2Plan, executor: Executor | None = None) -> dict:
    """Run (or resume) protocol 2's stages up to ``plan.until``; after each, claims.json is
    written again with protocol 1's content as it was and ``protocol_2`` beside it."""
    started = time.perf_counter()
    remove_stale_tmp(plan.out)
    path = plan.out / "claims.json"
    doc = read_json(path)
    store = Store(plan.store / "trials")
    p2 = {"protocol": "docs/protocol.md, addendum 'Protocol 2'", "scale": plan.scale.name}
    kw = dict(workers=plan.workers, executor=executor)

    def write(stage: str) -> None:
        p2["stages_done"] = list(STAGES[:STAGES.index(stage) + 1])
        p2.update(provenance(started))
        doc["protocol_2"] = p2
        written = [atomic_write_text(path, json.dumps(doc, indent=1, allow_nan=False))]
        manifest_record(plan.out, maker(plan.scale), written + draw_claims_figures(plan.out, doc))
        print(f"protocol 2 {stage}: written to {path}", file=sys.stderr, flush=True)

    setting_name = doc.get("setting", DEFAULT_SETTING)
    p2["selection"] = select(plan.scale, store, setting_name, **kw)
    reading = p2["selection"]["choice"]["reading"]
    write("select")
    if plan.until == "select":
        return doc
    default = next((r for r, v in READINGS_2.items()
                    if v["discard"] == A_READING["discard"] and v["base_rate_k"] == A_READING["base_rate_k"]), None)
    if plan.scale.name == "medium" and reading != default:
        raise FrozenChoiceError(f"protocol 2 chose the reading {reading!r} but A's default is {default!r}: "
                                f"freeze it in sandbox/params.py ExplorerParams.discard (and commit) first")
    p2["setting"], p2["reading"] = setting_name, reading
    p2["claims"] = claims(plan.scale, store, setting_name, reading, **kw)
    write("claims")
    if plan.until == "claims":
        return doc
    settings = doc.get("map", {}).get("settings") or [setting_name]
    p2["map"] = {"trials": plan.scale.map_trials, "column": reading, "settings": settings,
                 "cells": map_column(plan.scale, store, settings, reading, **kw)}
    write("map")
    return doc
