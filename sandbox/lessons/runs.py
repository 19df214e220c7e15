"""The runs the tasks ask for: the seeds lesson (the same comparison on the first n seeds, told
by a t interval) and the extensions' runs, above all a student's own discard reading beside
A's (``try_reading``; notebook 03). Nothing here writes a file.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161 (eqs 18-20).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from matplotlib.figure import Figure

from .. import voice
from ..notebook import NotebookScale
from ..style import INTERVAL_COLOUR, MARK_COLOUR, ZERO_LINE_COLOUR

__all__ = ["SeedRows", "by_seeds", "EXTENSION_SEEDS", "extension_size", "ReadingTrial", "try_reading"]

EXTENSION_SEEDS = (9101, 9102, 9103)  # new seeds: no stored run, protocol or grid used them


@dataclass(frozen=True)
class SeedRows:
    """The same comparison with the first n seeds of two groups, for each n (the lesson on why
    the paper ran ten trials): ``rows`` (n, mean x, mean y, statement), ``names``."""

    names: tuple[str, str]
    rows: tuple[tuple[int, float, float, voice.Statement], ...]

    def markdown(self) -> str:
        x, y = self.names
        lines = [f"| seeds | {x} | {y} | difference | 95 % t interval | what it says |",
                 "|---|---|---|---|---|---|"]
        for n, mx, my, said in self.rows:
            shown = voice.interval(said.low, said.high) if np.isfinite(said.low) else "—"
            lines.append(f"| {n} | {mx:.3f} | {my:.3f} | {voice.num(said.effect)} | {shown} | **{said.verdict}** |")
        lines += ["", f"The interval is Welch's t interval of the difference of means; below "
                  f"{voice.FEW_MIN_N} seeds per group the rule does not state one (it cannot tell)."]
        return "\n".join(lines)

    def figure(self, figsize=(6.4, 3.0)) -> Figure:
        """The difference at each seed count with its interval, against 0 (no effect)."""
        fig = Figure(figsize=figsize, layout="constrained")
        ax = fig.add_subplot()
        for k, (n, _, _, said) in enumerate(self.rows):
            if np.isfinite(said.low):
                ax.plot([said.low, said.high], [k, k], color=INTERVAL_COLOUR, lw=3, solid_capstyle="butt")
            ax.plot(said.effect, k, "o", color=MARK_COLOUR)
            note = ("interval excludes 0" if said.differs else said.verdict if not np.isfinite(said.low)
                    else "interval includes 0")
            ax.annotate(note, (1.0, k), xycoords=("axes fraction", "data"), xytext=(6, 0),
                        textcoords="offset points", va="center", fontsize=8)
        ax.axvline(0, color=ZERO_LINE_COLOUR, lw=1, ls="--")
        ax.set_yticks(range(len(self.rows)), [f"{n} seed{'s' if n > 1 else ''}" for n, *_ in self.rows])
        ax.invert_yaxis()
        ax.set_xlabel(f"final r_s: {self.names[0]} minus {self.names[1]} (mean, 95 % t interval)")
        return fig


def by_seeds(x, y, names: tuple[str, str], counts: Sequence[int] = (1, 3, 10, 30)) -> SeedRows:
    """mean(x) − mean(y) over the first n trials of each, for each n in ``counts`` both have,
    told by ``voice.say_few`` (a t interval; "one seed cannot tell")."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    rows = tuple((n, float(x[:n].mean()), float(y[:n].mean()),
                  voice.say_few(x[:n], y[:n], names=names, what="final r_s"))
                 for n in counts if n <= min(len(x), len(y)))
    return SeedRows(tuple(names), rows)


def extension_size(scale: NotebookScale, episodes: int = 10) -> dict:
    """``run_trial`` keyword arguments of an extension's run: ``episodes`` × 1000 s in class
    (about 0.4-0.8 s per episode on one core), one short episode at quick scale (the tests)."""
    if scale.quick:
        return {"resets": 1, "steps_per_reset": 500}
    return {"resets": int(episodes), "steps_per_reset": 50_000}


@dataclass(frozen=True)
class ReadingTrial:
    """A student's discard reading beside A's own on the same seeds: final r_s (eq 20) and
    n(U_I) per seed for each, and the paired comparison in the one voice."""

    name: str
    seeds: tuple[int, ...]
    rates: dict
    kept: dict
    said: voice.Statement

    def _repr_markdown_(self) -> str:
        rows = ["| seed | " + " | ".join(f"{k}: final r_s, n(U_I)" for k in self.rates) + " |",
                "|---|" + "---|" * len(self.rates)]
        for i, seed in enumerate(self.seeds):
            rows.append(f"| {seed} | " + " | ".join(f"{self.rates[k][i]:.3f}, {self.kept[k][i]}"
                                                    for k in self.rates) + " |")
        return "\n".join([*rows, "", self.said.markdown(), "",
                          "Nothing was written to disk: the runs live in this kernel only."])


def try_reading(reading, seeds: Sequence[int] = EXTENSION_SEEDS, episodes: int = 20,
                steps_per_reset: int = 50_000, name: str | None = None,
                against: str = "lifetime_rate") -> ReadingTrial:
    """Run Algorithm A with the discard reading ``reading`` (an instance of
    ``readings.Discard``: its ``when`` and ``drops``) and with ``against`` (a key of
    readings.DISCARDS, A's own by default) on the same ``seeds``, ``episodes`` × ``steps_per_reset``
    steps each (the paper's world and Table 1 otherwise), and compare the final r_s per seed
    (paired, ``voice.say_few``). Nothing is written: the runs stay in memory."""
    from ..experiment import run_trial
    from ..params import preset
    from ..readings import DISCARDS, Discard

    if not isinstance(reading, Discard):
        raise ValueError(f"reading must be an instance of a readings.Discard subclass, got {type(reading).__name__}")
    if reading.when not in ("never", "play", "window"):
        raise ValueError(f"reading.when must be 'never', 'play' or 'window', got {reading.when!r}")
    if against not in DISCARDS:
        raise ValueError(f"against must be one of {sorted(DISCARDS)}, got {against!r}")
    seeds = tuple(int(s) for s in seeds)
    if not seeds or int(episodes) < 1 or int(steps_per_reset) < 1:
        raise ValueError("seeds must name at least one seed, episodes and steps_per_reset be >= 1")
    name = name or type(reading).__name__
    rates, kept = {name: [], against: []}, {name: [], against: []}
    for label, judge in ((name, reading), (against, DISCARDS[against])):
        for seed in seeds:  # A with Table 1's parameters; only the discard reading differs
            result = run_trial(preset("A"), seed, int(episodes), int(steps_per_reset), discard=judge)
            rates[label].append(result.final_cover_rate)
            kept[label].append(len(result.fragments))
    said = voice.say_few(rates[name], rates[against], paired=True, names=(name, against), what="final r_s")
    return ReadingTrial(name, seeds, {k: np.array(v) for k, v in rates.items()}, kept, said)
