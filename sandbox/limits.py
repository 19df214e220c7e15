"""Input bounds, the checks that hold every parameter to its range, and the paper's time step.

A slip (``--resets 99999999999999``) is refused at once, in one line that names the parameter
and its allowed range, before anything is allocated or run. Each bound is far above what an
experiment of the paper needs (its sizes in brackets) and low enough that the arrays it
implies fit in a few hundred MB.

The checks speak one style: "<name> must be an integer in [1, 1,000], got 0", "... an integer
>= 0", "... in [0, 1]" or "... in (0, 1]" (reals), "... a finite number > 0", "... one of a, b",
"... True or False". An integer is never a bool; a real is never a bool, nan or inf. Each
check returns the value as a plain Python int / float / bool (numpy scalars would not survive
``json.dumps``).

``DT`` is the one definition of the paper's physics step (section 3.1); ``world.WorldParams``
and ``params.ExplorerParams`` both read it from here (they may not import each other).
"""

from __future__ import annotations

import math
import numbers

__all__ = ["DT", "MAX_SEED", "MAX_RESETS", "MAX_STEPS_PER_RESET", "MAX_TRIAL_STEPS", "MAX_TRIALS",
           "MAX_FRAGMENT_STEPS", "MAX_GIF_SECONDS", "MAX_GIF_FRAGMENTS", "MAX_EPISODES",
           "MAX_LEARNING_SEEDS", "MAX_WORKERS", "MAX_FOURIER_TERMS", "MAX_GRACE_PLAYS",
           "MAX_SWEEP_CELLS", "MAX_GIF_PIXELS", "MAX_RENDER_PX", "is_int", "is_real", "check_int", "check_real", "check_choice",
           "check_bool", "check_seed", "check_workers"]

DT = 0.02                        # s, one physics step of the paper's simulation (section 3.1)

MAX_SEED = 2**32 - 1             # seeds are 0 .. 2^32 - 1 (the paper's trials: 10 seeds)
MAX_RESETS = 10_000              # episodes per trial (paper: 200)
MAX_STEPS_PER_RESET = 1_000_000  # steps of DT per episode (paper: 50,000)
MAX_TRIAL_STEPS = 100_000_000    # resets x steps per reset: 10 x the paper's 10^7 steps
MAX_TRIALS = 10_000              # trials (seeds) of one command (paper: 10)
MAX_FRAGMENT_STEPS = 1_000       # l_u, l_min, l_max in steps, i.e. 20 s (paper: 50)
MAX_GIF_SECONDS = 600.0          # s of a recorded episode (default 30)
MAX_GIF_FRAGMENTS = 100          # fragments played one after another in a GIF (default 8)
MAX_EPISODES = 100_000           # Q-learning episodes per run (downstream: 400)
MAX_LEARNING_SEEDS = 1_000       # Q-learning runs per action set (downstream: 10)
MAX_WORKERS = 256                # local worker processes (a 2-core machine: 2)
MAX_FOURIER_TERMS = 100          # n_k of eq 14 (paper: 3)
MAX_GRACE_PLAYS = 10_000         # judged plays before "after_plays" may discard (default 3)
MAX_SWEEP_CELLS = 10_000         # grid cells of one sweep (the slider grid: 46)
MAX_GIF_PIXELS = 1_000_000_000   # frames x pixels of one GIF, ~1 GB of palette frames (default 54 M)
MAX_RENDER_PX = 4_096            # side of the Gymnasium env's rendered picture (default 400)


def is_int(value) -> bool:
    """Is ``value`` an integer (Python or numpy)? A bool is not."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_real(value) -> bool:
    """Is ``value`` a finite real number (Python or numpy)? A bool, nan or inf is not."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _show(value) -> str:
    """A number as its digits (``1.5``, not ``np.float64(1.5)``); anything else as its repr."""
    return str(value) if isinstance(value, numbers.Number) else repr(value)


def _bound(value) -> str:
    """A range end: 1,000 for an int, 0.5 or 1,000 for a float."""
    return f"{value:,}" if isinstance(value, numbers.Integral) else f"{value:,g}"


def check_int(name: str, value, low: int, high: int | None = None) -> int:
    """``value`` as an int in [low, high] (high None: no upper bound); ValueError if not."""
    if is_int(value) and low <= value and (high is None or value <= high):
        return int(value)
    span = f">= {_bound(low)}" if high is None else f"in [{_bound(low)}, {_bound(high)}]"
    raise ValueError(f"{name} must be an integer {span}, got {_show(value)}")


def check_real(name: str, value, low: float, high: float | None = None, *,
               open_low: bool = False, open_high: bool = False) -> float:
    """``value`` as a finite float in [low, high], the ends left out with ``open_low`` /
    ``open_high`` (high None or inf: no upper bound); ValueError if not (nan never passes)."""
    high = None if high == math.inf else high
    ok = (is_real(value) and (value > low if open_low else value >= low)
          and (high is None or (value < high if open_high else value <= high)))
    if ok:
        return float(value)
    if high is None:
        span = f"a finite number {'>' if open_low else '>='} {_bound(low)}"
    else:
        left, right = "(" if open_low else "[", ")" if open_high else "]"
        span = f"in {left}{_bound(low)}, {_bound(high)}{right}"
    raise ValueError(f"{name} must be {span}, got {_show(value)}")


def check_choice(name: str, value, choices: tuple):
    """``value`` if it is one of ``choices``; ValueError listing them if not."""
    if value in choices:
        return value
    raise ValueError(f"{name} must be one of {', '.join(map(str, choices))}, got {_show(value)}")


def check_bool(name: str, value) -> bool:
    """``value`` as a bool: True or False (a numpy bool too), never 1 or "yes"."""
    dtype_kind = getattr(getattr(value, "dtype", None), "kind", "")
    if isinstance(value, bool) or (dtype_kind == "b" and getattr(value, "ndim", 1) == 0):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {_show(value)}")


def check_seed(seed, trials: int = 1, name: str = "seed") -> int:
    """A first seed whose ``trials`` seeds seed .. seed + trials - 1 are all in [0, MAX_SEED]."""
    high = MAX_SEED - max(int(trials), 1) + 1
    if not (is_int(seed) and 0 <= seed <= high):
        extra = f" (the last of {trials:,} trials must be <= {MAX_SEED:,})" if trials > 1 else ""
        raise ValueError(f"{name} must be an integer in [0, {high:,}]{extra}, got {_show(seed)}")
    return int(seed)


def check_workers(workers, name: str = "workers") -> int | None:
    """``workers`` as an int in [1, MAX_WORKERS], or None (one per core)."""
    return None if workers is None else check_int(name, workers, 1, MAX_WORKERS)
