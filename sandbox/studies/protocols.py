"""The pre-registered protocols 1 and 2 (docs/protocol.md and its addendum) behind
``python -m sandbox claims [--protocol 2]``, as one table of stages (``STAGE_TABLE``).

Protocol 1, each stage resumable (trials live in a ``store.Store``):
calibrate  Random alone on every candidate setting; the world is frozen by criteria R1-R3.
select     A with each candidate discard reading (``READINGS``) on selection seeds; the
           reading is frozen by a criterion on A's own runs (median n(U_I) >= 5, then the
           highest final r_s).
claims     Random, A', A, A r_r=0.1, A r_r=0.7 on fresh seeds; the seven verdicts.
map        the seven verdicts over settings x discard readings (10 trials per cell).
Protocol 2, added to protocol 1's claims.json (as ``protocol_2``) without touching it:
select     A with each candidate of ``READINGS_2``, 10 seeds x 200 episodes; a set kept
           (n(U_I) >= 1 at every episode end from 10 on) on the most seeds, then the
           highest mean final r_s.
claims     protocol 1's five configurations with the chosen reading on fresh seeds.
map        the chosen reading as a new column of protocol 1's map (the map's seeds).

The stages share one way to name a trial (``trial_config``), one selection
(``selection_jobs``, ``select``: a protocol's readings, seeds, figures and rule in
``SELECTIONS``), one claims stage and one map. Protocol 3 (``protocol3.py``) reuses the
claims stage. The claims themselves: ``claims.py``; the figures: ``plots/claims.py``.
Sizes: ``FidelityScale`` (protocol 1, recorded in MANIFEST.json) and ``Protocol2Scale``;
``medium`` is the protocols', ``quick`` a smoke test.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from ..analysis import TrialSummary
from ..claims import (CLAIM_TEXT, THETA_SHARE, claim_descriptions, cover_rates, evaluate_claims,
                     lock_in, sensitivity_descriptions)
from ..experiment import DEFAULT_SETTING, LINEAGE_COLUMNS, SETTINGS, Config, setting
from ..files import atomic_write_text, provenance, read_json, remove_stale_tmp, save_png
from ..limits import check_choice, check_workers
from ..manifest import Destinations, Producer, configuration
from ..manifest import record as manifest_record
from ..motion import share_within
from ..params import A_READING
from ..records import Job
from ..scales import ScaleTable
from ..store import Store
from ..world import WorldParams

__all__ = ["FidelityScale", "Protocol2Scale", "FIDELITY_SCALES", "PROTOCOL2_SCALES", "SCALES",
           "CANDIDATES", "CRITERIA", "READINGS", "READINGS_2", "SELECTIONS", "Stage", "STAGE_TABLE",
           "stage_names", "calibration_jobs", "calibrate", "choose_setting", "selection_jobs",
           "reading_row", "choose_reading", "select", "claims_stage", "map_stage",
           "ClaimsPlan", "plan_claims", "plan_protocol2", "run_claims", "run_protocol2", "maker",
           "folders", "FrozenChoiceError", "draw_claims_figures", "KEEP_FROM_EPISODE"]


@dataclass(frozen=True)
class FidelityScale:
    """Protocol 1's trials and episodes per stage; steps_per_reset is the episode (50,000 =
    1000 s). MANIFEST.json records these sizes for every protocol's files."""

    name: str
    steps_per_reset: int
    calibration_trials: int  # Random per candidate setting (protocol: 10 x 20 episodes)
    calibration_resets: int
    selection_trials: int  # A per candidate reading (protocol: 10 x 50)
    selection_resets: int
    claim_trials: int  # per configuration (protocol: 30 x 50)
    claim_resets: int
    map_trials: int  # per map cell (protocol: 10, the first of the claim seeds)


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


