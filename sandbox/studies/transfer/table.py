"""The verdict table of the transfer study: per-seed values in, "holds / fails / undecided" out.

Docs/transfer.md, section 6. A run's metrics are ``auc`` (primary) and ``final`` (secondary).
``Values`` holds one row per learning run; a set's value per source seed is the mean over its
learning seeds; the hand-designed set and raw control, which have no source seed, count per
learning seed. One family per (learner, metric, kind of task), decided by
``verdicts.greater_family`` (bootstrap, Holm over the family); each comparison is read from its
Holm-adjusted p-values by ``read_part``. ``verdict_doc`` stores every per-seed value and each
family's ``verdicts.describe``, so ``recompute`` gives the same verdicts from the JSON alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ...verdicts import TestSpec, describe, evaluate, greater_family
from .sets import SET_NAMES

__all__ = ["Values", "MARGINS", "QUESTIONS", "read_part", "families", "verdict_doc",
           "recompute", "markdown"]

A, APRIME, RANDOM, HAND = SET_NAMES
RAW = "raw control"
MARGINS = MappingProxyType({"box": 0.05, "novelty": 0.5})  # success rate; new sensor values per episode
QUESTIONS = (("A > random f_rnd", RANDOM, True), ("A > A'", APRIME, True),
             ("A vs hand-designed", HAND, False), ("A vs raw control", RAW, False))


@dataclass
class Values:
    """One row per learning run: learner, task, set name, source seed (-1: none), learning
    seed, auc, final; scores (n, j) the greedy curve at points_s (j,)."""

    learner: np.ndarray
    task: np.ndarray
    set: np.ndarray
    source: np.ndarray
    seed: np.ndarray
    auc: np.ndarray
    final: np.ndarray
    scores: np.ndarray
    points_s: np.ndarray

    @classmethod
    def of(cls, results) -> "Values":
        """From [(LearnJob, TransferRun), ...] (every run stored)."""
        jobs, runs = zip(*results)
        return cls(np.array([j.learner for j in jobs]), np.array([j.task.name for j in jobs]),
                   np.array([j.set_name for j in jobs]), np.array([j.source for j in jobs]),
                   np.array([j.seed for j in jobs]), np.array([r.auc for r in runs]),
                   np.array([r.final for r in runs]), np.array([r.scores for r in runs]),
                   runs[0].points_s)

    def arrays(self) -> dict:
        return {k: getattr(self, k) for k in ("learner", "task", "set", "source", "seed", "auc",
                                               "final", "scores", "points_s")}

    def select(self, learner: str, task: str, set_name: str) -> np.ndarray:
        return (self.learner == learner) & (self.task == task) & (self.set == set_name)

    def per_source(self, learner, task, set_name, metric, sources) -> np.ndarray:
        """Mean over learning seeds per source seed, in ``sources`` order; 0 for a source
        without runs (A's U_I empty: nothing to transfer)."""
        m, v = self.select(learner, task, set_name), getattr(self, metric)
        return np.array([v[m & (self.source == s)].mean() if (m & (self.source == s)).any() else 0.0
                         for s in sources])

    def per_seed(self, learner, task, set_name, metric) -> np.ndarray:
        m = self.select(learner, task, set_name)
        order = np.argsort(self.seed[m], kind="stable")
        return getattr(self, metric)[m][order]


def read_part(part: dict, alpha: float, margin: float) -> str:
    """One comparison of a family from its Holm-adjusted p-values: holds if p_greater <= alpha;
    fails if p_less <= alpha or the (1 - 2 alpha) interval lies inside +-margin; else undecided."""
    if part["p_greater_holm"] <= alpha:
        return "holds"
    if part["p_less_holm"] <= alpha or -margin < part["equiv_ci_low"] and part["equiv_ci_high"] < margin:
        return "fails"
    return "undecided"


def families(values: Values, tasks, sources, metric: str = "auc") -> list[dict]:
    """The families of one metric: per learner with runs ("tabular", "dqn"), box tasks apart
    from novelty. Each: {"learner", "metric", "kind", "margin", "arguments"} (the arguments of
    ``greater_family``, labels "task: question")."""
    out = []
    for learner in ("tabular", "dqn"):
        for kind in ("box", "novelty"):
            pairs = []
            for task in (t for t in tasks if t.kind == kind):
                if not values.select(learner, task.name, A).any():
                    continue
                used = sorted(set(values.source[values.select(learner, task.name, A)]) | set(
                    values.source[values.select(learner, task.name, APRIME)]))
                used = [s for s in sources if s in used]
                x = values.per_source(learner, task.name, A, metric, used)
                for label, other, paired in QUESTIONS:
                    if other == RAW:
                        y = values.per_seed("ppo", task.name, RAW, metric)
                    elif paired:
                        y = values.per_source(learner, task.name, other, metric, used)
                    else:
                        y = values.per_seed(learner, task.name, other, metric)
                    if len(y) >= 2:
                        pairs.append((f"{task.name}: {label}", x.tolist(), y.tolist(), paired))
            if pairs:
                out.append({"learner": learner, "metric": metric, "kind": kind,
                            "margin": MARGINS[kind], "arguments": {
                                "claim": f"transfer, {learner}, {kind} tasks, {metric}", "pairs": pairs,
                                "margin": MARGINS[kind], "statistic": f"{metric} of the greedy policy"}})
    return out


def _decide(family: dict, spec: TestSpec) -> dict:
    verdict = greater_family(**family["arguments"], spec=spec)
    rows = [{"label": p["label"], "effect": p["effect"], "ci_low": p["ci_low"], "ci_high": p["ci_high"],
             "p_greater_holm": p["p_greater_holm"], "p_less_holm": p["p_less_holm"],
             "verdict": read_part(p, spec.alpha, family["margin"])} for p in verdict.parts]
    return {**{k: family[k] for k in ("learner", "metric", "kind", "margin")},
            "description": describe("greater_family", family["arguments"]),
            "verdict": verdict.to_dict(), "rows": rows}


def verdict_doc(values: Values, tasks, sources, spec: TestSpec) -> dict:
    """Every family of both metrics, decided; ``spec`` stored beside them."""
    fams = families(values, tasks, sources, "auc") + families(values, tasks, sources, "final")
    return {"format": "sandbox.transfer.verdicts/1",
            "spec": {"alpha": spec.alpha, "n_boot": spec.n_boot, "seed": spec.seed},
            "families": [_decide(f, spec) for f in fams]}


def recompute(doc: dict) -> list[dict]:
    """The verdicts recomputed from the stored descriptions alone (``verdicts.evaluate``)."""
    spec = TestSpec(**doc["spec"])
    return [evaluate(f["description"]["kind"], f["description"]["arguments"], spec).to_dict()
            for f in doc["families"]]


def markdown(doc: dict) -> str:
    """The verdict table: one row per comparison, effect with its 95 % interval."""
    lines = []
    for f in doc["families"]:
        what = "AUC (primary)" if f["metric"] == "auc" else "final greedy score (secondary)"
        lines += [f"### {f['learner']}, {f['kind']} tasks, {what}", "",
                  f"Holm over {len(f['rows'])} comparisons; margin ±{f['margin']:g}.", "",
                  "| task: question | A − other | 95 % interval | p (Holm, A ahead) | p (Holm, A behind) | verdict |",
                  "|---|---|---|---|---|---|"]
        for r in f["rows"]:
            lines.append(f"| {r['label']} | {r['effect']:+.3f} | [{r['ci_low']:+.3f}, {r['ci_high']:+.3f}] "
                         f"| {r['p_greater_holm']:.4f} | {r['p_less_holm']:.4f} | **{r['verdict']}** |")
        lines.append("")
    return "\n".join(lines)
