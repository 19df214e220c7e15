"""Intervals for few trials: Student's t (Welch for two groups) and the normal quantile.

The small-n counterpart of ``bootstrap.py``: a percentile bootstrap of 2 or 3 trials is far
too narrow, a t interval widens with t's quantile instead (12.7 × the standard error at 1
degree of freedom, 4.30 at 2, 2.78 at 4). The t distribution is computed here (the
regularized incomplete beta function by its continued fraction), so the package needs no
SciPy. Used by ``voice.say_few`` and ``voice.say_between`` (docs/teaching.md).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["t_quantile", "t_interval", "normal_quantile"]


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the regularized incomplete beta function (modified Lentz)."""
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 400):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)),
                   -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + aa * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + aa / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return h


def _t_cdf(t: float, df: float) -> float:
    """P(T <= t) of Student's t with ``df`` (> 0, real) degrees of freedom."""
    x = df / (df + t * t)
    a, b = df / 2.0, 0.5
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                     + a * math.log(x) + b * math.log1p(-x)) if 0 < x < 1 else 0.0
    ibeta = front * _betacf(a, b, x) / a if x < (a + 1) / (a + b + 2) else 1 - front * _betacf(b, a, 1 - x) / b
    tail = 0.5 * (ibeta if 0 < x < 1 else (1.0 if x >= 1 else 0.0))
    return 1 - tail if t >= 0 else tail


def t_quantile(p: float, df: float) -> float:
    """The p-quantile of Student's t with ``df`` degrees of freedom (bisection on the cdf)."""
    if not 0 < p < 1 or not df > 0:
        raise ValueError(f"p must lie in (0, 1) and df be > 0, got p={p!r}, df={df!r}")
    lo, hi = -1e6, 1e6
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if _t_cdf(mid, df) < p else (lo, mid)
    return (lo + hi) / 2


def t_interval(x, y, paired: bool = False, level: float = 0.95) -> tuple[float, float, float, float]:
    """(difference of means, low, high, df): the ``level`` t interval of mean(x) − mean(y);
    Welch's (unequal variances, Welch–Satterthwaite df) unpaired, the one-sample t of x − y
    paired. Needs at least two values per group (a variance); a zero spread gives a zero-width
    interval."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if paired:
        d = x - y
        n = len(d)
        se, df = float(d.std(ddof=1)) / math.sqrt(n), n - 1.0
    else:
        vx, vy = x.var(ddof=1) / len(x), y.var(ddof=1) / len(y)
        se = math.sqrt(vx + vy)
        denominator = vx ** 2 / (len(x) - 1) + vy ** 2 / (len(y) - 1)
        df = (vx + vy) ** 2 / denominator if denominator > 0 else len(x) + len(y) - 2.0
    diff = float(x.mean() - y.mean())
    half = t_quantile((1 + level) / 2, df) * se
    return diff, diff - half, diff + half, float(df)


def _erfinv(y: float) -> float:
    """Inverse error function by Newton's method on math.erf."""
    x = 0.0
    for _ in range(60):
        x -= (math.erf(x) - y) / (2 / math.sqrt(math.pi) * math.exp(-x * x))
    return x


def normal_quantile(p: float) -> float:
    """The p-quantile of the standard normal distribution, p in (0, 1)."""
    if not 0 < p < 1:
        raise ValueError(f"p must lie in (0, 1), got {p!r}")
    return math.sqrt(2) * _erfinv(2 * p - 1)