_ABOUT = MappingProxyType({"medium": "the protocol's sizes (hours on 2 cores)", "quick": "a smoke test"})
FIDELITY_SCALES = ScaleTable({
    "medium": FidelityScale("medium", 50_000, 10, 20, 10, 50, 30, 50, 10),
    "quick": FidelityScale("quick", 2_000, 2, 2, 2, 3, 3, 5, 2),
}, _ABOUT)
PROTOCOL2_SCALES = ScaleTable({
    "medium": Protocol2Scale("medium", 50_000, 10, 200, 30, 50, 10),
    "quick": Protocol2Scale("quick", 2_000, 2, 12, 3, 5, 2),
}, _ABOUT)
SCALES = MappingProxyType({1: FIDELITY_SCALES, 2: PROTOCOL2_SCALES})
# first seeds: protocol 1's calibration, selection, claims (and map); protocol 2's selection, claims
CALIBRATION_SEED0, SELECTION_SEED0, CLAIM_SEED0 = 1000, 2000, 3000
SELECTION2_SEED0, CLAIM2_SEED0 = 5000, 6000

# --------------------------------------------------------------------------- calibrate
# The candidate settings of stage 1, in the protocol's order ("original" is the reference).
CANDIDATES = tuple(name for name in SETTINGS if name != "original")
CRITERIA = MappingProxyType({  # docs/protocol.md, section 1
    "R1_theta_share_min": THETA_SHARE,  # share of motion vectors with |theta| < pi/2 at t' = 50
    "R2_near_wall_episodes_min": 0.50,  # episodes with a box within 1 m of a wall
    "R3_box_travel_min_m": 3.0,  # m per box per episode
    "R3_discoveries_min": 1.5,  # per episode
})


def calibration_jobs(scale: FidelityScale) -> dict[str, list[Job]]:
    """Random on "original" and every candidate: {setting name: jobs}."""
    seeds = range(CALIBRATION_SEED0, CALIBRATION_SEED0 + scale.calibration_trials)
    return {name: [Job(trial_config(name, "random"), seed, scale.calibration_resets, scale.steps_per_reset)
                   for seed in seeds]
            for name in ("original", *CANDIDATES)}


# Descriptive probes, never candidates (docs/protocol.md, deviation 4): what would it take to
# meet R1? Each is a setting with one constant of the world changed: (label, setting, field, value).
PROBES = (("periods-positive-dc, v_max 0.5 m/s", "periods-positive-dc", "max_wheel_speed", 0.5),
          ("periods-positive-dc, wheel track 1.2 m", "periods-positive-dc", "wheel_track", 1.2))


def probe_jobs(scale: FidelityScale) -> dict[str, list[Job]]:
    """Random on each probe world, with the calibration's seeds and size."""
    seeds = range(CALIBRATION_SEED0, CALIBRATION_SEED0 + scale.calibration_trials)
    out = {}
    for label, name, field_name, value in PROBES:
        base = trial_config(name, "random")
        world = dataclasses.replace(base.world, **{field_name: value})
        config = Config(base.explorer, world, f"Random [{label}]")
        out[label] = [Job(config, seed, scale.calibration_resets, scale.steps_per_reset) for seed in seeds]
    return out


def world_row(name: str, summaries: list[TrialSummary], choices: dict | None = None) -> dict:
    """The Random figures of one setting (or probe: its ``choices``), pooled over its
    trials, and R1-R3."""
    heat = np.sum([s.heatmaps[50] for s in summaries], axis=0)
    travel = np.concatenate([s.box_travel.ravel() for s in summaries])
    near = np.concatenate([(s.box_wall_distance < 1.0).any(axis=1) for s in summaries])
    discoveries = sum(len(s.discoveries) for s in summaries) / sum(s.resets for s in summaries)
    row = {"setting": name, **(choices or setting(name).choices()),
           "theta_share_within_90deg": share_within(heat),
           "share_episodes_box_near_wall": float(near.mean()),
           "box_travel_m_per_episode": float(travel.mean()),
           "discoveries_per_episode": float(discoveries),
           "final_cover_rate_mean": float(np.mean([s.final_cover_rate for s in summaries])),
           "trials": len(summaries), "episodes_per_trial": summaries[0].resets}
    row["R1"] = row["theta_share_within_90deg"] >= CRITERIA["R1_theta_share_min"]
    row["R2"] = row["share_episodes_box_near_wall"] >= CRITERIA["R2_near_wall_episodes_min"]
    row["R3"] = (row["box_travel_m_per_episode"] >= CRITERIA["R3_box_travel_min_m"]
                 and row["discoveries_per_episode"] >= CRITERIA["R3_discoveries_min"])
    row["passes"] = row["R1"] and row["R2"] and row["R3"]
    return row


