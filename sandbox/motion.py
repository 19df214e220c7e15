"""Motion vectors (eq 21) and their heat-map counts (Figs 6, 8-13), from robot positions.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, section 3.3.

eq 21      ``motion_vectors``: q(t) = p(t) - p(t - t') and the signed angle theta(t) from
           q(t - t') to q(t), inside one episode.
Figs 8-13  ``heatmap_counts``: counts of (theta, |q|) on a fixed grid of THETA_BINS columns
           over (-pi, pi] and MAG_BINS rows over [0, mag_max]; ``mag_max_for`` is its top,
           v_max t' dt.
readings   ``peak_mass``: how much of a heat map lies near go forward / turn left / turn
           right / go backward; ``share_within``: how much lies within |theta| < pi/2.

numpy only: ``analysis.py`` builds the per-trial heat maps of a ``TrialSummary`` from these
functions; every name here is imported from ``sandbox.motion``. The choices the paper leaves open (the sampling of
p(t), the angle theta, the grid): docs/decisions.md, "Motion vectors and spread".
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping

import numpy as np

from .limits import check_int, is_int, is_real
from .params import T_PRIME

__all__ = ["T_PRIMES", "QUARTER_T_PRIME", "THETA_BINS", "MAG_BINS", "motion_vectors",
           "heatmap_counts", "theta_edges", "mag_edges", "mag_max_for", "peak_mass",
           "share_within", "check_stride", "episode_vectors", "grid_counts"]

T_PRIMES = (20, T_PRIME, 100, 150)  # steps, the intervals t' of Fig 13; Table 1's t'
QUARTER_T_PRIME = T_PRIME  # steps, t' of the quarter heat maps (Fig 10)
THETA_BINS = 72  # columns of a heat map: 5 degrees each over (-pi, pi]
MAG_BINS = 40  # rows of a heat map: [0, mag_max] in 40 equal parts


# --------------------------------------------------------------------------- eq 21

def check_stride(t_prime, sample_every) -> int:
    """t' / sample_every, or a ValueError naming t_prime."""
    check_int("sample_every", sample_every, 1)
    if not is_int(t_prime) or t_prime < 1 or t_prime % sample_every:
        raise ValueError(f"t_prime must be a positive multiple of sample_every={sample_every} "
                         f"steps, got {t_prime!r}")
    return int(t_prime) // int(sample_every)


