"""The helpers every figure shares, and the house style as the figures use it.

Colours, scales and the paper's numbers are defined once in ``sandbox.style`` and read from
there (``style.ALGORITHM_COLOURS``: A blue, A' orange, Random grey; ``style.DISCARD_COLOURS``);
r_r is coloured on the sequential "viridis" scale (``rr_colour``).
Cover-rate curves: the mean over trials is exact (a step function evaluated at every
discovery time of the group, ``band_times``); the band is +-1 sample standard deviation
(ddof = 1), not drawn for a single trial. Time is in 10^3 s, as in the paper.
Scale: every figure made from trials says at the bottom how big the run was (trials x
episodes x seconds per episode) beside the paper's 10 x 200 x 1000 s (``_scale_note``).
Figures are built on ``matplotlib.figure.Figure`` directly (no pyplot, no global state).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from .. import analysis
from ..analysis import TrialSummary
from ..style import ALGORITHM_COLOURS, NOTE_COLOUR, OTHER_COLOURS, PAPER_SCALE, RR_CMAP

__all__ = ["colour_for", "rr_colour", "band_times"]

_PAPER_SCALE = f"paper: {PAPER_SCALE}"


# --------------------------------------------------------------------------- helpers

def colour_for(name: str, index: int = 0) -> str:
    """The colour of an algorithm: A, A' and Random fixed; other names take a colour by index."""
    if name in ALGORITHM_COLOURS:
        return ALGORITHM_COLOURS[name]
    return OTHER_COLOURS[index % len(OTHER_COLOURS)]


def rr_colour(r_r: float):
    """The colour of r_r on the sequential palette (dark = small r_r, light = r_r = 1, Random)."""
    return colormaps[RR_CMAP](0.05 + 0.8 * float(r_r))


def wrap_parts(parts, joiner: str, limit: int) -> list[str]:
    """Join ``parts`` with ``joiner`` into lines of at most ``limit`` characters (a part longer
    than that gets a line of its own); a line that goes on ends with ``joiner``'s first mark."""
    lines, line = [], ""
    for part in parts:
        candidate = f"{line}{joiner}{part}" if line else part
        if line and len(candidate) > limit:
            lines.append(line + joiner.strip())
            line = part
        else:
            line = candidate
    return lines + [line]


def _figure(width: float, height: float) -> Figure:
    return Figure(figsize=(width, height), layout="constrained")


def _footnote(fig: Figure, text: str) -> None:
    """A small grey note at the bottom of the figure, wrapped at '; ', kept clear of the axes."""
    width, height = fig.get_size_inches()
    limit = max(40, int(width * 17))  # characters per line at 7.5 pt
    lines = wrap_parts(text.replace("   (", "; (").split("; "), "; ", limit)
    h = min(0.3, (0.1 + 0.15 * len(lines)) / height)
    fig.get_layout_engine().set(rect=(0, h, 1, 1 - h))
    fig.text(0.01, h / 2, "\n".join(lines), fontsize=7.5, color=NOTE_COLOUR, va="center", ha="left",
             gid="footnote")


def _as_groups(groups) -> dict[str, list[TrialSummary]]:
    """A dict name -> trials (summarized) from a dict or a flat list of trials."""
    if isinstance(groups, Mapping):
        out = {k: analysis.summaries_of(v) for k, v in groups.items()}
    else:
        out = analysis.group(groups)
    if not out:
        raise ValueError("need at least one group of trials (got none)")
    return out


def _as_rr_groups(groups_by_rr) -> dict[float, list[TrialSummary]]:
    if isinstance(groups_by_rr, Mapping):
        out = {float(k): analysis.summaries_of(v) for k, v in groups_by_rr.items()}
    else:
        out = analysis.group(groups_by_rr, key=lambda s: float(s.explorer["r_r"]))
    if not out:
        raise ValueError("need at least one r_r group of trials (got none)")
    return dict(sorted(out.items()))


def _scale_note(groups: Mapping) -> str:
    """"scale: 3 trials × 2 episodes × 60 s" (per group when the groups differ)."""
    parts = {}
    for name, runs in groups.items():
        sizes = sorted({(s.resets, s.episode_s) for s in runs})
        text = ", ".join(f"{r} episode{'s' if r != 1 else ''} × {e:g} s" for r, e in sizes)
        parts[name] = f"{len(runs)} trial{'s' if len(runs) != 1 else ''} × {text}"
    if len(set(parts.values())) == 1:
        body = next(iter(parts.values())) + (" each" if len(parts) > 1 else "")
    else:
        body = "; ".join(f"{k}: {v}" for k, v in parts.items())
    return f"scale: {body}   ({_PAPER_SCALE})"


def band_times(summaries) -> np.ndarray:
    """Times (s) at which the mean cover-rate curve of these trials can change: 0, every
    discovery and the end. Evaluating the step functions there gives the exact mean."""
    runs = analysis.summaries_of(summaries)
    t = np.unique(np.concatenate([s.cover_rate_curve()[0] for s in runs]))
    return t


def _ui_times(summaries, cap: int = 4000) -> np.ndarray:
    runs = analysis.summaries_of(summaries)
    t_max = max(s.t_max_s for s in runs)
    t = np.unique(np.concatenate([[0.0, t_max]] + [(s.ui_size[1:, 0] + 1) * s.dt for s in runs]))
    if len(t) > cap:  # many changes (A discards often): a fine regular grid is enough
        t = np.linspace(0.0, t_max, cap)
    return t


def _band(ax, times_s, mean, std, colour, label, gid, linestyle="-") -> None:
    ax.plot(times_s / 1000.0, mean, color=colour, lw=1.8, label=label, drawstyle="steps-post",
            gid=gid, linestyle=linestyle)
    if np.all(np.isfinite(std)) and len(std):
        ax.fill_between(times_s / 1000.0, mean - std, mean + std, color=colour, alpha=0.18,
                        step="post", lw=0, gid=gid.replace("mean", "band"))


def _cover_axes(ax, t_max_s: float) -> None:
    ax.set_xlabel("time (10³ s)")
    ax.set_ylabel("sensor cover rate $r_s = n_d / n_{bin}$ (eq 20)")
    ax.set_xlim(0, t_max_s / 1000.0 if t_max_s > 0 else 1)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3, lw=0.6)


def _fmt(x: float, digits: int = 4) -> str:
    return "n/a" if not np.isfinite(x) else f"{x:.{digits}f}"