def _changes_from_original(row: dict) -> int:
    original = SETTINGS["original"]
    return sum(row[k] != getattr(original, k) for k in ("time_base", "coefficients", "motor"))


def choose_setting(rows: list[dict]) -> dict:
    """The protocol's rule: the passing candidate with the fewest changes from "original",
    then the largest R1 share; if none passes, the largest R1 share among those meeting R2
    and R3, else R3, else all. Returns {"setting", "passes", "rule", "reason"}."""
    candidates = [r for r in rows if r["setting"] != "original"]
    passing = [r for r in candidates if r["passes"]]
    if passing:
        best = min(passing, key=lambda r: (_changes_from_original(r), -r["theta_share_within_90deg"]))
        return {"setting": best["setting"], "passes": True,
                "reason": f"{len(passing)} of {len(candidates)} candidates pass R1-R3; "
                          f"fewest changes from original, then the largest theta share"}
    for label, pool in (("R2 and R3", [r for r in candidates if r["R2"] and r["R3"]]),
                        ("R3", [r for r in candidates if r["R3"]]), ("none", candidates)):
        if pool:
            best = max(pool, key=lambda r: r["theta_share_within_90deg"])
            return {"setting": best["setting"], "passes": False,
                    "reason": f"no candidate passes R1-R3; the largest theta share among those "
                              f"meeting {label}"}
    raise ValueError("no calibration rows")


def calibrate(scale: FidelityScale, store: Store, *, workers: int | None = None,
              executor: Executor | None = None) -> dict:
    """Stage 1: run (or resume) Random on every setting; the table and the frozen setting."""
    jobs = calibration_jobs(scale)
    print(f"calibrate: Random on {len(jobs)} settings", file=sys.stderr, flush=True)
    store.run_missing([j for js in jobs.values() for j in js], workers=workers, executor=executor)
    rows = [world_row(name, store.load_all(js)) for name, js in jobs.items()]
    probes = probe_jobs(scale)
    store.run_missing([j for js in probes.values() for j in js], workers=workers, executor=executor)
    return {"scale": scale.name, "criteria": dict(CRITERIA),
            "seeds": [j.seed for j in jobs["original"]], "rows": rows,
            "choice": choose_setting(rows),
            "probes": [world_row(label, store.load_all(js),
                                 {**setting(name).choices(), field_name: value})
                       for (label, name, field_name, value), js in zip(PROBES, probes.values())]}


# --------------------------------------------------------------------------- select
READINGS = MappingProxyType({  # docs/protocol.md, section 2, in the protocol's order (tie-break)
    "after_plays": {"discard": "after_plays"},
    "after_window": {"discard": "after_window"},
    "base_rate k=3": {"discard": "base_rate", "base_rate_k": 3.0},
    "base_rate k=10": {"discard": "base_rate", "base_rate_k": 10.0},
})
READINGS_2 = MappingProxyType({  # protocol 2's (docs/protocol.md, addendum), in its order (tie-break)
    "lifetime_rate": {"discard": "lifetime_rate", "base_rate_k": 3.0},
    "window_rate": {"discard": "window_rate", "base_rate_k": 3.0, "rate_window": 10},
    "noise_rate": {"discard": "noise_rate", "base_rate_k": 3.0},
    "base_rate k=3": {"discard": "base_rate", "base_rate_k": 3.0},
})
MIN_MEDIAN_FRAGMENTS = 5  # protocol 1: A keeps a set
KEEP_FROM_EPISODE = 10  # protocol 2: a seed keeps a set if n(U_I) >= 1 at every episode end from here
TIE_MARGIN = 0.005  # final r_s
REPORT_EPISODES = (10, 50, 100, 200)
_DISCARDED = LINEAGE_COLUMNS.index("discarded_step")  # -1 while in U_I


