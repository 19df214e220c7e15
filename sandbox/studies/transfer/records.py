"""The learning runs of the study, stored one by one the moment each finishes (resumable).

The same guarantees as ``store.TrialStore`` (docs/decisions.md, "The trial store"), for a
learning run instead of a trial: an entry is ``<key>.npz`` (the run's curve, ``TransferRun``)
then ``<key>.job.json``, written last, holding the job's identity and the sha256 of the .npz;
the key is a hash of the identity (learner, task, the set's name, labels and every wheel
command's bytes, the seed, the budget, the pose grid). An entry whose record is unreadable or
names another job, or whose .npz is missing, fails its checksum or cannot be decoded, is moved
into ``damaged/`` with one line on stderr and computed again. Several processes may share a
store: each entry is locked while it is computed (``locks.EntryLocks``, as ``TrialStore``), so
one job is never computed by two at once, and a job another process holds is waited for and
read back. The record's checksum is of the very bytes written, never of the file read again.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import sys
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..actions import FragmentSet
from ...files import (DamagedFile, atomic_write, atomic_write_text, make_folder, move_aside, read_json,
                     read_npz, reading, remove_stale_tmp, sha256_of)
from ...locks import EntryLocks
from ...workers import pool_for
from .env import PoseGrid
from .learner import BudgetParams, TransferRun
from .tasks import TransferTask

__all__ = ["LearnJob", "RunStore", "LEARNERS", "set_digest"]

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


class RunStore:
    """``folder/<key>.npz`` + ``<key>.job.json``: one TransferRun per finished LearnJob."""

    def __init__(self, folder: "str | os.PathLike"):
        self.folder = Path(folder)

    def _files(self, job: LearnJob) -> tuple[Path, Path]:
        return self.folder / f"{job.key}.job.json", self.folder / f"{job.key}.npz"

    def load(self, job: LearnJob, read_only: bool = False) -> TransferRun | None:
        """The stored run, or None (not stored; a damaged entry is moved aside first, or left
        where it is with ``read_only``: a status query writes nothing)."""
        record_path, npz = self._files(job)
        if not record_path.exists():
            return None
        try:
            record = read_json(record_path)
            with reading(record_path):
                identity = {k: v for k, v in record.items() if k != "sha256"}
                checksum = record["sha256"]
            if identity != json.loads(json.dumps(job.identity())):
                raise DamagedFile(record_path, "the record does not describe the job of its key")
            if not npz.is_file():
                raise DamagedFile(npz, "missing" if not npz.exists() else "a folder where a file belongs")
            if sha256_of(npz) != checksum:
                raise DamagedFile(npz, "its sha256 differs from the one in the job record")
            arrays = read_npz(npz)
            with reading(npz):
                return TransferRun.from_arrays(arrays)
        except DamagedFile as damage:
            if not read_only:
                move_aside([record_path, npz], str(damage), what="damaged stored learning run")
            return None
        except OSError:
            if read_only:
                return None
            raise

    def save(self, job: LearnJob, run: TransferRun) -> None:
        """The run's arrays first, then the record that makes the entry count as finished; the
        record's sha256 is of the bytes written (another process may replace the file)."""
        record_path, npz = self._files(job)
        make_folder(self.folder)
        buffer = io.BytesIO()
        np.savez(buffer, **run.arrays())
        data = buffer.getvalue()
        atomic_write(npz, lambda f: f.write(data))
        record = {**job.identity(), "sha256": hashlib.sha256(data).hexdigest()}
        atomic_write_text(record_path, json.dumps(record, indent=1, sort_keys=True))

    def run_missing(self, jobs: list[LearnJob], compute: Callable[[LearnJob], TransferRun], *,
                    workers: int | None = None, executor: Executor | None = None,
                    label: str = "runs") -> list[str]:
        """Compute the jobs not stored yet (``compute(job)``, in ``workers`` local processes or
        on ``executor``), storing each as it arrives; progress on stderr. Returns their keys.
        Each job is locked while it runs; a job another process holds is waited for after this
        process's own, then read back (computed here only if its holder stopped first)."""
        remove_stale_tmp(self.folder)
        todo = [j for j in {j.key: j for j in jobs}.values() if self.load(j) is None]
        print(f"  {label}: {len(jobs) - len(todo)} of {len(jobs)} stored, {len(todo)} to run",
              file=sys.stderr, flush=True)
        if not todo:
            return []
        with EntryLocks(self.folder) as locks:
            locks.clear_stale()
            mine, theirs = self._claim(todo, locks)
            done = self._compute(mine, compute, workers, executor, label)
            if theirs:
                print(f"  {label}: waiting for {len(theirs)} run(s) another process is computing in "
                      f"{self.folder}", file=sys.stderr, flush=True)
            while theirs:
                locks.release_all()  # hold no lock while waiting: two processes never wait on each other
                locks.wait(theirs[0].key)
                mine, theirs = self._claim(theirs, locks)
                done += self._compute(mine, compute, workers, executor, label) if mine else []
        return done

    def _claim(self, jobs: list[LearnJob], locks: EntryLocks) -> tuple[list[LearnJob], list[LearnJob]]:
        """(the jobs locked here and still not stored, the jobs another process holds)."""
        mine, theirs = [], []
        for job in jobs:
            if not locks.take(job.key, wait=False):
                theirs.append(job)
            elif self.load(job) is None:
                mine.append(job)
            else:  # another process stored it since we looked
                locks.release(job.key)
        return mine, theirs

    def _compute(self, todo: list[LearnJob], compute, workers, executor, label: str) -> list[str]:
        if not todo:
            return []
        done, started = [], time.perf_counter()
        with pool_for(executor, min(workers or os.cpu_count() or 1, len(todo))) as pool:
            futures = {pool.submit(compute, j): j for j in todo}
            for future in as_completed(futures):
                job = futures[future]
                self.save(job, future.result())
                done.append(job.key)
                rate = len(done) / (time.perf_counter() - started)
                print(f"  {label} {len(done)}/{len(todo)}  {(len(todo) - len(done)) / rate:,.0f} s left  "
                      f"({job.learner}, {job.task.name}, {job.set_name}, source {job.source}, seed {job.seed})",
                      file=sys.stderr, flush=True)
        return done
