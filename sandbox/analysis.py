"""Cover rate (eq 20), heat maps and statistics over trials, from compact per-trial summaries.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, sections 3.2 and 4 (Figs 6-13,
Table 2).

The full run is 60 trials x 200 episodes x 50,000 steps. The robot poses of one trial alone
are 8 MB, so every figure is drawn from a ``TrialSummary``: the discoveries (eq 20 needs
nothing else), the n(U_I) record, fixed-size heat-map counts and a short stretch of
trajectory. A summary is about 0.1 MB in memory (the eight 40 x 72 heat maps are int32) and a few
tens of kB on disk, whatever the number of steps per episode: 60 full trials fit in ~8 MB.

Map of the paper onto the code
------------------------------
eq 20      ``TrialSummary.cover_rate_curve`` / ``cover_rate_at`` / ``final_cover_rate``:
           r_s = n_d / n_bin over time (the same step function as ``TrialResult``'s).
Fig 7, 11  ``cover_rate_band``: mean and standard deviation over trials.
Table 2    ``final_std``: standard deviation over trials of the final r_s.
eq 21      ``motion_vectors`` and the heat-map grid (``heatmap_counts``, ``peak_mass``,
           ``share_within``): in ``motion.py``, imported from there.
Figs 8-13  ``summarize`` stores a trial's heat maps; ``total_heatmap`` sums them over trials.

Choices the paper leaves open (the sampling of p(t), the angle theta, the heat-map grid, the
quarters of Fig 10, the spread over trials): docs/decisions.md, "Motion vectors and spread".
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .experiment import Config, CoverRate, TrialResult, kept_records
from .files import atomic_write, atomic_write_text, make_folder, read_json, read_npz, reading
from .motion import (MAG_BINS, QUARTER_T_PRIME, T_PRIMES, THETA_BINS, episode_vectors, grid_counts,
                     check_stride, mag_max_for)
from .world import WorldParams

__all__ = [
    "SAMPLE_TRAJECTORY_S", "TrialSummary", "summarize", "as_summary", "cover_rate_band",
    "final_std", "final_mean", "mean_band", "ui_size_band", "group", "total_heatmap",
    "lineage_share", "summaries_of",
]

SAMPLE_TRAJECTORY_S = 200.0  # s, length of the trajectory stretch kept for Fig 6

_FORMAT = "sandbox.TrialSummary/2"
_READABLE = ("sandbox.TrialSummary/1", _FORMAT)  # /1 lacks the per-episode box figures,
# the lineage and the kept fragments: they load empty


# --------------------------------------------------------------------------- summaries

@dataclass(eq=False)
class TrialSummary(CoverRate):
    """What the figures need of one trial, in a few tens of kB (see the module docstring).

    Step indices are global, as in TrialResult: step t of episode e is e * steps_per_reset + t.
    """

    name: str  # the config's label, e.g. "A" or "A r_r=0.5"
    seed: int
    explorer: dict  # ExplorerParams.to_dict(): l_u, r_r, w, l_min, l_max, n_k, extract, discard ...
    world: dict  # WorldParams.to_dict(): dt (s), max_wheel_speed (m/s), ...
    resets: int  # episodes (200 in the paper)
    steps_per_reset: int  # steps per episode (50,000 in the paper)
    sample_every: int  # steps between the recorded poses the heat maps were made from
    discoveries: np.ndarray  # (N, 2) int64: global step, bin (as TrialResult)
    initial_bins: np.ndarray  # (resets,) int64: bins of the reset states
    ui_size: np.ndarray  # (K, 2) int64: global step, n(U_I) after it (recorded on change)
    heatmaps: dict  # t' (steps) -> (MAG_BINS, THETA_BINS) int32 counts over all episodes
    quarter_heatmaps: np.ndarray  # (4, MAG_BINS, THETA_BINS) int32 at t' = 50, per quarter
    n_fragments: int  # n(U_I) at the end of the trial
    n_discarded: int  # fragments discarded over the trial
    wall_time_s: float  # s, computing time of the trial
    sample_trajectory: np.ndarray  # (J0, 2) float32: robot x, y (m), sampled every sample_every
    trajectory_episode: int = 0  # the episode sample_trajectory comes from (its first J0 samples)
    box_travel: np.ndarray = None  # (resets, n_boxes) float32: path of each box per episode, m
    box_wall_distance: np.ndarray = None  # (resets, n_boxes) float32: closest approach to a wall, m
    lineage: np.ndarray = None  # (R, 7) int64: experiment.LINEAGE_COLUMNS of every I_i extracted
    fragment_actions: np.ndarray = None  # (sum l_i, 2) float: the final U_I's actuator arrays ...
    fragment_meta: np.ndarray = None  # (K, 6) int64: id, u, v, plays, born_step, l_i of each

    def __post_init__(self) -> None:
        n_boxes = int(self.world["n_boxes"])
        empty = {"box_travel": np.zeros((0, n_boxes), np.float32),
                 "box_wall_distance": np.zeros((0, n_boxes), np.float32),
                 "lineage": np.zeros((0, 7), np.int64), "fragment_actions": np.zeros((0, 2)),
                 "fragment_meta": np.zeros((0, 6), np.int64)}
        for name, value in empty.items():
            if getattr(self, name) is None:
                setattr(self, name, value)

    # ----------------------------------------------------------------- derived
    @property
    def dt(self) -> float:
        """s, one physics step."""
        return float(self.world["dt"])

    @property
    def n_bins(self) -> int:
        """n_bin of eq 20: n_regions ** n_boxes (729 in the paper)."""
        return (int(self.world["regions_per_side"]) ** 2) ** int(self.world["n_boxes"])

    @property
    def total_steps(self) -> int:
        return self.resets * self.steps_per_reset

    @property
    def t_max_s(self) -> float:
        """s, the length of the trial (200 x 10^3 s in the paper)."""
        return self.total_steps * self.dt

    @property
    def episode_s(self) -> float:
        """s, the length of one episode (1000 s in the paper)."""
        return self.steps_per_reset * self.dt

    @property
    def config(self) -> Config:
        """The trial's Config, rebuilt from the stored dicts."""
        return Config.from_dict({"name": self.name, "explorer": self.explorer, "world": self.world})

    @property
    def world_params(self) -> WorldParams:
        return WorldParams.from_dict(self.world)

    def mag_max(self, t_prime: int) -> float:
        """m, top of the magnitude axis of this trial's heat maps at t'."""
        return mag_max_for(self.world, t_prime)

    def kept_fragments(self) -> list[dict]:
        """The final U_I as TrialResult.fragments: {"id", "actions", "u", "v", "plays", "born_step"}."""
        return kept_records(self.fragment_meta, self.fragment_actions, self.fragment_meta[:, 5])

    @property
    def fragments(self) -> list[dict]:
        """The final U_I, as ``TrialResult.fragments`` (so ``actions.base_action_set`` takes a
        summary too); empty for summaries stored before format /2."""
        return self.kept_fragments()

    def top_lineage_share(self) -> float:
        """Share of all plays of extracted fragments taken by the most played lineage (a
        fragment and everything cut from its copies); nan if nothing was played (lock-in)."""
        return lineage_share(self.lineage)

    # ----------------------------------------------------------------- storage
    def _arrays(self) -> dict:
        arrays = {"discoveries": self.discoveries, "initial_bins": self.initial_bins,
                  "ui_size": self.ui_size, "quarter_heatmaps": self.quarter_heatmaps,
                  "sample_trajectory": self.sample_trajectory, "box_travel": self.box_travel,
                  "box_wall_distance": self.box_wall_distance, "lineage": self.lineage,
                  "fragment_actions": self.fragment_actions, "fragment_meta": self.fragment_meta}
        for t_prime, counts in self.heatmaps.items():
            arrays[f"heatmap_t{int(t_prime)}"] = counts
        return arrays

    @property
    def nbytes(self) -> int:
        """Bytes of the arrays held (uncompressed); fixed by the grid, not by the run length."""
        return sum(a.nbytes for a in self._arrays().values())

    def save(self, path: "str | os.PathLike") -> Path:
        """Write ``path.npz`` (arrays, compressed) and ``path.json`` (the rest), each atomically.

        ``path`` may end in .npz or .json or neither; any other dot in the name is kept.
        Returns the .json path.
        """
        npz, js = _paths(path)
        make_folder(npz.parent)
        meta = {
            "format": _FORMAT, "name": self.name, "seed": int(self.seed),
            "explorer": self.explorer, "world": self.world, "resets": int(self.resets),
            "steps_per_reset": int(self.steps_per_reset), "sample_every": int(self.sample_every),
            "t_primes": [int(t) for t in self.heatmaps], "n_fragments": int(self.n_fragments),
            "n_discarded": int(self.n_discarded), "wall_time_s": float(self.wall_time_s),
            "trajectory_episode": int(self.trajectory_episode),
            "final_cover_rate": self.final_cover_rate,  # for a reader of the JSON; not loaded
        }
        arrays = self._arrays()
        atomic_write(npz, lambda f: np.savez_compressed(f, **arrays))
        atomic_write_text(js, json.dumps(meta, indent=1))
        return js

    @classmethod
    def load(cls, path: "str | os.PathLike") -> "TrialSummary":
        """Read what ``save`` wrote (no pickles): an exact round trip.

        A file that cannot be decoded (truncated, garbage, a field missing) is a
        ``files.DamagedFile`` naming it; a file of another format a ValueError."""
        npz, js = _paths(path)
        meta = read_json(js)
        if not isinstance(meta, dict) or meta.get("format") not in _READABLE:
            kind = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
            raise ValueError(f"{js} is not a {_FORMAT} file (format {kind!r})")
        with reading(js):
            scalars = dict(name=meta["name"], seed=meta["seed"], explorer=meta["explorer"],
                           world=meta["world"], resets=meta["resets"],
                           steps_per_reset=meta["steps_per_reset"], sample_every=meta["sample_every"],
                           n_fragments=meta["n_fragments"], n_discarded=meta["n_discarded"],
                           wall_time_s=meta["wall_time_s"], trajectory_episode=meta["trajectory_episode"])
            t_primes = [int(t) for t in meta["t_primes"]]
        a = read_npz(npz)
        with reading(npz):
            arrays = dict(discoveries=a["discoveries"], initial_bins=a["initial_bins"],
                          ui_size=a["ui_size"], quarter_heatmaps=a["quarter_heatmaps"],
                          sample_trajectory=a["sample_trajectory"],
                          heatmaps={t: a[f"heatmap_t{t}"] for t in t_primes},
                          **{k: a[k] for k in ("box_travel", "box_wall_distance", "lineage",
                                               "fragment_actions", "fragment_meta") if k in a})
        with reading(js):  # __post_init__ reads the world dict
            return cls(**scalars, **arrays)

    def __eq__(self, other) -> bool:
        """Field by field; arrays must match in shape, dtype and every value."""
        if not isinstance(other, TrialSummary):
            return NotImplemented
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if f.name == "heatmaps":
                if list(a) != list(b) or not all(_same_array(a[k], b[k]) for k in a):
                    return False
            elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not _same_array(a, b):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None


