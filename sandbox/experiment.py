"""The trial loop of section 3.1: the explorer (algorithm.py) drives the world (world.py).

One trial = ``resets`` episodes of ``steps_per_reset`` physics steps (the paper: 200 x 50,000
steps of 0.02 s, so 200 x 1000 s). The world and the boxes go back to the start at every
reset; the histogram D_m and the extracted set U_I are kept for the whole trial.

Data flow: the explorer hands out a whole piece (one f_rnd fragment or one I_k), the world
plays it and returns the sensor value after every step, and the explorer looks at the whole
piece at once. This is exact, since the paper chooses the next piece only when the last one
ends (docs/decisions.md, "The algorithm's open points": eqs 15-16).

Trials run in worker processes, or on any ``concurrent.futures.Executor``; a trial depends
only on its config and seed, so results are bit-identical whatever the number of workers.
Results are saved as ``.npz`` (arrays) + ``.json`` (metadata), written atomically.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import os
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from types import MappingProxyType
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from .algorithm import Explorer, bin_index

from .params import ExplorerParams, preset

from .readings import COEFFICIENTS, TIME_BASES
from .episodes import EpisodeRecord, learn, play
from .files import atomic_write, atomic_write_text, make_folder, read_json, read_npz, reading
from .fragments import ExtractedFragment, kept_record
from .limits import MAX_RESETS, MAX_STEPS_PER_RESET, MAX_TRIAL_STEPS, check_int, check_seed, check_workers
from .workers import pool_for
from .world import MOTORS, World, WorldParams

__all__ = ["LINEAGE_COLUMNS", "lineage_array", "Setting", "SETTINGS", "setting", "Config", "CoverRate", "TrialResult", "run_trial", "run_trials", "record_episode",
           "kept_records", "as_config", "validate_run_size", "SAMPLE_EVERY", "PRESET_LABELS", "preset_label"]

SAMPLE_EVERY = 10  # steps between recorded poses: divides every t' in {20, 50, 100, 150}
# Columns of TrialResult.lineage: every I_i extracted, kept or discarded (parent -1: cut from
# f_rnd material; discarded_step -1: still in U_I at the end).
LINEAGE_COLUMNS = ("id", "parent", "plays", "u", "v", "born_step", "discarded_step")


@dataclass(frozen=True)
class Setting:
    """One reading of the choices the text leaves open, as a named pair (docs/protocol.md).

    time_base, coefficients: eq 14's t and coefficient range (``algorithm.py``).
    motor: the wheel model, "speed" or "dc" (``world.py``).
    solver_iterations: Chipmunk's velocity iterations, part of the world.
    """

    name: str
    time_base: str
    coefficients: str
    motor: str
    solver_iterations: int

    def __post_init__(self) -> None:
        for field_name, choices in (("time_base", TIME_BASES), ("coefficients", COEFFICIENTS),
                                    ("motor", MOTORS)):
            if getattr(self, field_name) not in choices:
                raise ValueError(f"{field_name} must be one of {', '.join(choices)}, "
                                 f"got {getattr(self, field_name)!r}")

    def world(self, base: WorldParams = WorldParams()) -> WorldParams:
        """``base`` with this setting's motor and solver iterations."""
        return dataclasses.replace(base, motor=self.motor, solver_iterations=self.solver_iterations)

    def explorer(self, params: ExplorerParams, world: WorldParams = WorldParams()) -> ExplorerParams:
        """``params`` with this setting's eq 14 (t in seconds uses the world's dt)."""
        return dataclasses.replace(params, time_base=self.time_base, coefficients=self.coefficients,
                                   step_s=world.dt)

    def config(self, params: "ExplorerParams | str", name: str = "", **overrides) -> "Config":
        """A Config of this setting: ``params`` (or a preset name with ``overrides``)."""
        if isinstance(params, str):
            name = name or preset_label(params)
            params = preset(params, **overrides)
        world = self.world()
        return Config(self.explorer(params, world), world, name)

    def choices(self) -> dict:
        """The four choices by name (what a claims-map row varies)."""
        return {"time_base": self.time_base, "coefficients": self.coefficients,
                "motor": self.motor, "solver_iterations": self.solver_iterations}


