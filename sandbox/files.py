"""Atomic writes: a result on disk is either complete or absent, never half written; and the
provenance stamped on what is written (commit, date, wall time)."""

from __future__ import annotations

import os
import subprocess
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import BinaryIO, Callable

__all__ = ["atomic_write", "atomic_write_text", "save_png", "check_writable_folder", "provenance"]


def atomic_write(path: "str | os.PathLike", write: Callable[[BinaryIO], object]) -> Path:
    """Call ``write(f)`` on a temporary file beside ``path``, then rename it over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: "str | os.PathLike", text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda f: f.write(text.encode()))


def check_writable_folder(folder: "str | os.PathLike", option: str = "--out") -> Path:
    """Create ``folder`` if needed and check a file can be written there (ValueError if not)."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise ValueError(f"{option} must be a writable folder, got {str(folder)!r} "
                         f"({error.strerror})") from None
    return folder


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
