"""Protocols: which trials to run, where to store them, what to print.

``demo()`` is the one-minute first look of the README; ``plan_run`` / ``execute_run`` back
``python -m sandbox run``. (The full reproduction of the paper's figures comes here too.)
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .algorithm import preset
from .experiment import Config, TrialResult, run_trials, validate_run_size

__all__ = ["RunPlan", "plan_run", "execute_run", "demo", "format_summary"]


@dataclass(frozen=True)
class RunPlan:
    """A validated ``python -m sandbox run``: nothing is computed before it exists."""

    config: Config
    seeds: tuple[int, ...]
    resets: int
    steps_per_reset: int
    workers: int | None
    out: Path


def _label(algorithm: str, overrides: dict) -> str:
    base = {"random": "Random", "A": "A", "A'": "A'"}[algorithm]
    extra = " ".join(f"{k}={v}" for k, v in sorted(overrides.items()))
    return f"{base} {extra}".strip()


def _check_writable(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as error:
        raise ValueError(f"--out must be a writable folder, got {str(out)!r} ({error.strerror})") from None


def plan_run(algorithm: str, overrides: dict, *, resets: int, steps_per_reset: int, trials: int,
             seed: int, workers: int | None, out: Path) -> RunPlan:
    """Validate everything; raise ValueError naming the parameter and its range."""
    params = preset(algorithm, **overrides)
    validate_run_size(resets, steps_per_reset)
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    _check_writable(Path(out))
    return RunPlan(Config(explorer=params, name=_label(algorithm, overrides)),
                   tuple(range(seed, seed + trials)), resets, steps_per_reset, workers, Path(out))


def _file_stem(result: TrialResult) -> str:
    safe = "".join(ch if ch.isalnum() or ch in "=._-" else "_" for ch in result.config.name)
    return f"{safe}_seed{result.seed}"


class _Progress:
    """Prints trials done, steps/s and time left to stderr as trials finish."""

    def __init__(self, total_trials: int, steps_per_trial: int):
        self.total, self.steps, self.done = total_trials, steps_per_trial, 0
        self.started = time.perf_counter()

    def __call__(self, result: TrialResult) -> None:
        self.done += 1
        elapsed = time.perf_counter() - self.started
        rate = self.done * self.steps / elapsed
        left = (self.total - self.done) * self.steps / rate
        print(f"  trials {self.done}/{self.total}  {rate:,.0f} steps/s  {left:.0f} s left",
              file=sys.stderr, flush=True)


def execute_run(plan: RunPlan) -> list[TrialResult]:
    """Run the plan; store every trial the moment it finishes; print the summary."""
    progress = _Progress(len(plan.seeds), plan.resets * plan.steps_per_reset)

    def store(result: TrialResult) -> None:
        result.save(plan.out / _file_stem(result))
        progress(result)

    results = run_trials([plan.config], plan.seeds, resets=plan.resets,
                         steps_per_reset=plan.steps_per_reset, workers=plan.workers, on_result=store)
    print(format_summary(results))
    print(f"results written to {plan.out}/")
    return results


def format_summary(results: list[TrialResult]) -> str:
    """Final cover rate per trial and mean +- std per config; the world figures for Random."""
    lines = []
    by_name: dict[str, list[TrialResult]] = {}
    for r in results:
        by_name.setdefault(r.config.name, []).append(r)
    for name, group in by_name.items():
        rates = np.array([r.final_cover_rate for r in group])
        hours = group[0].total_steps * group[0].dt
        lines.append(f"{name}: final cover rate after {hours:,.0f} s "
                     f"(eq 20, {group[0].n_bins} bins), per trial: "
                     + ", ".join(f"{x:.4f}" for x in rates))
        lines.append(f"  mean {rates.mean():.4f} +- {rates.std(ddof=1) if len(rates) > 1 else 0.0:.4f} "
                     f"(std over {len(rates)} trials), n(U_I) at the end: "
                     + ", ".join(str(len(r.fragments)) for r in group))
        if not group[0].config.explorer.extract:
            w = [r.world_summary() for r in group]
            mean = {k: np.mean([x[k] for x in w]) for k in w[0]}
            lines.append(
                f"  world (Random only): box travel {mean['box_travel_m_per_episode']:.2f} m per box "
                f"per episode; {100 * mean['share_episodes_any_box_near_wall']:.0f}% of episodes bring a box "
                f"within 1 m of a wall ({100 * mean['share_boxes_near_wall']:.0f}% of boxes); "
                f"{mean['discoveries_per_episode']:.2f} discoveries per episode; robot path "
                f"{mean['robot_path_m_per_episode']:.0f} m per episode")
    return "\n".join(lines)


def demo(workers: int | None = None) -> list[TrialResult]:
    """About a minute on two cores: Random, A and A', 3 seeds x 30 episodes of 1000 s each."""
    seeds, resets, steps = range(3), 30, 50_000
    print(f"Demo: Random, A and A', {len(seeds)} trials each of {resets} episodes x "
          f"{steps * 0.02:.0f} s (the paper: 10 trials of 200 episodes).", flush=True)
    configs = [Config(preset("random"), name="Random"), Config(preset("A"), name="A"),
               Config(preset("A'"), name="A'")]
    progress = _Progress(len(configs) * len(seeds), resets * steps)
    results = run_trials(configs, seeds, resets=resets, steps_per_reset=steps,
                         workers=workers, on_result=progress)
    print(format_summary(results))
    print("Next: README.md (what each number means, the choices behind them), "
          "`python -m sandbox run --help`, `python -m sandbox bench`.")
    return results
