"""``MANIFEST.json`` of a results folder: for every file a command wrote there, the command
and the scale that made it, so that a smaller run never replaces a larger one.

``figures/`` holds the paper-scale results. ``python -m sandbox downstream --scale quick
--out figures`` would replace its 10-seed learning curves with a 2-seed smoke test, and
delete base-action GIFs the quick run does not make. ``guard`` refuses that before anything
runs, and ``record`` notes what a finished command wrote. Runs of one kind of command are
compared by ``size``, a number that grows with the computation behind the files (the scale's
rank, or the learned steps of a GIF).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Iterable

from .files import atomic_write_text

__all__ = ["MANIFEST", "SCALE_SIZES", "Producer", "guard", "record", "read"]

MANIFEST = "MANIFEST.json"
SCALE_SIZES = MappingProxyType({"quick": 0, "medium": 1, "paper": 2})  # the size of a named scale


@dataclass(frozen=True)
class Producer:
    """What made a file. kind: the subcommand (reproduce, claims, downstream, gif);
    command: the command line to make it again; scale: its size in words; size: comparable
    between producers of one kind, larger = more computation."""

    kind: str
    command: str
    scale: str
    size: float

    @classmethod
    def of_scale(cls, kind: str, command: str, scale: str) -> "Producer":
        return cls(kind, command, f"{scale} scale", SCALE_SIZES[scale])


def read(folder: "str | os.PathLike") -> dict[str, Producer]:
    """The manifest of ``folder``: file name (relative to the folder) -> its producer; empty
    when there is none. A damaged manifest is a ValueError naming it."""
    path = Path(folder) / MANIFEST
    if not path.exists():
        return {}
    try:
        entries = json.loads(path.read_text())["files"]
        return {name: Producer(**entry) for name, entry in entries.items()}
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{path} cannot be read ({type(error).__name__}: {error}); "
                         f"move it aside to write into {folder}") from None


def guard(folder: "str | os.PathLike", producer: Producer, names: Iterable[str] | None = None,
          option: str = "--out") -> None:
    """ValueError naming ``option`` if ``folder`` holds a file (of ``names``, default any) that
    a larger run of the same kind made: the new run would replace or delete it."""
    wanted = None if names is None else set(names)
    for name, made in sorted(read(folder).items()):
        if wanted is not None and name not in wanted:
            continue
        if made.kind == producer.kind and made.size > producer.size and (Path(folder) / name).exists():
            raise ValueError(f"{option} {str(folder)!r} holds {name}, made by `{made.command}` "
                             f"({made.scale}); this run ({producer.scale}) would replace it: "
                             f"choose another {option}")


def record(folder: "str | os.PathLike", producer: Producer, paths: Iterable["str | os.PathLike"]) -> Path:
    """Note ``producer`` as the maker of each of ``paths`` (files inside ``folder``) and drop
    the entries of files no longer there; atomic."""
    folder = Path(folder)
    entries = {name: made for name, made in read(folder).items() if (folder / name).exists()}
    for path in paths:
        entries[Path(path).resolve().relative_to(folder.resolve()).as_posix()] = producer
    doc = {"about": "the command and scale that made each file here (sandbox/manifest.py)",
           "files": {name: asdict(made) for name, made in sorted(entries.items())}}
    return atomic_write_text(folder / MANIFEST, json.dumps(doc, indent=1) + "\n")
