"""A folder of finished trials, keyed by everything that decides their result.

A trial is fully determined by its config (algorithm and world parameters), its seed and its
size (resets, steps per reset, pose sampling). The key is a hash of exactly those, so a
stored trial is reused only for the same job, and the job is written beside it and checked
again on load. Each trial is stored the moment it finishes (atomic writes), so an
interrupted reproduction resumes where it stopped and recomputes nothing finished.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .analysis import TrialSummary, summarize
from .experiment import SAMPLE_EVERY, Config, run_trial
from .files import atomic_write_text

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

    def load(self, job: Job) -> TrialSummary | None:
        """The stored summary of this job, or None if absent or stored for another job."""
        path = self._path(job)
        identity = path.with_name(path.name + ".job.json")
        if not identity.exists() or not path.with_suffix(".npz").exists():
            return None
        if json.loads(identity.read_text()) != json.loads(json.dumps(job.identity())):
            return None
        return TrialSummary.load(path)

    def save(self, job: Job, summary: TrialSummary) -> None:
        """Store the summary first, then the job record that makes it count as finished."""
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self._path(job)
        summary.save(path)
        identity = path.with_name(path.name + ".job.json")
        atomic_write_text(identity, json.dumps(job.identity(), indent=1, sort_keys=True))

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
        """
        jobs = [j for j in {j.key: j for j in jobs}.values() if j not in self]
        print(f"  {len(jobs)} trials to run", file=sys.stderr, flush=True)
        if not jobs:
            return []
        steps = [j.resets * j.steps_per_reset for j in jobs]
        total, done_steps, computed = sum(steps), 0, []
        started = time.perf_counter()
        own = executor is None
        pool = executor or ProcessPoolExecutor(max_workers=min(workers or os.cpu_count() or 1, len(jobs)))
        try:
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
        finally:
            if own:
                pool.shutdown(wait=True, cancel_futures=True)
        return computed


def _run_job(job: Job) -> TrialSummary:
    """Worker side: run the trial and hand back only its compact summary."""
    return summarize(run_trial(job.config, job.seed, job.resets, job.steps_per_reset,
                               sample_every=job.sample_every))
