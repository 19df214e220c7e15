"""Worker processes that die with their parent, a Ctrl-C that stays one clean line, and the
error of a Dask cluster that went away.

``local_pool`` is the ProcessPoolExecutor of every command that starts its own workers
(run, reproduce, sweep, downstream, demo, bench, claims). Its workers exit when the parent
dies, even by ``kill -9``: on Linux the kernel kills them (PR_SET_PDEATHSIG), elsewhere a
thread in each worker notices the new parent within a second. They ignore SIGINT: Ctrl-C
reaches the whole process group, and the parent alone decides. Left by an exception (a
``with`` block, or ``stop_pool`` in an ``except``), the pool kills its workers at once
instead of waiting for the trials they run.

``interrupt_safely`` makes Ctrl-C (and SIGTERM, as ``Terminated``) raise KeyboardInterrupt
only outside pymunk's cffi callbacks and finalizers, where it would be printed as "Exception
ignored ..." and lost. ``map_in_order`` is ``pool.map`` without its race on interruption.
``ClusterError`` is what a Dask executor (``sandbox.sweep.connect``) raises when its
scheduler goes away, or no worker is connected for too long; the CLI prints it as one line.
Layer: the bottom one (standard library only).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor

__all__ = ["local_pool", "pool_for", "stop_pool", "have_exited", "map_in_order", "interrupt_safely",
           "Terminated", "ClusterError", "WORKER_TIMEOUT_S"]

WORKER_TIMEOUT_S = 120.0  # s without a Dask worker before a run stops (--worker-timeout)
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_PARENT_POLL_S = 1.0  # how often a worker looks for a new parent (the portable fallback)
_RETRY_S = 0.001  # an interrupt that arrived inside a callback is retried this much later


class ClusterError(RuntimeError):
    """The Dask cluster went away under a run: its scheduler, or every worker for too long.

    The message is one line saying which and how many trials were unfinished; the trials
    stored so far stay stored, so running the same command again resumes.
    """


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be and handled the same way (``interrupt_safely``)."""


class _LocalPool(ProcessPoolExecutor):
    """A ProcessPoolExecutor whose ``with`` block, left by an exception, kills its workers."""

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            stop_pool(self)
        else:
            self.shutdown(wait=True)
        return False


def local_pool(max_workers: int) -> ProcessPoolExecutor:
    """``max_workers`` worker processes that exit when this process dies, and ignore SIGINT."""
    context = multiprocessing.get_context()
    method = context.get_start_method()
    # PR_SET_PDEATHSIG fires when the *thread* that forked the worker exits. A fork pool
    # forks all its workers at the first submit, in the submitting thread: the worker
    # checks it was that thread's copy of the main thread (the one that lives as long as
    # the process). Spawned or forkserver workers rely on the parent watch alone.
    fork_thread = threading.main_thread().ident if method == "fork" else None
    parent = os.getpid() if method in ("fork", "spawn") else None  # forkserver: not our child
    return _LocalPool(max_workers=max_workers, mp_context=context, initializer=_init_worker,
                      initargs=(parent, fork_thread))


@contextlib.contextmanager
def pool_for(executor, workers: int):
    """``executor`` as it is, or a ``local_pool`` of ``workers`` processes owned by the block:
    on an error or Ctrl-C its workers are killed at once (``stop_pool``: no running trial is
    waited for), and it is shut down when the block ends."""
    if executor is not None:
        yield executor
        return
    pool = local_pool(workers)
    try:
        yield pool
    except BaseException:
        stop_pool(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def stop_pool(pool: ProcessPoolExecutor) -> None:
    """Kill the pool's workers now, cancel what has not started; wait for no trial.

    A worker killed while it sends a result leaves half a message in the result pipe, and
    the pool's manager thread would wait for the rest forever (and Python's exit joins that
    thread). So once the workers are dead, this process's own end of that pipe is closed
    too: the manager thread reads end-of-file, marks the pool broken and exits."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # private, stable since 3.2
    results = getattr(pool, "_result_queue", None)  # private too: a SimpleQueue
    for process in processes:
        with contextlib.suppress(Exception):
            process.kill()
    all_exited = have_exited(processes, timeout=5.0)
    pool.shutdown(wait=False, cancel_futures=True)
    if results is not None and all_exited:
        with contextlib.suppress(Exception):
            results._writer.close()


def have_exited(processes, timeout: float) -> bool:
    """Whether every one of ``processes`` has exited within ``timeout`` s.

    Read from each one's sentinel (a pipe end only the child held, closed by the kernel as
    it dies), not from ``is_alive()``: when the pool's own thread reaps a child first, both
    threads call ``waitpid`` and the loser is told "alive" for a moment (CPython 3.11;
    seen in 23 of 200 stopped pools here)."""
    pending = []
    for process in processes:
        with contextlib.suppress(ValueError):  # a closed Process has exited
            pending.append(process.sentinel)
    deadline = time.monotonic() + timeout
    while pending:
        ready = multiprocessing.connection.wait(pending, timeout=max(0.0, deadline - time.monotonic()))
        if not ready:
            return False
        pending = [sentinel for sentinel in pending if sentinel not in ready]
    return True


def map_in_order(pool, fn, *iterables) -> list:
    """The results of ``fn`` over ``zip(*iterables)`` in order, as ``Executor.map`` gives
    them, but safe to interrupt.

    ``Executor.map``, interrupted, cancels its pending futures from this thread while the
    pool's manager thread still holds them; once ``stop_pool`` kills the workers, that thread
    sets an exception on a cancelled future and dies printing ``InvalidStateError:
    CANCELLED`` (CPython 3.11). Here nothing is cancelled from this thread:
    ``stop_pool``'s ``shutdown(cancel_futures=True)`` does it inside the manager thread."""
    futures = [pool.submit(fn, *args) for args in zip(*iterables)]
    return [future.result() for future in futures]


