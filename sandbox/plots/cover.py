"""The sensor cover rate r_s (eq 20, section 3.2 of the paper): Figs 7 and 11, Table 2.

fig07_cover_rate         Fig 7   r_s of A, A', Random: mean over trials +-1 std
table2                   Table 2 standard deviation of the final r_s (csv, markdown)
fig11_cover_rate_rr      Fig 11  r_s of Algorithm A for several r_r (1.0 = Random, dashed)
"""

from __future__ import annotations

import csv
import io
import math
from typing import Mapping

import numpy as np
from matplotlib.figure import Figure

from .. import analysis
from ..style import PAPER_TABLE2
from .common import (_as_groups, _as_rr_groups, _band, _cover_axes, _figure, _fmt, _footnote,
                     _scale_note, band_times, colour_for, rr_colour)

__all__ = ["fig07_cover_rate", "table2", "fig11_cover_rate_rr"]

# --------------------------------------------------------------------------- Fig 7, Table 2

def _cover_figure(groups: Mapping, colours: Mapping, labels: Mapping, fig_title: str,
                  linestyles: Mapping | None = None) -> Figure:
    fig = _figure(8.5, 5.2)
    ax = fig.add_subplot()
    t_max = 0.0
    for key, runs in groups.items():
        times = band_times(runs)
        mean, std = analysis.cover_rate_band(runs, times)
        final = f"{_fmt(mean[-1], 3)}" + (f" ± {_fmt(std[-1], 3)}" if np.isfinite(std[-1]) else "")
        _band(ax, times, mean, std, colours[key], f"{labels[key]} (n = {len(runs)}): {final}",
              gid=f"mean:{key}", linestyle=(linestyles or {}).get(key, "-"))
        t_max = max(t_max, times[-1])
    _cover_axes(ax, t_max)
    ax.legend(loc="upper left", fontsize=8.5, title="mean ± 1 std over trials; final value",
              title_fontsize=8)
    fig.suptitle(fig_title, fontsize=11)
    _footnote(fig, _scale_note({labels[k]: v for k, v in groups.items()})
              + f"; $n_{{bin}}$ = {next(iter(groups.values()))[0].n_bins}")
    return fig


def fig07_cover_rate(groups) -> Figure:
    """Fig 7: mean sensor cover rate r_s (eq 20) over time per algorithm, +-1 std band.

    groups: {name: [TrialSummary or TrialResult, ...]} (e.g. A, A', Random), or a flat list
    (grouped by name). The mean is exact at every discovery time (``band_times``).
    """
    groups = _as_groups(groups)
    colours = {k: colour_for(k, i) for i, k in enumerate(groups)}
    return _cover_figure(groups, colours, {k: k for k in groups},
                         "Fig. 7 — Sensor cover rate of each algorithm (mean of the trials)")


def table2(groups) -> tuple[str, str]:
    """Table 2: standard deviation over trials of the final sensor cover rate, per algorithm.

    Returns (csv, markdown). Columns: algorithm, trials, t_max (s), final mean, final std
    (ddof = 1; n/a with one trial) and the paper's std where the paper has one.
    """
    groups = _as_groups(groups)
    rows = []
    for name, runs in groups.items():
        paper = PAPER_TABLE2.get(name, math.nan)
        rows.append((name, len(runs), max(s.t_max_s for s in runs), analysis.final_mean(runs),
                     analysis.final_std(runs), paper))
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["algorithm", "trials", "t_max_s", "final_mean", "final_std", "paper_std"])
    for name, n, t_max, mean, std, paper in rows:
        writer.writerow([name, n, f"{t_max:g}", f"{mean:.6f}",
                         "" if not np.isfinite(std) else f"{std:.6f}",
                         "" if not np.isfinite(paper) else f"{paper:.4f}"])
    md = ["| Algorithm | trials | final $r_s$ (mean) | standard deviation | paper |",
          "|---|---:|---:|---:|---:|"]
    for name, n, t_max, mean, std, paper in rows:
        md.append(f"| {name} | {n} | {mean:.4f} | {_fmt(std)} | {_fmt(paper)} |")
    md.append("")
    md.append(f"Table 2: standard deviation over trials (ddof = 1) of the sensor cover rate at the "
              f"end of the run. {_scale_note(groups)}.")
    return buf.getvalue(), "\n".join(md) + "\n"


# --------------------------------------------------------------------------- Fig 11

def fig11_cover_rate_rr(groups_by_rr) -> Figure:
    """Fig 11: mean sensor cover rate of Algorithm A for several r_r (0.1, 0.3, 0.5, 0.7,
    and 1.0 = Random, dashed), +-1 std band, on a sequential palette.

    groups_by_rr: {r_r: [trials]} or a flat list (grouped by explorer r_r).
    """
    groups = _as_rr_groups(groups_by_rr)
    colours = {k: rr_colour(k) for k in groups}
    labels = {k: f"$r_r$ = {k:g}" + (" (Random)" if k == 1.0 else "") for k in groups}
    styles = {k: "--" if k == 1.0 else "-" for k in groups}
    return _cover_figure(groups, colours, labels,
                         "Fig. 11 — Sensor cover rate of various $r_r$ values (mean of the trials)",
                         linestyles=styles)
