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
import math
import numbers
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Iterable

from .files import atomic_write_text, check_path, why_unwritable
from .limits import DT
from .params import A_READING
from .scales import RANKS, to_dict

__all__ = ["MANIFEST", "Destinations", "Producer", "configuration", "guard",
           "record", "read", "may_write", "resolved", "REPOSITORY", "COMMITTED", "STORE"]

MANIFEST = "MANIFEST.json"
REPOSITORY = Path(__file__).resolve().parent.parent  # default folders are relative to it
COMMITTED = REPOSITORY / "figures"  # the repository's committed results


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
        return cls(kind, command, f"{scale} scale", RANKS[scale], config)

    def differs_from(self, made: "Producer") -> str:
        """What of the configuration differs from ``made``'s, in words ('' if nothing, or if
        either recorded none): ``sizes.seeds (1; this run: 2)``."""
        if made.config is None or self.config is None:
            return ""
        return ", ".join(f"{key} ({_short(old)}; this run: {_short(new)})"
                         for key, old, new in _differences(made.config, self.config))


STORE = Producer("store", "a results store (sandbox/store.py)", "any", 0.0)  # may_write: a store's folder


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
    reading), A's reading (``params.A_READING``), the scale's name and its sizes (a record of
    a ``scales.ScaleTable`` such as ``ReproduceScale``, a GIF's request, or a mapping), as
    JSON reads it back (``scales.to_dict``), so that a recorded one compares equal."""
    return json.loads(json.dumps({"setting": setting, "a_reading": dict(A_READING), "scale": scale,
                                  "sizes": to_dict(sizes)}, sort_keys=True))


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
        """``out`` if given (relative to the working folder, as the user typed it), else the
        default folder of ``scale`` (``out`` or ``quick_out``) in the repository, wherever
        the command runs from."""
        if out is not None:
            return Path(out)
        return REPOSITORY / (self.out if scale == self.full else self.quick_out)

    def _store_for(self, scale: str, out: Path, store: "str | os.PathLike | None") -> Path | None:
        if self.store is None:
            return None
        if store is not None:
            return Path(store)
        return REPOSITORY / self.store if scale == self.full else out / self.quick_store

    def documented(self, scale: str, out: Path, store: Path | None) -> bool:
        """Is this the documented full-scale run: the full scale, into its default folders?"""
        if scale != self.full:
            return False
        default = self.out_for(scale), self._store_for(scale, self.out_for(scale), None)
        return (resolved(out) == resolved(default[0])
                and (store is None or resolved(store, self.store_option) == resolved(default[1])))

    def resolve(self, scale: str, out: "str | os.PathLike | None" = None,
                store: "str | os.PathLike | None" = None,
                producer: Producer | None = None, replace: bool = False,
                read_only: bool = False) -> tuple[Path, Path | None]:
        """(out, store) of a run at ``scale``; given folders win over the defaults. ValueError
        naming the option if a folder cannot be written or may not be written (``may_write``:
        the committed figures/ take only the documented full-scale run; ``out`` must not hold
        files a larger run or another configuration made; ``producer`` defaults to
        ``self.producer(scale)``). ``read_only``: a query that writes nothing (only the names
        are checked). Creates nothing."""
        out = self.out_for(scale, out)
        store = self._store_for(scale, out, store)
        check_path(out)
        if store is not None:
            check_path(store, self.store_option)
        if read_only:
            return out, store
        _writable(out, "--out")
        if store is not None:
            _writable(store, self.store_option)
        documented = self.documented(scale, out, store)
        maker = producer or self.producer(scale)
        hint = f"`python -m sandbox {self.kind} --scale {self.full}`, into its default folders"
        may_write(out, producer=maker, replace=replace, documented=documented, hint=hint)
        if store is not None:
            may_write(store, option=self.store_option, producer=maker, documented=False, within=out,
                      guard_files=False, hint="no command keeps its store there")
        return out, store


_FIELDS = MappingProxyType({"kind": str, "command": str, "scale": str, "size": numbers.Real,
                            "config": (dict, type(None))})  # Producer's fields and their types


def read(folder: "str | os.PathLike") -> dict[str, Producer]:
    """The manifest of ``folder``: file name (relative to the folder) -> its producer; empty
    when there is none. One that is not JSON or breaks the schema (``_check_entries``:
    types, finite sizes, names inside the folder) is a ValueError naming it and what is wrong."""
    path = Path(folder) / MANIFEST
    if not path.exists():
        return {}
    try:
        doc = json.loads(path.read_bytes())
        return {name: Producer(**entry) for name, entry in _check_entries(doc).items()}
    except (ValueError, KeyError, TypeError, OSError) as error:
        why = str(error) if isinstance(error, _Schema) else f"{type(error).__name__}: {error}"
        raise ValueError(f"{path} cannot be read ({' '.join(why.split())}); restore it "
                         f"(git checkout) or move it aside to write into {folder}") from None


class _Schema(ValueError):
    """What of a MANIFEST breaks its schema, in words."""


def _check_entries(doc) -> dict:
    """``doc["files"]`` if ``doc`` is {"files": {name: entry}} with each name a relative path
    inside the folder and each entry holding Producer's fields with their types and a finite
    size >= 0; _Schema saying what is wrong if not."""
    if not isinstance(doc, dict) or not isinstance(doc.get("files"), dict):
        raise _Schema('it must be an object with "files": {file name: its maker}')
    for name, entry in doc["files"].items():
        parts = Path(name).parts
        if (not name or "\0" in name or Path(name).is_absolute() or ".." in parts or "\\" in name
                or any(len(os.fsencode(p)) > 255 for p in parts) or name == MANIFEST):
            raise _Schema(f"the file name {name!r} is not a name inside the folder")
        if not isinstance(entry, dict):
            raise _Schema(f"the entry of {name!r} must be an object, got {type(entry).__name__}")
        missing = set(_FIELDS) - {"config"} - set(entry)
        unknown = set(entry) - set(_FIELDS)
        if missing or unknown:
            raise _Schema(f"the entry of {name!r} " + (f"lacks {', '.join(sorted(missing))}" if missing
                                                       else f"has unknown fields {', '.join(sorted(unknown))}"))
        for field, kind in _FIELDS.items():
            value = entry.get(field)
            if field in entry and (not isinstance(value, kind) or isinstance(value, bool)):
                raise _Schema(f"the {field} of {name!r} has the wrong type ({type(value).__name__})")
        if not (math.isfinite(entry["size"]) and entry["size"] >= 0):
            raise _Schema(f"the size of {name!r} must be a finite number >= 0, got {entry['size']!r}")
    return doc["files"]


def resolved(path: "str | os.PathLike", option: str = "--out") -> Path:
    """``path`` absolute, with ``..`` and every symlink resolved (as far as it exists); a name
    the system cannot hold is a ValueError naming ``option`` (``files.check_path``)."""
    check_path(path, option)
    try:
        return Path(os.path.realpath(path))
    except (OSError, ValueError) as error:
        raise ValueError(f"{option} {str(path)!r} cannot be resolved ({error})") from None


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def _link_into(target: Path, committed: Path, most: int = 200_000) -> Path | None:
    """A symlink at or below the folder ``target`` that leads into ``committed`` (a command's
    subfolder, say ``data -> figures/data``, would write through it), or None. Looks at no
    more than ``most`` entries."""
    if not target.is_dir():
        return None
    seen = 0
    for root, dirs, files in os.walk(target):
        for name in (*dirs, *files):
            seen += 1
            entry = Path(root) / name
            if entry.is_symlink() and _inside(Path(os.path.realpath(entry)), committed):
                return entry
        if seen > most:
            break
    return None


def _governing(target: Path) -> Path | None:
    """The nearest folder at or above ``target`` (resolved) that holds a MANIFEST.json, up to
    the repository holding it (a folder with ``.git``) or the file system's root."""
    for folder in (target, *target.parents):
        try:
            if (folder / MANIFEST).is_file():
                return folder
            if (folder / ".git").exists():
                return None
        except OSError:  # a folder we may not look into holds nothing of ours
            return None
    return None


def may_write(path: "str | os.PathLike", *, option: str = "--out", producer: Producer | None = None,
              names: Iterable[str] | None = None, replace: bool = False,
              documented: bool | None = None, within: "str | os.PathLike | None" = None,
              guard_files: bool = True, hint: str = "", file: bool = False) -> Path:
    """The one "may I write here" check of every command; ValueError naming ``option`` if not.
    Creates nothing. Paths are compared RESOLVED (``..``, symlinks), so no spelling reaches
    around it. ``path`` is a folder (``file``: the path of one file to write).

    - The folder must exist and be writable, or could be created (``files.why_unwritable``).
    - ``producer`` ``STORE``: a results store's folder (no MANIFEST files; ``within`` itself).
    - Inside the repository's committed ``figures/`` a file comes only from its documented
      command at full scale: ``documented`` True (the caller knows: the full scale into its
      default folders), or None: every one of ``names`` is already in the folder's MANIFEST,
      spelled exactly so, made by ``producer``'s kind (a GIF's command is what MANIFEST
      names). ``producer`` None (run, sweep, actions): never.
    - Elsewhere, below a folder holding a MANIFEST.json (``path`` or a parent, up to the
      repository): ``producer`` None never writes there; a producer writes into that folder
      itself, or below it only into its own ``within`` folder (a store inside its out).
    ``hint`` names, in a refusal inside figures/, who may write there.
    - Into a MANIFEST folder, ``guard`` then refuses to replace a file a larger run made, or
      (unless ``replace``) one of another configuration, and a file of ``names`` another
      command made (``_made_by_another``); ``guard_files`` False skips both.
    Returns ``path`` as given."""
    if file:
        _file_writable(Path(path), option)
        _made_by_another(path, producer, option, replace)
        may_write(Path(path).parent, option=option, producer=producer, names=[Path(path).name],
                  replace=replace, documented=documented, within=within, guard_files=guard_files, hint=hint)
        return Path(path)
    if producer is STORE:
        within, guard_files = path if within is None else within, False
    _writable(path, option)
    target = resolved(path, option)
    committed = Path(os.path.realpath(COMMITTED))
    if _inside(target, committed):
        wanted = None if names is None else list(names)
        allowed = producer is not None and (documented if documented is not None
                                            else _recorded(target, producer, wanted, option, path))
        if not allowed:
            named = Path(path) / wanted[0] if wanted is not None and len(wanted) == 1 else Path(path)
            only = f" (here: {hint})" if hint else ""
            raise ValueError(f"{option} {str(named)!r} is in {str(committed)!r} (the committed results), "
                             f"whose files come only from the commands its {MANIFEST} names, at full "
                             f"scale{only}: choose another {option}")
        if guard_files:
            _guard_names(target, producer, wanted, option, replace, path)
        return Path(path)
    link = _link_into(target, committed)
    if link is not None:
        raise ValueError(f"{option} {str(path)!r} holds {str(link)!r}, a link into {str(committed)!r} "
                         f"(the committed results): writing through it would change them; remove "
                         f"the link or choose another {option}")
    home = _governing(target)
    if home is None:
        return Path(path)
    if producer is None:
        raise ValueError(f"{option} {str(path)!r} is in {str(home)!r}, whose files come only from the "
                         f"commands its {MANIFEST} names: choose another {option}")
    if home != target:
        mine = within is not None and _inside(target, resolved(within))
        if not mine:
            raise ValueError(f"{option} {str(path)!r} is inside {str(home)!r}, whose files come only from "
                             f"the commands its {MANIFEST} names: choose another {option}")
        return Path(path)
    if guard_files:
        _guard_names(target, producer, names, option, replace, path)
    return Path(path)


def _guard_names(target: Path, producer: Producer, names, option: str, replace: bool, shown) -> None:
    """``guard``, then ``_made_by_another`` on each of ``names``."""
    names = None if names is None else list(names)
    guard(target, producer, names, option, replace, shown=shown)
    for name in names or ():
        _made_by_another(Path(shown) / name, producer, option, replace)


def _file_writable(path: Path, option: str) -> None:
    """ValueError naming ``option`` unless a file can be written at ``path`` (creates nothing)."""
    if path.is_dir():
        raise ValueError(f"{option} must be a file path, got the folder {str(path)!r}")
    why = why_unwritable(path.parent)
    if why is not None:
        raise ValueError(f"{option} must be a writable file path, got {str(path)!r} ({why})")


def _writable(folder: "str | os.PathLike", option: str) -> None:
    """ValueError naming ``option`` unless ``folder`` exists and is writable, or could be
    created (creates nothing)."""
    check_path(folder, option)
    why = why_unwritable(folder)
    if why is not None:
        raise ValueError(f"{option} must be a writable folder, got {str(folder)!r} ({why})")


def _recorded(target: Path, producer: Producer, names: list[str] | None, option: str, shown) -> bool:
    """Is every one of ``names`` in ``target``'s MANIFEST, spelled exactly so, by ``producer``'s
    kind? A name that differs only in case is refused in words (a new file on a case-sensitive
    disk, the committed one on another)."""
    if not names or not (target / MANIFEST).is_file():
        return False
    entries = read(target)
    for name in names:
        if name in entries:
            if entries[name].kind != producer.kind:
                return False
            continue
        twin = next((n for n in entries if n.casefold() == name.casefold()), None)
        if twin is not None:
            raise ValueError(f"{option} {str(Path(shown) / name)!r} differs only in case from {twin}, a committed "
                             f"file: choose another {option}")
        return False
    return True


def _rank(made: Producer) -> int | None:
    scale = (made.config or {}).get("scale")
    return RANKS.get(scale) if isinstance(scale, str) else None


def _gif_sizes(sizes: dict) -> dict:
    """A GIF's sizes, each larger = more of the recording: learned steps, seconds, frames, dpi."""
    every = sizes.get("every") or 1
    return {"learning": sizes.get("learned_episodes", 0) * sizes.get("steps_per_reset", 0),
            "seconds": sizes.get("seconds", 0), "frames": round(sizes.get("seconds", 0) / DT / every),
            "dpi": sizes.get("dpi", 0), "fragments": sizes.get("max_fragments", 0)
            if sizes.get("base_actions") else 0}


def _downstream_sizes(sizes: dict) -> dict:
    learner = sizes.get("learner") if isinstance(sizes.get("learner"), dict) else {}
    return {"seeds": sizes.get("seeds", 0), "episodes": learner.get("episodes", 0),
            "source steps": sizes.get("source_resets", 0) * sizes.get("source_steps", 0)}


_SIZES = MappingProxyType({"gif": _gif_sizes, "downstream": _downstream_sizes})


def smaller(new: Producer, made: Producer) -> str | None:
    """None if ``new`` is not a smaller run than ``made`` (of one kind); else how it is, in
    words ('' when its scale or size says it all): a lower scale (whatever its options), a
    smaller size, or, for a GIF or downstream, any one of its sizes smaller (a GIF of 0.1 s
    at 10 dpi is smaller, whatever its learning)."""
    if _rank(new) is not None and _rank(made) is not None and _rank(new) < _rank(made):
        return ""
    if made.size > new.size:
        return ""
    sizes = _SIZES.get(made.kind)
    old, mine = ((made.config or {}).get("sizes"), (new.config or {}).get("sizes"))
    if sizes is None or not isinstance(old, dict) or not isinstance(mine, dict):
        return None
    try:
        a, b = sizes(old), sizes(mine)
        less = [f"{k} {b[k]:g} < {a[k]:g}" for k in a if b[k] < a[k]]
    except (TypeError, ValueError):  # a recorded size of another type: compared by size alone
        return None
    return ", ".join(less) if less else None


def guard(folder: "str | os.PathLike", producer: Producer, names: Iterable[str] | None = None,
          option: str = "--out", replace: bool = False, shown=None) -> None:
    """ValueError naming ``option`` if ``folder`` holds a file (of ``names``, default any) that
    a larger run of the same kind made (``smaller``; ``replace`` never lets it), or one of
    another configuration (unless ``replace``): the new run would replace or delete it."""
    shown = str(folder if shown is None else shown)
    wanted = None if names is None else set(names)
    for name, made in sorted(read(folder).items()):
        if wanted is not None and name not in wanted:
            continue
        if made.kind != producer.kind or not (Path(folder) / name).exists():
            continue
        if (Path(folder) / name).is_dir():
            raise ValueError(f"{option} {shown!r} holds a folder {name} where its file belongs: "
                             f"move it away or choose another {option}")
        less = smaller(producer, made)
        if less is not None:
            raise ValueError(f"{option} {shown!r} holds {name}, made by `{made.command}` "
                             f"({made.scale}); this run ({producer.scale}) would replace it"
                             f"{f' with a smaller one ({less})' if less else ''}: choose another {option}")
        differs = producer.differs_from(made)
        if differs and not replace:
            raise ValueError(f"{option} {shown!r} holds {name}, made by `{made.command}` "
                             f"with another {differs}; this run would replace it: choose another "
                             f"{option}, or add --replace to regenerate it on purpose")


def _made_by_another(path: "str | os.PathLike", producer: Producer | None, option: str = "--out",
                     replace: bool = False) -> None:
    """ValueError naming ``option`` if the file at ``path`` is in its folder's MANIFEST and was
    made by another command: another kind, or the same kind with other options (``producer``
    None: a command that never writes MANIFEST files, such as ``actions``). ``replace`` lets a
    producer of the same kind replace it on purpose; another kind never does. The folder is
    resolved (``..``, symlinks)."""
    path = Path(path)
    folder = resolved(path.parent, option)
    made = read(folder).get(path.name)
    if made is None or not (folder / path.name).exists():
        return
    if producer is not None and made.kind == producer.kind and (
            replace or (made.command == producer.command and not producer.differs_from(made))):
        return
    hint = " or add --replace" if producer is not None and made.kind == producer.kind else ""
    raise ValueError(f"{option} {str(path)!r} was made by `{made.command}` ({made.scale}); this "
                     f"command would replace it: choose another {option}{hint}")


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
