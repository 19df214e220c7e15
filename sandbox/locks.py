"""Locks on the entries of a folder of results (a trial store, a ``run --out`` folder).

One ``<key>.lock`` file per entry a process is computing. POSIX locks (``fcntl.lockf``)
belong to the process: the system releases them when it dies, so a killed run never leaves
an entry locked, and worker processes forked while a lock is held do not inherit it (a
``flock`` would stay held by them). A lock file lives only while it is held: the holder
removes it before letting go, and a process that was waiting on a removed file takes the
new one instead (``_still_there``), so one entry is never locked by two processes at once.
A file that a killed process left (``kill -9``) is held by no one; ``clear_stale`` removes it.
"""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path

try:
    import fcntl
except ImportError:  # not a POSIX system: no locks (one process per folder)
    fcntl = None

from .files import WriteError, make_folder

__all__ = ["EntryLocks"]


class EntryLocks:
    """The ``<key>.lock`` files in ``folder`` this process holds, all released on exit."""

    def __init__(self, folder: Path):
        self.folder, self.held = Path(folder), {}

    def _file(self, key: str) -> Path:
        return self.folder / f"{key}.lock"

    def take(self, key: str, wait: bool) -> bool:
        """Lock entry ``key``; with ``wait`` False give up at once (False) if another holds it.

        A lock file that cannot be made (no inodes left, a read-only disk) is a
        ``files.WriteError`` naming it."""
        if fcntl is None:
            return True
        make_folder(self.folder)
        while True:
            try:
                fd = os.open(self._file(key), os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as error:
                raise WriteError(error.errno or errno.EIO, error.strerror or str(error),
                                 str(self._file(key))) from None
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except OSError as error:
                os.close(fd)
                if error.errno in (errno.EACCES, errno.EAGAIN):  # held by another process
                    return False
                raise
            if _still_there(fd, self._file(key)):
                self.held[key] = fd
                return True
            os.close(fd)  # its holder removed it while we waited: lock the current one

    def wait(self, key: str) -> None:
        """Wait until no other process holds entry ``key`` (and do not keep it)."""
        self.take(key, wait=True)
        self.release(key)

    def release(self, key: str) -> None:
        fd = self.held.pop(key, None)
        if fd is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._file(key))  # while still holding it
            os.close(fd)  # closing the file releases its lock

    def release_all(self) -> None:
        for key in list(self.held):
            self.release(key)

    def clear_stale(self) -> list[str]:
        """Remove the lock files no live process holds (left by ``kill -9``); their keys."""
        if fcntl is None or not self.folder.is_dir():
            return []
        cleared = []
        for path in sorted(self.folder.glob("*.lock")):
            key = path.name[: -len(".lock")]
            if key not in self.held and self.take(key, wait=False):
                self.release(key)  # taken, so no one held it: removed while held
                cleared.append(key)
        return cleared

    def __enter__(self) -> "EntryLocks":
        return self

    def __exit__(self, *exc) -> None:
        self.release_all()


def _still_there(fd: int, path: Path) -> bool:
    """Is the file open as ``fd`` still the one at ``path``?"""
    try:
        here, there = os.fstat(fd), os.stat(path)
    except FileNotFoundError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)
