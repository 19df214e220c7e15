"""The motion-vector heat maps of section 3.3: Figs 8, 9, 10, 12 and 13, and their shared drawing.

The image of a panel is the share of that panel's motion vectors (eq 21) in each bin
(counts / total, so it sums to 1), on a square-root colour map (PowerNorm, gamma = 0.5) so
that weaker structure stays visible beside strong peaks. Figs 8, 9, 12 and 13, whose panels
are compared by shape, give each panel its own scale, saturating at its 99.5th percentile bin
(said in the caption, ``PER_PANEL_NOTE``); Fig 10's quarters share one scale and one colour
bar. x = theta (rad) over (-pi, pi], y = |q| (m) over [0, v_max t' dt]; the grid is
motion.THETA_BINS x motion.MAG_BINS. theta > 0 is a left (counter-clockwise) turn
(``heat_map_guides`` names the directions on the top axis).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from matplotlib.colors import PowerNorm
from matplotlib.figure import Figure

from .. import analysis, motion
from ..params import T_PRIME
from ..analysis import TrialSummary
from ..style import (ALGORITHM_COLOURS, HEAT_GAMMA, HEATMAP_CMAP, ON_DARK_COLOUR, PI_TICKS,
                     REFERENCE_COLOUR)
from .common import _as_groups, _as_rr_groups, _figure, _footnote, _scale_note

__all__ = ["PER_PANEL_QUANTILE", "PER_PANEL_NOTE", "heat_map_guides", "fig08_heatmaps",
           "fig09_heatmaps_per_trial", "fig10_quarters", "fig12_heatmaps_rr",
           "fig13_heatmaps_tprime"]

def _mag_max(runs: Sequence[TrialSummary], t_prime: int) -> float:
    values = {round(s.mag_max(t_prime), 12) for s in runs}
    if len(values) != 1:
        raise ValueError(f"trials with different worlds cannot share a heat map at t'={t_prime} "
                         f"(mag_max {sorted(values)} m)")
    return values.pop()


def _shares(counts: np.ndarray) -> np.ndarray:
    counts = np.asarray(counts, dtype=float)
    total = counts.sum()
    return counts / total if total > 0 else np.zeros_like(counts)


def _heat_norm(images: Sequence[np.ndarray]) -> PowerNorm:
    vmax = max((float(im.max()) for im in images if im.size), default=0.0)
    return PowerNorm(gamma=HEAT_GAMMA, vmin=0.0, vmax=vmax if vmax > 0 else 1.0)


PER_PANEL_QUANTILE = 0.995  # a per-panel colour scale saturates at this quantile of its bins
PER_PANEL_NOTE = (f"colour scale per panel (compare shapes, not brightness), saturating at the "
                  f"{100 * PER_PANEL_QUANTILE:g}th percentile of its bins")


def _panel_norm(image: np.ndarray) -> PowerNorm:
    """A panel's own scale: one hot bin of one trial cannot darken the rest."""
    vmax = float(np.quantile(image, PER_PANEL_QUANTILE)) if image.size else 0.0
    vmax = vmax if vmax > 0 else (float(image.max()) if image.size and image.max() > 0 else 1.0)
    return PowerNorm(gamma=HEAT_GAMMA, vmin=0.0, vmax=vmax)


def _draw_heatmap(ax, counts: np.ndarray, mag_max: float, norm, title: str,
                  guides: bool = True, labels: tuple[bool, bool] = (True, True)):
    """One heat-map panel; returns the AxesImage (its array is the share per bin)."""
    image = _shares(counts)
    im = ax.imshow(image, origin="lower", extent=(-np.pi, np.pi, 0.0, mag_max), aspect="auto",
                   cmap=HEATMAP_CMAP, norm=norm, interpolation="nearest")
    ax.set_xticks(*PI_TICKS)
    ax.set_title(title, fontsize=10)
    if labels[0]:
        ax.set_xlabel("relative angle θ (rad)")
    if labels[1]:
        ax.set_ylabel("|q| (m)")
    total = int(np.asarray(counts).sum())
    if total == 0:
        ax.text(0.5, 0.5, "no motion vectors\n(episodes shorter than 3 t')", transform=ax.transAxes,
                ha="center", va="center", color=ON_DARK_COLOUR, fontsize=8)
    else:
        ax.text(0.02, 0.97, f"n = {total:,}", transform=ax.transAxes, ha="left", va="top",
                color=ON_DARK_COLOUR, fontsize=7)
    if guides:
        heat_map_guides(ax)
    return im


