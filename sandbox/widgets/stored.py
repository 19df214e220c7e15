"""The stored paper-scale trials beside a live panel's one short run, so that a panel never
shows one run that contradicts them without saying so.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161: r_s is the sensor cover rate of eq 20 (Fig 7: A against
Random).

``StoredTrials`` reads the reproduction in a folder (``figures/``: summary.json and the
TrialSummaries under data/trials that ``python -m sandbox reproduce --scale paper`` wrote), finds
the stored configuration a live run's config is (same explorer and world), and states, in
the one voice (``voice.say``), the difference of r_s between two such configurations over
the stored trials at the live run's own length (e.g. 4 × 10³ s). Nothing is run; a group is
read once per object, when first asked for.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .. import voice
from ..experiment import Config
from ..notebook import find_repo_root
from ..reproduce import REPRODUCE_SCALES, Choices, paper_configs
from ..records import Job, Reader

__all__ = ["StoredTrials", "repository_figures"]


def repository_figures() -> Path:
    """The repository's figures/ (the folder holding pyproject.toml above this package, else
    above the working folder): where the paper-scale reproduction is committed."""
    root = find_repo_root(Path(__file__).resolve().parent.parent)
    if not (root / "pyproject.toml").is_file():
        root = find_repo_root()
    return root / "figures"


class StoredTrials:
    """The reproduction stored in ``folder`` (``load`` gives None when there is none).

    Attributes: ``folder``, ``scale`` (its ReproduceScale: trials, resets, steps per reset),
    ``configs`` (its configurations, by name).
    """

    def __init__(self, folder: Path, summary: dict):
        self.folder = Path(folder)
        self.scale = REPRODUCE_SCALES[summary["scale"]]
        self.configs = {c.name: c for c in paper_configs(Choices.from_summary(summary))}
        self._store = Reader(self.folder / "data" / "trials")
        self._runs: dict[str, list] = {}

    @classmethod
    def load(cls, folder: "str | Path | None" = None) -> "StoredTrials | None":
        """The reproduction in ``folder`` (default: the repository's figures/), or None if it
        has no summary.json or it cannot be read."""
        folder = repository_figures() if folder is None else Path(folder)
        try:
            summary = json.loads((folder / "summary.json").read_text())
            return cls(folder, summary)
        except (OSError, ValueError, KeyError):
            return None

    def name_of(self, config: Config) -> str | None:
        """The stored configuration with the same explorer and world as ``config``, or None."""
        for name, stored in self.configs.items():
            if stored.explorer == config.explorer and stored.world == config.world:
                return name
        return None

    def cover_rates_at(self, name: str, t_s: float) -> np.ndarray:
        """r_s (eq 20) at ``t_s`` s of every stored trial of configuration ``name``, in seed order."""
        if name not in self._runs:
            sc = self.scale
            jobs = [Job(self.configs[name], seed, sc.resets, sc.steps_per_reset) for seed in range(sc.trials)]
            self._runs[name] = self._store.load_all(jobs, f"run `python -m sandbox reproduce --scale {sc.name}`")
        return np.array([float(s.cover_rate_at(np.array([t_s]))[0]) for s in self._runs[name]])

    def compare(self, config: Config, other: Config, resets: int, steps_per_reset: int,
                names: tuple[str, str]) -> voice.Statement | None:
        """r_s of ``config`` − r_s of ``other`` over the stored trials, at the end of a run of
        ``resets`` episodes × ``steps_per_reset`` steps (the live run's length, s), in the one
        voice; None if either is not stored, the episodes are not the stored length, the run
        is longer than the stored trials, or a stored trial cannot be read."""
        x, y = self.name_of(config), self.name_of(other)
        sc = self.scale
        if x is None or y is None or steps_per_reset != sc.steps_per_reset or resets > sc.resets:
            return None
        t_s = resets * steps_per_reset * config.world.dt
        try:
            a, b = self.cover_rates_at(x, t_s), self.cover_rates_at(y, t_s)
        except (OSError, ValueError, KeyError):
            return None
        size = f"{len(a)} trials each at {_time(t_s)}"
        return voice.say(x=a, y=b, names=names, what=f"r_s at {_time(t_s)} ({size})")

    def describe(self, t_s: float | None = None) -> str:
        """Where and how big the stored trials are, in words (read at ``t_s`` s, if given)."""
        sc = self.scale
        at = "" if t_s is None else f", read at {_time(t_s)}"
        return (f"the {sc.trials} stored paper-scale trials of each ({self.folder.name}/, "
                f"{sc.resets} episodes{at})")


def _time(t_s: float) -> str:
    """A time in the notebooks' unit: 4000 -> "4 × 10³ s"."""
    k = t_s / 1000.0
    return f"{k:g} × 10³ s" if k >= 1 and math.isclose(k, round(k, 3)) else f"{t_s:g} s"