def trial_config(setting_name: str, algorithm: str, reading: str | None = None,
                 r_r: float = 0.3) -> Config:
    """The one way every stage names and builds a trial's config (so stages share trials).

    algorithm: "random", "A" or "A'"; reading: a key of READINGS or READINGS_2 (A only)."""
    s = setting(setting_name)
    if algorithm == "random":
        return s.config("random", name=f"Random [{s.name}]")
    overrides = dict({**READINGS, **READINGS_2}[reading]) if algorithm == "A" else {}
    label = "A" if algorithm == "A" else "A'"
    tail = f" / {reading}" if algorithm == "A" else ""
    return s.config(algorithm, name=f"{label} r_r={r_r} [{s.name}{tail}]", r_r=r_r, **overrides)


def _row_1(reading: str, summaries: list[TrialSummary]) -> dict:
    rates = [s.final_cover_rate for s in summaries]
    sizes = [s.n_fragments for s in summaries]
    return {"reading": reading, **READINGS[reading], "final_cover_rate": rates,
            "final_cover_rate_mean": float(np.mean(rates)), "final_n_fragments": sizes,
            "median_final_n_fragments": float(np.median(sizes)),
            "top_lineage_share": [s.top_lineage_share() for s in summaries],
            "seeds": [s.seed for s in summaries]}


def _choose_1(rows: list[dict]) -> dict:
    """The protocol's rule: among readings with median final n(U_I) >= 5, the highest mean
    final r_s (within 0.005: the first listed); if none keeps 5, the highest median n(U_I)."""
    keeping = [r for r in rows if r["median_final_n_fragments"] >= MIN_MEDIAN_FRAGMENTS]
    if keeping:
        top = max(r["final_cover_rate_mean"] for r in keeping)
        best = next(r for r in keeping if r["final_cover_rate_mean"] >= top - TIE_MARGIN)
        return {"reading": best["reading"], "keeps_a_set": True,
                "reason": f"{len(keeping)} of {len(rows)} readings keep a median of >= "
                          f"{MIN_MEDIAN_FRAGMENTS} fragments; the highest mean final r_s "
                          f"(ties within {TIE_MARGIN}: the first listed)"}
    best = max(rows, key=lambda r: r["median_final_n_fragments"])
    return {"reading": best["reading"], "keeps_a_set": False,
            "reason": "no reading keeps a median of 5 fragments; the highest median n(U_I)"}


def _row_2(reading: str, summaries: list[TrialSummary]) -> dict:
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


def _choose_2(rows: list[dict]) -> dict:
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


@dataclass(frozen=True)
class Selection:
    """How a protocol chooses A's discard reading: its candidates (in order, the tie-break),
    first seed, the figures of one candidate (``row(reading, summaries)``) and its rule
    (``choose(rows)``)."""

    readings: Mapping
    seed0: int
    row: Callable
    choose: Callable


SELECTIONS = MappingProxyType({1: Selection(READINGS, SELECTION_SEED0, _row_1, _choose_1),
                               2: Selection(READINGS_2, SELECTION2_SEED0, _row_2, _choose_2)})


def selection_jobs(scale, setting_name: str, protocol: int = 1) -> dict[str, list[Job]]:
    """A with each candidate reading of ``protocol`` on its selection seeds: {reading: jobs}."""
    chosen = SELECTIONS[protocol]
    seeds = range(chosen.seed0, chosen.seed0 + scale.selection_trials)
    return {reading: [Job(trial_config(setting_name, "A", reading), seed, scale.selection_resets,
                          scale.steps_per_reset) for seed in seeds]
            for reading in chosen.readings}


def reading_row(reading: str, summaries: list[TrialSummary], protocol: int = 1) -> dict:
    """The figures ``protocol`` reports for one candidate reading (per seed and pooled)."""
    return SELECTIONS[protocol].row(reading, summaries)


def choose_reading(rows: list[dict], protocol: int = 1) -> dict:
    """``protocol``'s rule over its rows: {"reading", "reason", ...} (``_choose_1``, ``_choose_2``)."""
    return SELECTIONS[protocol].choose(rows)


