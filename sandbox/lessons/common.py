"""What the tasks' answers share: the Answer, the claims stage's per-seed rates, the shares of
the four directions, the stored grid, and the count of seeds until a difference is clear.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161 (eqs 20-21).
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field

import numpy as np

from .. import motion, voice
from ..notebook import NotebookScale
from ..params import T_PRIME
from ..slider_grid import SliderGrid

__all__ = ["Answer", "stage_rates", "trials_until_clear", "peak_shares"]


@dataclass(frozen=True, repr=False)
class Answer:
    """task: "<notebook>.<N>"; value: the checked result (JSON-able); lines: what it says."""

    task: str
    value: object
    lines: tuple[str, ...] = field(default_factory=tuple)
    evidence: tuple[str, ...] = field(default_factory=tuple)  # the statements it rests on, as printed

    @property
    def text(self) -> str:
        return "\n".join(self.lines)

    def __repr__(self) -> str:
        return f"Answer to task {self.task}:\n{self.text}"

    def _repr_html_(self) -> str:
        body = "".join(f"<li>{html.escape(line)}</li>" for line in self.lines)
        return (f"<details><summary><b>Answer to task {self.task.split('.')[-1]}</b> "
                f"(click to show)</summary><ul>{body}</ul></details>")


# --------------------------------------------------------------------------- shared pieces

def stage_rates(claims: dict, protocol: int | None = None) -> dict[str, np.ndarray]:
    """Final r_s (eq 20) per trial, in seed order, of each configuration of a claims stage
    ("A", "A'", "A r_r=0.1", "A r_r=0.7", "Random"; ``voice.stage_of``)."""
    stage, _ = voice.stage_of(claims, protocol)
    rates = {k: np.asarray(v["final_cover_rate"], dtype=float) for k, v in stage["lock_in"].items()}
    rates["Random"] = np.asarray(stage["verdicts"]["C2"]["description"]["arguments"]["y"], dtype=float)
    return rates


def trials_until_clear(x: np.ndarray, y: np.ndarray, names: tuple[str, str]
                       ) -> tuple[int | None, list[voice.Statement]]:
    """The first n from which the 95 % t interval of mean(x[:n]) - mean(y[:n]) excludes 0 for
    every n up to the last (None: not within the trials there are), and the statement at each n
    from 1 on (``voice.say_few``: below ``voice.FEW_MIN_N`` seeds it cannot tell, so the
    answer is never smaller than that minimum)."""
    said = [voice.say_few(x[:n], y[:n], names=names, what="final r_s")
            for n in range(1, min(len(x), len(y)) + 1)]
    clear = None
    for k in range(len(said) - 1, -1, -1):
        if not said[k].differs:
            break
        clear = k + 1
    return clear, said


def peak_shares(runs, t_prime: int = T_PRIME, heat: str = "heatmaps") -> np.ndarray:
    """(trials, 4): per trial the share of its motion vectors (eq 21) within ±15° of forward,
    turn left, turn right, backward (``motion.peak_mass``); ``heat="quarter:k"`` reads the
    heat map of quarter k (t' = 50) instead."""
    if heat.startswith("quarter:"):
        maps = [s.quarter_heatmaps[int(heat.split(":")[1])] for s in runs]
    else:
        maps = [s.heatmaps[t_prime] for s in runs]
    return np.array([list(motion.peak_mass(m).values()) for m in maps], dtype=float)


def _grid(scale: NotebookScale) -> SliderGrid | None:
    try:
        return SliderGrid.load(scale.figures / "data")
    except (FileNotFoundError, ValueError):
        return None
