"""GIFs of learned behaviour, behind ``python -m sandbox gif``.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (Fig 5 as a moving picture).

A GIF request is a frozen ``GifRequest`` (validated on creation, every error names its
parameter). ``make_gif`` lets the explorer learn for ``learned_episodes`` full episodes
unrecorded, records the next episode for ``seconds`` (``experiment.record_episode``, which
continues exactly the trial ``run_trial`` would run) and draws it with ``render.save_gif``;
with ``base_actions`` it plays instead the fragments I_i that the explorer kept in U_I at the
end of that recording, one after another from the start pose (``fragments_gif``: played with
``episodes.from_rest``, drawn by ``render.fragment_gif``), the most played first.
``make_gifs`` writes the three GIFs of ``figures/``::

    python -m sandbox gif --all --seed 2 --out figures   # gif_A_learned, gif_A_base_actions, gif_random

Sizes: a frame shows ``every`` steps of 0.02 s; a recording of ``seconds`` has
ceil(seconds / 0.02 / every) frames. The defaults (every 5, 70 dpi, 20 fps) give a
30 s recording in 300 frames of 462 x 392 px, played in 15 s.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from . import render
from .params import preset
from .episodes import play_from_rest
from .experiment import DEFAULT_SETTING, PRESET_LABELS, record_episode, setting
from .files import check_writable_folder, remove_stale_tmp
from .limits import (MAX_GIF_FRAGMENTS, MAX_GIF_PIXELS, MAX_GIF_SECONDS, MAX_RESETS, MAX_SEED,
                     MAX_STEPS_PER_RESET, MAX_TRIAL_STEPS, check_int, check_real)
from .manifest import Producer, guard, guard_maker
from .manifest import record as manifest_record
from .world import WorldParams

__all__ = ["GifRequest", "EmptyBaseActions", "check_out", "make_gif", "base_actions_gif",
           "fragments_gif", "make_gifs", "share_from_u_i", "FIGURE_GIFS"]

FIGURE_GIFS = ("gif_A_learned.gif", "gif_A_base_actions.gif", "gif_random.gif")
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
    every: steps per frame; fps: frames per second of the GIF; dpi: resolution (70: 462 x 392 px).
    base_actions: play the fragments kept in U_I instead of the episode.
    max_fragments: at most this many fragments (the most played) in a base-actions GIF.
    """

    algorithm: str = "A"
    seed: int = 0
    seconds: float = 30.0
    learned_episodes: int = 20
    steps_per_reset: int = 50_000
    every: int = 5
    fps: int = 20
    dpi: float = 70.0
    base_actions: bool = False
    max_fragments: int = 8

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
        frames = -(-self.steps // self.every)  # a base-actions GIF has fewer (its fragments are short)
        width, height = (round(side * self.dpi) for side in render.FRAME_SIZE_IN)
        if frames * width * height > MAX_GIF_PIXELS:
            raise ValueError(f"frames x pixels must be <= {MAX_GIF_PIXELS:,} (each frame is kept in "
                             f"memory), got {frames:,} frames (--seconds / 0.02 s / --every) x "
                             f"{width} x {height} px (--dpi {self.dpi:g}): raise --every or lower "
                             f"--seconds or --dpi")
        if self.base_actions and not preset(self.algorithm).extract:
            raise ValueError(f"base_actions needs an algorithm that extracts fragments (A or A'), "
                             f"got {self.algorithm!r}")

    @property
    def steps(self) -> int:
        """Steps of the recorded episode."""
        return int(round(self.seconds / _DT))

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
    target = check_writable_folder(out if folder else out.parent)
    if request is not None:
        producer = _producer(request, folder)
        names = FIGURE_GIFS if folder else [out.name]
        guard(target, producer, names)
        for name in names:
            guard_maker(target / name, producer, replace=replace)
    return out


def _producer(request: GifRequest, every_gif: bool = False) -> Producer:
    """Sized by the learning before the recorded episode (episodes x steps per episode)."""
    options = (" --all" if every_gif else f" --algorithm {request.algorithm}") + \
        f" --seed {request.seed} --learned-episodes {request.learned_episodes}" \
        f" --steps-per-reset {request.steps_per_reset} --seconds {request.seconds:g}" \
        f" --every {request.every} --fps {request.fps} --dpi {request.dpi:g}"
    if request.base_actions and not every_gif:
        options += f" --base-actions --max-fragments {request.max_fragments}"
    return Producer("gif", f"python -m sandbox gif{options}",
                    f"{request.learned_episodes} episodes x {request.steps_per_reset:,} steps of learning",
                    float(request.learned_episodes * request.steps_per_reset))


def fragments_gif(fragments, path, *, params: WorldParams = WorldParams(), fps: int = 20,
                  dpi: float = 80, labels=None, every: int = 1, pause: int = 10) -> Path:
    """Play each actuator array (l, 2) from the reset pose (``play_from_rest``) and draw the
    GIF (``render.fragment_gif``: its frames, labels, ``every`` and ``pause``)."""
    fragments = [np.asarray(a, dtype=float).reshape(-1, 2) for a in fragments]
    return render.fragment_gif(play_from_rest(fragments, params), fragments, path, params=params,
                               fps=fps, dpi=dpi, labels=labels, every=every, pause=pause)


def base_actions_gif(fragments, path, *, params=None, every: int = 1, fps: int = 20,
                     dpi: float = 70.0, max_fragments: int = 8) -> Path:
    """Play the extracted fragments I_i (dicts with "id", "actions", "u", "v", "plays", as in
    ``EpisodeRecord.fragments``) one after another from the start pose; the most played
    first, at most ``max_fragments``. Each is labelled with its id, plays and w_i = v_i / u_i
    (eq 18). Raises EmptyBaseActions if there is none."""
    if not fragments:
        raise EmptyBaseActions("U_I is empty: no base action to play "
                               "(more learned episodes, or algorithm A', may help)")
    chosen = sorted(fragments, key=lambda f: (-int(f["u"]), int(f["id"])))[:max_fragments]
    labels = []
    for k, f in enumerate(chosen):
        u, v = int(f["u"]), int(f["v"])
        w = f"{v / u:.2f}" if u else "n/a"
        labels.append(f"base action {k + 1}/{len(chosen)}: I_{f['id']}, played {f['plays']}x, "
                      f"w_i = {w}")
    kwargs = {} if params is None else {"params": params}
    return fragments_gif([f["actions"] for f in chosen], path, fps=fps, dpi=dpi,
                         labels=labels, every=every, **kwargs)


def _record(request: GifRequest):
    config = setting(DEFAULT_SETTING).config(request.algorithm, name=request.label)
    return record_episode(config, request.seed, steps=request.steps,
                          learned_resets=request.learned_episodes,
                          steps_per_reset=request.steps_per_reset)


def share_from_u_i(record) -> float:
    """Share of a recorded episode's steps played from extracted fragments I_i (eq 17's I_k),
    the rest from f_rnd: how much of what the GIF shows is learned behaviour."""
    return float(np.mean(record.source >= 0)) if len(record.source) else 0.0


def _draw(request: GifRequest, record, path) -> Path:
    if not request.base_actions and preset(request.algorithm).extract:
        print(f"{request.label}, seed {request.seed}, after {request.learned_episodes} learned episodes: "
              f"{share_from_u_i(record):.2f} of the {len(record.source):,} recorded steps played "
              f"from U_I fragments, the rest from f_rnd")
    if request.base_actions:
        return base_actions_gif(record.fragments, path, params=record.config.world,
                                every=request.every, fps=request.fps, dpi=request.dpi,
                                max_fragments=request.max_fragments)
    return render.save_gif(record, path, every=request.every, fps=request.fps, dpi=request.dpi)


def make_gif(request: GifRequest, path) -> Path:
    """Learn, record and draw one GIF (see the module docstring); return its path. Noted in
    the folder's MANIFEST.json; refused (ValueError) over a GIF made with more learning."""
    path = Path(path)
    guard(path.parent, _producer(request), [path.name])
    remove_stale_tmp(path.parent)
    written = _draw(request, _record(request), path)
    manifest_record(path.parent, _producer(request), [written])
    return written


def make_gifs(out="figures", request: GifRequest | None = None) -> list[Path]:
    """The three GIFs of ``figures/`` (``FIGURE_GIFS``) into ``out``, all from ``request``
    (default: ``GifRequest()``): Algorithm A's recorded episode after learning, the base
    actions it kept in U_I at the end of it (every // 2 steps per frame: they are short), and
    Algorithm Random, which learns nothing, with the same seed and length."""
    base = request if request is not None else GifRequest()
    out = Path(out)
    guard(out, _producer(base, True), FIGURE_GIFS)
    remove_stale_tmp(out)
    a = replace(base, algorithm="A", base_actions=False)
    random, record = replace(a, algorithm="random"), _record(a)
    paths = [_draw(a, record, out / FIGURE_GIFS[0]),
             _draw(replace(a, base_actions=True, every=max(1, base.every // 2)), record,
                   out / FIGURE_GIFS[1]),
             _draw(random, _record(random), out / FIGURE_GIFS[2])]
    manifest_record(out, _producer(base, True), paths)
    return paths
