"""The stored grid behind the r_r / l_u panel, read: Algorithm A over r_r x l_u, and Random
beside it, many seeds per cell, reduced to what the panel draws (docs/slider_grid.md).

One trial is too noisy to show the effect of r_r (eq 17): at 4 episodes, r_r = 0.3 is not
even above Random. So the panel does not rerun a trial per slider move; it reads a grid
computed once (``studies/slider_grid_maker.py``, ``python -m sandbox slider-grid``, through the
sweep machinery) and stored as per-cell aggregates on a common time grid:

    cover   (5, T)  r_s (eq 20): mean, 95 % interval of the mean (bootstrap), 2.5 / 97.5 %
                    quantiles of single trials
    ui      (3, T)  n(U_I): mean, 2.5 / 97.5 % quantiles of single trials
    final   (3,)    final r_s: mean and the 95 % interval of the mean
    heat    (P, 40, 72)  motion-vector heat maps (eq 21) summed over the seeds, one per t'
    final_seeds (n,)  final r_s of each seed (grids made before it was stored: absent)

This module is the reader (the panels import it): the format (``SliderGrid.save`` / ``load``),
a cell, and ``compare_cells``. It imports no sweep, store or Dask code. Two cells are compared
by the interval of their DIFFERENCE, never by whether their intervals overlap: from the
per-seed values (the percentile bootstrap of the difference of means, ``voice.say``) when
the grid stores them, else from the two stored 95 % intervals of the means
(``voice.say_between``: each half-width a standard error).

The committed product is ``figures/data/slider_grid.npz`` + ``.json`` (well under 1 MB).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .experiment import DEFAULT_SETTING
from .files import atomic_write, atomic_write_text
from . import voice
from .world import WorldParams

__all__ = ["GridScale", "Cell", "SliderGrid", "GRID_FILE", "compare_cells"]

GRID_FILE = "slider_grid"  # figures/data/slider_grid.npz + .json
_FORMAT = "sandbox.SliderGrid/1"


@dataclass(frozen=True)
class GridScale:
    """The pre-registered grid (docs/slider_grid.md). Sizes: episodes x steps of 0.02 s."""

    name: str = "paper"
    r_r: tuple[float, ...] = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)
    l_u: tuple[int, ...] = (10, 25, 50, 75, 100)
    seeds: tuple[int, ...] = tuple(range(4000, 4010))
    resets: int = 20
    steps_per_reset: int = 50_000
    n_times: int = 201  # points of the common time grid, 0 .. resets x steps x dt
    reference: tuple[float, int] = (0.3, 50)  # our run at the paper's values, drawn beside every cell
    setting: str = DEFAULT_SETTING


# ------------------------------------------------------------------------- one cell

@dataclass(frozen=True)
class Cell:
    """The aggregate of one grid cell over its seeds (module docstring for the shapes)."""

    label: str
    cover: np.ndarray  # (5, T): mean, mean_lo, mean_hi, q_lo, q_hi of r_s
    ui: np.ndarray  # (3, T): mean, q_lo, q_hi of n(U_I)
    final: np.ndarray  # (3,): mean, lo, hi of the final r_s
    heat: np.ndarray  # (P, 40, 72) counts summed over the seeds
    n: int  # seeds
    final_seeds: np.ndarray | None = None  # (n,) final r_s per seed, in seed order (None: not stored)


def compare_cells(x: Cell, y: Cell, names: tuple[str, str], what: str = "final r_s") -> voice.Statement:
    """Final r_s of cell ``x`` − cell ``y`` in the one voice, decided by the 95 % interval of
    the difference: the bootstrap of the per-seed values when both cells store them, else
    ``voice.say_between`` of their stored intervals (a normal approximation)."""
    if x.final_seeds is not None and y.final_seeds is not None:
        return voice.say(x=x.final_seeds, y=y.final_seeds, names=names, what=what)
    return voice.say_between((x.final, y.final), names=names, what=what,
                             n=f"{f'{x.n} seeds each' if x.n == y.n else f'{x.n} and {y.n} seeds'}; "
                               "interval from the two cells' intervals")


# ------------------------------------------------------------------------- the grid

@dataclass(frozen=True)
class SliderGrid:
    """Every cell of a grid, ready to draw. ``a[i][j]`` is A at r_r[i], l_u[j]."""

    spec: GridScale
    times_s: np.ndarray  # (T,) s
    t_primes: tuple[int, ...]  # the stored t' of the heat maps, steps
    mag_max: tuple[float, ...]  # the heat maps' magnitude range per t', m
    a: tuple[tuple[Cell, ...], ...]
    random: Cell
    criterion: dict  # the registered test: r_s(reference) - r_s(Random) at the end
    meta: dict = field(default_factory=dict)  # setting, discard reading, provenance

    def snap(self, r_r: float, l_u: float) -> tuple[int, int]:
        """The indices of the grid values nearest to (r_r, l_u): sliders move on the grid."""
        return (int(np.argmin(np.abs(np.asarray(self.spec.r_r) - r_r))),
                int(np.argmin(np.abs(np.asarray(self.spec.l_u) - l_u))))

    def cell(self, r_r: float, l_u: float) -> Cell:
        i, j = self.snap(r_r, l_u)
        return self.a[i][j]

    @property
    def reference(self) -> Cell:
        return self.cell(*self.spec.reference)

    def provenance_line(self) -> str:
        """Which world, reading, sizes and seeds the panel shows, and the registered test in the
        one voice (``voice.say``). No line break can fall inside "A (r_r = 0.3, l_u = 50) −
        Random" (no-break spaces), so no wrapped line starts with "− " like a bullet."""
        s, c = self.spec, self.criterion
        keep = lambda text: text.replace(" ", "\u00a0")  # noqa: E731 - one-line helper
        names = (keep(f"A (r_r = {s.reference[0]}, l_u = {s.reference[1]})"), "Random")
        said = voice.say(diff=(c["diff"], c["lo"], c["hi"]), names=names, what="final r_s",
                         n=f"{len(s.seeds)} seeds each")
        return (f"grid: setting {s.setting}, A's discard reading {self.meta.get('a_reading', '?')}, "
                f"{s.resets} episodes x {s.steps_per_reset * WorldParams.dt:,.0f} s, {len(s.seeds)} seeds per cell "
                f"(seeds {s.seeds[0]}-{s.seeds[-1]}). Registered test, our run at the paper's values "
                f"against Random: {said.text.replace(' − ', chr(0xa0) + '−' + chr(0xa0))}")

    # --------------------------------------------------------------- storage
    def save(self, folder: "str | os.PathLike") -> list[Path]:
        """``folder``/slider_grid.npz (arrays) and .json (the rest), atomically."""
        folder = Path(folder)
        cells = [c for row in self.a for c in row] + [self.random]
        arrays = {"times_s": self.times_s, "mag_max": np.array(self.mag_max)}
        for key in ("cover", "ui", "final", "heat"):
            arrays[key] = np.stack([getattr(c, key) for c in cells])
        if all(c.final_seeds is not None for c in cells) and len({c.n for c in cells}) == 1:
            arrays["final_seeds"] = np.stack([c.final_seeds for c in cells])
        arrays["cover"] = arrays["cover"].astype(np.float32)  # 7 digits: far below the bands' width
        arrays["ui"] = arrays["ui"].astype(np.float32)
        meta = {"format": _FORMAT, "spec": asdict(self.spec), "t_primes": list(self.t_primes),
                "labels": [c.label for c in cells], "n": [c.n for c in cells],
                "criterion": self.criterion, **self.meta}
        npz = atomic_write(folder / f"{GRID_FILE}.npz", lambda f: np.savez_compressed(f, **arrays))
        return [npz, atomic_write_text(folder / f"{GRID_FILE}.json", json.dumps(meta, indent=1))]

    @classmethod
    def load(cls, folder: "str | os.PathLike") -> "SliderGrid":
        """What ``save`` wrote. FileNotFoundError if absent; ValueError naming a damaged file."""
        folder = Path(folder)
        npz, js = folder / f"{GRID_FILE}.npz", folder / f"{GRID_FILE}.json"
        if not (npz.exists() and js.exists()):
            raise FileNotFoundError(f"no slider grid in {folder} (make it: python -m sandbox slider-grid)")
        try:
            meta = json.loads(js.read_text())
            if meta.get("format") != _FORMAT:
                raise ValueError(f"format {meta.get('format')!r}, not {_FORMAT}")
            with np.load(npz, allow_pickle=False) as z:
                a = {k: z[k] for k in z.files}
            spec_d = meta.pop("spec")
            spec = GridScale(**{k: tuple(v) if isinstance(v, list) else v for k, v in spec_d.items()})
            seeds = a.get("final_seeds")
            cells = [Cell(label, a["cover"][k].astype(float), a["ui"][k].astype(float), a["final"][k],
                          a["heat"][k], n, None if seeds is None else seeds[k])
                     for k, (label, n) in enumerate(zip(meta.pop("labels"), meta.pop("n")))]
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise ValueError(f"the slider grid in {folder} cannot be read ({type(error).__name__}: "
                             f"{error}); make it again: python -m sandbox slider-grid") from None
        n_l = len(spec.l_u)
        rows = tuple(tuple(cells[i * n_l:(i + 1) * n_l]) for i in range(len(spec.r_r)))
        t_primes = tuple(int(t) for t in meta.pop("t_primes"))
        criterion = meta.pop("criterion")
        meta.pop("format")
        return cls(spec, a["times_s"], t_primes, tuple(float(m) for m in a["mag_max"]), rows,
                   cells[-1], criterion, meta)


