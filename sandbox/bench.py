"""``python -m sandbox bench``: what one physics step costs, bare and inside the full loop.

Measured in one run on the same world, so the figures can be read as ratios:
    bare_step_us       pymunk's ``space.step(dt)`` alone, on a world replaying A's pieces
    raw_step_us        Chipmunk's cpSpaceStep through cffi, the same way (what the loop calls)
    loop_us            the full trial loop per step: Algorithm A (r_r = 0.3), world, recording
    ratio              loop_us / bare_step_us
    (all four on the frozen setting's world, DEFAULT_SETTING; "original_..." the same on the
    first world, 10 solver iterations, for comparison)
    speedup_2_workers  throughput of 2 worker processes over 1, two equal trials
    slider_response_s  one move of a widgets.ExperimentPanel slider at its default settings:
                       rerun of its small trial + redraw of the PNG (the live fallback)
    slider_grid_s      one move of the r_r slider of the grid panel (widgets.GridPanel on
                       figures/data/slider_grid): read the cell, move the artists, the PNG;
                       the MEDIAN of moves through every r_r (what a student waits for)
    grid_l_u_move_s    the same for the l_u slider (median of moves through every l_u)
    grid_first_draw_s  the first draw of a new grid panel, on its own clock (median of 3)
    grid_open_s        building a new grid panel and its first draw, the wall time from the
                       constructor's call to the first PNG (median of the same 3)
    grid_worst_move_s  the slowest single move of a walk over every cell and t' (max)
    gif_500_frames_s   render.save_gif of a recorded episode, 500 frames (every 5 steps, 80 dpi)
Targets on a 2-core machine: ratio <= 1.5, loop_us <= 6, speedup_2_workers >= 1.8,
slider_response_s about 2, slider_grid_s and the grid_ figures of moves and first draw <= 0.3.
"""

from __future__ import annotations

import functools
import json
import os
import tempfile
import time

import numpy as np

from pymunk._chipmunk_cffi import lib as _cp

from .algorithm import Explorer
from .episodes import play
from .experiment import DEFAULT_SETTING, Config, record_episode, run_trial, run_trials, setting
from .workers import local_pool
from .world import World, WorldParams


def _pieces_of_a(steps: int, config: Config) -> list[np.ndarray]:
    """The pieces Algorithm A (r_r = 0.3) plays in its first ``steps`` steps, seed 0."""
    world = World(config.world)
    explorer = Explorer(config.explorer, 3, 9, np.random.default_rng(0), max_episode_steps=steps)
    explorer.start_episode(world.reset())
    pieces = []
    play(explorer, world, steps, lambda piece, actions, *_: pieces.append(actions))
    return pieces


def _bare_step_us(pieces: list[np.ndarray], params: WorldParams) -> tuple[float, float]:
    """pymunk's ``space.step`` and the raw cpSpaceStep, on a world driven as in the loop.

    The robot replays Algorithm A's pieces: the first step of each piece goes through
    ``world.run`` (untimed; it aims the wheel tracks), the rest of the piece is timed bare
    steps holding those wheel velocities. So the world visits states like the loop's
    (pushes, contacts), without any Python between the timed steps.
    """
    figures = []
    for step_call in ("space.step", "cpSpaceStep"):
        world = World(params)
        space, raw_space, dt = world.space, world.space._space, world.params.dt
        step = space.step if step_call == "space.step" else functools.partial(_cp.cpSpaceStep, raw_space)
        timed, elapsed = 0, 0.0
        for piece in pieces:
            world.run(piece[:1])
            n = len(piece) - 1
            started = time.perf_counter()
            for _ in range(n):
                step(dt)
            elapsed += time.perf_counter() - started
            timed += n
        figures.append(elapsed / timed * 1e6)
    return figures[0], figures[1]


def _loop_us(steps: int, config: Config) -> float:
    result = run_trial(config, seed=0, resets=1, steps_per_reset=steps)
    return result.wall_time_s / steps * 1e6


def _speedup_2_workers(steps: int, repeats: int) -> float:
    """Throughput of 2 worker processes over 1: equal trials, best of ``repeats`` each.

    Both sides run in worker processes, so process start-up is on both sides.
    """
    kwargs = dict(resets=1, steps_per_reset=steps)
    one, two = [], []
    for _ in range(repeats):
        with local_pool(1) as pool:
            started = time.perf_counter()
            run_trials(["A"], [0], executor=pool, **kwargs)
            one.append(time.perf_counter() - started)
        with local_pool(2) as pool:
            started = time.perf_counter()
            run_trials(["A"], [0, 0], executor=pool, **kwargs)
            two.append(time.perf_counter() - started)
    return 2 * min(one) / min(two)


