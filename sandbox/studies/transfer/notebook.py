"""For notebook 08: the committed results of the transfer study and the answers of its tasks.

``load_results`` reads ``figures/transfer_verdicts.json`` and ``transfer_values.npz`` (None
when the study has not been committed yet); ``row`` finds one comparison of the verdict table;
``answer`` says it in one sentence; ``ranking`` orders the sets of a task by their mean metric; ``*_markdown``, ``status`` and
``answer_or_hint`` say the same in Markdown (or which command makes the results);
``paper_sensor_sets`` builds the sets of the paper-sensor variant, saying so before a long run;
``task_answer`` gives a task's answer as a collapsed ``lessons.Answer`` (as in notebooks 06 and
09); ``live_panel`` is the variant's live panel, opened on the committed figure (nothing learns
until "run" is pressed); ``relative`` shows a path relative to the repository.
Nothing here learns or runs physics at import or Run All: the notebook reads what the command stored.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ...files import read_npz
from ...lessons import Answer
from ...voice import say_transfer, say_transfer2, say_transfer2_status
from .sensor_panel import DownstreamPanel
from .table import Values

__all__ = ["load_results", "row", "answer", "protocol2_markdown", "ranking", "answer_or_hint",
           "ranking_markdown", "sets_markdown", "status", "paper_sensor_sets", "HINT", "TASKS", "task_answer",
           "live_panel", "relative"]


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
    """One plain sentence, the one voice's (``voice.say_transfer``): the verdict, the
    difference and its 95 % interval, in Markdown."""
    return say_transfer(row(doc, label, learner, metric), label, learner, metric).markdown() + "."


def protocol2_markdown(root: "str | os.PathLike", store: "str | os.PathLike | None" = None) -> str:
    """Protocol 2 (docs/transfer.md, "Protocol 2") as it stands, in the one voice: its verdicts
    from the committed ``root/figures/transfer2_verdict.json`` (``outputs2``); without it, from
    the store's ``study/verdict.json`` (default ``root/runs/transfer2``) once every registered
    source seed is stored, else "running: n of N source seeds", else that it has not run on
    this machine. Interim values decide nothing and are not shown as verdicts."""
    from .study2 import PROTOCOL2
    total = len(PROTOCOL2.source_seeds)
    committed = Path(root) / "figures" / "transfer2_verdict.json"
    path = Path(store if store is not None else Path(root) / "runs" / "transfer2") / "study" / "verdict.json"
    if store is None and committed.exists():
        path = committed
    if not path.exists() and (path.parent / "trials").is_dir():  # started, no source seed finished yet
        return say_transfer2_status(0, total) + "."
    if not path.exists():
        return (f"Protocol 2 is registered (N = {total} source seeds) but no run of it is stored here "
                f"(`{relative(path, root)}`): `python -m sandbox transfer --protocol 2` runs or resumes it.")
    doc = json.loads(path.read_text())
    if doc.get("state") != "done":
        return say_transfer2_status(int(doc["n_sources"]), total) + "."
    return "\n\n".join("- " + say_transfer2(part, doc["n_sources"]).markdown() for part in doc["comparisons"])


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
    """The four sets of the paper-sensor variant (``sets.build_sets``) for notebook 08's
    live panel. Full scale: the paper-scale A and A' trials cached in ``root/runs/downstream``;
    when missing each is run first (about 1 min each on a free core) and ``log`` says so before
    it starts. Quick: two short trials in a temporary folder."""
    import tempfile

    from .downstream_run import DOWNSTREAM_SCALES, source_trial
    from .sets import build_sets

    sc = DOWNSTREAM_SCALES["quick" if quick else "paper"]
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) if quick else Path(root) / "runs" / "downstream"
        a, ap = (source_trial(name, sc, cache, log=None if quick else log) for name in ("A", "A'"))
    return build_sets(a, ap, sc.random_seed)


# ------------------------------------------------------------------ the tasks' answers, collapsed

# "08.<N>": (kind, label or task) of the notebook's four tasks
TASKS = MappingProxyType({"08.1": ("answer", "box1-north: A > random f_rnd"),
         "08.2": ("ranking", "box3-corner"),
         "08.3": ("answer", "novelty: A vs hand-designed"),
         "08.4": ("protocol2", "A − random f_rnd and A − A′, pooled over the box tasks")})


def task_answer(task: str, results, root: "str | os.PathLike | None" = None):
    """The answer of notebook 08's task ``task`` ("08.1" .. "08.4") as a ``lessons.Answer``,
    which shows collapsed ("click to show") as the answers of 06 and 09 do; its ``value`` is
    the verdict (08.1, 08.3), the sets best first (08.2), protocol 2's two verdicts (08.4, read
    from ``root/figures/transfer2_verdict.json``), None with no committed results."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {', '.join(TASKS)}, got {task!r}")
    kind, what = TASKS[task]
    if kind == "protocol2":
        path = Path(root if root is not None else ".") / "figures" / "transfer2_verdict.json"
        doc = json.loads(path.read_text()) if path.exists() else None
        text = protocol2_markdown(root if root is not None else ".").replace("**", "")
        lines = tuple(line.removeprefix("- ") for line in text.split("\n\n"))
        return Answer(task, None if doc is None else [p["verdict"] for p in doc["comparisons"]], lines)
    if results is None:
        return Answer(task, None, (HINT.replace("`", ""),))
    if kind == "answer":
        return Answer(task, row(results[0], what)["verdict"], (answer(results[0], what).replace("**", ""),))
    ranked = ranking(results[1], what)
    lines = [f"{what} (tabular), best first:"] + [f"{k}. {name}: mean auc {v:.3f}"
                                                 for k, (name, v) in enumerate(ranked, 1)]
    lines.append("These are means; whether a difference is more than its uncertainty is the "
                 "verdict table's call.")
    return Answer(task, [name for name, _ in ranked], tuple(lines))


