"""A folder of finished trials, keyed by everything that decides their result.

A trial is fully determined by its config, its seed and its size; the key is a hash of exactly
those, and the job is written beside it and checked again on load. Each trial is stored the
moment it finishes (atomic writes), so an interrupted run resumes and recomputes nothing.

Record format
-------------
An entry is ``<key>.npz`` + ``<key>.json`` (one TrialSummary), then the job record
``<key>.job.json``, written last, which makes the entry count as finished::

    {"format": 1, "config": {...}, "seed": 0, "resets": 200, "steps_per_reset": 50000,
     "sample_every": 10,                               <- the job: what the key hashes
     "sha256": {"npz": "<hex>", "json": "<hex>"}}      <- content checksums of the two files

The key hashes the job alone. A record without "sha256" (written before checksums existed) is
trusted if its summary loads; reading never rewrites it, ``add_checksums`` does on request.

Damage policy: nothing lost, nothing silently wrong
---------------------------------------------------
An entry whose record is unreadable or names another job, whose .npz or .json is missing,
fails its checksum or cannot be decoded is moved into ``<store>/damaged/`` (timestamped;
nothing is deleted), reported in ONE line on stderr naming its files, and counts as
missing, so ``run_missing`` computes it again. A failed write (a full disk) raises
``files.WriteError`` (one line naming the file) and leaves every finished entry as it was.
``run_missing`` first removes the temporary files of writers killed long ago
(``files.remove_stale_tmp``).

Several processes may share one store (a lock per entry): docs/decisions.md, "The trial store".
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from .analysis import TrialSummary, summarize
from .experiment import SAMPLE_EVERY, Config, run_trial
from .files import (DamagedFile, atomic_write_text, make_folder, move_aside, read_json, remove_stale_tmp,
                    sha256_of)
from .locks import EntryLocks
from .workers import pool_for

__all__ = ["Job", "TrialStore"]

_FORMAT = 1  # bump when the stored summary changes meaning


@dataclass(frozen=True)
class Job:
    """One trial to run: its config, seed and size."""

    config: Config
    seed: int
    resets: int
    steps_per_reset: int
    sample_every: int = SAMPLE_EVERY

    def identity(self) -> dict:
        """Everything that decides the result (the name is a label, but kept: it names files)."""
        return {"format": _FORMAT, "config": self.config.to_dict(), "seed": self.seed,
                "resets": self.resets, "steps_per_reset": self.steps_per_reset,
                "sample_every": self.sample_every}

    @property
    def key(self) -> str:
        text = json.dumps(self.identity(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


class TrialStore:
    """``folder/<key>.npz`` + ``.json``: one TrialSummary per finished job."""

    def __init__(self, folder: "str | Path"):
        self.folder = Path(folder)

    def _path(self, job: Job) -> Path:
        return self.folder / job.key

    def _files(self, job: Job) -> tuple[Path, Path, Path]:
        """The entry's job record, .npz and .json (the record first: it is moved first)."""
        path = self._path(job)
        return (path.with_name(path.name + ".job.json"), path.with_name(path.name + ".npz"),
                path.with_name(path.name + ".json"))

    def load(self, job: Job, read_only: bool = False) -> TrialSummary | None:
        """The stored summary of this job, or None if it is not stored.

        A damaged entry is moved aside with one line on stderr and is None too (module
        docstring); with ``read_only`` (a status query) it is left where it is.
        """
        record_path, npz, js = self._files(job)
        if not record_path.exists():
            return None  # not stored (or interrupted before its record: it will be rewritten)
        try:
            record = read_json(record_path)
            summary = self._verified(job, record)
        except ValueError as damage:  # files.DamagedFile, or a summary of an unknown format
            if not read_only:
                move_aside([record_path, npz, js], damage, what="damaged stored trial")
            return None
        except OSError:  # unreadable (permissions): not stored, as far as we can tell
            if read_only:
                return None
            raise
        return summary

    def _verified(self, job: Job, record) -> TrialSummary:
        """The summary of an entry whose record is ``record``, checked against the job and
        the checksums; DamagedFile naming the file that fails."""
        record_path, npz, js = self._files(job)
        identity = {k: v for k, v in record.items() if k != "sha256"} if isinstance(record, dict) else record
        if identity != json.loads(json.dumps(job.identity())):
            raise DamagedFile(record_path, "the record does not describe the job of its key")
        for path in (npz, js):
            if not path.is_file():
                raise DamagedFile(path, "missing" if not path.exists() else "a folder where a file belongs")
        checksums = record.get("sha256")
        if checksums is not None:
            for kind, path in (("npz", npz), ("json", js)):
                if not isinstance(checksums, dict) or sha256_of(path) != checksums.get(kind):
                    raise DamagedFile(path, "its sha256 differs from the one in the job record")
        return TrialSummary.load(npz)

    def add_checksums(self, jobs: Iterable[Job]) -> list[str]:
        """Add the sha256 of the stored files to each of ``jobs``' records written before
        checksums existed (an explicit upgrade: nothing else rewrites a record); their keys."""
        upgraded = []
        for job in jobs:
            record_path = self._files(job)[0]
            if record_path.exists() and "sha256" not in read_json(record_path) and self.load(job) is not None:
                self._write_record(job)
                upgraded.append(job.key)
        return upgraded

    def _write_record(self, job: Job) -> None:
        """The job record: the job and the sha256 of the stored .npz and .json (atomic)."""
        record_path, npz, js = self._files(job)
        record = {**job.identity(), "sha256": {"npz": sha256_of(npz), "json": sha256_of(js)}}
        atomic_write_text(record_path, json.dumps(record, indent=1, sort_keys=True))

    def save(self, job: Job, summary: TrialSummary) -> None:
        """Store the summary first, then the job record that makes it count as finished."""
        make_folder(self.folder)
        summary.save(self._path(job))
        self._write_record(job)

    def load_all(self, jobs: list[Job], hint: str = "") -> list[TrialSummary]:
        """The stored summary of every job, in order; FileNotFoundError naming the first one
        missing (and ``hint``: the command that would run it)."""
        out = []
        for job in jobs:
            summary = self.load(job)
            if summary is None:
                raise FileNotFoundError(f"trial {job.config.name!r} seed {job.seed} is not stored in "
                                        f"{self.folder}{': ' + hint if hint else ''}")
            out.append(summary)
        return out

    def __contains__(self, job: Job) -> bool:
        return self.load(job) is not None

    def run_missing(self, jobs: list[Job], *, workers: int | None = None,
                    executor: Executor | None = None,
                    on_trial: Callable[[Job, TrialSummary], None] | None = None) -> list[str]:
        """Run the jobs not stored yet, in parallel; store each summary the moment it arrives.

        Runs on ``executor`` (any concurrent.futures.Executor, e.g. a Dask cluster's) or on
        ``workers`` local processes. Prints progress to stderr; calls ``on_trial`` after each
        store. Returns the keys of the jobs it computed.

        Damaged entries count as missing; old records get their checksums. Each job is locked
        while it runs: a job another process is computing is waited for and loaded, after
        this process's own jobs (module docstring).
        """
        remove_stale_tmp(self.folder)
        jobs = [j for j in {j.key: j for j in jobs}.values() if self.load(j) is None]
        with EntryLocks(self.folder) as locks:
            locks.clear_stale()  # left by a run killed with kill -9
            mine, theirs = self._claim(jobs, locks)
            computed = self._compute(mine, workers, executor, on_trial)
            if theirs:
                print(f"  waiting for {len(theirs)} trial(s) another process is computing in "
                      f"{self.folder}", file=sys.stderr, flush=True)
            while theirs:
                locks.release_all()  # hold no lock while waiting: two processes never wait on each other
                locks.wait(theirs[0].key)
                mine, theirs = self._claim(theirs, locks)  # mine: a holder stopped before storing
                computed += self._compute(mine, workers, executor, on_trial) if mine else []
        return computed

    def _claim(self, jobs: list[Job], locks: "EntryLocks") -> tuple[list[Job], list[Job]]:
        """Lock what no other process holds: (the jobs locked and still missing, the jobs
        another process holds)."""
        mine, theirs = [], []
        for job in jobs:
            if not locks.take(job.key, wait=False):
                theirs.append(job)
            elif not self._files(job)[0].exists():  # still no record (run_missing just looked)
                mine.append(job)
            else:  # another process stored it since we looked
                locks.release(job.key)
        return mine, theirs

    def _compute(self, jobs: list[Job], workers: int | None, executor: Executor | None,
                 on_trial: Callable[[Job, TrialSummary], None] | None) -> list[str]:
        """Run ``jobs`` (none of them stored) and store each; the keys computed."""
        print(f"  {len(jobs)} trials to run", file=sys.stderr, flush=True)
        if not jobs:
            return []
        steps = [j.resets * j.steps_per_reset for j in jobs]
        total, done_steps, computed = sum(steps), 0, []
        started = time.perf_counter()
        with pool_for(executor, min(workers or os.cpu_count() or 1, len(jobs))) as pool:
            futures = {pool.submit(_run_job, j): (j, n) for j, n in zip(jobs, steps)}
            for future in as_completed(futures):
                job, n = futures[future]
                summary = future.result()
                self.save(job, summary)
                computed.append(job.key)
                done_steps += n
                rate = done_steps / (time.perf_counter() - started)
                print(f"  trials {len(computed)}/{len(jobs)}  {rate:,.0f} steps/s  "
                      f"{(total - done_steps) / rate:,.0f} s left  ({job.config.name}, seed {job.seed})",
                      file=sys.stderr, flush=True)
                if on_trial is not None:
                    on_trial(job, summary)
        return computed


def _run_job(job: Job) -> TrialSummary:
    """Worker side: run the trial and hand back only its compact summary."""
    return summarize(run_trial(job.config, job.seed, job.resets, job.steps_per_reset,
                               sample_every=job.sample_every))