def episode_vectors(xy: np.ndarray, t_prime: int, sample_every: int,
                     min_length: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta, |q(t)| and t (steps since the reset) of every angle of one episode (eq 21)."""
    stride = check_stride(t_prime, sample_every)
    xy = np.asarray(xy)
    if xy.ndim != 2 or xy.shape[1] < 2:
        raise ValueError(f"xy must have shape (J, 2) (extra columns are ignored), got {xy.shape}")
    p = xy[stride - 1::stride, :2].astype(np.float64)  # p(t'), p(2t'), ...
    q = np.diff(p, axis=0)                              # q(2t'), q(3t'), ...
    prev, cur = q[:-1], q[1:]                           # q(t - t'), q(t) for t = 3t', 4t', ...
    cross = prev[:, 0] * cur[:, 1] - prev[:, 1] * cur[:, 0]
    dot = (prev * cur).sum(axis=1)
    theta = np.arctan2(cross, dot)
    theta[theta <= -np.pi] = np.pi                      # (-pi, pi]: reversing is +pi
    mag_prev, mag = np.hypot(prev[:, 0], prev[:, 1]), np.hypot(cur[:, 0], cur[:, 1])
    keep = (mag_prev > min_length) & (mag > min_length)
    t = (np.arange(len(cur)) + 3) * int(t_prime)
    return theta[keep], mag[keep], t[keep]


def motion_vectors(xy: np.ndarray, t_prime: int, sample_every: int = 10, *,
                   min_length: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Angles and magnitudes of the robot's motion vectors inside ONE episode (eq 21, Fig 6).

    Args:
        xy: (J, 2) robot positions (m) sampled after steps sample_every, 2 sample_every, ...
            of the episode (a (J, 3) pose array works too: the heading is ignored).
        t_prime: t', steps between the positions p(t); a multiple of sample_every.
        sample_every: steps between the samples of ``xy``.
        min_length: vectors with |q| <= min_length (m) have no direction and are dropped,
            with every angle that uses them. The default drops only exact zeros.

    Returns:
        (theta, magnitude): for every t = 3t', 4t', ... that has both q(t) and q(t - t'),
        theta is the signed angle from q(t - t') to q(t) in (-pi, pi] (counter-clockwise
        positive) and magnitude is |q(t)| in m, where q(t) = p(t) - p(t - t').
    """
    theta, mag, _ = episode_vectors(xy, t_prime, sample_every, min_length)
    return theta, mag


def theta_edges() -> np.ndarray:
    """(THETA_BINS + 1,) column edges (rad) of a heat map, -pi .. pi; columns are right-closed."""
    return np.linspace(-np.pi, np.pi, THETA_BINS + 1)


def mag_edges(mag_max: float) -> np.ndarray:
    """(MAG_BINS + 1,) row edges (m) of a heat map, 0 .. mag_max; rows are left-closed."""
    return np.linspace(0.0, float(mag_max), MAG_BINS + 1)


def _bin_vectors(theta: np.ndarray, mag: np.ndarray, mag_max: float) -> tuple[np.ndarray, np.ndarray]:
    """(row, column) of each vector on the heat-map grid (see the module docstring)."""
    col = np.searchsorted(theta_edges(), theta, side="left") - 1
    col = np.clip(col, 0, THETA_BINS - 1)
    row = np.floor(mag / mag_max * MAG_BINS).astype(np.int64)
    row = np.clip(row, 0, MAG_BINS - 1)
    return row, col


def grid_counts(theta, mag, mag_max) -> np.ndarray:
    row, col = _bin_vectors(theta, mag, mag_max)
    flat = np.bincount(row * THETA_BINS + col, minlength=MAG_BINS * THETA_BINS)
    return flat.reshape(MAG_BINS, THETA_BINS).astype(np.int64)


def _check_mag_max(mag_max) -> float:
    if not (is_real(mag_max) and mag_max > 0):
        raise ValueError(f"mag_max must be a finite number > 0 (m), got {mag_max!r}")
    return float(mag_max)


def _episode_indices(n: int, episodes) -> np.ndarray:
    if episodes is None:
        return np.arange(n)
    if isinstance(episodes, slice):
        return np.arange(n)[episodes]
    idx = np.atleast_1d(np.asarray(episodes))
    if idx.dtype.kind not in "iu":
        raise ValueError(f"episodes must be None, a slice or episode indices, got {episodes!r}")
    if idx.size and (idx.min() < -n or idx.max() >= n):
        raise ValueError(f"episodes must be indices in [0, {n}), got {episodes!r}")
    return idx


def heatmap_counts(poses: np.ndarray, t_prime: int, sample_every: int, mag_max: float,
                   episodes=None) -> np.ndarray:
    """Heat-map counts of the motion vectors of several episodes (Figs 8-13).

    Args:
        poses: (resets, J, 2 or 3) robot poses, sampled as in ``motion_vectors``.
        t_prime, sample_every: as in ``motion_vectors``.
        mag_max: top of the magnitude axis (m); larger magnitudes count in the last row.
        episodes: None (all), a slice, or an array of episode indices.

    Returns:
        (MAG_BINS, THETA_BINS) int64 counts: row = |q(t)| bin (0 at the bottom), column =
        theta bin (-pi at the left). Each episode is its own trajectory: no vector spans a
        reset. The total is the number of motion vectors.
    """
    mag_max = _check_mag_max(mag_max)
    check_stride(t_prime, sample_every)
    poses = np.asarray(poses)
    if poses.ndim != 3 or poses.shape[2] < 2:
        raise ValueError(f"poses must have shape (resets, J, 2 or 3), got {poses.shape}")
    counts = np.zeros((MAG_BINS, THETA_BINS), dtype=np.int64)
    for e in _episode_indices(len(poses), episodes):
        theta, mag, _ = episode_vectors(poses[e], t_prime, sample_every)
        counts += grid_counts(theta, mag, mag_max)
    return counts


def mag_max_for(world_params, t_prime: int) -> float:
    """v_max t' dt (m): the farthest the robot can drive in t' steps, the heat maps' top.

    world_params: a WorldParams or its dict (``max_wheel_speed`` in m/s, ``dt`` in s).
    """
    get = world_params.get if isinstance(world_params, Mapping) else \
        (lambda k: getattr(world_params, k))
    return float(get("max_wheel_speed")) * int(t_prime) * float(get("dt"))



# --------------------------------------------------------------------------- readings

def peak_mass(counts: np.ndarray, centres: Iterable[float] = (0.0, np.pi / 2, -np.pi / 2, np.pi),
              half_width: float = np.pi / 12) -> dict:
    """Share of a heat map's vectors whose theta column lies within +-half_width of each centre.

    A column counts if its centre angle is within half_width of the centre, measured around
    the circle (pi and -pi are the same angle). The defaults are the four responses of Fig 8a:
    go forward (0), turn left (pi/2), turn right (-pi/2), go backward (pi). With 5 degree
    columns and half_width = 15 degrees, six columns belong to each centre. Returns
    {centre: share}; shares are nan for an empty heat map.
    """
    counts = np.asarray(counts, dtype=float)
    if counts.ndim != 2:
        raise ValueError(f"counts must be a 2-D heat map (magnitude, theta), got {counts.shape}")
    per_col = counts.sum(axis=0)
    n = len(per_col)
    col_centres = -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n
    total = per_col.sum()
    out = {}
    for c in centres:
        d = np.angle(np.exp(1j * (col_centres - c)))  # wrapped difference in [-pi, pi]
        inside = np.abs(d) <= half_width + 1e-12
        out[c] = float(per_col[inside].sum() / total) if total > 0 else math.nan
    return out


def share_within(counts: np.ndarray, half_width: float = np.pi / 2) -> float:
    """Share of a heat map's vectors whose theta column centre lies within +-half_width of 0
    (default: |theta| < pi / 2, the band of Random in Figs 8c and 12); nan if empty."""
    per_col = np.asarray(counts, dtype=float).sum(axis=0)
    centres = -np.pi + (np.arange(len(per_col)) + 0.5) * 2 * np.pi / len(per_col)
    total = per_col.sum()
    return float(per_col[np.abs(centres) < half_width].sum() / total) if total > 0 else math.nan
