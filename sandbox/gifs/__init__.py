"""GIFs of learned behaviour, behind ``python -m sandbox gif``.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (Fig 5 as a moving picture).

A GIF request is a frozen ``GifRequest`` (validated on creation, every error names its
parameter). ``make_gif`` lets the explorer learn for ``learned_episodes`` full episodes
unrecorded, records the next episode for ``seconds`` (``experiment.record_episode``, which
continues exactly the trial ``run_trial`` would run) and draws it with ``render.save_gif``;
with ``base_actions`` it plays instead the fragments I_i that the explorer kept in U_I at the
end of that recording, one after another from the start pose, the most played first
(``fragments_gif``, the one front door for GIFs of fragments: played with
``episodes.play_from_rest``, drawn by ``render.fragment_gif``).
With ``side_by_side`` it records A (or A') and Random, the same seed, episode and window,
and draws them in one GIF (``render.save_pair_gif``). ``start`` places the window in the
episode: a time, or "discovery" (5 s before the episode's first discovery). ``make_gifs``
writes three GIFs of ``figures/``; ``learning_gif`` the learning time-lapse (whole episodes of
A beside Random, with the stored trials' means on its closing card)::

    python -m sandbox gif --all --seed 0 --title-card --out figures   # gif_A_learned, gif_A_base_actions, gif_random
    python -m sandbox gif --side-by-side --seed 0 --learned-episodes 0 --start discovery \
        --seconds 60 --every 8 --title-card --out figures/gif_A_vs_random.gif
    python -m sandbox gif --learning --seed 0 --out figures/gif_learning_A_vs_random.gif

Sizes: a frame shows ``every`` steps of 0.02 s; a recording of ``seconds`` has
ceil(seconds / 0.02 / every) frames (and a title card). The defaults (every 5, 100 dpi, 20
fps) give a 30 s recording in 300 frames of 660 x 560 px, played in 15 s.
"""

from __future__ import annotations

import dataclasses
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import render
from ..effects import effect_of, empty_field, name_effect
from ..params import preset
from ..episodes import play_from_rest
from ..experiment import DEFAULT_SETTING, PRESET_LABELS, record_episode, setting
from ..files import remove_stale_tmp
from ..limits import (MAX_GIF_FRAGMENTS, MAX_GIF_PIXELS, MAX_GIF_SECONDS, MAX_RESETS, MAX_SEED,
                     MAX_STEPS_PER_RESET, MAX_TRIAL_STEPS, check_int, check_real)
from ..manifest import Producer, configuration, may_write
from ..manifest import record as manifest_record
from ..world import WorldParams
from .learning import (LEARNING_GIF, CounterStats, LearningRequest, episode_counts, learning_cards,
                       learning_gif, learning_records, seed_values, stored_counters)
from .learning import _fmt  # noqa: F401 (the README test quotes the card's format)

__all__ = ["GifRequest", "EmptyBaseActions", "check_out", "make_gif",
           "base_action_captions", "weight_text", "fragments_gif", "make_gifs", "share_from_u_i",
           "FIGURE_GIFS", "LEARNING_GIF", "LearningRequest", "CounterStats", "episode_counts",
           "stored_counters", "learning_cards", "learning_records", "seed_values", "learning_gif",
           "title_card"]

FIGURE_GIFS = ("gif_A_learned.gif", "gif_A_base_actions.gif", "gif_random.gif")
DISCOVERY_LEAD_S = 5.0  # s: start = "discovery" opens the window this long before the discovery
_DT = setting(DEFAULT_SETTING).world().dt  # s, one step of the world the GIFs record


class EmptyBaseActions(RuntimeError):
    """U_I held no fragment to play (every extracted fragment was discarded, or none found)."""


