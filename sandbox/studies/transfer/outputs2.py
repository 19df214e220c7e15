"""What protocol 2 writes once every registered source seed is stored (docs/transfer.md, P2.1).

``transfer2_verdict.json``   the verdict (``study2.decide``): per comparison the effect (mean
                             over source seeds of d(s) = Y_A(s) − Y_X(s), AUC), its 97.5 %
                             interval, the Holm-adjusted one-sided p-values and the word; the
                             per-source-seed values Y_X(s) they came from; P2.7's secondary rows.
``transfer2_differences.png`` left: Y_X(s) of the three sets, one line per source seed;
                             right: d(s) of each comparison, its mean and interval, and 0.

The store keeps the runs; these two files are what a fresh clone reads (notebook 08, README).
"""

from __future__ import annotations

import json
from pathlib import Path
from types import MappingProxyType

import numpy as np
from matplotlib.figure import Figure

from ...files import atomic_write_text, save_png
from ...manifest import Producer
from ...manifest import record as manifest_record
from ...scales import RANKS
from ...style import (ALGORITHM_COLOURS, MARK_COLOUR, NOTE_COLOUR, PAIRING_COLOUR,
                      UNIT_POINT_COLOUR, ZERO_LINE_COLOUR)
from ...voice import say_transfer2

__all__ = ["OUTPUTS2", "producer2", "differences_figure", "write_outputs2"]

OUTPUTS2 = ("transfer2_verdict.json", "transfer2_differences.png")
_WORDS = MappingProxyType({"holds": "holds: A ahead", "fails": "fails: A behind", "undecided": "undecided"})
_COLOURS = (ALGORITHM_COLOURS["A"], ALGORITHM_COLOURS["A'"], ALGORITHM_COLOURS["Random"])  # SETS2's order


def producer2(n_sources: int) -> Producer:
    """The maker of protocol 2's files: the registered study, the paper's scale."""
    return Producer("transfer-protocol2", "python -m sandbox transfer --protocol 2", "paper scale",
                    RANKS["paper"], {"protocol": 2, "n_sources": int(n_sources)})


def _jitter(n: int, width: float = 0.12) -> np.ndarray:
    """Evenly spread horizontal offsets (no randomness: the same picture every time)."""
    return np.linspace(-width, width, n) if n > 1 else np.zeros(n)


def differences_figure(doc: dict, pairs) -> Figure:
    """The pooled endpoint per source seed and the two registered differences (``doc`` from
    ``study2.decide``; ``pairs``: (x set, y set) indices into its values, one per comparison,
    as ``study2.COMPARISONS`` orders them)."""
    names = list(doc["values"])
    values = np.array([doc["values"][k] for k in names])  # (3 sets, n sources)
    n = values.shape[1]
    fig = Figure(figsize=(10.0, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2, width_ratios=(1.25, 1))
    x = np.arange(len(names))
    for row in values.T:  # one grey line per source seed: the pairing
        left.plot(x, row, color=PAIRING_COLOUR, lw=0.7, zorder=1)
    for i, (name, colour) in enumerate(zip(names, _COLOURS)):
        left.scatter(x[i] + _jitter(n, 0.05), values[i], s=12, color=colour, zorder=2)
        left.hlines(values[i].mean(), i - 0.25, i + 0.25, color=colour, lw=2.5, zorder=3)
    left.set_xticks(x, [s.replace(" (", "\n(") for s in names], fontsize=8)
    left.set(ylabel="Y(s): mean AUC over the 3 box tasks", ylim=(-0.03, 1.03),
             title=f"each source seed's endpoint (n = {n}; bar: mean)")
    left.grid(alpha=0.3, axis="y")
    for j, (part, (i, k)) in enumerate(zip(doc["comparisons"], pairs, strict=True)):
        d = values[i] - values[k]
        right.scatter(j - 0.08 + _jitter(n), d, s=12, color=UNIT_POINT_COLOUR, zorder=2)
        right.errorbar(j + 0.25, part["effect"], yerr=[[part["effect"] - part["ci_low"]],
                                                       [part["ci_high"] - part["effect"]]],
                       fmt="o", color=MARK_COLOUR, capsize=6, lw=2, zorder=3)
        right.text(j, 0.98, f"{_WORDS[part['verdict']]}\n{part['effect']:+.3f} [{part['ci_low']:+.3f}, "
                   f"{part['ci_high']:+.3f}]", transform=right.get_xaxis_transform(), ha="center",
                   va="top", fontsize=8)
    right.axhline(0.0, color=ZERO_LINE_COLOUR, lw=0.8)
    right.set_xticks(range(len(doc["comparisons"])), [p["label"] for p in doc["comparisons"]])
    right.set_xlim(-0.5, len(doc["comparisons"]) - 0.5)
    low, high = right.get_ylim()
    right.set_ylim(low, high + 0.22 * (high - low))  # room for the words
    level = doc["comparisons"][0]["level"]
    right.set(ylabel="d(s) = Y_A(s) − Y_X(s)",
              title=f"d(s); mean and {100 * level:g} % interval")
    right.grid(alpha=0.3, axis="y")
    fig.suptitle("Transfer, protocol 2: does A's set help a learner from starts that vary?")
    fig.get_layout_engine().set(rect=(0, 0.05, 1, 0.95))
    fig.text(0.01, 0.0, "paired over source seeds; one-sided bootstrap, Holm over 2, α = 0.025 "
             "(docs/transfer.md, Protocol 2)", fontsize=7, color=NOTE_COLOUR, va="bottom")
    return fig


def write_outputs2(out: Path, doc: dict, pairs, log=print) -> list[Path]:
    """Write OUTPUTS2 into ``out`` from a finished verdict ``doc`` (``pairs`` as in
    ``differences_figure``) and record them in its MANIFEST.json; returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    files = [atomic_write_text(out / OUTPUTS2[0], json.dumps(doc, indent=1) + "\n"),
             save_png(differences_figure(doc, pairs), out / OUTPUTS2[1], dpi=100)]
    manifest_record(out, producer2(doc["n_sources"]), files)
    for part in doc["comparisons"]:
        log(say_transfer2(part, doc["n_sources"]).text)
    return files
