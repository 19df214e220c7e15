"""Atomic writes: a result on disk is either complete or absent, never half written; reading
stored results back, where a damaged file is an error naming it; and the provenance stamped
on what is written (commit, date, wall time).

Policy (the store, the downstream cache and ``run --out`` follow it):
- a write goes to ``.<name>.<random>.tmp`` beside the target and is renamed over it, so the
  previous file stays intact until the new one is complete; a failed write (a full disk)
  removes its temporary file and raises ``WriteError`` naming the target;
- a file that cannot be decoded raises ``DamagedFile`` naming it; a cache that finds one
  moves it into ``damaged/`` (``move_aside``: nothing is deleted) and computes it again;
- ``remove_stale_tmp`` clears the temporary files a killed process left behind.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import zipfile
import zlib
from datetime import datetime, timezone
from pathlib import Path
from typing import BinaryIO, Callable, Iterable, Iterator

import numpy as np

__all__ = ["atomic_write", "atomic_write_text", "make_folder", "save_png", "check_path", "why_unwritable",
           "provenance", "WriteError", "DamagedFile", "reading", "read_json", "read_json_or_aside",
           "read_npz", "sha256_of", "move_aside", "remove_stale_tmp", "STALE_TMP_AGE_S"]

STALE_TMP_AGE_S = 600.0  # s: a temporary file this old belongs to no live writer
_TMP_NAME = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")  # mkstemp(prefix=".<name>.", suffix=".tmp")


class WriteError(OSError):
    """A file could not be written (e.g. the disk is full); what was stored before is intact.

    ``str(error)`` is one line naming the file; ``errno`` is the cause's (ENOSPC: disk full).
    """

    def __str__(self) -> str:
        hint = "; free some space and run the same command again" if self.errno == errno.ENOSPC else ""
        return f"cannot write {self.filename}: {self.strerror} (what was stored before is unchanged{hint})"


class DamagedFile(ValueError):
    """A stored file that cannot be decoded (truncated, garbage, edited, wrong checksum)."""

    def __init__(self, path: "str | os.PathLike", reason: str):
        self.path, self.reason = Path(path), " ".join(str(reason).split())  # one line
        super().__init__(f"{self.path} is damaged ({self.reason})")


# Errors that mean "these bytes are not what was written": JSON or zip decoding, a missing
# key or a wrong type in what was read. OSError (permissions, a vanished disk) is not one.
_DECODE_ERRORS = (ValueError, KeyError, TypeError, IndexError, AttributeError, EOFError,
                  zipfile.BadZipFile, zlib.error)


def atomic_write(path: "str | os.PathLike", write: Callable[[BinaryIO], object]) -> Path:
    """Call ``write(f)`` on a temporary file beside ``path``, then rename it over ``path``.

    Any OSError (ENOSPC: disk full) removes the temporary file and becomes a ``WriteError``
    naming ``path``; the file that was at ``path`` is untouched.
    """
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; results are for everyone to read
        os.replace(tmp, path)
    except BaseException as error:
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
        if isinstance(error, OSError) and not isinstance(error, WriteError):
            raise WriteError(error.errno or errno.EIO, error.strerror or str(error), str(path)) from error
        raise
    return path


def make_folder(folder: "str | os.PathLike") -> Path:
    """``mkdir -p folder``; an OSError (no inodes left, ``/proc``, a read-only disk) becomes a
    ``WriteError`` naming the folder."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise WriteError(error.errno or errno.EIO, error.strerror or str(error), str(folder)) from None
    return folder


def atomic_write_text(path: "str | os.PathLike", text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda f: f.write(text.encode()))


NAME_MAX = 255    # bytes of one file name (Linux, macOS, Windows)
PATH_MAX = 4_095  # bytes of a whole path (Linux)
NAME_MAX_WRITTEN = NAME_MAX - len("..12345678.tmp")  # room for atomic_write's temporary name


def check_path(path: "str | os.PathLike", option: str = "--out") -> Path:
    """``path`` if the system can name it: ValueError naming ``option`` for an empty path, a
    NUL byte, a name longer than NAME_MAX_WRITTEN bytes or a path longer than PATH_MAX bytes
    (the system would refuse it with ENAMETOOLONG in the middle of a run)."""
    text = os.fspath(path)
    if not str(text).strip():  # Path("") would be the current folder
        raise ValueError(f"{option} must be a path, got an empty one")
    if "\0" in str(text):
        raise ValueError(f"{option} must not contain a NUL byte, got {str(text)!r}")
    for part in Path(text).parts:
        if len(os.fsencode(part)) > NAME_MAX_WRITTEN:
            raise ValueError(f"{option} has a name of {len(os.fsencode(part)):,} bytes ({part[:24]}...); "
                             f"a file name may have at most {NAME_MAX_WRITTEN} bytes (the system's "
                             f"{NAME_MAX}, less room for the temporary file written beside it)")
    if len(os.fsencode(os.path.abspath(text))) > PATH_MAX:
        raise ValueError(f"{option} is a path of more than {PATH_MAX:,} bytes: choose a shorter one")
    return Path(text)


