"""The comparison: every action set learned with the same seeds, stored, tabled and drawn.

``compare`` (optionally in worker processes; the results do not depend on it), ``Comparison``
(``save`` / ``load``: .npz arrays and Q tables + .json, no pickles; ``key``, the sha256 of
what it was learned from, ``comparison_key``) and ``results_table`` (Markdown). The learning
curves (``plots.learning_figure``) and their colours (``plots.SET_COLOURS``) are drawn in
``plots/learning.py``.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ..actions import FragmentSet
from ...files import atomic_write, atomic_write_text, read_json, read_npz, reading
from ...workers import local_pool, map_in_order
from .learner import LearnerParams, LearningRun, q_learning
from .sensor_task import BoxTask, TaskParams, state_label


def _learn_job(fragment_set: FragmentSet, task: TaskParams, learner: LearnerParams,
               seed: int) -> LearningRun:
    return q_learning(BoxTask(task, fragment_set), learner, np.random.default_rng(seed))


@dataclass
class Comparison:
    """Learning runs of several action sets over the same seeds.

    names: (n_sets,) set names; k: (n_sets,) actions per set; seeds: (n_seeds,).
    success, time_s: (n_sets, n_seeds, episodes) per training episode (see LearningRun).
    eval_at: (j,); eval_success, eval_time_s: (n_sets, n_seeds, j).
    task, learner: the dicts of TaskParams / LearnerParams; wall_time_s: s of computing.
    key: ``comparison_key`` of the sets, task, learner and seeds ("" if stored without one).
    """

    names: list[str]
    k: np.ndarray
    seeds: np.ndarray
    success: np.ndarray
    time_s: np.ndarray
    eval_at: np.ndarray
    eval_success: np.ndarray
    eval_time_s: np.ndarray
    task: dict
    learner: dict
    wall_time_s: float = 0.0
    q: list = field(default_factory=list, repr=False)  # [set][seed] final Q tables
    key: str = ""

    @property
    def state_label(self) -> str:
        return state_label(bool(self.task.get("last_action")))

    @property
    def time_limit_s(self) -> float:
        """s, the length of an episode that misses the goal (the task's time limit)."""
        return self.task["time_limit_steps"] * self.task["world"]["dt"]

    def save(self, path: "str | os.PathLike") -> Path:
        """``path`` + .npz (arrays, Q tables included) and + .json (the rest), atomically."""
        path = Path(path)
        arrays = {"k": self.k, "seeds": self.seeds, "success": self.success, "time_s": self.time_s,
                  "eval_at": self.eval_at, "eval_success": self.eval_success,
                  "eval_time_s": self.eval_time_s}
        arrays.update({f"q_{i}_{j}": q for i, row in enumerate(self.q) for j, q in enumerate(row)})
        atomic_write(path.with_name(path.name + ".npz"), lambda f: np.savez_compressed(f, **arrays))
        # the format names the package it was first stored by: a stored key, kept as it is
        meta = {"format": "sandbox.studies.downstream.Comparison/1", "names": self.names, "task": self.task,
                "learner": self.learner, "wall_time_s": self.wall_time_s, "key": self.key}
        return atomic_write_text(path.with_name(path.name + ".json"), json.dumps(meta, indent=1))

    @classmethod
    def load(cls, path: "str | os.PathLike") -> "Comparison":
        """Read what ``save`` wrote (no pickles); a file that cannot be decoded is a
        ``files.DamagedFile`` naming it."""
        path = Path(path)
        js, npz = path.with_name(path.name + ".json"), path.with_name(path.name + ".npz")
        meta = read_json(js)
        with reading(js):
            n_sets = len(meta["names"])
        a = read_npz(npz)
        with reading(npz):
            q = [[a[f"q_{i}_{j}"] for j in range(len(a["seeds"]))] for i in range(n_sets) if f"q_{i}_0" in a]
            arrays = [a[k] for k in ("k", "seeds", "success", "time_s", "eval_at", "eval_success",
                                     "eval_time_s")]
        with reading(js):
            return cls(meta["names"], *arrays, meta["task"], meta["learner"], meta["wall_time_s"], q,
                       meta.get("key", ""))


def comparison_key(sets: Sequence[FragmentSet], task: TaskParams, learner: LearnerParams,
                   seeds: Sequence[int]) -> str:
    """sha256 of all a comparison is learned from: each set's name, labels and wheel commands
    (every fragment's float64 bytes), the task, the learner and the seeds. The same key means
    the same learning runs (a change in the learner's code is not seen: clear the cache)."""
    digest = hashlib.sha256(json.dumps({
        "sets": [[fs.name, list(fs.labels), [a.shape for a in fs.fragments]] for fs in sets],
        "task": task.to_dict(), "learner": learner.to_dict(), "seeds": [int(s) for s in seeds],
    }, sort_keys=True).encode())
    for fs in sets:
        for a in fs.fragments:
            digest.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return digest.hexdigest()


def compare(sets: Sequence[FragmentSet], task: TaskParams, learner: LearnerParams,
            seeds: Sequence[int], workers: int | None = 1) -> Comparison:
    """Run ``q_learning`` for every set with every seed (seed s: ``default_rng(s)``, the same
    seeds for every set). ``workers`` > 1 runs the jobs in worker processes; the results do
    not depend on it."""
    sets, seeds = list(sets), [int(s) for s in seeds]
    if not sets or not seeds:
        raise ValueError("need at least one action set and one seed")
    started = time.perf_counter()
    jobs = [(fs, task, learner, s) for fs in sets for s in seeds]
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(jobs) == 1:
        runs = [_learn_job(*job) for job in jobs]
    else:
        with local_pool(min(workers, len(jobs))) as pool:
            runs = map_in_order(pool, _learn_job, *zip(*jobs))
    shape = (len(sets), len(seeds))

    def stack(attr):
        return np.array([getattr(r, attr) for r in runs]).reshape(*shape, -1)

    return Comparison(
        names=[fs.name for fs in sets], k=np.array([len(fs) for fs in sets]),
        seeds=np.array(seeds), success=stack("success"), time_s=stack("time_s"),
        eval_at=learner.eval_at, eval_success=stack("eval_success"),
        eval_time_s=stack("eval_time_s"), task=task.to_dict(), learner=learner.to_dict(),
        wall_time_s=time.perf_counter() - started,
        q=[[runs[i * len(seeds) + j].q for j in range(len(seeds))] for i in range(len(sets))],
        key=comparison_key(sets, task, learner, seeds))


def results_table(c: Comparison, last: int = 100) -> str:
    """A Markdown table: per set, mean ± std over seeds of the success rate of the last
    ``last`` training episodes (epsilon-greedy), of the final greedy evaluation, and of the
    greedy time to the goal (s; a failed episode counts as the time limit)."""
    last = min(last, c.success.shape[-1])
    lines = [f"state = {c.state_label}", "",
             f"| action set | K | success, last {last} training episodes | greedy policy: success "
             f"| greedy policy: time to goal (s) |", "|---|---|---|---|---|"]
    for i, name in enumerate(c.names):
        train = c.success[i, :, -last:].mean(axis=1)
        cells = [f"{name}", f"{int(c.k[i])}", _pm(train)]
        if c.eval_success.shape[-1]:
            cells += [_pm(c.eval_success[i, :, -1]), _pm(c.eval_time_s[i, :, -1], 1)]
        else:
            cells += ["—", "—"]
        lines.append("| " + " | ".join(cells) + " |")
    lines.append(f"\n{len(c.seeds)} seeds each, {c.success.shape[-1]} episodes of "
                 f"{c.time_limit_s:g} s; mean ± sample std over seeds.")
    return "\n".join(lines)


def _pm(x: np.ndarray, digits: int = 2) -> str:
    std = float(np.std(x, ddof=1)) if len(x) > 1 else 0.0
    return f"{float(np.mean(x)):.{digits}f} ± {std:.{digits}f}"
