"""The life of the base action set U_I over a run (sec 2.4-2.5; not a figure of the paper).

fig_ui_life: per configuration (a column), per seed, n(U_I) at every episode end, the births
and discards per episode, and the share of plays taken by the most played lineage (lock-in).
A student sees a set form, churn and settle — or empty.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..analysis import TrialSummary, lineage_share
from ..experiment import LINEAGE_COLUMNS
from ..style import ALGORITHM_COLOURS, OTHER_COLOURS
from .common import _as_groups, _figure, _footnote, _scale_note

__all__ = ["fig_ui_life", "ui_life"]

_BORN, _DISCARDED = LINEAGE_COLUMNS.index("born_step"), LINEAGE_COLUMNS.index("discarded_step")


def ui_life(s: TrialSummary) -> dict[str, np.ndarray]:
    """Per episode 1 .. R of one trial: n(U_I) at its end, fragments born and discarded in it."""
    born = s.lineage[:, _BORN] // s.steps_per_reset
    gone = s.lineage[:, _DISCARDED]
    gone = gone[gone >= 0] // s.steps_per_reset
    return {"size": s.ui_size_at_episode_ends(), "born": np.bincount(born, minlength=s.resets)[:s.resets],
            "discarded": np.bincount(gone, minlength=s.resets)[:s.resets]}


def fig_ui_life(groups) -> Figure:
    """One column per configuration (e.g. A under two discard readings, and A').

    Top: n(U_I) at the end of each episode, one line per seed (each column its own scale). Middle: fragments born and
    discarded per episode, mean over the seeds. Bottom: the most played lineage's share of
    all plays of extracted fragments, per seed (1 = one fragment's family took every play).
    """
    groups = _as_groups(groups)
    fig = _figure(4.2 * len(groups), 9)
    axes = fig.subplots(3, len(groups), squeeze=False)
    for col, (name, runs) in enumerate(groups.items()):
        ax_n, ax_bd, ax_share = axes[:, col]
        lives = [ui_life(s) for s in runs]
        episodes = np.arange(1, runs[0].resets + 1)
        for n, (s, life) in enumerate(zip(runs, lives)):
            ax_n.plot(episodes, life["size"], lw=1.0, color=OTHER_COLOURS[n % len(OTHER_COLOURS)],
                      alpha=0.8, gid=f"size:{name}:{s.seed}")
        empty = sum(int(life["size"][-1] == 0) for life in lives)
        ax_n.set_title(f"{name}\n{empty} of {len(runs)} seeds end with U_I empty", fontsize=10)
        ax_n.set_ylim(0, 1.05 * max(life["size"].max() for life in lives) + 1)
        born = np.mean([life["born"] for life in lives], axis=0)
        gone = np.mean([life["discarded"] for life in lives], axis=0)
        ax_bd.plot(episodes, born, color=ALGORITHM_COLOURS["A"], lw=1.0, label="born", gid=f"born:{name}")
        ax_bd.plot(episodes, gone, color=ALGORITHM_COLOURS["A'"], lw=1.0, ls="--", label="discarded",
                   gid=f"discarded:{name}")
        ax_bd.set_ylim(bottom=0)
        ax_bd.legend(fontsize=8, loc="upper right")
        shares = [lineage_share(s.lineage) for s in runs]
        ax_share.bar(range(len(runs)), np.nan_to_num(shares), color=ALGORITHM_COLOURS["Random"],
                     gid=f"share:{name}")
        ax_share.set_xticks(range(len(runs)), [str(s.seed) for s in runs], fontsize=8)
        ax_share.set_ylim(0, 1)
        for ax in (ax_n, ax_bd, ax_share):
            ax.grid(alpha=0.3, lw=0.6)
        ax_bd.set_xlabel("episode (1000 s each)")
        ax_share.set_xlabel("seed")
    axes[0, 0].set_ylabel("$n(U_I)$ at the episode's end")
    axes[1, 0].set_ylabel("fragments per episode\n(mean over seeds)")
    axes[2, 0].set_ylabel("most played lineage's\nshare of plays")
    fig.suptitle("The life of the base action set $U_I$ (sec 2.4-2.5) — the project's figure, "
                 "not one of the paper's", fontsize=11)
    _footnote(fig, _scale_note(groups) + "; a lineage = a fragment cut from f_rnd material and "
              "every fragment cut from copies of its members")
    return fig