def select(scale, store: Store, setting_name: str, *, protocol: int = 1,
           workers: int | None = None, executor: Executor | None = None) -> dict:
    """Stage select: A with every candidate reading of ``protocol``; the chosen reading."""
    jobs = selection_jobs(scale, setting_name, protocol)
    print(f"{_PREFIX[protocol]}select: A with {len(jobs)} readings on {setting_name}", file=sys.stderr,
          flush=True)
    store.run_missing([j for js in jobs.values() for j in js], workers=workers, executor=executor)
    rows = [reading_row(r, store.load_all(js), protocol) for r, js in jobs.items()]
    return {"scale": scale.name, "setting": setting_name, "rows": rows,
            "choice": choose_reading(rows, protocol)}


# --------------------------------------------------------------------------- stage 3: claims
def claim_configs(setting_name: str, reading: str, a_prime_as_a: bool = False) -> dict[str, Config]:
    """The five groups of the claims; with ``a_prime_as_a`` the A groups are A' (map column)."""
    a = (lambda r: trial_config(setting_name, "A'", r_r=r)) if a_prime_as_a else \
        (lambda r: trial_config(setting_name, "A", reading, r))
    return {"Random": trial_config(setting_name, "random"), "A'": trial_config(setting_name, "A'"),
            "A": a(0.3), "A r_r=0.1": a(0.1), "A r_r=0.7": a(0.7)}


def checkpoints_s(scale: FidelityScale, dt: float = WorldParams.dt) -> np.ndarray:
    """s, the ends of episodes R/5, 2R/5, ..., R (protocol: 10, 20, ..., 50); dt (s) is one
    physics step, the world's by default."""
    per = scale.claim_resets // 5
    return np.arange(1, 6) * per * scale.steps_per_reset * dt


def claim_jobs(scale: FidelityScale, configs: dict[str, Config], trials: int,
               seed0: int = CLAIM_SEED0) -> dict[str, list[Job]]:
    seeds = range(seed0, seed0 + trials)
    return {group: [Job(c, seed, scale.claim_resets, scale.steps_per_reset) for seed in seeds]
            for group, c in configs.items()}


def claims_stage(scale: FidelityScale, store: Store, setting_name: str, reading: str, *,
                 workers: int | None = None, executor: Executor | None = None,
                 seed0: int = CLAIM_SEED0) -> dict:
    """Stage 3: the five groups on fresh seeds; the seven verdicts with their descriptions."""
    jobs = claim_jobs(scale, claim_configs(setting_name, reading), scale.claim_trials, seed0)
    print(f"claims: {len(jobs)} groups x {scale.claim_trials} trials on {setting_name} / {reading}",
          file=sys.stderr, flush=True)
    store.run_missing([j for js in jobs.values() for j in js], workers=workers, executor=executor)
    groups = {g: store.load_all(js) for g, js in jobs.items()}
    times = checkpoints_s(scale)
    descriptions = claim_descriptions(groups, times)
    verdicts = evaluate_claims(descriptions)
    sensitivity = sensitivity_descriptions(descriptions)
    return {"setting": setting_name, "reading": reading, "trials": scale.claim_trials,
            "resets": scale.claim_resets, "steps_per_reset": scale.steps_per_reset,
            "seeds": [j.seed for j in jobs["A"]], "checkpoints_s": times.tolist(),
            "verdicts": {cid: {"text": CLAIM_TEXT[cid], "verdict": v.to_dict(),
                               "description": descriptions[cid]} for cid, v in verdicts.items()},
            "sensitivity": {
                "note": "not pre-registered (docs/protocol.md, deviation 3): the 'throughout' "
                        "families without the equivalence branch",
                "verdicts": {cid: {"verdict": v.to_dict(), "description": sensitivity[cid]}
                             for cid, v in evaluate_claims(sensitivity).items()}},
            "lock_in": {g: lock_in(groups[g]) for g in ("A", "A'", "A r_r=0.1", "A r_r=0.7")},
            "cover_rate_at_checkpoints": {
                g: {"mean": cover_rates(v, times).mean(axis=0).tolist(),
                    "std": cover_rates(v, times).std(axis=0, ddof=1).tolist()}
                for g, v in groups.items()}}


# --------------------------------------------------------------------------- map
MAP_READINGS = ("after_plays", "after_window")  # + the new reading (base_rate, k as chosen)
_CHOICES = ("time_base", "coefficients", "motor")