def _same_array(a, b) -> bool:
    return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.dtype == b.dtype
            and a.shape == b.shape and np.array_equal(a, b))


def _paths(path) -> tuple[Path, Path]:
    path = Path(path)
    if path.suffix in (".npz", ".json"):
        path = path.with_suffix("")
    return path.with_name(path.name + ".npz"), path.with_name(path.name + ".json")


def _json_plain(d: dict) -> dict:
    """The dict as it comes back from JSON (tuples become lists), so round trips are exact."""
    return json.loads(json.dumps(d))


def summarize(result: TrialResult, t_primes: Sequence[int] = T_PRIMES) -> TrialSummary:
    """The compact summary of one trial: heat maps for each t' in ``t_primes`` over all
    episodes, the four quarter heat maps at t' = 50, and the first SAMPLE_TRAJECTORY_S seconds
    of the last episode's trajectory. Every t' must be a multiple of result.sample_every."""
    se = int(result.sample_every)
    for t_prime in (*t_primes, QUARTER_T_PRIME):
        check_stride(t_prime, se)
    world = result.config.world
    poses = result.poses
    S, R = int(result.steps_per_reset), int(result.resets)
    heatmaps = {int(t): np.zeros((MAG_BINS, THETA_BINS), dtype=np.int64) for t in t_primes}
    quarters = np.zeros((4, MAG_BINS, THETA_BINS), dtype=np.int64)
    q_max = mag_max_for(world, QUARTER_T_PRIME)
    for e in range(len(poses)):
        for t_prime in heatmaps:
            theta, mag, _ = episode_vectors(poses[e], t_prime, se)
            heatmaps[t_prime] += grid_counts(theta, mag, mag_max_for(world, t_prime))
        theta, mag, t = episode_vectors(poses[e], QUARTER_T_PRIME, se)
        quarter = (4 * (e * S + t - 1)) // (R * S)  # end time t falls in ((k) T/4, (k+1) T/4]
        for k in range(4):
            sel = quarter == k
            quarters[k] += grid_counts(theta[sel], mag[sel], q_max)
    n_keep = int(round(SAMPLE_TRAJECTORY_S / (se * world.dt)))
    last = len(poses) - 1
    trajectory = np.array(poses[last, :n_keep, :2], dtype=np.float32) if len(poses) else \
        np.zeros((0, 2), np.float32)
    return TrialSummary(
        name=result.config.name, seed=int(result.seed),
        explorer=_json_plain(result.config.explorer.to_dict()),
        world=_json_plain(world.to_dict()), resets=R, steps_per_reset=S, sample_every=se,
        discoveries=np.asarray(result.discoveries, dtype=np.int64).reshape(-1, 2),
        initial_bins=np.asarray(result.initial_bins, dtype=np.int64),
        ui_size=np.asarray(result.ui_size, dtype=np.int64).reshape(-1, 2),
        heatmaps={t: _compact(h) for t, h in heatmaps.items()}, quarter_heatmaps=_compact(quarters),
        n_fragments=len(result.fragments), n_discarded=int(result.n_discarded),
        wall_time_s=float(result.wall_time_s), sample_trajectory=trajectory,
        trajectory_episode=max(last, 0),
        box_travel=np.asarray(result.box_travel, dtype=np.float32),
        box_wall_distance=np.asarray(result.box_wall_distance, dtype=np.float32),
        lineage=np.asarray(result.lineage, dtype=np.int64),
        fragment_actions=np.concatenate([np.asarray(f["actions"], float).reshape(-1, 2)
                                         for f in result.fragments] or [np.zeros((0, 2))]),
        fragment_meta=np.array([[f["id"], f["u"], f["v"], f["plays"], f["born_step"],
                                 len(f["actions"])] for f in result.fragments],
                               dtype=np.int64).reshape(-1, 6),
    )


