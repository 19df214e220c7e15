"""Upper bounds on every size a user can type, so a slip (``--resets 99999999999999``) is
refused at once, in one line, before anything is allocated or run.

Each bound is far above what an experiment of the paper needs (its sizes in brackets) and
low enough that the arrays it implies fit in a few hundred MB.
"""

from __future__ import annotations

import numbers

__all__ = ["MAX_SEED", "MAX_RESETS", "MAX_STEPS_PER_RESET", "MAX_TRIAL_STEPS", "MAX_TRIALS",
           "MAX_FRAGMENT_STEPS", "MAX_GIF_SECONDS", "MAX_GIF_FRAGMENTS", "MAX_EPISODES",
           "MAX_LEARNING_SEEDS", "MAX_WORKERS", "check_int", "check_seed", "check_workers"]

MAX_SEED = 2**32 - 1             # seeds are 0 .. 2^32 - 1 (the paper's trials: 10 seeds)
MAX_RESETS = 10_000              # episodes per trial (paper: 200)
MAX_STEPS_PER_RESET = 1_000_000  # steps of 0.02 s per episode (paper: 50,000)
MAX_TRIAL_STEPS = 100_000_000    # resets x steps per reset: 10 x the paper's 10^7 steps
MAX_TRIALS = 10_000              # trials (seeds) of one command (paper: 10)
MAX_FRAGMENT_STEPS = 1_000       # l_u, l_min, l_max in steps, i.e. 20 s (paper: 50)
MAX_GIF_SECONDS = 600.0          # s of a recorded episode (default 30)
MAX_GIF_FRAGMENTS = 100          # fragments played one after another in a GIF (default 8)
MAX_EPISODES = 100_000           # Q-learning episodes per run (downstream: 400)
MAX_LEARNING_SEEDS = 1_000       # Q-learning runs per action set (downstream: 10)
MAX_WORKERS = 256                # local worker processes (a 2-core machine: 2)


def check_int(name: str, value, low: int, high: int) -> int:
    """``value`` as an int in [low, high]; ValueError naming ``name`` and the range if not."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not low <= value <= high:
        raise ValueError(f"{name} must be an integer in [{low:,}, {high:,}], got {value!r}")
    return int(value)


def check_seed(seed, trials: int = 1, name: str = "seed") -> int:
    """A first seed whose ``trials`` seeds seed .. seed + trials - 1 are all in [0, MAX_SEED]."""
    high = MAX_SEED - max(int(trials), 1) + 1
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= seed <= high:
        extra = f" (the last of {trials:,} trials must be <= {MAX_SEED:,})" if trials > 1 else ""
        raise ValueError(f"{name} must be an integer in [0, {high:,}]{extra}, got {seed!r}")
    return int(seed)


def check_workers(workers, name: str = "workers") -> int | None:
    """``workers`` as an int in [1, MAX_WORKERS], or None (one per core)."""
    return None if workers is None else check_int(name, workers, 1, MAX_WORKERS)
