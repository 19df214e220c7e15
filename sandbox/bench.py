"""``python -m sandbox bench``: what one physics step costs, bare and inside the full loop.

Measured in one run on the same world, so the figures can be read as ratios:
    bare_step_us       pymunk's ``space.step(dt)`` alone, the robot driving, boxes resting
    raw_step_us        Chipmunk's cpSpaceStep through cffi (what the loop calls)
    loop_us            the full trial loop per step: Algorithm A (r_r = 0.3), world, recording
    ratio              loop_us / bare_step_us
    speedup_2_workers  throughput of 2 worker processes over 1, two equal trials
Targets on a 2-core machine: ratio <= 1.5, loop_us <= 6, speedup_2_workers >= 1.8.
"""

from __future__ import annotations

import json
import os
import statistics
import time

from pymunk._chipmunk_cffi import lib as _cp

from .algorithm import preset
from .experiment import run_trial, run_trials
from .world import World


def _bare_step_us(steps: int) -> tuple[float, float]:
    world = World()
    world.run([[0.6, 0.8]])  # sets the wheel tracks moving: the robot drives in circles
    space, dt = world.space, world.params.dt
    started = time.perf_counter()
    for _ in range(steps):
        space.step(dt)
    bare = (time.perf_counter() - started) / steps * 1e6
    world = World()
    world.run([[0.6, 0.8]])
    raw_space, step = world.space._space, _cp.cpSpaceStep
    started = time.perf_counter()
    for _ in range(steps):
        step(raw_space, dt)
    return bare, (time.perf_counter() - started) / steps * 1e6


def _loop_us(steps: int) -> float:
    result = run_trial(preset("A"), seed=0, resets=1, steps_per_reset=steps)
    return result.wall_time_s / steps * 1e6


def _speedup_2_workers(steps: int) -> float:
    kwargs = dict(resets=1, steps_per_reset=steps)
    configs = [preset("A")]
    started = time.perf_counter()
    run_trials(configs, [0, 1], workers=1, **kwargs)
    one = time.perf_counter() - started
    started = time.perf_counter()
    run_trials(configs, [0, 1], workers=2, **kwargs)
    two = time.perf_counter() - started
    return one / two


def measure(quick: bool = False) -> dict:
    """Run the benchmark; medians of 3 alternating repeats of bare and loop."""
    steps = 50_000 if quick else 200_000
    bare, raw, loop = [], [], []
    for _ in range(3):
        b, r = _bare_step_us(steps)
        bare.append(b)
        raw.append(r)
        loop.append(_loop_us(steps))
    bare_us, loop_us = statistics.median(bare), statistics.median(loop)
    return {
        "bare_step_us": round(bare_us, 3),
        "raw_step_us": round(statistics.median(raw), 3),
        "loop_us": round(loop_us, 3),
        "ratio": round(loop_us / bare_us, 3),
        "speedup_2_workers": round(_speedup_2_workers(steps * 2), 3),
        "steps": steps,
        "cores": os.cpu_count(),
    }


def main(as_json: bool = False, quick: bool = False) -> dict:
    figures = measure(quick=quick)
    if as_json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:>18}  {value}")
    return figures
