"""The learning time-lapse (docs/gifs.md, "How the learning time-lapse is chosen"): whole
episodes of A (or A') beside Random, the same seed and episodes, with a title card and a
closing card giving the same counters over the stored paper-scale trials.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (eq 20's discoveries, per episode).

``learning_gif`` records the shown episodes (``experiment.record_episode``, which continues
exactly the trial ``run_trial`` runs), computes the closing card's numbers from the trial
store (``stored_counters``: per-trial means, 95 % percentile-bootstrap intervals over trials)
and draws them with ``render.save_timelapse_gif``::

    python -m sandbox gif --learning --seed 0 --out figures/gif_learning_A_vs_random.gif
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import render
from ..bootstrap import bootstrap_stat, percentile_ci
from ..experiment import DEFAULT_SETTING, PRESET_LABELS, record_episode, setting
from ..files import remove_stale_tmp
from ..limits import MAX_RESETS, MAX_SEED, MAX_STEPS_PER_RESET, MAX_TRIAL_STEPS, check_int, check_real
from ..manifest import Producer, configuration, may_write
from ..manifest import record as manifest_record
from ..reproduce import load_results
from ..verdicts import TestSpec
from ..voice import interval, num, say

__all__ = ["LEARNING_GIF", "LearningRequest", "CounterStats", "episode_counts", "stored_counters",
           "learning_cards", "learning_records", "seed_values", "learning_gif"]

LEARNING_GIF = "gif_learning_A_vs_random.gif"  # the README's GIF (docs/gifs.md: its rule)
STORE_HINT = "run `python -m sandbox reproduce --scale paper` first"
_DT = setting(DEFAULT_SETTING).world().dt  # s, one step of the world the GIFs record


@dataclass(frozen=True)
class LearningRequest:
    """The learning time-lapse (docs/gifs.md, "How the learning time-lapse is chosen").

    algorithm: "A" or "A'" (beside Random). seed: the trials' seed.
    learned_episodes: episodes before the first shown one (paper-scale rule: 20, so episodes
        21 .. 20 + episodes are shown). episodes: consecutive whole episodes shown.
    steps_per_reset: steps of dt = 0.02 s per episode (paper: 50,000 = 1000 s).
    frames_per_episode: time-lapse frames per episode (one per steps_per_reset / this steps).
    fps: frames per second; dpi: resolution (100: 960 x 600 px).
    store: the folder whose summary.json and data/trials hold the stored trials of the
        closing card (None: no closing numbers, e.g. a small test case).
    """

    algorithm: str = "A"
    seed: int = 0
    learned_episodes: int = 20
    episodes: int = 4
    steps_per_reset: int = 50_000
    frames_per_episode: int = 50
    fps: int = 10
    dpi: float = 100.0
    store: "str | None" = "figures"

    def __post_init__(self) -> None:
        if self.algorithm not in ("A", "A'"):
            raise ValueError(f"algorithm must be 'A' or \"A'\" (beside Random), got {self.algorithm!r}")
        check_int("seed", self.seed, 0, MAX_SEED)
        check_int("learned_episodes", self.learned_episodes, 0, MAX_RESETS)
        check_int("episodes", self.episodes, 1, 10)
        check_int("steps_per_reset", self.steps_per_reset, 10, MAX_STEPS_PER_RESET)
        check_int("frames_per_episode", self.frames_per_episode, 1, 200)
        check_int("fps", self.fps, 1, 100)
        check_real("dpi", self.dpi, 10, 300)
        if (self.learned_episodes + self.episodes) * self.steps_per_reset > MAX_TRIAL_STEPS:
            raise ValueError(f"(learned_episodes + episodes) x steps_per_reset must be <= "
                             f"{MAX_TRIAL_STEPS:,} steps")

    @property
    def every(self) -> int:
        """Steps per time-lapse frame."""
        return -(-self.steps_per_reset // self.frames_per_episode)

    @property
    def shown(self) -> tuple[int, ...]:
        """The shown episodes, 1-based."""
        return tuple(range(self.learned_episodes + 1, self.learned_episodes + self.episodes + 1))


@dataclass(frozen=True)
class CounterStats:
    """One counter over trials: each trial's mean per episode over the shown episodes
    (``per_trial``), their mean and its 95 % percentile-bootstrap interval over trials."""

    name: str
    per_trial: np.ndarray
    mean: float
    low: float
    high: float
    resets: int  # episodes of each stored trial


def episode_counts(summary) -> tuple[np.ndarray, np.ndarray]:
    """((resets,) new s(t) found in each episode, (resets,) box travel in each episode, m per
    box: the mean of the boxes' path lengths) of a stored ``analysis.TrialSummary``."""
    if len(summary.box_travel) != summary.resets:
        raise ValueError(f"the stored trial {summary.name} seed {summary.seed} keeps no box travel "
                         f"(a summary of format /1): {STORE_HINT}")
    episode = np.asarray(summary.discoveries[:, 0], dtype=np.int64) // summary.steps_per_reset
    found = np.bincount(episode, minlength=summary.resets)[:summary.resets]
    return found.astype(float), np.asarray(summary.box_travel, float).mean(axis=1)


def stored_counters(summaries, episodes) -> tuple[CounterStats, CounterStats]:
    """(new s(t) per episode, box travel per box and episode, m) over the given 1-based
    ``episodes`` of each stored trial, with the mean over trials and its 95 % interval
    (percentile bootstrap over trials, B and seed of ``verdicts.TestSpec``)."""
    index = np.asarray(episodes, dtype=int) - 1
    if len(summaries) < 2 or index.min() < 0 or index.max() >= min(s.resets for s in summaries):
        raise ValueError(f"episodes must be within 1..{min(s.resets for s in summaries)} of at "
                         f"least 2 stored trials, got {list(episodes)} of {len(summaries)}")
    counts = [episode_counts(s) for s in summaries]
    spec, out = TestSpec(), []
    for k, name in enumerate(("new s(t) per episode", "box travel, m per box and episode")):
        values = np.array([c[k][index].mean() for c in counts])
        replicates = bootstrap_stat(values, n_boot=spec.n_boot, rng=np.random.default_rng(spec.seed))
        low, high = percentile_ci(replicates, 0.95)
        out.append(CounterStats(name, values, float(values.mean()), float(low), float(high),
                               min(s.resets for s in summaries)))
    return out[0], out[1]


def _stored_groups(request: LearningRequest, records) -> tuple[list, list]:
    """The stored trials of the request's algorithm and of Random (``reproduce.load_results``),
    checked to be the configurations recorded."""
    groups = load_results(request.store).main
    label = PRESET_LABELS.get(request.algorithm, request.algorithm)
    chosen, random = groups[label], groups[PRESET_LABELS["random"]]
    if chosen[0].steps_per_reset != request.steps_per_reset:
        raise ValueError(f"steps_per_reset must be the stored trials' {chosen[0].steps_per_reset:,} "
                         f"(in {request.store}) for the closing card, got {request.steps_per_reset:,}: "
                         f"give --store none for a GIF without stored means")
    for stored, record in ((chosen[0], records[0]), (random[0], records[1])):
        if stored.config.explorer != record.config.explorer or stored.config.world != record.config.world:
            raise ValueError(f"the stored trials of {stored.name} in {request.store} are not the "
                             f"configuration recorded: {STORE_HINT}")
    return chosen, random


def _fmt(stats: CounterStats, digits: int = 1) -> str:
    return f"{num(stats.mean, digits, sign=False)} {interval(stats.low, stats.high, digits, sign=False)}"


def learning_cards(request: LearningRequest, label: str, seed_values, stored=None):
    """(title card, closing card) of the time-lapse. ``seed_values``: {name: (new s(t) per
    episode, box travel per box and episode, m)} of the GIF's own episodes; ``stored``:
    (the algorithm's, Random's) ``stored_counters``, or None (no stored trials)."""
    shown = request.shown
    span = f"{shown[0]}-{shown[-1]}" if len(shown) > 1 else f"{shown[0]}"
    title = render.Card(
        f"What learning changes: {label} beside Random",
        f"Seed {request.seed}, episode{'s' if len(shown) > 1 else ''} {span}: "
        f"{len(shown)} whole {request.steps_per_reset * _DT:g} s episode"
        f"{'s' if len(shown) > 1 else ''} of each explorer,\n"
        f"each after the same number of earlier episodes ({request.learned_episodes} before "
        f"the first shown). Left: {label}; right: Random.\nRandom learns nothing. {label} keeps "
        f"the short moves (up to 1 s) that led to a new\nsensor value s(t) and plays them again.\n\n"
        f"Time-lapse: one frame per {request.every * _DT:g} s of simulated time.\n"
        f"Coloured lines: each box's path since the episode's start.\n"
        f"Counters: new s(t) found (a sensor value never seen before in the trial)\n"
        f"and box travel (m per box) in this episode.\n\n"
        f"One seed is one draw of chance: the closing card gives the mean over the\n"
        f"stored trials beside it.")
    rows = [("", label, "Random")]
    stats = [None, None] if stored is None else list(zip(*stored))
    n = 0 if stored is None else len(stored[0][0].per_trial)
    for k, what in enumerate(("new s(t) per episode", "box travel, m per box and episode")):
        rows.append((what, "", ""))
        rows.append((f"   seed {request.seed}, this GIF (one seed)",
                     *(num(seed_values[name][k], 1, sign=False) for name in (label, "Random"))))
        if stats[k] is not None:
            rows.append((f"   {n} stored trials, mean [95 % interval]", *map(_fmt, stats[k])))
    body = f"Episodes {span} of each: seed {request.seed} (one seed: its luck)"
    footer = "Seed values: this GIF's episodes, counted from its records."
    note = ""
    if stored is None:
        body += ". No stored trials were given, so no mean over trials."
    else:
        (a_found, a_travel), (r_found, r_travel) = stored
        body += f", and the mean over the {n} stored trials."
        verdicts = []
        for what, a, r in (("new s(t) per episode", a_found, r_found),
                           ("box travel per box and episode", a_travel, r_travel)):
            s = say(x=a.per_trial, y=r.per_trial, names=(label, "Random"), what=what)
            verdicts.append(f"{what}: {label} − Random = {num(s.effect, 1)} "
                            f"{interval(s.low, s.high, 1)}, {s.verdict}")
        note = ("The difference of the means over the stored trials, with its 95 % interval:\n"
                + "\n".join(verdicts))
        footer += (f"\nStored trials: {request.store}/data/trials ({label} and Random, {n} seeds "
                   f"x {a_found.resets} episodes,\npython -m sandbox reproduce --scale "
                   f"paper), episodes {span} of each. Intervals: percentile bootstrap over "
                   f"trials, B = 10,000.")
    closing = render.Card(f"Seed {request.seed} is one trial: the stored trials say more",
                          body, tuple(rows), note, footer)
    return title, closing


def learning_records(request: LearningRequest) -> tuple[list, list]:
    """(the algorithm's, Random's) records of the shown episodes, whole, each continuing
    exactly the trial ``run_trial`` runs (``experiment.record_episode``)."""
    out = []
    for algorithm in (request.algorithm, "random"):
        label = PRESET_LABELS.get(algorithm, algorithm)
        config = setting(DEFAULT_SETTING).config(algorithm, name=label)
        out.append([record_episode(config, request.seed, steps=request.steps_per_reset,
                                   learned_resets=episode - 1, steps_per_reset=request.steps_per_reset)
                    for episode in request.shown])
    return out[0], out[1]


def seed_values(records) -> tuple[float, float]:
    """(new s(t) per episode, box travel per box and episode, m) over whole recorded episodes:
    the last frame's counters (``render.episode_counters``), averaged over the episodes."""
    last = [render.episode_counters(r, [len(r.actions) - 1]) for r in records]
    return (float(np.mean([found[0] for found, _ in last])),
            float(np.mean([travel[0] for _, travel in last])))


def _learning_producer(request: LearningRequest) -> Producer:
    options = (f" --learning --algorithm {request.algorithm} --seed {request.seed}"
               f" --learned-episodes {request.learned_episodes} --episodes {request.episodes}"
               f" --steps-per-reset {request.steps_per_reset}")
    return Producer("gif", f"python -m sandbox gif{options}",
                    f"{request.learned_episodes + request.episodes} episodes x "
                    f"{request.steps_per_reset:,} steps",
                    float((request.learned_episodes + request.episodes) * request.steps_per_reset),
                    configuration(DEFAULT_SETTING, "gif", request))


def learning_gif(request: LearningRequest, path, replace: bool = False) -> Path:
    """The learning time-lapse (docs/gifs.md): the algorithm beside Random, seed and episodes
    of ``request``, whole episodes, title and closing cards (``learning_cards``; the closing
    numbers from the stored trials of ``request.store``). Noted in the folder's MANIFEST.json."""
    path = Path(path)
    producer = _learning_producer(request)
    may_write(path.parent, producer=producer, names=[path.name], replace=replace)
    remove_stale_tmp(path.parent)
    chosen, random = learning_records(request)
    label = PRESET_LABELS.get(request.algorithm, request.algorithm)
    stored = None
    if request.store is not None:
        groups = _stored_groups(request, (chosen[0], random[0]))
        stored = tuple(stored_counters(g, request.shown) for g in groups)
    values = {label: seed_values(chosen), "Random": seed_values(random)}
    title, closing = learning_cards(request, label, values, stored)
    panels = [render.Panel(f"Algorithm {label} (learns)", tuple(chosen), request.shown),
              render.Panel("Random (learns nothing)", tuple(random), request.shown)]
    written = render.save_timelapse_gif(panels, path, title=title, closing=closing,
                                        every=request.every, fps=request.fps, dpi=request.dpi)
    manifest_record(path.parent, producer, [written])
    for name, (found, travel) in values.items():
        print(f"{name}, seed {request.seed}, episodes {request.shown[0]}-{request.shown[-1]}: "
              f"{found:.2f} new s(t) per episode, {travel:.2f} m of box travel per box and episode")
    return written