def heat_map_guides(ax) -> None:
    """Name the directions on a heat map's top axis: back, turn right, forward, turn left."""
    top = ax.secondary_xaxis("top")
    top.set_xticks([-np.pi, -np.pi / 2, 0.0, np.pi / 2, np.pi],
                   ["back", "turn right", "forward", "turn left", "back"])
    top.tick_params(labelsize=7, length=2, colors=REFERENCE_COLOUR)
    for x in (-np.pi / 2, 0.0, np.pi / 2):
        ax.axvline(x, color=ON_DARK_COLOUR, lw=0.5, alpha=0.35, ls=":")


def _heat_colourbar(fig: Figure, im, axes) -> None:
    cb = fig.colorbar(im, ax=axes, shrink=0.9, pad=0.02)
    cb.set_label("share of motion vectors per bin (√ scale)")


def _tprime_note(t_prime: int, runs: Sequence[TrialSummary]) -> str:
    dt = runs[0].dt
    return f"t' = {t_prime} steps = {t_prime * dt:g} s"


# --------------------------------------------------------------------------- Figs 8-10, 12-13

def _heat_panels(fig: Figure, panels: Sequence[tuple[str, np.ndarray, float]], ncols: int,
                 guides: bool = True, per_panel: bool = False):
    """panels: (title, counts, mag_max). Returns the axes (flat) and the images.

    per_panel: each panel its own colour scale (``_panel_norm``), for figures whose panels
    are compared by shape; else one scale and one colour bar for all."""
    nrows = math.ceil(len(panels) / ncols)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    shares = [_shares(c) for _, c, _ in panels]
    shared = _heat_norm(shares)
    images = []
    for n, (ax, (title, counts, mag_max)) in enumerate(zip(axes, panels)):
        row, col = divmod(n, ncols)
        norm = _panel_norm(shares[n]) if per_panel else shared
        images.append(_draw_heatmap(ax, counts, mag_max, norm, title, guides=guides,
                                    labels=(row == nrows - 1 or n + ncols >= len(panels), col == 0)))
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    if not per_panel:
        _heat_colourbar(fig, images[0], list(axes[:len(panels)]))
    return axes[:len(panels)], images


def fig08_heatmaps(groups, t_prime: int = T_PRIME) -> Figure:
    """Fig 8: one motion-vector heat map per algorithm, all vectors of all its trials.

    Each image is the share of the group's vectors per bin, each panel on its own colour
    scale (compared by shape; one stationary bin of one algorithm would darken the rest).
    """
    groups = _as_groups(groups)
    panels = []
    for n, (name, runs) in enumerate(groups.items()):
        panels.append((f"({chr(97 + n)}) Algorithm {name}" if name in ALGORITHM_COLOURS else
                       f"({chr(97 + n)}) {name}", analysis.total_heatmap(runs, t_prime),
                       _mag_max(runs, t_prime)))
    fig = _figure(4.2 * len(panels) + 1.2, 4.4)
    _heat_panels(fig, panels, ncols=len(panels), per_panel=True)
    first = next(iter(groups.values()))
    fig.suptitle(f"Fig. 8 — Motion-vector heat map of each algorithm ({_tprime_note(t_prime, first)})",
                 fontsize=11)
    _footnote(fig, f"{_scale_note(groups)}; {PER_PANEL_NOTE}")
    return fig


def fig09_heatmaps_per_trial(groups, t_prime: int = T_PRIME) -> Figure:
    """Fig 9: one heat map per trial; one row per algorithm, one column per trial."""
    groups = _as_groups(groups)
    ncols = max(len(v) for v in groups.values())
    nrows = len(groups)
    fig = _figure(min(2.3 * ncols + 1.5, 24), 2.3 * nrows + 1.0)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    images = []
    for r, (name, runs) in enumerate(groups.items()):
        mag_max = _mag_max(runs, t_prime)
        for c in range(ncols):
            ax = axes[r, c]
            if c >= len(runs):
                ax.set_visible(False)
                continue
            s = runs[c]
            counts = analysis.total_heatmap([s], t_prime)
            images.append(_draw_heatmap(ax, counts, mag_max, _panel_norm(_shares(counts)),
                                        f"seed {s.seed}", guides=False,
                                        labels=(r == nrows - 1, c == 0)))
            if c == 0:
                ax.set_ylabel(f"({chr(97 + r)}) {name}\n|q| (m)")
            ax.tick_params(labelsize=7)
    first = next(iter(groups.values()))
    fig.suptitle(f"Fig. 9 — Motion-vector heat map of each trial ({_tprime_note(t_prime, first)})",
                 fontsize=11)
    _footnote(fig, f"{_scale_note(groups)}; {PER_PANEL_NOTE}")
    return fig


