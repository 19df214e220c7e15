"""The bootstrap over trials: resampled statistics, one-sided p-values, intervals, Holm.

The numpy-only primitives under the pre-registered decision rules of ``verdicts.py`` (which
re-exports every name here) and the seed lessons of the notebooks. Trials are the unit of
resampling: a row of per-trial values (or a trial's K checkpoints together) is drawn with
replacement, B times, from one ``np.random.Generator`` handed in by the caller.

bootstrap_stat      B replicates of stat(x)
bootstrap_diff      B replicates of stat(x) - stat(y), paired or unpaired
bootstrap_pvalues   one-sided p-values (p_greater, p_less) from the centred replicates
percentile_ci       two-sided percentile interval of given coverage
holm                Holm step-down adjusted p-values (family-wise error rate)
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .limits import check_real

__all__ = ["Stat", "as_trials", "check_paired", "bootstrap_stat", "bootstrap_diff", "bootstrap_pvalues",
           "percentile_ci", "holm"]

_BLOCK = 1 << 22  # at most this many resampled values in memory at once (about 32 MB)


# --------------------------------------------------------------------------- primitives

Stat = Callable[..., np.ndarray]  # numpy-style reduction: stat(array, axis=...) like np.mean


def as_trials(name: str, values, ndim: int = 1) -> np.ndarray:
    """``values`` as a C-contiguous float64 array of per-trial rows; ValueError naming ``name``
    if it is not ``ndim``-D, empty, has fewer than 2 trials or non-finite values."""
    try:
        array = np.ascontiguousarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers") from None
    if array.size == 0:
        raise ValueError(f"{name} is empty")
    if array.ndim != ndim:
        shape = "(trials,)" if ndim == 1 else "(trials, checkpoints)"
        raise ValueError(f"{name} must be {ndim}-D {shape}, got shape {array.shape}")
    if len(array) < 2:
        raise ValueError(f"{name} needs at least 2 trials, got {len(array)}")
    if np.isnan(array).any():
        raise ValueError(f"{name} contains nan")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} contains inf")
    return array


def check_paired(x: np.ndarray, y: np.ndarray, names: str = "x and y") -> None:
    if len(x) != len(y):
        raise ValueError(f"paired {names} must have the same number of trials, "
                         f"got {len(x)} and {len(y)}")


def _stat_of_rows(values: np.ndarray, index: np.ndarray, stat: Stat) -> np.ndarray:
    """stat over the trials picked by each row of ``index`` (n_boot, n): shape (n_boot, ...).
    Vectorised, in blocks of rows to bound memory."""
    rows = max(1, _BLOCK // (index.shape[1] * (values.size // len(values))))
    return np.concatenate([np.asarray(stat(values[index[i:i + rows]], axis=1), dtype=float)
                           for i in range(0, len(index), rows)])


def bootstrap_stat(x, stat: Stat = np.mean, *, n_boot: int, rng: np.random.Generator
                   ) -> np.ndarray:
    """Bootstrap replicates of stat(x): trials (rows of x) resampled with replacement.

    ``stat`` is a numpy-style reduction called as stat(array, axis=...) (np.mean, np.median,
    ...). Returns shape (n_boot,) for 1-D x, (n_boot, K) for x of shape (n, K).
    """
    x = as_trials("x", x, np.ndim(x))
    index = rng.integers(0, len(x), size=(n_boot, len(x)))
    return _stat_of_rows(x, index, stat)


def bootstrap_diff(x, y, stat: Stat = np.mean, *, paired: bool, n_boot: int,
                   rng: np.random.Generator) -> np.ndarray:
    """Bootstrap replicates of stat(x) - stat(y), shape (n_boot,) (or (n_boot, K) for
    (n, K) inputs: the K columns of a trial are resampled together).

    Unpaired: x's and y's trials are resampled independently, each to its own size (x first).
    Paired: trial i of x belongs with trial i of y; one index draw per replicate serves both.
    """
    x, y = as_trials("x", x, np.ndim(x)), as_trials("y", y, np.ndim(y))
    if not paired:
        return (bootstrap_stat(x, stat, n_boot=n_boot, rng=rng)
                - bootstrap_stat(y, stat, n_boot=n_boot, rng=rng))
    check_paired(x, y)
    index = rng.integers(0, len(x), size=(n_boot, len(x)))
    return _stat_of_rows(x, index, stat) - _stat_of_rows(y, index, stat)


def bootstrap_pvalues(observed, replicates) -> tuple:
    """One-sided p-values (p_greater, p_less) from the centred bootstrap distribution.

    p_greater = (1 + #{d* - d >= d}) / (B + 1) tests H0: true difference <= 0;
    p_less    = (1 + #{d* - d <= d}) / (B + 1) tests H0: true difference >= 0.
    ``observed`` d is a scalar (or shape (K,)); ``replicates`` d* has shape (B,) (or (B, K)).
    """
    d = np.asarray(observed, dtype=float)
    replicates = np.asarray(replicates, dtype=float)
    centred = replicates - d
    n_boot = len(replicates)
    p_greater = (1 + np.count_nonzero(centred >= d, axis=0)) / (n_boot + 1)
    p_less = (1 + np.count_nonzero(centred <= d, axis=0)) / (n_boot + 1)
    return p_greater, p_less


def percentile_ci(replicates, level: float) -> tuple:
    """Two-sided percentile interval (low, high) of the replicates (along axis 0) with
    coverage ``level``: the (1 - level)/2 and (1 + level)/2 quantiles, linear interpolation."""
    check_real("level", level, 0.0, 1.0, open_low=True, open_high=True)
    low, high = np.quantile(np.asarray(replicates, dtype=float),
                            [(1 - level) / 2, (1 + level) / 2], axis=0, method="linear")
    return low, high


def holm(pvalues) -> np.ndarray:
    """Holm step-down adjusted p-values, in the input order.

    With p sorted ascending, p_(1) <= ... <= p_(K): adjusted p_(i) = max over j <= i of
    min(1, (K - j + 1) p_(j)).
    """
    p = np.asarray(pvalues, dtype=float)
    if p.ndim != 1 or p.size == 0:
        raise ValueError(f"pvalues must be a non-empty 1-D sequence, got shape {p.shape}")
    if np.isnan(p).any() or (p < 0).any() or (p > 1).any():
        raise ValueError("pvalues must lie in [0, 1]")
    k = len(p)
    order = np.argsort(p, kind="stable")
    scaled = np.minimum(1.0, (k - np.arange(k)) * p[order])
    adjusted = np.empty(k)
    adjusted[order] = np.maximum.accumulate(scaled)
    return adjusted
