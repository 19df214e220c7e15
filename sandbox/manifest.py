"""``MANIFEST.json`` of a results folder: for every file a command wrote there, the command
and the scale that made it, so that a smaller run never replaces a larger one.

``figures/`` holds the paper-scale results. ``python -m sandbox downstream --scale quick
--out figures`` would replace its 10-seed learning curves with a 2-seed smoke test, and
delete base-action GIFs the quick run does not make. ``guard`` refuses that before anything
runs, and ``record`` notes what a finished command wrote. Runs of one kind of command are
compared by ``size``, a number that grows with the computation behind the files (the scale's
rank, or the learned steps of a GIF). ``Destinations`` says, once per command, where each scale
writes by default, and checks the folders and the guard before anything runs.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, is_dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Iterable

from .files import atomic_write_text, check_writable_folder
from .params import A_READING

__all__ = ["guard_maker", "MANIFEST", "SCALE_SIZES", "Destinations", "Producer", "configuration", "guard",
           "refuse_guarded", "record", "read"]

MANIFEST = "MANIFEST.json"
COMMITTED = Path(__file__).resolve().parent.parent / "figures"  # the repository's committed results
SCALE_SIZES = MappingProxyType({"quick": 0, "medium": 1, "paper": 2})  # the size of a named scale


@dataclass(frozen=True)
class Producer:
    """What made a file. kind: the subcommand (reproduce, claims, downstream, gif);
    command: the command line to make it again; scale: its size in words; size: comparable
    between producers of one kind, larger = more computation; config: the effective
    configuration (``configuration``: setting, A's reading, scale, sizes; None in entries
    written before it was recorded)."""

    kind: str
    command: str
    scale: str
    size: float
    config: dict | None = None

    @classmethod
    def of_scale(cls, kind: str, command: str, scale: str, config: dict | None = None) -> "Producer":
        return cls(kind, command, f"{scale} scale", SCALE_SIZES[scale], config)

    def differs_from(self, made: "Producer") -> str:
        """What of the configuration differs from ``made``'s, in words ('' if nothing, or if
        either recorded none): ``sizes.seeds (1; this run: 2)``."""
        if made.config is None or self.config is None:
            return ""
        return ", ".join(f"{key} ({_short(old)}; this run: {_short(new)})"
                         for key, old, new in _differences(made.config, self.config))


def _differences(old: dict, new: dict, prefix: str = "") -> list[tuple[str, object, object]]:
    """(dotted key, old value, new value) of every leaf that differs; a mapping that differs
    as a whole is named as one leaf when its keys differ."""
    out = []
    for key in sorted({*old, *new}):
        a, b = old.get(key), new.get(key)
        if a == b:
            continue
        if isinstance(a, dict) and isinstance(b, dict) and set(a) == set(b):
            out += _differences(a, b, f"{prefix}{key}.")
        else:
            out.append((f"{prefix}{key}", a, b))
    return out


def _short(value) -> str:
    """A configuration value in a few words: a mapping as ``key=value, ...`` sorted by key."""
    if isinstance(value, dict):
        return ", ".join(f"{k}={_short(value[k])}" for k in sorted(value))
    return str(value)


def configuration(setting: str, scale: str, sizes) -> dict:
    """The effective configuration MANIFEST records for a file: the setting (world and eq 14
    reading), A's reading (``params.A_READING``), the scale's name and its sizes (a frozen
    dataclass such as ``ReproduceScale``, or a mapping: trials, episodes, steps, ...), as
    JSON reads it back (tuples become lists), so that a recorded one compares equal."""
    sizes = asdict(sizes) if is_dataclass(sizes) else dict(sizes)
    return json.loads(json.dumps({"setting": setting, "a_reading": dict(A_READING), "scale": scale,
                                  "sizes": sizes}, sort_keys=True))


@dataclass(frozen=True)
class Destinations:
    """Where a command writes, by scale: its ``full`` scale into the committed folder ``out``
    (with its trials in ``store``, not committed); any other scale into ``quick_out`` under
    runs/, with its store inside it. So a quick run never writes into figures/ by default, and
    ``resolve`` refuses it there when asked.

    kind: the subcommand (reproduce, claims, downstream, slider-grid); store=None: the command
    keeps its trials inside ``out``; store_option: the option naming the store.
    """

    kind: str
    full: str
    out: str
    quick_out: str
    store: str | None = None
    quick_store: str = "store"
    store_option: str = "--store"

    def producer(self, scale: str, config: dict | None = None) -> Producer:
        """The maker of a run at the named ``scale`` (sized by the scale's rank)."""
        return Producer.of_scale(self.kind, f"python -m sandbox {self.kind} --scale {scale}", scale, config)

    def out_for(self, scale: str, out: "str | os.PathLike | None" = None) -> Path:
        """``out`` if given, else the default folder of ``scale`` (``out`` or ``quick_out``)."""
        return Path(out if out is not None else (self.out if scale == self.full else self.quick_out))

    def resolve(self, scale: str, out: "str | os.PathLike | None" = None,
                store: "str | os.PathLike | None" = None,
                producer: Producer | None = None, replace: bool = False) -> tuple[Path, Path | None]:
        """(out, store) of a run at ``scale``; given folders win over the defaults. ValueError
        naming the option if a folder cannot be written, or if ``out`` holds files a larger run
        or another configuration made (``guard``; ``producer`` defaults to
        ``self.producer(scale)``). Creates nothing."""
        full = scale == self.full
        out = self.out_for(scale, out)
        check_writable_folder(out)
        if self.store is not None:
            store = Path(store if store is not None else (self.store if full else out / self.quick_store))
            check_writable_folder(store, self.store_option)
        guard(out, producer or self.producer(scale), replace=replace)
        return out, store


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
          option: str = "--out", replace: bool = False) -> None:
    """ValueError naming ``option`` if ``folder`` holds a file (of ``names``, default any) that
    a larger run of the same kind made, or one of another configuration (unless ``replace``):
    the new run would replace or delete it."""
    wanted = None if names is None else set(names)
    for name, made in sorted(read(folder).items()):
        if wanted is not None and name not in wanted:
            continue
        if made.kind != producer.kind or not (Path(folder) / name).exists():
            continue
        if made.size > producer.size:
            raise ValueError(f"{option} {str(folder)!r} holds {name}, made by `{made.command}` "
                             f"({made.scale}); this run ({producer.scale}) would replace it: "
                             f"choose another {option}")
        differs = producer.differs_from(made)
        if differs and not replace:
            raise ValueError(f"{option} {str(folder)!r} holds {name}, made by `{made.command}` "
                             f"with another {differs}; this run would replace it: choose another "
                             f"{option}, or add --replace to regenerate it on purpose")


