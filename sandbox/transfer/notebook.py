"""For notebook 08: the committed results of the transfer study and the answers of its tasks.

``load_results`` reads ``figures/transfer_verdicts.json`` and ``transfer_values.npz`` (None
when the study has not been committed yet); ``row`` finds one comparison of the verdict table;
``answer`` says it in one sentence; ``ranking`` orders the sets of a task by their mean metric.
Nothing here learns or runs physics: the notebook reads what the command stored.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..files import read_npz
from .table import Values

__all__ = ["load_results", "row", "answer", "ranking"]


def load_results(folder: "str | os.PathLike") -> tuple[dict, Values] | None:
    """(verdict document, Values) stored in ``folder`` by ``python -m sandbox transfer``, or None."""
    folder = Path(folder)
    js, npz = folder / "transfer_verdicts.json", folder / "transfer_values.npz"
    if not (js.exists() and npz.exists()):
        return None
    return json.loads(js.read_text()), Values(**read_npz(npz))


def row(doc: dict, label: str, learner: str = "tabular", metric: str = "auc") -> dict:
    """The comparison ``label`` ("box1-north: A > random f_rnd", ...) of one learner and metric;
    KeyError naming what exists if there is none."""
    for family in doc["families"]:
        if family["learner"] == learner and family["metric"] == metric:
            for r in family["rows"]:
                if r["label"] == label:
                    return {**r, "margin": family["margin"], "holm_over": len(family["rows"])}
    labels = sorted({r["label"] for f in doc["families"] for r in f["rows"]})
    raise KeyError(f"no comparison {label!r} for {learner} / {metric}; there are: {labels}")


def answer(doc: dict, label: str, learner: str = "tabular", metric: str = "auc") -> str:
    """One plain sentence: the difference, its 95 % interval and the verdict."""
    r = row(doc, label, learner, metric)
    meaning = {"holds": "A's set is ahead", "fails": "A's set is not ahead (behind, or within "
               f"±{r['margin']:g})", "undecided": "the interval cannot tell"}[r["verdict"]]
    return (f"{label} ({learner}, {metric}): A − other = {r['effect']:+.3f}, 95 % interval "
            f"[{r['ci_low']:+.3f}, {r['ci_high']:+.3f}], Holm over {r['holm_over']}: "
            f"**{r['verdict']}**, {meaning}.")


def ranking(values: Values, task: str, learner: str = "tabular", metric: str = "auc") -> list[tuple[str, float]]:
    """The sets of ``task`` ordered by their mean ``metric`` over every run, best first (ties:
    by name)."""
    m = (values.learner == learner) & (values.task == task)
    means = {str(s): float(np.mean(getattr(values, metric)[m & (values.set == s)]))
             for s in sorted(set(values.set[m]))}
    return sorted(means.items(), key=lambda kv: (-kv[1], kv[0]))
