"""The one results store: finished entries kept the moment they finish, resumable, shared.

It serves every folder of results: the trials (``records.TRIALS``: a TrialSummary keyed by
everything that decides it), ``run --out`` (``records.RUN_TRIALS``: full TrialResults, one run
per folder), the transfer study's learning runs and the downstream comparisons (their kinds
live in their study). The record format and its reader are ``sandbox/records.py``; this
module adds what writes:

- ``save`` writes the data files, then the record (the job and the sha256 of each file),
  each atomically: only an entry with its record counts as finished;
- ``load`` moves a damaged entry into ``<folder>/damaged/`` (timestamped; nothing is deleted)
  with ONE line on stderr naming its files, and gives None, so it is computed again; a record
  without checksums is trusted if its data decode (``add_checksums`` upgrades it on request);
- ``run_missing`` computes what is not stored, in parallel, one lock per entry being computed
  (``locks.EntryLocks``): several processes share a folder, a job another holds is waited for
  and read back; ``hold`` takes the folder's one ``run.lock`` for a folder that holds one run;
- before its first write the store asks ``manifest.may_write``: no store writes into the
  committed figures/ unless its caller says the run is the documented one (``documented``),
  nor through a link into them.

A failed write (a full disk) raises ``files.WriteError`` (one line naming the file) and leaves
every finished entry as it was. docs/results.md says more.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from concurrent.futures import Executor, as_completed
from typing import Callable, Iterable

from .analysis import TrialSummary, summarize
from .experiment import run_trial
from .files import DamagedFile, atomic_write, atomic_write_text, make_folder, move_aside, read_json, remove_stale_tmp, sha256_of
from .locks import EntryLocks
from .manifest import STORE, may_write
from .records import RECORD, TRIALS, Job, Kind, Reader
from .workers import pool_for

__all__ = ["Store", "FolderBusy"]

_RUN_LOCK = "run"  # run.lock: held while a run writes into a folder that holds one run


class FolderBusy(RuntimeError):
    """Another process is writing into the folder."""


class Store(Reader):
    """``folder``'s entries of ``kind`` (records.Kind; default: trials), read and written.

    option: the command-line option naming the folder (in refusals); documented: the caller's
    run is the documented full-scale one, the only writer of the committed figures/."""

    def __init__(self, folder: "str | os.PathLike", kind: Kind = TRIALS, *, option: str = "--store",
                 documented: bool = False):
        super().__init__(folder, kind)
        self.option, self.documented, self._allowed = option, documented, False

    # ------------------------------------------------------------------ reading
    def load(self, job, read_only: bool = False):
        """The stored object of ``job``, or None if it is not stored. A damaged entry is moved
        aside with one line on stderr and is None too; with ``read_only`` (a status query) it
        is left where it is, and an unreadable one is None."""
        try:
            return self.read(job)
        except ValueError as damage:  # DamagedFile, or data of an unknown format
            if not read_only:
                move_aside(self.files(job), damage, what=f"damaged {self.kind.what}")
            return None
        except OSError:  # unreadable (permissions): not stored, as far as we can tell
            if read_only:
                return None
            raise

    # ------------------------------------------------------------------ writing
    def _guard(self) -> None:
        """``manifest.may_write`` on the folder, once (ValueError naming ``option``)."""
        if not self._allowed:
            may_write(self.folder, option=self.option, producer=STORE, documented=self.documented,
                      hint="only the documented full-scale command keeps its store there")
            self._allowed = True

    def save(self, job, stored) -> None:
        """Write the data files, then the record that makes the entry count as finished."""
        self._guard()
        make_folder(self.folder)
        stem = self.folder / self.kind.stem(job)
        written = self.kind.save(stored, stem)
        record_path, *data = self.files(job)
        if isinstance(written, dict):  # bytes to write: the checksum is of the very bytes written
            for part, path in zip(self.kind.parts, data):
                atomic_write(path, lambda f, b=written[part]: f.write(b))
            sums = {part: hashlib.sha256(written[part]).hexdigest() for part in self.kind.parts}
        else:
            sums = {part: sha256_of(path) for part, path in zip(self.kind.parts, data)}
        checksum = sums[self.kind.parts[0]] if self.kind.one_sum else sums
        atomic_write_text(record_path, json.dumps({**job.identity(), "sha256": checksum}, indent=1,
                                                  sort_keys=True))

    def add_checksums(self, jobs: Iterable) -> list[str]:
        """Add the sha256 of the stored files to each of ``jobs``' records written before
        checksums existed (an explicit upgrade: nothing else rewrites a record); their keys."""
        upgraded = []
        for job in jobs:
            record_path, *data = self.files(job)
            if record_path.exists() and "sha256" not in read_json(record_path) and self.load(job) is not None:
                self._guard()
                sums = {part: sha256_of(path) for part, path in zip(self.kind.parts, data)}
                atomic_write_text(record_path, json.dumps(
                    {**job.identity(), "sha256": sums[self.kind.parts[0]] if self.kind.one_sum else sums},
                    indent=1, sort_keys=True))
                upgraded.append(job.key)
        return upgraded

    def hold(self) -> EntryLocks:
        """Hold the folder's ``run.lock`` (``with store.hold():``) for a folder that holds one
        run; FolderBusy if another process holds it. Clears lock files a killed run left."""
        locks = EntryLocks(self.folder)
        locks.clear_stale()
        if not locks.take(_RUN_LOCK, wait=False):
            raise FolderBusy(f"another run is writing into {self.folder}/ (it holds "
                             f"{_RUN_LOCK}.lock): wait for it or choose another --out")
        return locks

    def check_one_run(self, jobs: list[Job]) -> None:
        """ValueError naming the file if the folder holds a trial of another run than
        ``jobs`` (one config and size, one job per seed: ``run --out``): an entry of their
        seeds that holds another job, or any entry of another configuration or size (another
        algorithm, --rr, --setting, resets x steps), whatever its seed, so that ``actions
        --from`` never pools two runs. More seeds of this run are welcome; a damaged entry is
        left to ``load``. Creates nothing."""
        wanted = {job.seed: job.identity() for job in jobs}
        by_seed = {job.seed: job for job in jobs}
        sources = {self.files(job)[0]: job.seed for job in jobs}
        if self.folder.is_dir():
            for path in sorted(self.folder.glob(f"*_seed*{RECORD}")):
                sources.setdefault(path, None)
        for seed, job in by_seed.items():
            record, _, js = self.files(job)
            if not record.exists() and js.exists():
                sources[js] = seed  # a trial stored before records existed
        some = next(iter(wanted.values()))
        for source, seed in sources.items():
            if not source.is_file():
                continue  # absent, or a folder where the file belongs: moved aside when reached
            try:
                stored = read_json(source)
                stored = ({k: v for k, v in stored.items() if k != "sha256"} if source.name.endswith(RECORD)
                          else {**wanted[seed], **{k: stored[k] for k in
                                ("config", "resets", "steps_per_reset", "seed", "sample_every")}})
            except (DamagedFile, KeyError, TypeError, AttributeError, OSError):
                continue  # damaged: moved aside and computed again when the run reaches it
            mine = wanted[seed] if seed is not None else {**some, "seed": stored.get("seed")}
            why = _difference(stored, mine)
            if why:
                raise ValueError(f"--out already holds {str(source)!r}, a trial of another run "
                                 f"({why}): a folder holds one run; choose another --out or move "
                                 f"that trial away")

    # ------------------------------------------------------------------ computing
    def run_missing(self, jobs: list, compute: Callable | None = None, *, workers: int | None = None,
                    executor: Executor | None = None, on_trial: Callable | None = None,
                    label: str = "trials") -> list[str]:
        """Compute the jobs not stored yet, in parallel; store each the moment it arrives.

        ``compute(job)`` (default: run the trial and summarize it) runs on ``executor`` (any
        concurrent.futures.Executor, e.g. a Dask cluster's) or on ``workers`` local processes.
        Progress on stderr (``label``: what the entries are; the kind's ``describe`` and
        ``steps``); ``on_trial(job, stored)`` after each store. Returns the keys computed.

        Damaged entries count as missing. Each job is locked while it runs: a job another
        process is computing is waited for and loaded, after this process's own jobs."""
        compute = compute or _run_job
        remove_stale_tmp(self.folder)
        jobs = list({j.key: j for j in jobs}.values())
        todo = [j for j in jobs if self.load(j) is None]
        print(f"  {label}: {len(jobs) - len(todo)} of {len(jobs)} stored, {len(todo)} to run",
              file=sys.stderr, flush=True)
        if not todo:
            return []
        self._guard()
        run = (compute, workers, executor, on_trial, label)
        with EntryLocks(self.folder) as locks:
            locks.clear_stale()  # left by a run killed with kill -9
            mine, theirs = self._claim(todo, locks)
            computed = self._compute(mine, *run)
            if theirs:
                print(f"  {label}: waiting for {len(theirs)} another process is computing in "
                      f"{self.folder}", file=sys.stderr, flush=True)
            while theirs:
                locks.release_all()  # hold no lock while waiting: two processes never wait on each other
                locks.wait(theirs[0].key)
                mine, theirs = self._claim(theirs, locks)  # mine: a holder stopped before storing
                computed += self._compute(mine, *run) if mine else []
        return computed

    def _claim(self, jobs: list, locks: EntryLocks) -> tuple[list, list]:
        """(the jobs locked here and still not stored, the jobs another process holds)."""
        mine, theirs = [], []
        for job in jobs:
            if not locks.take(job.key, wait=False):
                theirs.append(job)
            elif not self.files(job)[0].exists():  # still no record
                mine.append(job)
            else:  # another process stored it since we looked
                locks.release(job.key)
        return mine, theirs

    def _compute(self, jobs: list, compute, workers, executor, on_trial, label) -> list[str]:
        """Run ``jobs`` (none of them stored) and store each; the keys computed."""
        if not jobs:
            return []
        steps = self.kind.steps
        weights = [steps(j) if steps else 1 for j in jobs]
        total, done_weight, computed = sum(weights), 0, []
        started = time.perf_counter()
        with pool_for(executor, min(workers or os.cpu_count() or 1, len(jobs))) as pool:
            futures = {pool.submit(compute, j): (j, w) for j, w in zip(jobs, weights)}
            for future in as_completed(futures):
                job, w = futures[future]
                stored = future.result()
                self.save(job, stored)
                computed.append(job.key)
                done_weight += w
                rate = done_weight / (time.perf_counter() - started)
                per = f"  {rate:,.0f} steps/s" if steps else ""
                print(f"  {label} {len(computed)}/{len(jobs)}{per}  {(total - done_weight) / rate:,.0f} s left  "
                      f"({self.kind.describe(job)})", file=sys.stderr, flush=True)
                if on_trial is not None:
                    on_trial(job, stored)
        return computed


def _difference(stored: dict, wanted: dict) -> str:
    """What differs between two trial identities, in words ('' if nothing)."""
    if (stored.get("resets"), stored.get("steps_per_reset")) != (wanted["resets"], wanted["steps_per_reset"]):
        return (f"{stored.get('resets')} x {stored.get('steps_per_reset')} steps (resets x "
                f"steps_per_reset); this run is {wanted['resets']} x {wanted['steps_per_reset']}")
    if json.dumps(stored.get("config"), sort_keys=True) != json.dumps(wanted["config"], sort_keys=True):
        return "another configuration: world or explorer parameters differ, e.g. another --setting"
    if stored != wanted:
        return "another seed or sampling"
    return ""


def _run_job(job: Job) -> TrialSummary:
    """Worker side: run the trial and hand back only its compact summary."""
    return summarize(run_trial(job.config, job.seed, job.resets, job.steps_per_reset,
                               sample_every=job.sample_every))
