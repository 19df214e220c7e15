"""For notebook 08: the committed results of the transfer study and the answers of its tasks.

``load_results`` reads ``figures/transfer_verdicts.json`` and ``transfer_values.npz`` (None
when the study has not been committed yet); ``row`` finds one comparison of the verdict table;
``answer`` says it in one sentence; ``ranking`` orders the sets of a task by their mean metric; ``*_markdown``, ``status`` and
``answer_or_hint`` say the same in Markdown (or which command makes the results);
``paper_sensor_sets`` builds the sets of the paper-sensor variant, saying so before a long run.
Nothing here learns or runs physics: the notebook reads what the command stored.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..files import read_npz
from .table import Values

__all__ = ["load_results", "row", "answer", "ranking", "answer_or_hint", "ranking_markdown",
           "sets_markdown", "status", "paper_sensor_sets", "HINT"]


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


def answer_or_hint(results, label: str, learner: str = "tabular", metric: str = "auc") -> str:
    """``answer`` when the results are committed, else the command that makes them."""
    if results is None:
        return HINT
    return answer(results[0], label, learner, metric)


def ranking_markdown(results, task: str, learner: str = "tabular", metric: str = "auc") -> str:
    """``ranking`` as a Markdown list, or the hint."""
    if results is None:
        return HINT
    lines = [f"{k}. **{name}**: mean {metric} {v:.3f}" for k, (name, v) in
             enumerate(ranking(results[1], task, learner, metric), 1)]
    return (f"{task} ({learner}), best first:\n\n" + "\n".join(lines) + "\n\nThese are means; "
            "whether a difference is more than its uncertainty is the verdict table's call.")


def sets_markdown(results) -> str:
    """The sets of the committed study: name, source seed, K and the members' names."""
    if results is None:
        return HINT
    lines = ["| set | source seed | K | members |", "|---|---|---|---|"]
    for s in results[0]["sets"]:
        source = "—" if s["source"] < 0 else str(s["source"])
        lines.append(f"| {s['name']} | {source} | {len(s['labels'])} | {'; '.join(s['labels'])} |")
    return "\n".join(lines)


def status(results) -> str:
    """One line: which study is committed (scale, runs, computing time)."""
    if results is None:
        return HINT
    doc = results[0]
    return (f"Committed transfer study: scale {doc['scale']}, {doc['runs']['stored']} learning runs "
            f"({doc['runs']['wall_s'] / 3600:.1f} h of computing), tasks {', '.join(doc['tasks'])}.")


HINT = ("The transfer study's results are not committed yet: `python -m sandbox transfer --scale "
        "paper` makes them (resumable; docs/transfer.md says how long).")


def paper_sensor_sets(quick: bool, root: "str | os.PathLike", log=print):
    """The four sets of the paper-sensor variant (``downstream.build_sets``) for notebook 08's
    live panel. Full scale: the paper-scale A and A' trials cached in ``root/runs/downstream``;
    when missing each is run first (about 1 min each on a free core) and ``log`` says so before
    it starts. Quick: two short trials in a temporary folder."""
    import tempfile

    from ..downstream import DOWNSTREAM_SCALES, build_sets, source_trial

    sc = DOWNSTREAM_SCALES["quick" if quick else "paper"]
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) if quick else Path(root) / "runs" / "downstream"
        a, ap = (source_trial(name, sc, cache, log=None if quick else log) for name in ("A", "A'"))
    return build_sets(a, ap, sc.random_seed)
