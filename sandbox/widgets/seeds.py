"""How many trials it takes to see the effect of r_r: the same comparison with the first 1,
3, 10 and 30 seeds of the protocol's claims stage (figures/claims.json; 30 trials x 50
episodes of 1000 s per configuration, docs/protocol.md).

It is the notebooks' lesson on why the paper ran ten trials: with one seed the difference
between two r_r is a single noisy number; its 95 % interval narrows as 1 / sqrt(n).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from matplotlib.figure import Figure

from .. import voice
from ..style import INTERVAL_COLOUR, MARK_COLOUR, ZERO_LINE_COLOUR
from ..bootstrap import bootstrap_diff, percentile_ci

__all__ = ["SEED_COUNTS", "final_rates", "compare_by_seeds", "row_statement", "seeds_figure", "seeds_markdown"]

SEED_COUNTS = (1, 3, 10, 30)
_BOOT_B, _BOOT_SEED = 10_000, 20261216


def final_rates(claims: dict, protocol: int | None = None) -> dict[str, np.ndarray]:
    """Final r_s (eq 20) per trial, in seed order, of each configuration of a claims stage
    ("A" is r_r = 0.3; "A r_r=0.1", "A r_r=0.7", "A'", "Random"); ``protocol`` 1 or 2, None:
    the current one (``voice.stage_of``)."""
    stage, _ = voice.stage_of(claims, protocol)
    rates = {name: np.asarray(v["final_cover_rate"], dtype=float) for name, v in stage["lock_in"].items()}
    rates["Random"] = np.asarray(stage["verdicts"]["C2"]["description"]["arguments"]["y"], dtype=float)
    return rates


def compare_by_seeds(x: np.ndarray, y: np.ndarray, counts: Sequence[int] = SEED_COUNTS) -> list[dict]:
    """mean(x) - mean(y) over the first n trials of each, for each n in ``counts`` that both
    have, with the 95 % percentile-bootstrap interval (B = 10,000; none with one trial)."""
    rows = []
    for n in (n for n in counts if n <= min(len(x), len(y))):
        a, b = x[:n], y[:n]
        row = {"n": n, "x": float(a.mean()), "y": float(b.mean()), "diff": float(a.mean() - b.mean()),
               "lo": np.nan, "hi": np.nan}
        if n > 1:
            rng = np.random.default_rng(_BOOT_SEED)
            lo, hi = percentile_ci(bootstrap_diff(a, b, paired=False, n_boot=_BOOT_B, rng=rng), 0.95)
            row.update(lo=float(lo), hi=float(hi))
        rows.append(row)
    return rows


def seeds_figure(rows: list[dict], x_label: str, y_label: str, figsize=(6.4, 3.0)) -> Figure:
    """The difference at each seed count with its interval, against 0 (no effect)."""
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    for k, row in enumerate(rows):
        if np.isfinite(row["lo"]):
            ax.plot([row["lo"], row["hi"]], [k, k], color=INTERVAL_COLOUR, lw=3, solid_capstyle="butt")
        ax.plot(row["diff"], k, "o", color=MARK_COLOUR)
        said = row_statement(row, x_label, y_label)
        ax.annotate("interval excludes 0" if said.differs else ("one seed cannot tell" if row["n"] == 1
                                                                 else "interval includes 0"),
                    (1.0, k), xycoords=("axes fraction", "data"), xytext=(6, 0),
                    textcoords="offset points", va="center", fontsize=8)
    ax.axvline(0, color=ZERO_LINE_COLOUR, lw=1, ls="--")
    ax.set_yticks(range(len(rows)), [f"{r['n']} seed{'s' if r['n'] > 1 else ''}" for r in rows])
    ax.invert_yaxis()
    ax.set_xlabel(f"final r_s: {x_label} minus {y_label} (mean, 95 % interval)")
    return fig


def row_statement(row: dict, x_label: str, y_label: str) -> voice.Statement:
    """One row of ``compare_by_seeds`` in the one voice (a difference only if its 95 %
    interval excludes 0; one seed has no interval: "one seed cannot tell")."""
    if row["n"] == 1:
        return voice.cannot_tell(row["diff"], names=(x_label, y_label), what="final r_s", one="one seed")
    return voice.say(diff=(row["diff"], row["lo"], row["hi"]), names=(x_label, y_label),
                     what="final r_s", n=f"first {row['n']} seed{'s' if row['n'] > 1 else ''} each")


def seeds_markdown(rows: list[dict], x_label: str, y_label: str) -> str:
    """The rows of ``compare_by_seeds`` as a Markdown table, with what each says (``voice``)."""
    lines = [f"| seeds | {x_label} | {y_label} | difference | 95 % interval | what it says |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        said = row_statement(r, x_label, y_label)
        interval = "—" if r["n"] == 1 else voice.interval(r["lo"], r["hi"])
        lines.append(f"| {r['n']} | {r['x']:.3f} | {r['y']:.3f} | {voice.num(r['diff'])} | {interval} "
                     f"| **{said.verdict}** |")
    return "\n".join(lines)