@dataclass(frozen=True)
class GifRequest:
    """One GIF of an explorer's behaviour.

    algorithm: "A", "A'" or "random" (``algorithm.preset``, Table 1 parameters).
    seed: the trial's seed.
    seconds: s of the recorded episode (steps = round(seconds / dt)).
    learned_episodes: full episodes of learning, unrecorded, before the recorded one.
    steps_per_reset: steps of dt = 0.02 s in each learning episode (paper: 50,000 = 1000 s).
    every: steps per frame; fps: frames per second of the GIF; dpi: resolution (100: 660 x 560
        px; at dpi >= 100 every digit is at least 9 px high, ``render.text``).
    base_actions: play the fragments kept in U_I instead of the episode.
    max_fragments: at most this many fragments (the most played) in a base-actions GIF.
    side_by_side: A (or A') beside Random, the same seed, episode and window, in one GIF.
    start: where the window begins in the recorded episode, s, or "discovery": 5 s
        (DISCOVERY_LEAD_S) before the episode's first discovery (side by side: the earlier
        of the two explorers'; 0 if there is none).
    title_card: open the GIF with a card saying what it shows (``title_card``), 5 s; the
        committed GIFs have one (a base-actions GIF has a card per action anyway).
    """

    algorithm: str = "A"
    seed: int = 0
    seconds: float = 30.0
    learned_episodes: int = 20
    steps_per_reset: int = 50_000
    every: int = 5
    fps: int = 20
    dpi: float = 100.0
    base_actions: bool = False
    max_fragments: int = 8
    side_by_side: bool = False
    start: "float | str" = 0.0
    title_card: bool = False

    def __post_init__(self) -> None:
        preset(self.algorithm)  # ValueError: "algorithm must be one of ..."
        check_int("seed", self.seed, 0, MAX_SEED)
        check_real("seconds", self.seconds, _DT, MAX_GIF_SECONDS)
        check_int("learned_episodes", self.learned_episodes, 0, MAX_RESETS)
        check_int("steps_per_reset", self.steps_per_reset, 1, MAX_STEPS_PER_RESET)
        check_int("every", self.every, 1, 1000)
        check_int("fps", self.fps, 1, 100)
        check_real("dpi", self.dpi, 10, 300)
        check_int("max_fragments", self.max_fragments, 1, MAX_GIF_FRAGMENTS)
        if self.learned_episodes * self.steps_per_reset > MAX_TRIAL_STEPS:
            raise ValueError(f"learned_episodes x steps_per_reset must be <= {MAX_TRIAL_STEPS:,} steps, "
                             f"got {self.learned_episodes:,} x {self.steps_per_reset:,}")
        self._check_start()
        frames = -(-self.steps // self.every)  # a base-actions GIF has fewer (its fragments are short)
        size = render.PAIR_FRAME_SIZE_IN if self.side_by_side else render.FRAME_SIZE_IN
        width, height = (round(side * self.dpi) for side in size)
        if frames * width * height > MAX_GIF_PIXELS:
            raise ValueError(f"frames x pixels must be <= {MAX_GIF_PIXELS:,} (each frame is kept in "
                             f"memory), got {frames:,} frames (--seconds / 0.02 s / --every) x "
                             f"{width} x {height} px (--dpi {self.dpi:g}): raise --every or lower "
                             f"--seconds or --dpi")
        if self.base_actions and not preset(self.algorithm).extract:
            raise ValueError(f"base_actions needs an algorithm that extracts fragments (A or A'), "
                             f"got {self.algorithm!r}")
        if self.side_by_side and (self.base_actions or not preset(self.algorithm).extract):
            raise ValueError(f"side_by_side puts A or A' beside Random (not with base_actions), "
                             f"got algorithm {self.algorithm!r}, base_actions={self.base_actions}")

    def _check_start(self) -> None:
        if isinstance(self.start, str) and self.start != "discovery":
            raise ValueError(f"start must be a time in s or 'discovery', got {self.start!r}")
        if isinstance(self.start, (int, float)) and self.start == 0:
            return  # the window starts with the episode (and may be longer than one)
        episode_s = self.steps_per_reset * _DT
        if self.seconds > episode_s:
            raise ValueError(f"seconds must be <= one episode ({episode_s:g} s = --steps-per-reset "
                             f"x 0.02 s) when the window has a start, got {self.seconds:g}")
        if not isinstance(self.start, str):
            check_real("start", self.start, 0.0, episode_s - self.seconds)

    @property
    def steps(self) -> int:
        """Steps of the recorded episode."""
        return int(round(self.seconds / _DT))

    @property
    def recorded_steps(self) -> int:
        """Steps of the episode to record: up to the window's end (the whole episode when the
        window starts at a discovery)."""
        if self.start == "discovery":
            return max(self.steps_per_reset, self.steps)
        return int(round(self.start / _DT)) + self.steps

    @property
    def label(self) -> str:
        return PRESET_LABELS.get(self.algorithm, self.algorithm)


def check_out(out, folder: bool = False, request: "GifRequest | None" = None,
              replace: bool = False) -> Path:
    """The output path; ValueError naming --out if it cannot be written, or (given the
    ``request``) if it would replace a GIF made with more learning, or one in the folder's
    MANIFEST made by another command (other options, or another kind such as downstream)
    unless ``replace`` (for a gif command). Creates nothing.

    folder: ``out`` is a folder (``make_gifs``), else a GIF file.
    """
    out = Path(out)
    if not folder and out.is_dir():
        raise ValueError(f"--out must be a GIF file, got the folder {str(out)!r}")
    if not folder and out.suffix.lower() != ".gif":
        raise ValueError(f"--out must be a file ending in .gif, got {str(out)!r}")
    if request is not None:  # without one, the command that writes asks may_write before it runs
        may_write(out if folder else out.parent, producer=_producer(request, folder),
                  names=FIGURE_GIFS if folder else [out.name], replace=replace)
    return out


def _producer(request: GifRequest, every_gif: bool = False) -> Producer:
    """Sized by the learning before the recorded episode (episodes x steps per episode)."""
    options = (" --all" if every_gif else f" --algorithm {request.algorithm}") + \
        f" --seed {request.seed} --learned-episodes {request.learned_episodes}" \
        f" --steps-per-reset {request.steps_per_reset} --seconds {request.seconds:g}" \
        f" --every {request.every} --fps {request.fps} --dpi {request.dpi:g}"
    if request.base_actions and not every_gif:
        options += f" --base-actions --max-fragments {request.max_fragments}"
    if request.side_by_side:
        options += " --side-by-side"
    if request.title_card:
        options += " --title-card"
    if request.start != 0:
        options += f" --start {request.start:g}" if not isinstance(request.start, str) else \
            f" --start {request.start}"
    return Producer("gif", f"python -m sandbox gif{options}",
                    f"{request.learned_episodes} episodes x {request.steps_per_reset:,} steps of learning",
                    float(request.learned_episodes * request.steps_per_reset),
                    configuration(DEFAULT_SETTING, "gif", request))


def fragments_gif(fragments, path, *, params: "WorldParams | None" = None, labels=None, cards=None,
                  max_fragments: int | None = None, every: int = 1, fps: int = 20, dpi: float = 80,
                  pause: int = 10) -> Path:
    """The one front door for a GIF of base actions: play each fragment from the reset pose,
    one after another (``episodes.play_from_rest``), and draw them (``render.fragment_gif``:
    its frames, ``every``, ``pause``, ``fps``, ``dpi``); return the GIF's path.

    ``fragments`` is either
      - actuator arrays (l, 2), a_1, a_2 in [-1, 1]: played in ``params`` (default
        ``WorldParams()``), captioned by ``labels`` and ``cards`` (default "fragment k/n"); or
      - the fragments I_i kept in U_I (dicts with "id", "actions", "u", "v", "plays", as in
        ``EpisodeRecord.fragments``): the most played first, played in
        ``effects.empty_field(params)`` (the boxes at the field's edge, where the base action
        set is measured), each captioned with its effect measured on that very replay
        (``base_action_captions``).
    At most ``max_fragments`` (default all) are played; EmptyBaseActions if there is none.
    """
    if max_fragments is not None:
        check_int("max_fragments", max_fragments, 1, MAX_GIF_FRAGMENTS)
    fragments = list(fragments)
    if not fragments:
        raise EmptyBaseActions("U_I is empty: no base action to play "
                               "(more learned episodes, or algorithm A', may help)")
    world = WorldParams() if params is None else params
    kept = isinstance(fragments[0], dict)
    if kept:  # U_I: the most played first, replayed where base actions are measured
        fragments = sorted(fragments, key=lambda f: (-int(f["u"]), int(f["id"])))
        world = empty_field(world)
    chosen = fragments[:max_fragments]
    actions = [np.asarray(f["actions"] if kept else f, dtype=float).reshape(-1, 2) for f in chosen]
    played = play_from_rest(actions, world)
    if kept:
        labels, cards = base_action_captions(chosen, played, world)
    return render.fragment_gif(played, actions, path, params=world, fps=fps, dpi=dpi,
                               labels=labels, cards=cards, every=every, pause=pause)


def weight_text(fragment: dict) -> str:
    """Eq 18's w_i = v_i / u_i of a kept fragment with its two counts (steps of I_i played,
    u_i, and of those credited to a discovery, v_i), to two significant digits."""
    u, v = int(fragment["u"]), int(fragment["v"])
    if not u:
        return "w_i = v_i / u_i: not played yet"
    return f"w_i = v_i / u_i = {v:,} / {u:,} = {v / u:.2g}"


def base_action_captions(chosen, played, world: WorldParams) -> tuple[list[str], list[str]]:
    """(captions, title cards) of fragments replayed from rest (``played``: one
    ``episodes.FromRest`` each, in ``world``): each names the effect measured from the
    replay's start pose to its end pose (``actions.effects.effect_of``, ``name_effect``:
    "forward 1.2 m", "turn left 88°"), its id and plays; the card adds w_i (eq 18)."""
    n, labels, cards = len(chosen), [], []
    for k, (f, replay) in enumerate(zip(chosen, played), 1):
        name = name_effect(effect_of(replay, world))
        labels.append(f"base action {k}/{n}: {name} (I_{f['id']}, played {int(f['plays']):,}x)")
        cards.append(f"base action {k} of {n}\n{name}\nI_{f['id']}, played {int(f['plays']):,} times"
                     f"\n{weight_text(f)}")
    return labels, cards


def _record(request: GifRequest):
    config = setting(DEFAULT_SETTING).config(request.algorithm, name=request.label)
    return record_episode(config, request.seed, steps=request.recorded_steps,
                          learned_resets=request.learned_episodes,
                          steps_per_reset=request.steps_per_reset)


def window(request: GifRequest, records) -> tuple[int, int]:
    """(start, stop) record steps of the GIF's window (``GifRequest.start``), the same for
    every record: with "discovery", DISCOVERY_LEAD_S before the earliest first discovery of
    the records (a line on stderr and step 0 if none has one), moved back if the window
    would pass the recording's end."""
    n = min(len(r.actions) for r in records)
    if request.start == "discovery":
        firsts = [int(r.discoveries[0]) for r in records if len(r.discoveries)]
        if not firsts:
            print(f"no discovery in the recorded episode (seed {request.seed}, episode "
                  f"{request.learned_episodes + 1}): the window starts at 0 s", file=sys.stderr)
        begin = max(0, min(firsts) - int(round(DISCOVERY_LEAD_S / _DT))) if firsts else 0
    else:
        begin = int(round(request.start / _DT))
    begin = max(0, min(begin, n - request.steps))
    return begin, min(n, begin + request.steps)


def share_from_u_i(record, start: int = 0, stop: int | None = None) -> float:
    """Share of a recorded episode's steps start .. stop - 1 played from extracted fragments
    I_i (eq 17's I_k), the rest from f_rnd: how much of what the GIF shows is learned."""
    source = record.source[start:stop]
    return float(np.mean(source >= 0)) if len(source) else 0.0


def _report(request: GifRequest, record, begin: int, stop: int) -> None:
    """The share of the window played from U_I (stdout) and, when it is 0, the warning that
    U_I gave nothing to the recorded window (stderr, one line)."""
    if not preset(request.algorithm).extract:
        return
    share, where = share_from_u_i(record, begin, stop), (
        f"seed {request.seed}, episode {request.learned_episodes + 1}, {begin * _DT:g}-{stop * _DT:g} s")
    print(f"{request.label}, {where}: {share:.2f} of the {stop - begin:,} recorded steps played "
          f"from U_I fragments, the rest from f_rnd")
    if share == 0:
        print(f"warning: {request.label}'s U_I is empty in the recorded window ({where}): every "
              f"step is f_rnd, as Random plays; learn longer (--learned-episodes) or use "
              f"--start discovery", file=sys.stderr)


def _found(record, begin: int, stop: int) -> int:
    """New s(t) found in record steps begin .. stop - 1."""
    return int(np.count_nonzero((record.discoveries >= begin) & (record.discoveries < stop)))


def _where(request: GifRequest, begin: int, stop: int) -> str:
    return (f"Seed {request.seed}, {begin * _DT:g}-{stop * _DT:g} s of episode "
            f"{request.learned_episodes + 1} (after {request.learned_episodes} episodes of "
            f"{request.steps_per_reset * _DT:g} s)")


LOOK_FURTHER = (f"One seed and {{seconds}} show chance as much as learning. What learning changes "
                f"is in {LEARNING_GIF}: whole episodes, and the mean over the stored trials.")


def title_card(request: GifRequest, record, begin: int, stop: int) -> "render.Card":
    """The title card of a one-episode GIF: what is shown, its counters, and where to look
    for what learning changes."""
    seconds = f"{(stop - begin) * _DT:g} s"
    if preset(request.algorithm).extract:
        played = (f"{share_from_u_i(record, begin, stop):.2f} of its steps are played from the "
                  f"fragments in U_I (coloured badge), the rest from f_rnd (grey).")
    else:
        played = "Random learns nothing: every step is a random piece f_rnd (grey badge)."
    return render.Card(f"{request.label}, {seconds} of one episode",
                       f"{_where(request, begin, stop)}.\n{played}\n"
                       f"New s(t) found in these {seconds}: {_found(record, begin, stop)}.\n"
                       f"Bars: the wheel commands a_1, a_2 (fractions of the top speed).\n\n"
                       + LOOK_FURTHER.format(seconds=seconds))


def _draw(request: GifRequest, record, path) -> Path:
    begin, stop = window(request, [record])
    if request.base_actions:
        return fragments_gif(record.fragments, path, params=record.config.world,
                             every=request.every, fps=request.fps, dpi=request.dpi,
                             max_fragments=request.max_fragments)
    _report(request, record, begin, stop)
    return render.save_gif(record, path, every=request.every, fps=request.fps, dpi=request.dpi,
                           start=begin, stop=stop,
                           title=title_card(request, record, begin, stop) if request.title_card else None)


def _draw_pair(request: GifRequest, path) -> Path:
    """A (or A') beside Random: the same seed, episode and window (``window``)."""
    random = dataclasses.replace(request, algorithm="random", side_by_side=False)
    records = [_record(request), _record(random)]
    begin, stop = window(request, records)
    _report(request, records[0], begin, stop)
    where = f"seed {request.seed}, episode {request.learned_episodes + 1}"
    seconds = f"{(stop - begin) * _DT:g} s"
    opening = (f" It opens {DISCOVERY_LEAD_S:g} s before the first discovery of either."
               if request.start == "discovery" else "")
    same = (" With the same seed both play the same random pieces until A extracts its first "
            "fragment." if request.learned_episodes == 0 else "")
    found = ", ".join(f"{r.config.name} {_found(r, begin, stop)}" for r in records)
    card = render.Card(f"{request.label} beside Random, the same {seconds}",
                       f"{_where(request, begin, stop)}.{opening}{same}\n"
                       f"Each panel's title counts the new s(t) found since the first frame and, "
                       f"for {request.label}, the share of steps played from U_I.\n"
                       f"New s(t) found in these {seconds}: {found}.\n\n"
                       + LOOK_FURTHER.format(seconds=seconds))
    return render.save_pair_gif(records, [f"{request.label}, {where}", f"{random.label}, {where}"],
                                path, start=begin, stop=stop, every=request.every,
                                fps=request.fps, dpi=request.dpi,
                                card=card if request.title_card else None)


def make_gif(request: GifRequest, path, replace: bool = False) -> Path:
    """Learn, record and draw one GIF (see the module docstring); return its path. Noted in
    the folder's MANIFEST.json; refused (ValueError) over a GIF made with more learning, or
    with other options unless ``replace``."""
    path = Path(path)
    may_write(path.parent, producer=_producer(request), names=[path.name], replace=replace)
    remove_stale_tmp(path.parent)
    written = (_draw_pair(request, path) if request.side_by_side
               else _draw(request, _record(request), path))
    manifest_record(path.parent, _producer(request), [written])
    return written


def make_gifs(out="figures", request: GifRequest | None = None, replace: bool = False) -> list[Path]:
    """The three GIFs of ``figures/`` (``FIGURE_GIFS``) into ``out``, all from ``request``
    (default: ``GifRequest()``): Algorithm A's recorded episode after learning, the base
    actions it kept in U_I at the end of it (every // 2 steps per frame: they are short), and
    Algorithm Random, which learns nothing, with the same seed and length."""
    base = request if request is not None else GifRequest()
    out = Path(out)
    may_write(out, producer=_producer(base, True), names=FIGURE_GIFS, replace=replace)
    remove_stale_tmp(out)
    a = dataclasses.replace(base, algorithm="A", base_actions=False)
    random, record = dataclasses.replace(a, algorithm="random"), _record(a)
    paths = [_draw(a, record, out / FIGURE_GIFS[0]),
             _draw(dataclasses.replace(a, base_actions=True, every=max(1, base.every // 2)), record,
                   out / FIGURE_GIFS[1]),
             _draw(random, _record(random), out / FIGURE_GIFS[2])]
    manifest_record(out, _producer(base, True), paths)
    return paths