def fig10_quarters(summaries) -> Figure:
    """Fig 10: Algorithm A's heat maps (t' = 50, all trials) in the four quarters of the run,
    [0, t_max/4], [t_max/4, t_max/2], [t_max/2, 3 t_max/4], [3 t_max/4, t_max]."""
    runs = analysis.summaries_of(summaries)
    t_prime = motion.QUARTER_T_PRIME
    mag_max = _mag_max(runs, t_prime)
    quarters = np.sum([s.quarter_heatmaps for s in runs], axis=0, dtype=np.int64)
    t_max = max(s.t_max_s for s in runs) / 1000.0
    names = ["[0, $t_{max}$/4]", "[$t_{max}$/4, $t_{max}$/2]", "[$t_{max}$/2, 3$t_{max}$/4]",
             "[3$t_{max}$/4, $t_{max}$]"]
    panels = [(f"{names[k]} = [{k * t_max / 4:g}, {(k + 1) * t_max / 4:g}] 10³ s", quarters[k], mag_max)
              for k in range(4)]
    fig = _figure(15, 4.2)
    _heat_panels(fig, panels, ncols=4)
    name = runs[0].name or "A"
    fig.suptitle(f"Fig. 10 — Motion-vector heat map of each time section, Algorithm {name} "
                 f"($r_r$ = {runs[0].explorer['r_r']:g}, {_tprime_note(t_prime, runs)})", fontsize=11)
    _footnote(fig, _scale_note({name: runs}))
    return fig


def fig12_heatmaps_rr(groups_by_rr, t_prime: int = T_PRIME) -> Figure:
    """Fig 12: heat maps of Algorithm A for several r_r (r_r = 1.0 is Algorithm Random)."""
    groups = _as_rr_groups(groups_by_rr)
    panels = [(f"$r_r$ = {rr:g}" + (" (Random)" if rr == 1.0 else ""),
               analysis.total_heatmap(runs, t_prime), _mag_max(runs, t_prime))
              for rr, runs in groups.items()]
    ncols = min(len(panels), 5)
    fig = _figure(3.6 * ncols + 1.2, 3.9 * math.ceil(len(panels) / ncols) + 0.6)
    _heat_panels(fig, panels, ncols=ncols, per_panel=True)
    first = next(iter(groups.values()))
    fig.suptitle(f"Fig. 12 — Motion-vector heat map of various $r_r$ values "
                 f"({_tprime_note(t_prime, first)})", fontsize=11)
    _footnote(fig, f"{_scale_note({f'r_r={k:g}': v for k, v in groups.items()})}; {PER_PANEL_NOTE}")
    return fig


def fig13_heatmaps_tprime(summaries, t_primes: Sequence[int] = motion.T_PRIMES) -> Figure:
    """Fig 13: Algorithm A's heat maps (all trials) for the intervals t' = 20, 50, 100, 150.
    Each panel's magnitude axis runs to v_max t' dt."""
    runs = analysis.summaries_of(summaries)
    panels = [(_tprime_note(t, runs), analysis.total_heatmap(runs, t), _mag_max(runs, t))
              for t in t_primes]
    fig = _figure(3.7 * len(panels) + 1.2, 4.2)
    _heat_panels(fig, panels, ncols=len(panels), per_panel=True)
    name = runs[0].name or "A"
    fig.suptitle(f"Fig. 13 — Motion-vector heat map of various time intervals t', Algorithm {name} "
                 f"($l_u$ = {runs[0].explorer['l_u']} steps)", fontsize=11)
    _footnote(fig, f"{_scale_note({name: runs})}; {PER_PANEL_NOTE}")
    return fig