# ------------------------------------------------------------------ the live panel

def relative(path: "str | os.PathLike", root: "str | os.PathLike") -> str:
    """``path`` relative to the repository ``root`` when it lies inside it (what a page shows:
    no machine's absolute path), else as given."""
    path, root = Path(path), Path(root)
    try:
        return str(path.resolve().relative_to(root.resolve()))
    except ValueError:
        return str(path)


def live_panel(scale, workers: int | None = None):
    """Notebook 08's live panel (``sensor_panel.DownstreamPanel``) on the paper-sensor variant's
    sets. Full scale: it opens on the committed ``downstream_learning.png`` and learns
    nothing until "run" is pressed; the first press builds the sets (running the two
    paper-scale source trials first when ``runs/downstream/`` does not cache them, about 2
    min on 2 free cores) and says so in its progress line, with paths relative to the
    repository. Quick scale: two short source trials and a small comparison, run at once."""
    root = Path(scale.root)

    def sets(log):
        def shown(line: str) -> None:  # the source trials' log names absolute cache paths
            for prefix in {f"{root}{os.sep}", f"{root.resolve()}{os.sep}"}:
                line = line.replace(prefix, "")
            log(line)

        shown("building the four sets from the source trials…")
        made = paper_sensor_sets(scale.quick, root, log=shown)
        return made[0]

    if scale.quick:
        return DownstreamPanel(sets, episodes=5, seeds=1, workers=workers)
    png = Path(scale.figures) / "downstream_learning.png"
    note = (f"Shown: the committed result ({relative(png, root)}, made by python -m sandbox "
            "downstream --scale paper). Press run to learn again at the size you choose: about "
            "10 s for 100 episodes × 2 seeds on 2 cores; the first press also runs the two source "
            "trials (about 2 min) unless runs/downstream/ holds them.")
    opening = (png.read_bytes() if png.exists() else b"", f"<p>{note}</p>")
    return DownstreamPanel(sets, workers=workers, autorun=False, opening=opening)