def _compact(counts: np.ndarray) -> np.ndarray:
    """int32 storage: a trial has at most resets * J angles (10^6 at full scale) per grid."""
    if counts.size and counts.max() > np.iinfo(np.int32).max:
        raise OverflowError("heat-map counts exceed int32")
    return counts.astype(np.int32)


def as_summary(x: "TrialSummary | TrialResult") -> TrialSummary:
    """A TrialSummary as it is; a TrialResult summarized (a fraction of a second per trial)."""
    if isinstance(x, TrialSummary):
        return x
    if isinstance(x, TrialResult):
        return summarize(x)
    raise TypeError(f"expected a TrialSummary or TrialResult, got {type(x).__name__}")


def summaries_of(summaries) -> list[TrialSummary]:
    """One trial or many (TrialSummary or TrialResult) as a non-empty list of TrialSummary."""
    if isinstance(summaries, (TrialSummary, TrialResult)):
        summaries = [summaries]
    out = [as_summary(s) for s in summaries]
    if not out:
        raise ValueError("need at least one trial (got an empty list)")
    return out


# --------------------------------------------------------------------------- statistics

def mean_band(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample std (ddof = 1) over axis 0 of (trials, ...); std is nan for one trial."""
    values = np.asarray(values, dtype=float)
    mean = values.mean(axis=0)
    std = values.std(axis=0, ddof=1) if len(values) > 1 else np.full_like(mean, np.nan)
    return mean, std


def cover_rate_band(summaries, times_s) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation over trials of r_s (eq 20) at ``times_s`` (Figs 7, 11).

    The std is the sample standard deviation (ddof = 1), as "standard deviation" over the ten
    trials of Table 2; nan with a single trial. A trial shorter than a time holds its last value.
    """
    runs = summaries_of(summaries)
    return mean_band([s.cover_rate_at(times_s) for s in runs])


def ui_size_band(summaries, times_s) -> tuple[np.ndarray, np.ndarray]:
    """Mean and standard deviation (ddof = 1) over trials of n(U_I) at ``times_s``."""
    runs = summaries_of(summaries)
    return mean_band([s.ui_size_at(times_s) for s in runs])


def final_mean(summaries) -> float:
    """Mean over trials of the final sensor cover rate."""
    return float(np.mean([s.final_cover_rate for s in summaries_of(summaries)]))


def final_std(summaries) -> float:
    """Standard deviation over trials (ddof = 1) of the final sensor cover rate (Table 2);
    nan with a single trial."""
    return float(mean_band([s.final_cover_rate for s in summaries_of(summaries)])[1])


def lineage_share(lineage: np.ndarray) -> float:
    """Share of all plays of extracted fragments taken by the most played lineage.

    lineage: (R, >= 3) rows (id, parent, plays, ...) in extraction order (a parent always
    comes before its child). A lineage is a root cut from f_rnd material (parent -1) and
    every fragment cut from copies of its members. nan if no fragment was ever played.
    """
    lineage = np.asarray(lineage)
    if len(lineage) == 0 or lineage[:, 2].sum() == 0:
        return math.nan
    root: dict[int, int] = {}
    for fid, parent in lineage[:, :2].tolist():
        root[fid] = fid if parent < 0 else root.get(parent, parent)
    plays: dict[int, int] = {}
    for fid, n in zip(lineage[:, 0].tolist(), lineage[:, 2].tolist()):
        plays[root[fid]] = plays.get(root[fid], 0) + n
    return max(plays.values()) / float(lineage[:, 2].sum())


def group(summaries, key: Callable[[TrialSummary], object] | None = None) -> dict:
    """Trials grouped by name (or by ``key(summary)``), groups and trials in first-seen order.
    TrialResults are summarized."""
    out: dict = {}
    for s in summaries:
        s = as_summary(s)
        out.setdefault(s.name if key is None else key(s), []).append(s)
    return out


def total_heatmap(summaries, t_prime: int = QUARTER_T_PRIME) -> np.ndarray:
    """The heat-map counts at t' summed over trials (Fig 8: "all the vectors of ten trials")."""
    runs = summaries_of(summaries)
    missing = [s.name for s in runs if int(t_prime) not in s.heatmaps]
    if missing:
        raise ValueError(f"t_prime={t_prime} has no heat map in trial(s) of {sorted(set(missing))}; "
                         f"available: {sorted(runs[0].heatmaps)}")
    return np.sum([s.heatmaps[int(t_prime)] for s in runs], axis=0, dtype=np.int64)