def _slider_response_s(repeats: int) -> float:
    """Best of ``repeats`` moves of the r_r slider of a default ExperimentPanel."""
    from .widgets import ExperimentPanel  # ipywidgets is imported only when measured
    panel = ExperimentPanel()
    slider, times = panel.controls["r_r"], []
    for k in range(repeats):
        started = time.perf_counter()
        slider.value = 0.35 if k % 2 == 0 else 0.3
        times.append(time.perf_counter() - started)
    return min(times)


def _moves(slider, repeats: int) -> list[float]:
    """The wall time of each of ``repeats`` passes of moves through every value of a slider."""
    values, times = [v for _, v in slider.options], []
    start = values.index(slider.value)
    for k in range(repeats * len(values)):
        started = time.perf_counter()
        slider.value = values[(start + k + 1) % len(values)]
        times.append(time.perf_counter() - started)
    return times


def _grid_figures(repeats: int) -> dict:
    """The grid panel on the committed grid (every figure None if it is absent): the median
    r_r and l_u moves, the first draw (the panel's own clock, ``last_response_s``, median of
    3 new panels) and the slowest move of a walk over every cell (r_r then l_u) and t'."""
    from .widgets.grid import GridPanel  # ipywidgets is imported only when measured
    from .slider_grid import SliderGrid
    from .notebook import find_repo_root
    names = ("slider_grid_s", "grid_l_u_move_s", "grid_first_draw_s", "grid_worst_move_s", "grid_open_s")
    try:
        grid = SliderGrid.load(find_repo_root() / "figures" / "data")
    except FileNotFoundError:
        return dict.fromkeys(names)
    first, opened = [], []
    for _ in range(3):
        started = time.perf_counter()
        panel = GridPanel(grid)
        opened.append(time.perf_counter() - started)
        first.append(panel.last_response_s)
    r_r, l_u = _moves(panel.controls["r_r"], repeats), _moves(panel.controls["l_u"], repeats)
    c, walk = panel.controls, []
    for t_prime in [v for _, v in c["t_prime"].options]:
        for value in [v for _, v in c["r_r"].options]:
            for l in [v for _, v in c["l_u"].options]:
                for name, new in (("t_prime", t_prime), ("r_r", value), ("l_u", l)):
                    if c[name].value != new:
                        started = time.perf_counter()
                        c[name].value = new
                        walk.append(time.perf_counter() - started)
    return dict(zip(names, (float(np.median(r_r)), float(np.median(l_u)), float(np.median(first)),
                            max(walk), float(np.median(opened)))))


def _gif_500_frames_s() -> float:
    """render.save_gif of 500 frames: a 2500-step episode of A, every 5 steps."""
    from .render import save_gif
    record = record_episode("A", seed=0, steps=2500)
    with tempfile.TemporaryDirectory() as folder:
        started = time.perf_counter()
        save_gif(record, os.path.join(folder, "bench.gif"), every=5)
        return time.perf_counter() - started


def measure(quick: bool = False) -> dict:
    """Run the benchmark. Every figure is the best of several alternating repeats: this
    machine is shared and noisy, and the minimum is the least disturbed estimate."""
    steps = 50_000 if quick else 200_000
    repeats = 3 if quick else 5
    step_figures = {}
    for prefix, name in (("", DEFAULT_SETTING), ("original_", "original")):
        config = setting(name).config("A")
        bare, raw, loop = [], [], []
        pieces = _pieces_of_a(steps, config)
        for _ in range(repeats):
            b, r = _bare_step_us(pieces, config.world)
            bare.append(b)
            raw.append(r)
            loop.append(_loop_us(steps, config))
        bare_us, loop_us = min(bare), min(loop)
        step_figures.update({f"{prefix}bare_step_us": round(bare_us, 3),
                             f"{prefix}raw_step_us": round(min(raw), 3),
                             f"{prefix}loop_us": round(loop_us, 3),
                             f"{prefix}ratio": round(loop_us / bare_us, 3)})
    return {
        "setting": DEFAULT_SETTING,
        **step_figures,
        "speedup_2_workers": round(_speedup_2_workers(2 * steps, repeats), 3),
        "slider_response_s": round(_slider_response_s(repeats), 3),
        **{k: _round(v) for k, v in _grid_figures(repeats).items()},
        "gif_500_frames_s": round(_gif_500_frames_s(), 3),
        "steps": steps,
        "repeats": repeats,
        "cores": os.cpu_count(),
    }


def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 3)


def main(as_json: bool = False, quick: bool = False) -> dict:
    figures = measure(quick=quick)
    if as_json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:>18}  {value}")
    return figures