def map_settings(chosen: str) -> list[str]:
    """"original", "original" at the new solver iterations, each single change of the chosen
    setting's choices applied to it, and the chosen setting (no repeats)."""
    base = "periods-symmetric-speed"
    target = setting(chosen)
    names = ["original", base]
    for choice in _CHOICES:
        changed = dict(setting(base).choices(), **{choice: getattr(target, choice)})
        names.append(f"{changed['time_base']}-{changed['coefficients']}-{changed['motor']}")
    names.append(chosen)
    return list(dict.fromkeys(names))


def map_columns(reading: str) -> list[str]:
    new = reading if reading.startswith("base_rate") else "base_rate k=3"
    return [*MAP_READINGS, new, "A'"]


def _map_cells(scale, store: Store, cells_jobs: dict, kw: dict) -> list[dict]:
    """Run the jobs of every map cell {(setting, column): {group: jobs}}; each cell's verdicts."""
    store.run_missing([j for cell in cells_jobs.values() for js in cell.values() for j in js], **kw)
    times = checkpoints_s(scale)
    cells = []
    for (s, column), jobs in cells_jobs.items():
        verdicts = evaluate_claims(claim_descriptions({g: store.load_all(js) for g, js in jobs.items()},
                                                      times))
        cells.append({"setting": s, "column": column,
                      "verdicts": {c: v.verdict for c, v in verdicts.items()},
                      "effects": {c: v.to_dict()["effect"] for c, v in verdicts.items()}})
    return cells


def _trials(cells_jobs: dict) -> int:
    return len({j.key for cell in cells_jobs.values() for js in cell.values() for j in js})


def map_stage(scale: FidelityScale, store: Store, chosen_setting: str, reading: str, *,
              workers: int | None = None, executor: Executor | None = None,
              settings: list[str] | None = None) -> dict:
    """Protocol 1's map: the seven verdicts per (setting, column) cell, ``map_trials`` each."""
    settings = settings or map_settings(chosen_setting)
    columns = map_columns(reading)
    cells_jobs = {(s, column): claim_jobs(scale, claim_configs(s, column, a_prime_as_a=column == "A'"),
                                          scale.map_trials)
                  for s in settings for column in columns}
    print(f"map: {len(settings)} settings x {len(columns)} columns, {_trials(cells_jobs)} trials",
          file=sys.stderr, flush=True)
    return {"trials": scale.map_trials, "resets": scale.claim_resets,
            "episode_s": scale.steps_per_reset * WorldParams.dt, "settings": settings, "columns": columns,
            "chosen": {"setting": chosen_setting, "column": reading},
            "cells": _map_cells(scale, store, cells_jobs, dict(workers=workers, executor=executor))}


# --------------------------------------------------------------------------- the table of stages
_PREFIX = MappingProxyType({1: "", 2: "protocol 2 "})  # how a protocol's lines on stderr begin


class FrozenChoiceError(RuntimeError):
    """A stage's choice is not yet the code's default (the protocol's order)."""


def _frozen_check(plan: "ClaimsPlan", what: str, chosen: str, frozen: str, where: str) -> None:
    """At the protocols' scale the code's default must already be the rule's choice."""
    if plan.scale.name == "medium" and chosen != frozen:
        raise FrozenChoiceError(f"the protocol chose {what} {chosen!r} but the code's default is "
                                f"{frozen!r}: freeze it in {where} (and commit) before the next stage")


# Each stage: run(plan, store, doc, part, kw) -> its result; doc is claims.json, part the
# protocol's part of it (protocol 1: doc itself; protocol 2: doc["protocol_2"]).
def _calibrate(plan, store, doc, part, kw):
    return calibrate(plan.scale, store, **kw)


def _select_1(plan, store, doc, part, kw):
    chosen = doc["calibration"]["choice"]["setting"]
    _frozen_check(plan, "the setting", chosen, DEFAULT_SETTING, "sandbox/experiment.py DEFAULT_SETTING")
    return select(plan.scale, store, chosen, **kw)


def _claims_1(plan, store, doc, part, kw):
    reading = doc["selection"]["choice"]["reading"]
    _frozen_check(plan, "the discard reading", reading,
                  next((r for r, v in READINGS.items() if v == dict(A_READING)), str(dict(A_READING))),
                  "sandbox/algorithm.py A_READING")
    doc["setting"], doc["reading"] = doc["calibration"]["choice"]["setting"], reading
    return claims_stage(plan.scale, store, doc["setting"], reading, **kw)