def why_unwritable(folder: "str | os.PathLike") -> str | None:
    """Why ``folder`` could neither be written nor created (a file in the way, a folder that
    is not writable), or None if it can. Creates nothing. Commands ask ``manifest.may_write``,
    the one "may I write here" check, which asks this first."""
    existing = Path(folder)
    try:
        while not existing.exists() and existing != existing.parent:
            existing = existing.parent
    except OSError as error:  # ENAMETOOLONG, ELOOP (a symlink loop), EACCES
        return error.strerror or str(error)
    if not existing.is_dir():
        return f"the file {str(existing)!r} is in the way"
    if not os.access(existing, os.W_OK | os.X_OK):
        return f"{str(existing)!r} is not writable"
    return None


def save_png(fig, path: "str | os.PathLike", dpi: float = 120) -> Path:
    """A matplotlib figure as a PNG at ``path``, atomically, with no software stamp (so the
    same figure gives the same bytes)."""
    return atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=dpi,
                                                   metadata={"Software": None}))


def provenance(started: float) -> dict:
    """The commit of this code, the date, the wall time since ``started``
    (``time.perf_counter()``, s) and the cores: stamped on summary.json and claims.json."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return {"commit": commit, "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "wall_time_s": round(time.perf_counter() - started, 1), "cores": os.cpu_count()}


# --------------------------------------------------------------------------- reading back
@contextlib.contextmanager
def reading(path: "str | os.PathLike") -> Iterator[None]:
    """Inside this block a decoding error of ``path`` becomes ``DamagedFile`` naming it."""
    try:
        yield
    except DamagedFile:
        raise
    except _DECODE_ERRORS as error:
        raise DamagedFile(path, f"{type(error).__name__}: {error}") from None


def read_json(path: "str | os.PathLike"):
    """The JSON at ``path``; DamagedFile naming it if it is not JSON (FileNotFoundError if absent)."""
    path = Path(path)
    if path.is_dir():  # a folder where the file belongs: not what was written
        raise DamagedFile(path, "a folder where a file belongs")
    text = path.read_bytes()
    with reading(path):
        return json.loads(text)


def read_json_or_aside(path: "str | os.PathLike", then: str):
    """The JSON at ``path``, or None if there is none; a damaged one is moved aside into
    ``damaged/`` (named in one line on stderr, ending with ``then``) and None returned, as the
    store treats a damaged entry, so one bad file never stops every later run."""
    try:
        return read_json(path)
    except FileNotFoundError:
        return None
    except DamagedFile as damage:
        move_aside([path], str(damage), then=then)
        return None


def read_npz(path: "str | os.PathLike") -> dict:
    """Every array of the .npz at ``path`` (no pickles), read in full; DamagedFile naming it if
    the zip or an array in it is damaged (FileNotFoundError if absent)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, "no such file", str(path))
    if path.is_dir():
        raise DamagedFile(path, "a folder where a file belongs")
    with reading(path), np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def sha256_of(path: "str | os.PathLike") -> str:
    """Hex sha256 of the file's bytes (the content checksum a store records)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def move_aside(paths: Iterable["str | os.PathLike"], reason: str, what: str = "damaged file",
               then: str = "it will be computed again") -> list[Path]:
    """Move the files of one damaged entry into ``damaged/`` beside them (nothing is deleted)
    and say so in ONE line on stderr, naming them and ``reason``. Files already gone (another
    process moved them) are skipped. Returns the new paths.

    ``damaged/<UTC time>_<name>`` keeps every move apart, so a file damaged twice keeps both.
    """
    paths = [Path(p) for p in paths]
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
    moved = []
    for path in paths:
        target = path.parent / "damaged" / f"{stamp}_{path.name}"
        if target.parent.is_symlink() or (target.parent.exists() and not target.parent.is_dir()):
            raise WriteError(errno.EEXIST, "damaged/ is a link or a file, not a folder beside the "
                             "damaged entry (move it away and run again): "
                             f"{' '.join(str(reason).split())}", str(target.parent))
        try:
            target.parent.mkdir(exist_ok=True)
            os.replace(path, target)
        except FileNotFoundError:
            continue
        except OSError as error:  # e.g. a read-only folder: say what is damaged, in one line
            raise WriteError(error.errno or errno.EIO, f"{error.strerror} while moving a damaged "
                             f"file aside: {' '.join(str(reason).split())}", str(target)) from None
        moved.append(target)
    if moved:
        names = ", ".join(p.name for p in paths)
        print(f"{what}: {' '.join(str(reason).split())}; moved {names} to {moved[0].parent}/; {then}",
              file=sys.stderr, flush=True)
    return moved


def remove_stale_tmp(folder: "str | os.PathLike", min_age_s: float = STALE_TMP_AGE_S) -> list[Path]:
    """Remove the temporary files ``atomic_write`` leaves when its process is killed mid-write
    (``.<name>.<8 chars>.tmp`` in ``folder``, not below it) that are older than ``min_age_s``
    (s; a live writer's file is seconds old). Nothing else is touched. Returns what it removed."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    now, removed = time.time(), []
    for path in folder.iterdir():
        if not _TMP_NAME.match(path.name) or not path.is_file():
            continue
        with contextlib.suppress(FileNotFoundError):
            if now - path.stat().st_mtime >= min_age_s:
                path.unlink()
                removed.append(path)
    return removed
