"""The pre-registered fidelity protocol (docs/protocol.md) behind ``python -m sandbox claims``.

Stages, in the protocol's order, each resumable (trials live in a ``store.Store``):

calibrate   Random alone on every candidate setting; the world is frozen by criteria R1-R3.
select      A with each candidate discard reading on selection seeds; the reading is frozen
            by a criterion on A's own runs (median n(U_I) >= 5, then the highest final r_s).
claims      Random, A', A, A r_r=0.1, A r_r=0.7 on fresh seeds; the seven verdicts.
map         the seven verdicts over settings x discard readings (10 trials per cell).

The claims themselves (texts, per-trial statistics, tests): ``claims.py``, imported from there.
The figures of the stages: ``plots/claims.py``.

Sizes are a ``FidelityScale``: ``medium`` is the protocol's, ``quick`` a smoke test.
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

import numpy as np

from ..analysis import TrialSummary
from ..claims import (CLAIM_TEXT, THETA_SHARE, claim_descriptions, cover_rates, evaluate_claims,
                     lock_in, sensitivity_descriptions)
from ..experiment import SETTINGS, Config, setting
from ..files import atomic_write_text, provenance, read_json, remove_stale_tmp, save_png
from ..limits import check_choice, check_workers
from ..manifest import Destinations, Producer, configuration
from ..manifest import record as manifest_record
from ..motion import share_within
from ..records import Job
from ..store import Store
from ..world import WorldParams

__all__ = ["FidelityScale", "FIDELITY_SCALES", "CANDIDATES", "CRITERIA", "READINGS", "STAGES",
           "READINGS_2", "calibration_jobs", "calibrate", "choose_setting", "select", "choose_reading",
           "claims_stage", "map_stage", "ClaimsPlan", "plan_claims", "run_claims",
           "FrozenChoiceError"]


@dataclass(frozen=True)
class FidelityScale:
    """Trials and episodes of each stage; steps_per_reset is the episode (50,000 = 1000 s)."""

    name: str
    steps_per_reset: int
    calibration_trials: int  # Random per candidate setting (protocol: 10 x 20 episodes)
    calibration_resets: int
    selection_trials: int  # A per candidate reading (protocol: 10 x 50)
    selection_resets: int
    claim_trials: int  # per configuration (protocol: 30 x 50)
    claim_resets: int
    map_trials: int  # per map cell (protocol: 10, the first of the claim seeds)


FIDELITY_SCALES = MappingProxyType({
    "medium": FidelityScale("medium", 50_000, 10, 20, 10, 50, 30, 50, 10),
    "quick": FidelityScale("quick", 2_000, 2, 2, 2, 3, 3, 5, 2),
})
CALIBRATION_SEED0, SELECTION_SEED0, CLAIM_SEED0 = 1000, 2000, 3000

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


# --------------------------------------------------------------------------- stage 2: select
READINGS = MappingProxyType({  # docs/protocol.md, section 2, in the protocol's order (tie-break)
    "after_plays": {"discard": "after_plays"},
    "after_window": {"discard": "after_window"},
    "base_rate k=3": {"discard": "base_rate", "base_rate_k": 3.0},
    "base_rate k=10": {"discard": "base_rate", "base_rate_k": 10.0},
})
# protocol 2's candidates (docs/protocol.md, addendum), in its order (tie-break): protocol2.py
READINGS_2 = MappingProxyType({
    "lifetime_rate": {"discard": "lifetime_rate", "base_rate_k": 3.0},
    "window_rate": {"discard": "window_rate", "base_rate_k": 3.0, "rate_window": 10},
    "noise_rate": {"discard": "noise_rate", "base_rate_k": 3.0},
    "base_rate k=3": {"discard": "base_rate", "base_rate_k": 3.0},
})
MIN_MEDIAN_FRAGMENTS = 5  # A keeps a set
TIE_MARGIN = 0.005  # final r_s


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


def selection_jobs(scale: FidelityScale, setting_name: str) -> dict[str, list[Job]]:
    seeds = range(SELECTION_SEED0, SELECTION_SEED0 + scale.selection_trials)
    return {reading: [Job(trial_config(setting_name, "A", reading), seed, scale.selection_resets,
                          scale.steps_per_reset) for seed in seeds]
            for reading in READINGS}


def reading_row(reading: str, summaries: list[TrialSummary]) -> dict:
    rates = [s.final_cover_rate for s in summaries]
    sizes = [s.n_fragments for s in summaries]
    return {"reading": reading, **READINGS[reading], "final_cover_rate": rates,
            "final_cover_rate_mean": float(np.mean(rates)), "final_n_fragments": sizes,
            "median_final_n_fragments": float(np.median(sizes)),
            "top_lineage_share": [s.top_lineage_share() for s in summaries],
            "seeds": [s.seed for s in summaries]}


def choose_reading(rows: list[dict]) -> dict:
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


def select(scale: FidelityScale, store: Store, setting_name: str, *,
           workers: int | None = None, executor: Executor | None = None) -> dict:
    """Stage 2: A with every candidate reading on the selection seeds; the frozen reading."""
    jobs = selection_jobs(scale, setting_name)
    print(f"select: A with {len(jobs)} readings on {setting_name}", file=sys.stderr, flush=True)
    store.run_missing([j for js in jobs.values() for j in js], workers=workers, executor=executor)
    rows = [reading_row(r, store.load_all(js)) for r, js in jobs.items()]
    return {"scale": scale.name, "setting": setting_name, "rows": rows,
            "choice": choose_reading(rows)}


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


# --------------------------------------------------------------------------- stage 4: map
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


def map_stage(scale: FidelityScale, store: Store, chosen_setting: str, reading: str, *,
              workers: int | None = None, executor: Executor | None = None,
              settings: list[str] | None = None) -> dict:
    """Stage 4: the seven verdicts per (setting, column) cell, ``map_trials`` trials each."""
    settings = settings or map_settings(chosen_setting)
    columns = map_columns(reading)
    cells_jobs = {}
    for s in settings:
        for column in columns:
            configs = claim_configs(s, column, a_prime_as_a=True) if column == "A'" else \
                claim_configs(s, column)
            cells_jobs[(s, column)] = claim_jobs(scale, configs, scale.map_trials)
    all_jobs = [j for cell in cells_jobs.values() for js in cell.values() for j in js]
    print(f"map: {len(settings)} settings x {len(columns)} columns, "
          f"{len({j.key for j in all_jobs})} trials", file=sys.stderr, flush=True)
    store.run_missing(all_jobs, workers=workers, executor=executor)
    times = checkpoints_s(scale)
    cells = []
    for (s, column), jobs in cells_jobs.items():
        verdicts = evaluate_claims(claim_descriptions({g: store.load_all(js) for g, js in jobs.items()},
                                                      times))
        cells.append({"setting": s, "column": column,
                      "verdicts": {c: v.verdict for c, v in verdicts.items()},
                      "effects": {c: v.to_dict()["effect"] for c, v in verdicts.items()}})
    return {"trials": scale.map_trials, "resets": scale.claim_resets,
            "episode_s": scale.steps_per_reset * WorldParams.dt, "settings": settings, "columns": columns,
            "chosen": {"setting": chosen_setting, "column": reading}, "cells": cells}


# --------------------------------------------------------------------------- the command
STAGES = ("calibrate", "select", "claims", "map")
FOLDERS = Destinations("claims", full="medium", out="figures", quick_out="runs/quick-claims",
                       store="runs/fidelity")


@dataclass(frozen=True)
class ClaimsPlan:
    """A validated ``python -m sandbox claims``: nothing runs before it exists."""

    scale: FidelityScale
    out: Path  # claims.json, claims_map.png, calibration_random.png
    store: Path  # the trial store of every stage (not committed)
    until: str  # the last stage to run
    workers: int | None


def plan_claims(scale: str, out: "str | Path | None", store: "str | Path | None",
                until: str = "map", workers: int | None = None, replace: bool = False) -> ClaimsPlan:
    """Validate; default folders: figures/ and runs/fidelity/ (medium), runs/quick-claims/ (quick)."""
    check_choice("--scale", scale, tuple(FIDELITY_SCALES))
    check_choice("--until", until, STAGES)
    check_workers(workers)
    out, store = FOLDERS.resolve(scale, out, store, maker(FIDELITY_SCALES[scale]), replace)
    return ClaimsPlan(FIDELITY_SCALES[scale], out, store, until, workers)


def maker(scale: FidelityScale) -> Producer:
    """The maker MANIFEST records for protocol 1's files at ``scale``."""
    return FOLDERS.producer(scale.name, configuration("chosen by protocol 1", scale.name, scale))


