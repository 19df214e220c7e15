"""The learning runs of the study, stored one by one the moment each finishes (resumable).

A learning run is an entry of the one results store (``store.Store(folder, LEARNING_RUNS)``,
its record format in sandbox/records.py): ``<key>.npz`` (the run's curve, ``TransferRun``),
then ``<key>.job.json``, written last, holding the job's identity and the sha256 of the .npz
(one hex: the checksum of the very bytes written); the key is a hash of the identity (learner,
task, the set's name, labels and every wheel command's bytes, the seed, the budget, the pose
grid). Damaged entries are moved aside and computed again, each entry is locked while it is
computed, as for every store.
"""

from __future__ import annotations

import hashlib
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..actions import FragmentSet
from ...files import read_npz, reading
from ...records import Kind
from ..env import PoseGrid
from .learner import BudgetParams, TransferRun
from .tasks import TransferTask

__all__ = ["LearnJob", "LEARNING_RUNS", "LEARNERS", "set_digest"]

_FORMAT = "sandbox.transfer.run/1"
LEARNERS = ("tabular", "dqn", "ppo")  # ppo: raw control, no action set


def set_digest(fs: FragmentSet | None) -> str:
    """sha256 of a set's name, labels and wheel commands (float64 bytes); "" for no set."""
    if fs is None:
        return ""
    digest = hashlib.sha256(json.dumps([fs.name, list(fs.labels)]).encode())
    for a in fs.fragments:
        digest.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return digest.hexdigest()


@dataclass(frozen=True)
class LearnJob:
    """One learning run: ``learner`` (one of LEARNERS) on ``task`` with ``fragment_set`` (None
    for raw control), learning seed ``seed``; ``source`` labels the set's source seed (-1: the
    hand-designed set or raw control)."""

    learner: str
    task: TransferTask
    fragment_set: FragmentSet | None
    seed: int
    source: int
    budget: BudgetParams
    grid: PoseGrid = field(default_factory=PoseGrid)

    def identity(self) -> dict:
        fs = self.fragment_set
        return {"format": _FORMAT, "learner": self.learner, "task": self.task.to_dict(),
                "set": None if fs is None else {"name": fs.name, "labels": list(fs.labels),
                                                "sha256": set_digest(fs)},
                "seed": int(self.seed), "source": int(self.source),
                "budget": self.budget.to_dict(), "grid": self.grid.to_dict()}

    @property
    def key(self) -> str:
        return hashlib.sha256(json.dumps(self.identity(), sort_keys=True).encode()).hexdigest()[:16]

    @property
    def set_name(self) -> str:
        return "raw control" if self.fragment_set is None else self.fragment_set.name


def _arrays_bytes(run: TransferRun, stem: Path) -> dict:
    """The run's curve as .npz bytes, for the store to write and checksum."""
    buffer = io.BytesIO()
    np.savez(buffer, **run.arrays())
    return {"npz": buffer.getvalue()}


def _load_run(stem: Path) -> TransferRun:
    npz = stem.with_name(stem.name + ".npz")
    arrays = read_npz(npz)
    with reading(npz):
        return TransferRun.from_arrays(arrays)


def _describe(job: LearnJob) -> str:
    return f"{job.learner}, {job.task.name}, {job.set_name}, source {job.source}, seed {job.seed}"


LEARNING_RUNS = Kind("stored learning run", ("npz",), _load_run, _arrays_bytes, one_sum=True,
                     describe=_describe, steps=None)
