"""The pre-registered fidelity protocol (docs/protocol.md) behind ``python -m sandbox claims``.

Stages, in the protocol's order, each resumable (trials live in a ``TrialStore``):

calibrate   Random alone on every candidate setting; the world is frozen by criteria R1-R3.
select      A with each candidate discard reading on selection seeds; the reading is frozen
            by a criterion on A's own runs (median n(U_I) >= 5, then the highest final r_s).
claims      Random, A', A, A r_r=0.1, A r_r=0.7 on fresh seeds; the seven verdicts.
map         the seven verdicts over settings x discard readings (10 trials per cell).

Sizes are a ``FidelityScale``: ``medium`` is the protocol's, ``quick`` a smoke test.
"""

from __future__ import annotations

import sys
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from .analysis import TrialSummary, share_within
from .experiment import SETTINGS, Config, Setting, setting
from .store import Job, TrialStore

__all__ = ["FidelityScale", "FIDELITY_SCALES", "CANDIDATES", "CRITERIA", "calibration_jobs",
           "calibrate", "choose_setting"]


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


FIDELITY_SCALES = {
    "medium": FidelityScale("medium", 50_000, 10, 20, 10, 50, 30, 50, 10),
    "quick": FidelityScale("quick", 2_000, 2, 2, 2, 3, 3, 5, 2),
}
CALIBRATION_SEED0, SELECTION_SEED0, CLAIM_SEED0 = 1000, 2000, 3000

# The candidate settings of stage 1, in the protocol's order ("original" is the reference).
CANDIDATES = tuple(name for name in SETTINGS if name != "original")
CRITERIA = {  # docs/protocol.md, section 1
    "R1_theta_share_min": 0.90,  # share of motion vectors with |theta| < pi/2 at t' = 50
    "R2_near_wall_episodes_min": 0.50,  # episodes with a box within 1 m of a wall
    "R3_box_travel_min_m": 3.0,  # m per box per episode
    "R3_discoveries_min": 1.5,  # per episode
}


def _random(s: Setting) -> Config:
    return s.config("random", name=f"Random [{s.name}]")


def calibration_jobs(scale: FidelityScale) -> dict[str, list[Job]]:
    """Random on "original" and every candidate: {setting name: jobs}."""
    seeds = range(CALIBRATION_SEED0, CALIBRATION_SEED0 + scale.calibration_trials)
    return {name: [Job(_random(setting(name)), seed, scale.calibration_resets, scale.steps_per_reset)
                   for seed in seeds]
            for name in ("original", *CANDIDATES)}


def world_row(name: str, summaries: list[TrialSummary]) -> dict:
    """The Random figures of one setting, pooled over its trials, and R1-R3."""
    heat = np.sum([s.heatmaps[50] for s in summaries], axis=0)
    travel = np.concatenate([s.box_travel.ravel() for s in summaries])
    near = np.concatenate([(s.box_wall_distance < 1.0).any(axis=1) for s in summaries])
    discoveries = sum(len(s.discoveries) for s in summaries) / sum(s.resets for s in summaries)
    row = {"setting": name, **setting(name).choices(),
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


def _load_all(store: TrialStore, jobs: list[Job]) -> list[TrialSummary]:
    out = []
    for job in jobs:
        summary = store.load(job)
        if summary is None:
            raise FileNotFoundError(f"trial {job.config.name!r} seed {job.seed} missing from "
                                    f"{store.folder}")
        out.append(summary)
    return out


def calibrate(scale: FidelityScale, store: TrialStore, *, workers: int | None = None,
              executor: Executor | None = None) -> dict:
    """Stage 1: run (or resume) Random on every setting; the table and the frozen setting."""
    jobs = calibration_jobs(scale)
    print(f"calibrate: Random on {len(jobs)} settings", file=sys.stderr, flush=True)
    store.run_missing([j for js in jobs.values() for j in js], workers=workers, executor=executor)
    rows = [world_row(name, _load_all(store, js)) for name, js in jobs.items()]
    return {"scale": scale.name, "criteria": dict(CRITERIA),
            "seeds": [j.seed for j in jobs["original"]], "rows": rows,
            "choice": choose_setting(rows)}