def _frozen_check(plan: ClaimsPlan, what: str, chosen: str, frozen: str, where: str) -> None:
    """At the protocol's scale the code's default must already be the rule's choice."""
    if plan.scale.name == "medium" and chosen != frozen:
        raise FrozenChoiceError(f"the protocol chose {what} {chosen!r} but the code's default is "
                                f"{frozen!r}: freeze it in {where} (and commit) before the next stage")


class FrozenChoiceError(RuntimeError):
    """A stage's choice is not yet the code's default (the protocol's order)."""


def run_claims(plan: ClaimsPlan, executor: Executor | None = None) -> dict:
    """Run (or resume) the stages up to ``plan.until``; write claims.json after each stage."""
    from ..params import A_READING
    from ..experiment import DEFAULT_SETTING
    started = time.perf_counter()
    remove_stale_tmp(plan.out)  # left by a run killed while writing
    store = Store(plan.store / "trials")
    path = plan.out / "claims.json"
    doc = {"format": "sandbox.Claims/1", "scale": plan.scale.name, "protocol": "docs/protocol.md",
           "claims_text": dict(CLAIM_TEXT), "bootstrap": {"B": 10_000, "seed": 20261216, "alpha": 0.05}}
    if path.exists():  # protocol 2 (protocol2.py) lives in the same file: a rerun keeps it
        second = read_json(path).get("protocol_2")
        if second is not None:
            doc["protocol_2"] = second
    kw = dict(workers=plan.workers, executor=executor)

    def write(stage: str) -> None:
        doc["stages_done"] = list(STAGES[:STAGES.index(stage) + 1])
        doc.update(provenance(started))
        written = [atomic_write_text(path, json.dumps(doc, indent=1, allow_nan=False))]
        manifest_record(plan.out, maker(plan.scale), written + draw_claims_figures(plan.out, doc))
        print(f"{stage}: written to {path}", file=sys.stderr, flush=True)

    doc["calibration"] = calibrate(plan.scale, store, **kw)
    chosen = doc["calibration"]["choice"]["setting"]
    write("calibrate")
    if plan.until == "calibrate":
        return doc
    _frozen_check(plan, "the setting", chosen, DEFAULT_SETTING, "sandbox/experiment.py DEFAULT_SETTING")
    doc["selection"] = select(plan.scale, store, chosen, **kw)
    reading = doc["selection"]["choice"]["reading"]
    write("select")
    if plan.until == "select":
        return doc
    _frozen_check(plan, "the discard reading", reading,
                  next((r for r, v in READINGS.items() if v == dict(A_READING)), str(dict(A_READING))),
                  "sandbox/algorithm.py A_READING")
    doc["setting"], doc["reading"] = chosen, reading
    doc["claims"] = claims_stage(plan.scale, store, chosen, reading, **kw)
    write("claims")
    if plan.until == "claims":
        return doc
    doc["map"] = map_stage(plan.scale, store, chosen, reading, **kw)
    write("map")
    return doc


def draw_claims_figures(out: Path, doc: dict) -> list[Path]:
    """The calibration figure and, once the map stage is done, the claims map; their paths."""
    from ..plots.claims import calibration_figure, claims_map_figure
    figures = {"calibration_random": lambda: calibration_figure(doc["calibration"])}
    if "map" in doc:
        figures["claims_map"] = lambda: claims_map_figure(doc)
    return [save_png(make(), out / f"{name}.png") for name, make in figures.items()]