def _map_1(plan, store, doc, part, kw):
    return map_stage(plan.scale, store, doc["setting"], doc["reading"], **kw)


def _select_2(plan, store, doc, part, kw):
    return select(plan.scale, store, doc.get("setting", DEFAULT_SETTING), protocol=2, **kw)


def _claims_2(plan, store, doc, part, kw):
    reading = part["selection"]["choice"]["reading"]
    default = next((r for r, v in READINGS_2.items() if v["discard"] == A_READING["discard"]
                    and v["base_rate_k"] == A_READING["base_rate_k"]), None)
    if plan.scale.name == "medium" and reading != default:
        raise FrozenChoiceError(f"protocol 2 chose the reading {reading!r} but A's default is {default!r}: "
                                f"freeze it in sandbox/params.py ExplorerParams.discard (and commit) first")
    part["setting"], part["reading"] = doc.get("setting", DEFAULT_SETTING), reading
    return claims_stage(plan.scale, store, part["setting"], reading, seed0=CLAIM2_SEED0, **kw)


def _map_2(plan, store, doc, part, kw):
    """One cell per setting of protocol 1's map for the chosen reading, on the map's seeds."""
    settings, reading = doc.get("map", {}).get("settings") or [part["setting"]], part["reading"]
    cells_jobs = {(s, reading): claim_jobs(plan.scale, claim_configs(s, reading), plan.scale.map_trials)
                  for s in settings}
    print(f"protocol 2 map: {len(settings)} settings, {_trials(cells_jobs)} trials", file=sys.stderr,
          flush=True)
    return {"trials": plan.scale.map_trials, "column": reading, "settings": settings,
            "cells": _map_cells(plan.scale, store, cells_jobs, kw)}


@dataclass(frozen=True)
class Stage:
    """One stage of a protocol, as ``--until`` names it: the key of the protocol's part of
    claims.json it fills, and what runs it (resumable: its trials are in the store)."""

    protocol: int
    name: str
    key: str
    run: Callable


STAGE_TABLE = (
    Stage(1, "calibrate", "calibration", _calibrate),
    Stage(1, "select", "selection", _select_1),
    Stage(1, "claims", "claims", _claims_1),
    Stage(1, "map", "map", _map_1),
    Stage(2, "select", "selection", _select_2),
    Stage(2, "claims", "claims", _claims_2),
    Stage(2, "map", "map", _map_2),
)


def stage_names(protocol: int) -> tuple[str, ...]:
    """The stages of ``protocol``, in order."""
    return tuple(s.name for s in STAGE_TABLE if s.protocol == protocol)


def folders(protocol: int) -> Destinations:
    """Where ``protocol`` writes: figures/ at medium, runs/quick-claims/ at quick; its trials
    in runs/fidelity/ (protocol 1), runs/fidelity2/, runs/fidelity3/."""
    return Destinations("claims", full="medium", out="figures", quick_out="runs/quick-claims",
                        store="runs/fidelity" + ("" if protocol == 1 else str(protocol)))


def maker(scale: FidelityScale, protocol: int = 1) -> Producer:
    """The maker MANIFEST records for ``protocol``'s files at ``scale``: protocol 1's
    configuration at that scale (protocols 2 and 3 add to its claims.json), their own command."""
    config = configuration("chosen by protocol 1", scale.name, scale)
    option = "" if protocol == 1 else f" --protocol {protocol}"
    return Producer.of_scale("claims", f"python -m sandbox claims{option} --scale {scale.name}",
                             scale.name, config)


@dataclass(frozen=True)
class ClaimsPlan:
    """A validated ``python -m sandbox claims [--protocol 2]``: nothing runs before it exists."""

    protocol: int
    scale: "FidelityScale | Protocol2Scale"
    out: Path  # claims.json, claims_map.png, calibration_random.png
    store: Path  # the trial store of every stage (not committed)
    until: str  # the last stage to run
    workers: int | None