def _init_worker(parent: int | None, fork_thread: int | None) -> None:
    """Worker side, before the first task: ignore Ctrl-C and SIGTERM (the parent decides and
    kills its workers), die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if fork_thread is not None and threading.get_ident() == fork_thread and sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    ppid = os.getppid()
    if parent is not None and ppid != parent:  # the parent died before we got here
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(ppid,), name="watch-parent", daemon=True).start()


def _watch_parent(ppid: int) -> None:
    while True:
        time.sleep(_PARENT_POLL_S)
        if os.getppid() != ppid:  # reparented: the parent is gone
            os._exit(1)


# --------------------------------------------------------------------------- Ctrl-C

@contextlib.contextmanager
def interrupt_safely():
    """For the duration: Ctrl-C raises KeyboardInterrupt and SIGTERM raises ``Terminated`` (a
    KeyboardInterrupt: the same clean-up, locks released), never inside a pymunk callback.

    A KeyboardInterrupt raised inside a cffi callback (a collision handler, a finalizer) is
    printed as "Exception ignored from cffi callback" and swallowed. The handler looks at the
    interrupted stack; inside a callback it retries 1 ms later (SIGALRM), until the
    interrupted frame is safe. Costs nothing until a signal arrives. Usable as a decorator.
    A no-op off the main thread or without setitimer; a signal whose handler is not Python's
    default (SIGINT ignored in a background job, say) is left as it is.
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return
    pending = [None]  # the signal waiting for a safe frame

    def on_signal(signum, frame):
        if signum == signal.SIGALRM:
            if pending[0] is None:
                return
            signum = pending[0]
        if _in_callback(frame):
            pending[0] = signum
            signal.setitimer(signal.ITIMER_REAL, _RETRY_S)
            return
        pending[0] = None
        raise Terminated if signum == signal.SIGTERM else KeyboardInterrupt

    taken = {sig: signal.getsignal(sig) for sig, default in
             ((signal.SIGINT, signal.default_int_handler), (signal.SIGTERM, signal.SIG_DFL))
             if signal.getsignal(sig) is default}
    previous_alarm = signal.signal(signal.SIGALRM, on_signal)
    for sig in taken:
        signal.signal(sig, on_signal)
    try:
        yield
    finally:
        for sig, previous in taken.items():
            signal.signal(sig, previous)
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous_alarm)


def _in_callback(frame) -> bool:
    """Whether ``frame`` or a caller is a pymunk cffi callback or finalizer, or a ``__del__``."""
    pymunk = sys.modules.get("pymunk")
    root = os.path.dirname(pymunk.__file__) + os.sep if getattr(pymunk, "__file__", None) else None
    while frame is not None:
        code = frame.f_code
        if code.co_name == "__del__":
            return True
        if root is not None and code.co_filename.startswith(root):
            qualname = getattr(code, "co_qualname", None)  # Python >= 3.11
            # _callbacks.py: every @ffi.def_extern; "<locals>": the ffi.gc finalizers
            if qualname is None or code.co_filename.endswith("_callbacks.py") or ".<locals>." in qualname:
                return True
        frame = frame.f_back
    return False
