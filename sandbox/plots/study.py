"""The project's study of the w = 0 discard rule (eq 18): not a figure of the paper.

fig_discard_readings: the cover rate and n(U_I) over time for each reading of the rule.
"""

from __future__ import annotations

from matplotlib.figure import Figure

from .. import analysis
from ..analysis import TrialSummary
from ..style import ALGORITHM_COLOURS, DISCARD_COLOURS
from .common import (_as_groups, _band, _cover_axes, _figure, _fmt, _footnote, _scale_note,
                     _ui_times, band_times, colour_for)

__all__ = ["fig_discard_readings"]

# --------------------------------------------------------------------------- discard study

def _reading(s: TrialSummary) -> str:
    return "random" if not s.explorer.get("extract", True) else str(s.explorer.get("discard", ""))


def fig_discard_readings(groups) -> Figure:
    """The project's study of the w = 0 discard rule (eq 18; not a figure of the paper).

    Top: mean sensor cover rate over time (+-1 std) for each discard reading (never, literal,
    after_window, after_plays, birth_credit) and Random. Bottom: mean n(U_I), the number of
    extracted fragments kept, over time (+-1 std). Colours by reading (``DISCARD_COLOURS``).
    """
    groups = _as_groups(groups)
    fig = _figure(9, 8)
    ax_r, ax_u = fig.subplots(2, 1, sharex=True)
    t_max = 0.0
    for n, (name, runs) in enumerate(groups.items()):
        reading = _reading(runs[0])
        colour = ALGORITHM_COLOURS["Random"] if reading == "random" else \
            DISCARD_COLOURS.get(reading, colour_for(name, n))
        label = name if reading in name.lower() or reading == "random" and "random" in name.lower() \
            else f"{name} ({reading})"
        times = band_times(runs)
        mean, std = analysis.cover_rate_band(runs, times)
        _band(ax_r, times, mean, std, colour, f"{label} (n = {len(runs)}): {_fmt(mean[-1], 3)}",
              gid=f"mean:{name}")
        ut = _ui_times(runs)
        umean, ustd = analysis.ui_size_band(runs, ut)
        _band(ax_u, ut, umean, ustd, colour, label, gid=f"mean:{name}")
        t_max = max(t_max, times[-1], ut[-1])
    _cover_axes(ax_r, t_max)
    ax_r.set_xlabel("")
    ax_r.legend(loc="upper left", fontsize=8, title="discard reading: final mean $r_s$",
                title_fontsize=8)
    ax_u.set_ylabel("$n(U_I)$: extracted fragments kept")
    ax_u.set_xlabel("time (10³ s)")
    ax_u.set_ylim(bottom=0)
    ax_u.grid(alpha=0.3, lw=0.6)
    fig.suptitle("Readings of the discard rule $w_i < w$, $w = 0$ (eq 18) — the project's study, "
                 "not a figure of the paper", fontsize=11)
    _footnote(fig, _scale_note(groups) + "; never = Algorithm A'; Random = $r_r$ = 1, no extraction")
    return fig