def plan_claims(scale: str, out: "str | Path | None", store: "str | Path | None",
                until: str = "map", workers: int | None = None, replace: bool = False,
                protocol: int = 1) -> ClaimsPlan:
    """Validate; default folders: ``folders(protocol)``. Protocol 2 adds to protocol 1's
    claims.json, which must be in ``out``; its ``--until calibrate`` (protocol 1's, done)
    runs its first stage."""
    names = stage_names(protocol)
    sizes = SCALES[protocol].pick(scale)
    check_choice("--until", until, names + (("calibrate",) if protocol == 2 else ()))
    check_workers(workers)
    out, store = folders(protocol).resolve(scale, out, store, maker(FIDELITY_SCALES[scale], protocol),
                                           replace)
    if protocol == 2 and not (out / "claims.json").exists():
        raise ValueError(f"--out {str(out)!r} holds no claims.json: protocol 2 adds to protocol 1's "
                         f"(run `python -m sandbox claims --scale {scale}` there first)")
    return ClaimsPlan(protocol, sizes, out, store,
                      names[0] if until not in names else until, workers)


def plan_protocol2(scale: str, out, store, until: str = "map", workers: int | None = None,
                   replace: bool = False) -> ClaimsPlan:
    """``plan_claims`` of protocol 2."""
    return plan_claims(scale, out, store, until, workers, replace, protocol=2)


def _run(plan: ClaimsPlan, doc: dict, part: dict, executor: Executor | None) -> dict:
    """Run (or resume) ``plan.protocol``'s stages up to ``plan.until``; write claims.json
    (with ``part`` in it) and its figures after each stage."""
    started = time.perf_counter()
    store, path = Store(plan.store / "trials"), plan.out / "claims.json"
    kw = dict(workers=plan.workers, executor=executor)
    names = stage_names(plan.protocol)
    for stage in (s for s in STAGE_TABLE if s.protocol == plan.protocol):
        part[stage.key] = stage.run(plan, store, doc, part, kw)
        part["stages_done"] = list(names[:names.index(stage.name) + 1])
        part.update(provenance(started))
        if part is not doc:
            doc["protocol_2"] = part
        written = [atomic_write_text(path, json.dumps(doc, indent=1, allow_nan=False))]
        manifest_record(plan.out, maker(FIDELITY_SCALES[plan.scale.name], plan.protocol),
                        written + draw_claims_figures(plan.out, doc))
        print(f"{_PREFIX[plan.protocol]}{stage.name}: written to {path}", file=sys.stderr, flush=True)
        if stage.name == plan.until:
            break
    return doc


def run_claims(plan: ClaimsPlan, executor: Executor | None = None) -> dict:
    """Protocol 1: run (or resume) its stages; claims.json is written anew after each (keeping
    protocol 2's part, which lives in the same file)."""
    remove_stale_tmp(plan.out)  # left by a run killed while writing
    path = plan.out / "claims.json"
    doc = {"format": "sandbox.Claims/1", "scale": plan.scale.name, "protocol": "docs/protocol.md",
           "claims_text": dict(CLAIM_TEXT), "bootstrap": {"B": 10_000, "seed": 20261216, "alpha": 0.05}}
    if path.exists():
        second = read_json(path).get("protocol_2")
        if second is not None:
            doc["protocol_2"] = second
    return _run(plan, doc, doc, executor)


def run_protocol2(plan: ClaimsPlan, executor: Executor | None = None) -> dict:
    """Protocol 2: run (or resume) its stages; after each, claims.json is written again with
    protocol 1's content as it was and ``protocol_2`` beside it."""
    remove_stale_tmp(plan.out)
    doc = read_json(plan.out / "claims.json")
    return _run(plan, doc, {"protocol": "docs/protocol.md, addendum 'Protocol 2'",
                            "scale": plan.scale.name}, executor)


def draw_claims_figures(out: Path, doc: dict) -> list[Path]:
    """The calibration figure and, once the map stage is done, the claims map; their paths."""
    from ..plots.claims import calibration_figure, claims_map_figure
    figures = {"calibration_random": lambda: calibration_figure(doc["calibration"])}
    if "map" in doc:
        figures["claims_map"] = lambda: claims_map_figure(doc)
    return [save_png(make(), out / f"{name}.png") for name, make in figures.items()]