def _candidate_settings() -> dict[str, Setting]:
    """"original" (the first landed world, 10 iterations) and every combination of eq 14's
    time base and coefficients with the two motors at 5 solver iterations (the fewest that
    keep every physics test of tests/test_world.py within its tolerance)."""
    out = {"original": Setting("original", "periods", "symmetric", "speed", 10)}
    for time_base, coefficients, motor in itertools.product(TIME_BASES, COEFFICIENTS, MOTORS):
        name = f"{time_base}-{coefficients}-{motor}"
        out[name] = Setting(name, time_base, coefficients, motor, solver_iterations=5)
    return out


SETTINGS = MappingProxyType(_candidate_settings())
DEFAULT_SETTING = "seconds-symmetric-speed"  # frozen by the calibration (docs/protocol.md)


def setting(name: str) -> Setting:
    """The setting called ``name`` (one of SETTINGS); ValueError naming the choices."""
    if name not in SETTINGS:
        raise ValueError(f"setting must be one of {', '.join(SETTINGS)}, got {name!r}")
    return SETTINGS[name]


@dataclass(frozen=True)
class Config:
    """What a trial runs: the algorithm's parameters and the world's constants.

    ``Config()`` is Algorithm A on the frozen setting, as the committed runs: the defaults of
    ExplorerParams and WorldParams are that setting's (a test checks they agree).
    """

    explorer: ExplorerParams = field(default_factory=ExplorerParams)
    world: WorldParams = field(default_factory=WorldParams)
    name: str = ""  # a label for tables and plots, e.g. "A" or "A r_r=0.5"

    def __post_init__(self) -> None:
        if self.explorer.time_base == "seconds" and self.explorer.step_s != self.world.dt:
            raise ValueError(f"step_s must equal the world's dt = {self.world.dt} s with "
                             f"time_base 'seconds', got {self.explorer.step_s}")

    def to_dict(self) -> dict:
        return {"name": self.name, "explorer": self.explorer.to_dict(), "world": self.world.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "Config":
        return cls(ExplorerParams.from_dict(d["explorer"]), WorldParams.from_dict(d["world"]),
                   d.get("name", ""))


def as_config(config: "Config | ExplorerParams | str") -> Config:
    """Accept a Config, an ExplorerParams (on the default world, WorldParams()), or a preset
    name ("random", "A", "A'"); with nothing else named, all three are the frozen setting."""
    if isinstance(config, Config):
        return config
    if isinstance(config, ExplorerParams):
        return Config(explorer=config)
    if isinstance(config, str):  # a preset on the frozen setting
        return setting(DEFAULT_SETTING).config(config)
    raise TypeError(f"config must be a Config, ExplorerParams or preset name, got {type(config).__name__}")


# The label of each preset (``algorithm.preset``) in trial names (Config.name), tables and plots.
PRESET_LABELS = MappingProxyType({"random": "Random", "A": "A", "A'": "A'"})


def preset_label(name: str) -> str:
    """The label of a preset named in any case ("random", "RANDOM" -> "Random"); any other
    name is its own label."""
    return {p.lower(): label for p, label in PRESET_LABELS.items()}.get(name.lower(), name)


def validate_run_size(resets: int, steps_per_reset: int, sample_every: int = SAMPLE_EVERY) -> None:
    """Raise ValueError naming the parameter and its allowed range (bounds: ``limits``)."""
    check_int("resets", resets, 1, MAX_RESETS)
    check_int("steps_per_reset", steps_per_reset, 1, MAX_STEPS_PER_RESET)
    check_int("sample_every", sample_every, 1, MAX_STEPS_PER_RESET)
    if resets * steps_per_reset > MAX_TRIAL_STEPS:
        raise ValueError(f"resets x steps_per_reset must be <= {MAX_TRIAL_STEPS:,} steps per trial, "
                         f"got {resets:,} x {steps_per_reset:,}")


class CoverRate:
    """The sensor cover rate r_s = n_d / n_bin (eq 20) and n(U_I) of a finished trial over time.

    For any record with ``discoveries`` ((N, 2): global step, bin), ``initial_bins``,
    ``ui_size`` ((K, 2): global step, n(U_I) after it), ``total_steps``, ``resets``,
    ``steps_per_reset``, ``dt`` (s) and ``n_bins``: TrialResult and analysis.TrialSummary.
    """

    def cover_rate_curve(self) -> tuple[np.ndarray, np.ndarray]:
        """Sensor cover rate r_s = n_d / n_bin (eq 20) over time.

        Returns (times_s, r_s): a step function, one point at t = 0 (the reset state), one at
        each discovery, and one at the end of the trial.
        """
        n0 = len(np.unique(self.initial_bins))
        times = np.concatenate([[0.0], (self.discoveries[:, 0] + 1) * self.dt,
                                [self.total_steps * self.dt]])
        counts = n0 + np.concatenate([[0], np.arange(1, len(self.discoveries) + 1),
                                      [len(self.discoveries)]])
        return times, counts / self.n_bins

    def cover_rate_at(self, times_s) -> np.ndarray:
        """r_s at the given times (s), read off the step function of ``cover_rate_curve``."""
        t, r = self.cover_rate_curve()
        return r[np.searchsorted(t, np.asarray(times_s, dtype=float), side="right") - 1]

    @property
    def final_cover_rate(self) -> float:
        return float(self.cover_rate_curve()[1][-1])

    def ui_size_at(self, times_s) -> np.ndarray:
        """n(U_I) at the given times (s): the value after the last change at or before them."""
        steps, sizes = self.ui_size[:, 0], self.ui_size[:, 1]
        if len(steps) == 0:
            return np.zeros(np.shape(times_s))
        t = (steps + 1) * self.dt
        t[:1] = 0.0  # the first row, (0, 0), is the start of the trial, not a change
        idx = np.searchsorted(t, np.asarray(times_s, dtype=float), side="right") - 1
        return sizes[np.clip(idx, 0, None)].astype(float)

    def ui_size_at_episode_ends(self) -> np.ndarray:
        """n(U_I) at the end of episodes 1 .. resets (the record's ``resets`` and
        ``steps_per_reset``), float array (resets,)."""
        return self.ui_size_at(np.arange(1, self.resets + 1) * (self.steps_per_reset * self.dt))


@dataclass
class TrialResult(CoverRate):
    """Everything one trial recorded. Arrays are numpy; see the field comments for units.

    Step indices are global: step t of episode e has index e * steps_per_reset + t, and the
    sensor value it produced belongs to time (index + 1) * dt seconds.
    """

    config: Config
    seed: int
    resets: int
    steps_per_reset: int
    sample_every: int
    discoveries: np.ndarray  # (N, 2) int64: global step index, bin index (eq 20's n_d grows by one)
    initial_bins: np.ndarray  # (j,) int64: bins of the reset states (counted, never discoveries)
    poses: np.ndarray  # (resets, steps_per_reset // sample_every, 3) float32: x, y (m), heading (rad)
    box_travel: np.ndarray  # (resets, n_boxes) float: path length of each box per episode, m
    box_wall_distance: np.ndarray  # (resets, n_boxes) float: closest approach of each box centre to a wall, m
    ui_size: np.ndarray  # (K, 2) int64: global step index, n(U_I) after it (recorded on change)
    fragments: list[dict]  # final U_I: {"id", "actions" (l, 2) array, "u", "v", "plays", "born_step"}
    n_discarded: int  # fragments discarded over the trial
    wall_time_s: float = 0.0
    # (R, 7) int64, one row per I_i ever extracted: LINEAGE_COLUMNS
    lineage: np.ndarray = field(default_factory=lambda: np.zeros((0, len(LINEAGE_COLUMNS)), np.int64))

    @property
    def dt(self) -> float:
        return self.config.world.dt

    @property
    def n_bins(self) -> int:
        p = self.config.world
        return p.n_regions**p.n_boxes

    @property
    def total_steps(self) -> int:
        return self.resets * self.steps_per_reset

    def discoveries_per_episode(self) -> np.ndarray:
        """(resets,) int: how many undiscovered sensor values each episode found."""
        episode = self.discoveries[:, 0] // self.steps_per_reset
        return np.bincount(episode, minlength=self.resets)

    def world_summary(self, wall_distance_m: float = 1.0) -> dict:
        """The Random-only richness figures of the world (README): per episode, box travel,
        share of boxes that came within ``wall_distance_m`` of a wall, discoveries."""
        return {
            "box_travel_m_per_episode": float(self.box_travel.mean()),
            "share_boxes_near_wall": float((self.box_wall_distance < wall_distance_m).mean()),
            "share_episodes_any_box_near_wall":
                float((self.box_wall_distance < wall_distance_m).any(axis=1).mean()),
            "discoveries_per_episode": float(self.discoveries_per_episode().mean()),
            "robot_path_m_per_episode": float(self._robot_path().mean()),
        }

    def _robot_path(self) -> np.ndarray:
        if self.poses.shape[1] < 2:
            return np.zeros(self.resets)
        return np.linalg.norm(np.diff(self.poses[:, :, :2], axis=1), axis=2).sum(axis=1)

    # ------------------------------------------------------------------ storage
    def save(self, path: "str | os.PathLike") -> Path:
        """Write ``path`` + ``.npz`` and ``path`` + ``.json`` atomically; return the .json path."""
        path = Path(path)
        make_folder(path.parent)
        frag_actions = [np.asarray(f["actions"], dtype=float).reshape(-1, 2) for f in self.fragments]
        arrays = {
            "discoveries": self.discoveries, "initial_bins": self.initial_bins, "poses": self.poses,
            "box_travel": self.box_travel, "box_wall_distance": self.box_wall_distance,
            "ui_size": self.ui_size,
            "fragment_actions": np.concatenate(frag_actions) if frag_actions else np.zeros((0, 2)),
            "fragment_lengths": np.array([len(a) for a in frag_actions], dtype=np.int64),
            "fragment_meta": np.array([[f["id"], f["u"], f["v"], f["plays"], f["born_step"]]
                                       for f in self.fragments], dtype=np.int64).reshape(-1, 5),
            "lineage": self.lineage,
        }
        meta = {
            "format": "sandbox.TrialResult/1", "config": self.config.to_dict(), "seed": int(self.seed),
            "resets": int(self.resets), "steps_per_reset": int(self.steps_per_reset),
            "sample_every": int(self.sample_every), "n_discarded": int(self.n_discarded),
            "wall_time_s": float(self.wall_time_s), "final_cover_rate": self.final_cover_rate,
        }
        atomic_write(_with(path, ".npz"), lambda f: np.savez_compressed(f, **arrays))
        json_path = atomic_write_text(_with(path, ".json"), json.dumps(meta, indent=1))
        return json_path

    @classmethod
    def load(cls, path: "str | os.PathLike") -> "TrialResult":
        """Read what ``save`` wrote (no pickles); a file that cannot be decoded (truncated,
        garbage, a field missing) is a ``files.DamagedFile`` naming it."""
        path = Path(path)
        js, npz = _with(path, ".json"), _with(path, ".npz")
        meta = read_json(js)
        with reading(js):
            scalars = dict(config=Config.from_dict(meta["config"]), seed=meta["seed"],
                           resets=meta["resets"], steps_per_reset=meta["steps_per_reset"],
                           sample_every=meta["sample_every"], n_discarded=meta["n_discarded"],
                           wall_time_s=meta["wall_time_s"])
        a = read_npz(npz)
        with reading(npz):
            fragments = kept_records(a["fragment_meta"], a["fragment_actions"], a["fragment_lengths"])
            return cls(
                **scalars, discoveries=a["discoveries"], initial_bins=a["initial_bins"],
                poses=a["poses"], box_travel=a["box_travel"], box_wall_distance=a["box_wall_distance"],
                ui_size=a["ui_size"], fragments=fragments,
                lineage=a.get("lineage", np.zeros((0, len(LINEAGE_COLUMNS)), np.int64)),
            )


def kept_records(meta: np.ndarray, actions: np.ndarray, lengths: np.ndarray) -> list[dict]:
    """The final U_I (``fragments.kept_record`` each) from its stored arrays, as TrialResult and
    TrialSummary files hold it: ``meta`` rows begin id, u, v, plays, born_step; ``actions`` are
    the fragments' actuator arrays one after another, ``lengths`` rows each."""
    starts = np.concatenate([[0], np.cumsum(lengths)]).astype(int)
    return [kept_record(ExtractedFragment(id=int(m[0]), actions=actions[starts[i]:starts[i + 1]],
                                          born_step=int(m[4]), u=int(m[1]), v=int(m[2]), plays=int(m[3])))
            for i, m in enumerate(meta)]


def _with(path: Path, suffix: str) -> Path:
    """``path`` + suffix; names may hold dots ("A r_r=0.5_seed0"), so no ``with_suffix``."""
    return path.with_name(path.name + suffix)


def run_trial(config: "Config | ExplorerParams | str", seed: int, resets: int = 200,
              steps_per_reset: int = 50_000, *, sample_every: int = SAMPLE_EVERY,
              on_episode: Callable[[int], None] | None = None, discard=None) -> TrialResult:
    """Run one trial: ``resets`` episodes of ``steps_per_reset`` steps with one explorer.

    Args:
        config: a Config, an ExplorerParams, or a preset name ("random", "A", "A'").
        seed: seeds the one ``np.random.Generator`` the explorer draws from.
        resets, steps_per_reset: the run's size (paper: 200 and 50,000).
        sample_every: steps between recorded robot poses.
        on_episode: called with the episode number after each episode (progress).
        discard: a ``readings.Discard`` object in place of the config's named reading (a
            student's own rule, notebook 03; not stored, so such a trial is never cached).
    """
    config = as_config(config)
    validate_run_size(resets, steps_per_reset, sample_every)
    check_seed(seed)
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    world = World(config.world, sample_every=sample_every)
    p = world.params
    explorer = Explorer(config.explorer, n_sensors=p.n_boxes, n_values=p.n_regions, rng=rng,
                        max_episode_steps=steps_per_reset, discard=discard)
    n_samples = steps_per_reset // sample_every
    poses = np.zeros((resets, n_samples, 3), dtype=np.float32)
    box_travel = np.zeros((resets, p.n_boxes))
    box_wall = np.zeros((resets, p.n_boxes))
    discoveries, initial_bins, ui_size = [], [], [(0, 0)]

    for episode in range(resets):
        s0 = world.reset()
        initial_bins.append(int(bin_index(s0, p.n_regions)))
        explorer.start_episode(s0)
        start_boxes = world.box_positions()
        first = episode * steps_per_reset  # global index of the episode's step 0

        def keep(piece, actions, sensors, found, start):
            if len(found):
                bins = bin_index(sensors[found], p.n_regions)
                discoveries.extend(zip((first + start + found).tolist(), bins.tolist()))
            if explorer.n_fragments != ui_size[-1][1]:
                ui_size.append((first + start + len(actions) - 1, explorer.n_fragments))

        play(explorer, world, steps_per_reset, keep)
        poses[episode] = world.pose_samples()[:n_samples]
        boxes = np.concatenate([start_boxes[None], world.box_samples()[:, :, :2], world.box_positions()[None]])
        box_travel[episode] = np.linalg.norm(np.diff(boxes, axis=0), axis=2).sum(axis=0)
        box_wall[episode] = np.minimum(boxes, p.field_size - boxes).min(axis=2).min(axis=0)
        if on_episode is not None:
            on_episode(episode)

    fragments = [kept_record(f) for f in explorer.fragments]
    return TrialResult(
        config=config, seed=int(seed), resets=resets, steps_per_reset=steps_per_reset,
        sample_every=sample_every,
        discoveries=np.array(discoveries, dtype=np.int64).reshape(-1, 2),
        initial_bins=np.array(initial_bins, dtype=np.int64),
        poses=poses, box_travel=box_travel, box_wall_distance=box_wall,
        ui_size=np.array(ui_size, dtype=np.int64).reshape(-1, 2),
        fragments=fragments, n_discarded=len(explorer.discarded),
        wall_time_s=time.perf_counter() - started, lineage=lineage_array(explorer),
    )


def lineage_array(explorer: Explorer) -> np.ndarray:
    """(R, 7) int64: LINEAGE_COLUMNS of every I_i the explorer extracted."""
    rows = [(f.id, f.parent, f.plays, f.u, f.v, f.born_step, f.discarded_step)
            for f in explorer.all_fragments]
    return np.array(rows, dtype=np.int64).reshape(-1, len(LINEAGE_COLUMNS))


def record_episode(config: "Config | ExplorerParams | str", seed: int, steps: int = 1500, *,
                   learned_resets: int = 0, steps_per_reset: int = 50_000) -> EpisodeRecord:
    """Record one episode of ``steps`` steps, every step (an ``episodes.EpisodeRecord``).

    With ``learned_resets`` > 0 the explorer first plays that many full episodes of
    ``steps_per_reset`` steps unrecorded (it learns), so the record shows learned behaviour.
    The same config and seed with ``learned_resets=r`` continue exactly the trial that
    ``run_trial(config, seed)`` would run (episode r of it, cut to ``steps``).
    """
    config = as_config(config)
    validate_run_size(1, steps)
    if learned_resets < 0:
        raise ValueError(f"learned_resets must be >= 0, got {learned_resets!r}")
    rng = np.random.default_rng(seed)
    p = config.world
    explorer = Explorer(config.explorer, n_sensors=p.n_boxes, n_values=p.n_regions, rng=rng,
                        max_episode_steps=max(steps_per_reset, steps))
    learn(explorer, World(p), learned_resets, steps_per_reset)
    world = World(p, sample_every=1)
    explorer.start_episode(world.reset())
    start_robot, start_boxes = world.robot_pose(), np.column_stack([world.box_positions(), world.box_angles()])
    known = {f.id for f in explorer.fragments} | {f.id for f in explorer.discarded}
    actions, source, starts, sensors, found = [], [], [], [], []

    def keep(piece, a, s, new, start):
        found.extend((start + new).tolist())
        actions.append(a)
        source.append(np.full(len(a), piece.source))
        starts.append(np.arange(len(a)) == 0)
        sensors.append(s)

    play(explorer, world, steps, keep)
    episode_start = explorer.total_steps - explorer.episode_step  # global index of step 0
    extracted = []
    for f in sorted([*explorer.fragments, *explorer.discarded], key=lambda f: f.id):
        if f.id not in known:
            end = f.born_step - episode_start
            extracted.append({"id": f.id, "start": end - len(f.actions) + 1, "end": end})
    return EpisodeRecord(
        config=config, seed=int(seed), learned_resets=learned_resets,
        actions=np.concatenate(actions), source=np.concatenate(source),
        piece_start=np.concatenate(starts), sensors=np.concatenate(sensors),
        robot=world.pose_samples(), boxes=world.box_samples(),
        discoveries=np.array(found, dtype=np.int64), extracted=extracted,
        fragments=[kept_record(f) for f in explorer.fragments],
        start_robot=start_robot, start_boxes=start_boxes,
    )


def run_trials(configs: Sequence["Config | ExplorerParams | str"], seeds: Iterable[int], *,
               resets: int = 200, steps_per_reset: int = 50_000, workers: int | None = None,
               executor: Executor | None = None, sample_every: int = SAMPLE_EVERY,
               on_result: Callable[[TrialResult], None] | None = None) -> list[TrialResult]:
    """Run every config with every seed; results in the order (config 0 seed 0, config 0 seed 1, ...).

    Args:
        workers: local worker processes (default: one per core); 1 runs in this process.
        executor: any ``concurrent.futures.Executor`` (e.g. a Dask client's executor); wins
            over ``workers``.
        on_result: called with each TrialResult as it finishes (any order).
    """
    configs = [as_config(c) for c in configs]
    seeds = [check_seed(s) for s in seeds]
    validate_run_size(resets, steps_per_reset, sample_every)
    check_workers(workers)
    jobs = [(c, s) for c in configs for s in seeds]
    kwargs = dict(resets=resets, steps_per_reset=steps_per_reset, sample_every=sample_every)
    workers = workers or os.cpu_count() or 1
    if executor is None and (workers == 1 or len(jobs) == 1):
        results = []
        for c, s in jobs:
            results.append(run_trial(c, s, **kwargs))
            if on_result is not None:
                on_result(results[-1])
        return results
    with pool_for(executor, min(workers, len(jobs))) as pool:
        futures = [pool.submit(run_trial, c, s, **kwargs) for c, s in jobs]
        if on_result is not None:
            for f in as_completed(futures):
                on_result(f.result())
        return [f.result() for f in futures]
