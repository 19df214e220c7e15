"""The folder of ``python -m sandbox run --out``: checksummed, locked and resumable.

It keeps the full ``TrialResult`` of each seed (U_I, poses, lineage: what ``actions --from``
and the notebooks read), with the same guarantees as the trial store (sandbox/store.py):

- an entry is ``<name>_seed<k>.npz`` + ``.json`` (``TrialResult.save``), then the record
  ``<name>_seed<k>.job.json``, written last: the job (``store.Job.identity``: config, seed,
  sizes) and the sha256 of both files. Only an entry with a record counts as finished;
- a run skips its finished entries, so the same command after a Ctrl-C or a kill recomputes
  nothing finished;
- an entry whose record is unreadable, whose files fail their checksum or cannot be decoded
  is moved into ``damaged/`` (one line on stderr) and computed again;
- a folder holds one run: an entry of another job (another size, world or explorer, under
  any file name) is refused before anything is computed, and a second process writing into
  the folder at the same time is refused (``run.lock``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .experiment import Config, TrialResult
from .files import DamagedFile, atomic_write_text, move_aside, read_json, sha256_of
from .locks import EntryLocks
from .store import Job

__all__ = ["RunFolder", "FolderBusy", "trial_stem"]

_LOCK = "run"  # run.lock: held while a run writes into the folder


class FolderBusy(RuntimeError):
    """Another process is writing into the folder."""


def trial_stem(name: str, seed: int) -> str:
    """``<name>_seed<k>``: the file name (without suffix) of a trial in ``run --out``."""
    safe = "".join(ch if ch.isalnum() or ch in "=._-" else "_" for ch in name)
    return f"{safe}_seed{seed}"


@dataclass(frozen=True)
class RunFolder:
    """The trials of one run (one config and size) in ``folder``, one entry per seed."""

    folder: Path
    config: Config
    resets: int
    steps_per_reset: int

    def job(self, seed: int) -> Job:
        return Job(self.config, seed, self.resets, self.steps_per_reset)

    def _stem(self, seed: int) -> Path:
        return self.folder / trial_stem(self.config.name, seed)

    def _files(self, seed: int) -> tuple[Path, Path, Path]:
        """(record, .npz, .json) of ``seed``'s entry."""
        stem = self._stem(seed)
        return (stem.with_name(stem.name + ".job.json"), stem.with_name(stem.name + ".npz"),
                stem.with_name(stem.name + ".json"))

    def check(self, seeds) -> None:
        """ValueError naming the file if the folder holds a trial of another run: an entry of
        ``seeds`` that holds another job, or any entry of another configuration or size
        (another algorithm, --rr, --setting, resets x steps), whatever its seed, so that
        ``actions --from`` never pools two runs. More seeds of this run are welcome. Creates
        nothing."""
        wanted = {seed: self.job(seed).identity() for seed in seeds}
        sources = {self._files(seed)[0]: seed for seed in wanted}
        if self.folder.is_dir():
            for path in sorted(self.folder.glob("*_seed*.job.json")):
                sources.setdefault(path, None)
        for seed in wanted:
            record, _, js = self._files(seed)
            if not record.exists() and js.exists():
                sources[js] = seed  # a trial stored before records existed
        for source, seed in sources.items():
            if not source.is_file():
                continue  # absent, or a folder where the file belongs: moved aside when reached
            try:
                stored = read_json(source)
                stored = _job_of(stored) if source.name.endswith(".job.json") else {
                    **self.job(seed).identity(), "config": stored["config"],
                    "resets": stored["resets"], "steps_per_reset": stored["steps_per_reset"],
                    "seed": stored["seed"], "sample_every": stored["sample_every"]}
                if not isinstance(stored, dict):
                    continue
            except (DamagedFile, KeyError, TypeError, OSError):
                continue  # damaged: moved aside and computed again when the run reaches it
            mine = wanted[seed] if seed is not None else {**self.job(0).identity(),
                                                          "seed": stored.get("seed")}
            why = _difference(stored, mine)
            if why:
                raise ValueError(f"--out already holds {str(source)!r}, a trial of another run "
                                 f"({why}): a folder holds one run; choose another --out or move "
                                 f"that trial away")

    def finished(self, seed: int) -> TrialResult | None:
        """The stored trial of ``seed``, or None if it must be computed (a damaged entry is
        moved aside, one line on stderr; an entry without its record is computed again)."""
        record, npz, js = self._files(seed)
        if not record.exists():
            return None
        try:
            stored = read_json(record)
            if _difference(_job_of(stored), self.job(seed).identity()):
                raise DamagedFile(record, "it names another job")
            for path, kind in ((npz, "npz"), (js, "json")):
                if not path.exists() or sha256_of(path) != stored["sha256"][kind]:
                    raise DamagedFile(path, "missing, or its sha256 differs from its record's")
            return TrialResult.load(self._stem(seed))
        except (DamagedFile, KeyError, TypeError) as error:
            move_aside([record, npz, js], str(error))
            return None

    def save(self, result: TrialResult) -> None:
        """Store the trial, then the record that makes it count as finished (atomic each)."""
        record, npz, js = self._files(result.seed)
        result.save(self._stem(result.seed))
        identity = self.job(result.seed).identity()
        atomic_write_text(record, json.dumps(
            {**identity, "sha256": {"npz": sha256_of(npz), "json": sha256_of(js)}},
            indent=1, sort_keys=True))

    def lock(self) -> EntryLocks:
        """Hold ``run.lock`` for the run (``with folder.lock():``); FolderBusy if another
        process holds it. Clears lock files a killed run left."""
        locks = EntryLocks(self.folder)
        locks.clear_stale()
        if not locks.take(_LOCK, wait=False):
            raise FolderBusy(f"another run is writing into {self.folder}/ (it holds "
                             f"{_LOCK}.lock): wait for it or choose another --out")
        return locks


def _job_of(record: dict) -> dict:
    return {k: v for k, v in record.items() if k != "sha256"}


def _difference(stored: dict, wanted: dict) -> str:
    """What differs between two job identities, in words ('' if nothing)."""
    if (stored.get("resets"), stored.get("steps_per_reset")) != (wanted["resets"], wanted["steps_per_reset"]):
        return (f"{stored.get('resets')} x {stored.get('steps_per_reset')} steps (resets x "
                f"steps_per_reset); this run is {wanted['resets']} x {wanted['steps_per_reset']}")
    if json.dumps(stored.get("config"), sort_keys=True) != json.dumps(wanted["config"], sort_keys=True):
        return "another configuration: world or explorer parameters differ, e.g. another --setting"
    if stored != wanted:
        return "another seed or sampling"
    return ""
