"""The trials a base action set is made from and what ``python -m sandbox actions`` writes:
``trial_files`` (find them in a folder), ``load_trials`` (load and check them) and ``check_out``
(a writable output path); the GIF of a set's base actions is ``gif.py``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Sequence

from ...analysis import TrialSummary
from ...experiment import TrialResult
from ...files import DamagedFile, read_json
from ...manifest import may_write
from ...params import A_READING
from ...records import RECORD, TRIALS, check_checksums

_TRIAL_FORMAT = "sandbox.TrialResult/1"  # what TrialResult.save writes into its .json
_SUMMARY_FORMAT = "sandbox.TrialSummary/2"  # a stored summary that keeps its final U_I


def trial_files(folder: "str | os.PathLike", seed: int | None = None,
                name: str | None = None, discard: str | None = None) -> list[Path]:
    """The trials in ``folder``: every ``*.json`` in it that ``TrialResult.save`` wrote
    (``python -m sandbox run --out``) or that a trial store holds as a summary with its final
    U_I (``figures/data/trials``), with its ``.npz`` beside it, sorted by name; only those of
    ``seed`` and of the config ``name`` if given (a store holds every configuration: there
    ``name`` defaults to "A", and only the trials of the discard reading ``discard``, by
    default A's, ``params.A_READING``, are taken). Returns the paths without suffix. Raises ValueError naming
    ``--from`` (or ``--seed``) when there is none, and naming the file when a trial is
    damaged: a .json beside an .npz that is not JSON, or a trial's .json without its .npz."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"--from must be a folder of trial results, got {str(folder)!r} (no such folder)")
    found, seeds, other_readings = [], set(), set()
    for path in sorted(folder.glob("*.json")):
        stem = path.with_name(path.name[: -len(".json")])
        has_npz = stem.with_name(stem.name + ".npz").is_file()
        try:
            meta = read_json(path)
        except DamagedFile as damage:
            if has_npz:  # a trial's own .json: never skip it silently
                raise ValueError(f"--from holds a damaged trial: {damage}") from None
            continue  # some other file
        except OSError:
            continue
        kind = meta.get("format") if isinstance(meta, dict) else None
        if kind not in (_TRIAL_FORMAT, _SUMMARY_FORMAT):
            continue
        if not has_npz:
            raise ValueError(f"--from holds a damaged trial: {str(path)!r} has no "
                             f"{stem.name + '.npz'!r} beside it")
        wanted = name if name is not None or kind == _TRIAL_FORMAT else "A"
        if wanted is not None and meta.get("name") != wanted and \
                meta.get("config", {}).get("name") != wanted:
            continue
        reading = meta.get("explorer", {}).get("discard")
        if kind == _SUMMARY_FORMAT and reading != (discard or A_READING["discard"]):
            other_readings.add(str(reading))  # a store holds A under other readings: never pooled
            continue
        seeds.add(meta.get("seed"))
        if seed is None or meta.get("seed") == seed:
            found.append(stem)
    if not seeds and other_readings:
        raise ValueError(f"--discard {discard or A_READING['discard']}: {str(folder)!r} holds no A trial "
                         f"of that reading (it holds: {', '.join(sorted(other_readings))})")
    if not seeds:
        raise ValueError(f"--from must hold trial results (<name>_seed<k>.json + .npz from "
                         f"'python -m sandbox run --out'), found none in {str(folder)!r}")
    if not found:
        raise ValueError(f"--seed {seed} matches no trial in {str(folder)!r} "
                         f"(seeds there: {', '.join(str(s) for s in sorted(seeds))})")
    return found


def load_trials(files: Sequence) -> list:
    """Load each path of ``trial_files`` (a TrialResult, or a TrialSummary from a store, checked
    against the sha256 in its job record); a broken trial, or trials of different worlds or
    sizes (resets x steps_per_reset) pooled together, is a ValueError naming ``--from``."""
    results = []
    for stem in files:
        try:
            meta = read_json(f"{stem}.json")
            load = TrialSummary.load if meta.get("format") == _SUMMARY_FORMAT else TrialResult.load
            _check_store_record(Path(stem))
            results.append(load(stem))
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
            raise ValueError(f"--from holds a trial that cannot be read: {str(stem)!r}.json/.npz "
                             f"({type(error).__name__}: {error})") from None
    worlds = {json.dumps(r.config.world.to_dict(), sort_keys=True) for r in results}
    if len(worlds) > 1:
        raise ValueError(f"--from pools trials of {len(worlds)} different worlds: pick one "
                         f"setting's trials (--seed, or a folder of one run)")
    sizes = {}  # (resets, steps_per_reset) -> the first file of that size
    for stem, r in zip(files, results):
        sizes.setdefault((int(r.resets), int(r.steps_per_reset)), stem)
    if len(sizes) > 1:
        shown = "; ".join(f"{a} x {b} in {str(stem)!r}" for (a, b), stem in sizes.items())
        raise ValueError(f"--from pools trials of {len(sizes)} different sizes (resets x "
                         f"steps_per_reset: {shown}): pick trials of one size (--seed, or a "
                         f"folder of one run)")
    return results


def _check_store_record(stem: Path) -> None:
    """A store's entry (its record ``<stem>.job.json`` beside it) must match the sha256 its
    record holds for its .npz and .json (the one record format, sandbox/records.py);
    DamagedFile naming the file if not."""
    record = stem.with_name(stem.name + RECORD)
    if record.exists():
        check_checksums(read_json(record), {p: stem.with_name(f"{stem.name}.{p}") for p in TRIALS.parts})


def check_out(path: "str | os.PathLike", option: str = "--out") -> Path:
    """Make sure a file can be written at ``path`` (its folder exists and is writable, or could
    be created: the write creates it); ValueError otherwise. Creates nothing."""
    return may_write(path, option=option, file=True)  # nor into a MANIFEST folder (run records nothing there)