def guard_maker(path: "str | os.PathLike", producer: Producer | None, option: str = "--out",
                replace: bool = False) -> None:
    """ValueError naming ``option`` if the file at ``path`` is in its folder's MANIFEST and was
    made by another command: another kind, or the same kind with other options (``producer``
    None: a command that never writes MANIFEST files, such as ``actions``). ``replace`` lets a
    producer of the same kind replace it on purpose; another kind never does."""
    path = Path(path)
    made = read(path.parent).get(path.name)
    if made is None or not path.exists():
        return
    if producer is not None and made.kind == producer.kind and (
            replace or (made.command == producer.command and not producer.differs_from(made))):
        return
    hint = " or add --replace" if producer is not None and made.kind == producer.kind else ""
    raise ValueError(f"{option} {str(path)!r} was made by `{made.command}` ({made.scale}); this "
                     f"command would replace it: choose another {option}{hint}")


def refuse_guarded(folder: "str | os.PathLike", option: str = "--out") -> None:
    """ValueError naming ``option`` if ``folder`` holds a MANIFEST.json or lies in the
    repository's committed ``figures/`` (``figures/data/trials`` included): their files come
    only from the commands MANIFEST names, so a command that records nothing there (run,
    sweep, actions) writes elsewhere. Creates nothing."""
    target = Path(folder).absolute()
    if (target / MANIFEST).is_file():
        where = target
    elif target == COMMITTED or COMMITTED in target.parents:
        where = COMMITTED
    else:
        return
    raise ValueError(f"{option} {str(folder)!r} is in {str(where)!r}, whose files come only from the "
                     f"commands its {MANIFEST} names: choose another {option}")


def record(folder: "str | os.PathLike", producer: Producer, paths: Iterable["str | os.PathLike"]) -> Path:
    """Note ``producer`` as the maker of each of ``paths`` (files inside ``folder``) and drop
    the entries of files no longer there; atomic."""
    folder = Path(folder)
    entries = {name: made for name, made in read(folder).items() if (folder / name).exists()}
    for path in paths:
        entries[Path(path).resolve().relative_to(folder.resolve()).as_posix()] = producer
    doc = {"about": "the command, scale and effective configuration that made each file here "
                    "(sandbox/manifest.py)",
           "files": {name: asdict(made) for name, made in sorted(entries.items())}}
    return atomic_write_text(folder / MANIFEST, json.dumps(doc, indent=1) + "\n")
