"""The figures of the method (sections 2 and 3.1-3.3 of the paper): Figs 1-6.

fig01_random_motion      Fig 1   random motion generation, eq 14
fig02a_extraction        Fig 2a  extraction of I_i = F[t - l_u : t]
fig02b_generation        Fig 2b  generation from f_rnd and U_I, eqs 15-17
fig03_flowchart          Fig 3   the algorithm's flowchart (sections 2.4-2.5)
fig04a_environment       Fig 4a  the field (drawn by sandbox.render)
fig04b_regions           Fig 4b  the nine sensor regions (drawn by sandbox.render)
fig05_frame              Fig 5   a frame of the simulation (drawn by sandbox.render)
fig06_motion_vectors     Fig 6   the motion vectors of eq 21 on a real trajectory

Figs 1-3 and 6 read parameters, EpisodeRecord objects and trajectories; they never run
physics.
"""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Arc, FancyArrowPatch, FancyBboxPatch, Polygon, Rectangle

from .. import analysis, motion
from ..params import A_READING, T_PRIME, ExplorerParams
from ..analysis import TrialSummary
from ..episodes import first_pieces
from ..experiment import DEFAULT_SETTING, TrialResult, setting
from ..limits import check_int
from ..style import (ACTUATOR_COLOURS, BAND_COLOURS, BOX_TRACE_COLOURS, DISCOVERY_COLOUR,
                     EXTRACTED_LABEL_COLOUR, FLOWCHART_COLOURS, FRAGMENT_BOUNDARY_COLOUR,
                     INK_COLOUR, LABEL_COLOUR, MARK_COLOUR, OKABE_ITO, ON_DARK_COLOUR,
                     PAPER_COLOUR, PATH_COLOUR, PIECE_BOUNDARY_COLOUR, RANDOM_PIECE_COLOUR,
                     TRAJECTORY_COLOUR, piece_colour)
from ..world import WorldParams
from .common import _figure, _footnote

__all__ = ["fig01_random_motion", "fig02a_extraction", "fig02b_generation", "fig03_flowchart",
           "fig04a_environment", "fig04b_regions", "fig05_frame", "fig06_motion_vectors"]

# --------------------------------------------------------------------------- Fig 1

def fig01_random_motion(seed: int = 0, n_fragments: int = 5, *,
                        params: ExplorerParams | None = None, dt: float = WorldParams.dt) -> Figure:
    """Fig 1 / eq 14: ``n_fragments`` random fragments f_rnd(l_g), l_g uniform in
    [l_min, l_max], concatenated, for both wheels. Every fragment draws fresh coefficients.

    The pieces are Algorithm Random's first ones with the same seed: drawn by the algorithm
    itself (``episodes.first_pieces``: ``Explorer.next_piece``), on the frozen setting's eq 14
    unless ``params`` says otherwise.
    """
    check_int("n_fragments", n_fragments, 1)
    random = setting(DEFAULT_SETTING).config("random")
    p = params if params is not None else random.explorer
    pieces = first_pieces(p, random.world, seed, n_fragments)
    signal = np.concatenate(pieces)
    bounds = np.cumsum([0] + [len(x) for x in pieces])
    t = np.arange(len(signal)) * dt

    fig = _figure(9, 5)
    axes = fig.subplots(2, 1, sharex=True)
    for j, ax in enumerate(axes):
        for i in range(n_fragments):
            ax.axvspan(bounds[i] * dt, bounds[i + 1] * dt, color=BAND_COLOURS[i % 2],
                       lw=0, zorder=0)
        for b in bounds[1:-1]:
            ax.axvline(b * dt, color=FRAGMENT_BOUNDARY_COLOUR, lw=0.9, ls="--", gid="boundary")
        ax.plot(t, signal[:, j], color=ACTUATOR_COLOURS[j], lw=1.6, gid=f"a{j + 1}")
        ax.set_ylim(-1.12, 1.12)
        ax.set_ylabel(f"$a_{j + 1}$ ({'left' if j == 0 else 'right'} wheel)")
        ax.grid(alpha=0.25, lw=0.5)
    for i in range(n_fragments):
        axes[0].text((bounds[i] + bounds[i + 1]) / 2 * dt, 1.14, f"$f_{{rnd}}({bounds[i + 1] - bounds[i]})$",
                     ha="center", va="bottom", fontsize=8, color=LABEL_COLOUR, clip_on=False)
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(0, len(signal) * dt)
    fig.suptitle("Fig. 1 — Random motion generation: $f_{rnd}(l_g)$ fragments one after another "
                 "(eq 14)", fontsize=11)
    _footnote(fig, f"$a_j(\\tau) = b^{{(j)}} + \\sum_{{k=1}}^{{{p.n_k}}} c_k^{{(j)}}\\cos kt + "
                   f"d_k^{{(j)}}\\sin kt$, $t = 2\\pi\\tau/l_g$; b, c, d ~ U(−1, 1) afresh for each "
                   f"fragment, clipped to [−1, 1]; $l_g$ uniform in [{p.l_min}, {p.l_max}] steps, "
                   f"1 step = {dt:g} s; seed {seed}")
    return fig


# --------------------------------------------------------------------------- Fig 2

def _stretch(record, start, steps, default_steps, focus):
    k = len(record.actions)
    if start is None:
        start = max(0, focus - default_steps // 3) if focus is not None else 0
    steps = default_steps if steps is None else steps
    start = int(min(max(0, start), max(k - 1, 0)))
    end = int(min(k, start + max(1, steps)))
    return start, end


def _record_note(record, start: int, end: int) -> str:
    return (f"{record.config.name or 'trial'} seed {record.seed}, episode after "
            f"{record.learned_resets} learned reset(s), steps {start}–{end - 1} "
            f"(1 step = {record.dt:g} s)")


def fig02a_extraction(record, start: int | None = None, steps: int | None = None) -> Figure:
    """Fig 2a: the actuator signals a_1, a_2 and the sensor values s(t) over a stretch of an
    episode; each undiscovered sensor value (red line, at the end of its step) extracts the
    window I_i = F[t - l_u : t] (shaded).

    Args:
        record: an EpisodeRecord (experiment.record_episode).
        start, steps: the stretch (episode steps); by default 8 l_u steps around the first
            extraction (or the first discovery, or the start).
    """
    l_u = int(record.config.explorer.l_u)
    focus = record.extracted[0]["start"] if record.extracted else \
        (int(record.discoveries[0]) if len(record.discoveries) else None)
    start, end = _stretch(record, start, steps, 8 * l_u, focus)
    dt = record.dt
    t = np.arange(start, end) * dt
    windows = [w for w in record.extracted if w["end"] >= start and w["start"] < end]
    found = [int(d) for d in record.discoveries if start <= d < end]

    fig = _figure(9, 6)
    axes = fig.subplots(3, 1, sharex=True, height_ratios=[1, 1, 0.8])
    for ax in axes:
        for w in windows:
            ax.axvspan(w["start"] * dt, (w["end"] + 1) * dt, color=OKABE_ITO["sky_blue"], alpha=0.22, lw=0,
                       gid=f"window:{w['id']}")
        for d in found:
            ax.axvline((d + 1) * dt, color=DISCOVERY_COLOUR, lw=1.3, gid="discovery")
        ax.grid(alpha=0.25, lw=0.5)
    for j in range(2):
        axes[j].plot(t, record.actions[start:end, j], color=ACTUATOR_COLOURS[j], lw=1.4,
                     gid=f"a{j + 1}")
        axes[j].set_ylim(-1.12, 1.12)
        axes[j].set_ylabel(f"$a_{j + 1}$ ({'left' if j == 0 else 'right'} wheel)")
    for w in windows:
        mid = (max(w["start"], start) + min(w["end"] + 1, end)) / 2 * dt
        axes[0].text(mid, 1.14, f"$I_{{{w['id']}}}$", ha="center", va="bottom", fontsize=9,
                     color=EXTRACTED_LABEL_COLOUR, clip_on=False)
    sensors = np.asarray(record.sensors)
    for b in range(sensors.shape[1]):
        axes[2].plot(t, sensors[start:end, b] + 0.08 * (b - 1), color=BOX_TRACE_COLOURS[b % 3],
                     lw=1.3, drawstyle="steps-post", label=f"box {b + 1}", gid=f"s{b + 1}")
    axes[2].set_ylim(0.5, 9.5)
    axes[2].set_yticks(range(1, 10))
    axes[2].tick_params(axis="y", labelsize=7)
    axes[2].set_ylabel("s(t): region")
    axes[2].legend(loc="upper right", fontsize=7, ncol=3, framealpha=0.8)
    axes[-1].set_xlabel("time in the episode (s)")
    axes[-1].set_xlim(start * dt, end * dt)
    fig.suptitle(f"Fig. 2a — Extraction: at an undiscovered s(t), $I_i = F[t - l_u : t]$ joins "
                 f"$U_I$ ($l_u$ = {l_u} steps = {l_u * dt:g} s)", fontsize=11)
    note = _record_note(record, start, end)
    if not found:
        note += "; no undiscovered sensor value in this stretch"
    _footnote(fig, note + "; red: undiscovered sensor value, blue: extracted window")
    return fig


def fig02b_generation(record, first_piece: int | None = None, n_pieces: int = 10) -> Figure:
    """Fig 2b / eqs 15-17: a generated actuator sequence, piece g(j) by piece, each coloured by
    its source: a random f_rnd(l_g) (grey, probability r_r) or an extracted I_k from U_I
    (coloured and labelled I_k, probability (1 - r_r) / n(U_I) each). The colours are those of
    the GIFs' piece badge (``style.piece_colour``).

    Args:
        record: an EpisodeRecord; pieces from U_I need one that learned first
            (``record_episode(..., learned_resets=1)``) or a long one.
        first_piece, n_pieces: which pieces; by default from two pieces before the first
            extracted one played.
    """
    k = len(record.actions)
    starts = np.flatnonzero(record.piece_start)
    if len(starts) == 0 or starts[0] != 0:
        starts = np.concatenate([[0], starts]).astype(int)
    ends = np.concatenate([starts[1:], [k]])
    sources = np.asarray(record.source)[starts]
    if first_piece is None:
        used = np.flatnonzero(sources >= 0)
        first_piece = max(0, int(used[0]) - 2) if len(used) else 0
    first_piece = int(min(max(0, first_piece), len(starts) - 1))
    sel = range(first_piece, min(len(starts), first_piece + max(1, int(n_pieces))))
    dt = record.dt
    r_r = record.config.explorer.r_r

    fig = _figure(9, 6)
    axes = fig.subplots(3, 1, sharex=True, height_ratios=[0.45, 1, 1])
    strip = axes[0]
    for i in sel:
        s0, s1, src = int(starts[i]), int(ends[i]), int(sources[i])
        colour = piece_colour(src)
        strip.add_patch(Rectangle((s0 * dt, 0.1), (s1 - s0) * dt, 0.8, facecolor=colour,
                                  edgecolor=PAPER_COLOUR, lw=1.2, alpha=0.9, gid=f"piece:{src}"))
        label = f"$I_{{{src}}}$" if src >= 0 else f"$f_{{rnd}}({s1 - s0})$"
        strip.text((s0 + s1) / 2 * dt, 0.5, label, ha="center", va="center", fontsize=8,
                   color=ON_DARK_COLOUR if src >= 0 else MARK_COLOUR, clip_on=True)
        x = np.arange(s0, s1) * dt
        for j in range(2):
            axes[j + 1].plot(x, record.actions[s0:s1, j], color=colour, lw=1.6,
                             gid=f"piece:{src}")
            axes[j + 1].axvline(s0 * dt, color=PIECE_BOUNDARY_COLOUR, lw=0.6, zorder=0, gid="boundary")
    strip.set_ylim(0, 1)
    strip.set_yticks([])
    strip.set_ylabel("g(j)", rotation=0, ha="right", va="center")
    for side in ("top", "right", "left"):
        strip.spines[side].set_visible(False)
    for j in range(2):
        ax = axes[j + 1]
        ax.set_ylim(-1.12, 1.12)
        ax.set_ylabel(f"$a_{j + 1}$ ({'left' if j == 0 else 'right'} wheel)")
        ax.grid(alpha=0.25, lw=0.5)
    lo, hi = int(starts[sel[0]]), int(ends[sel[-1]])
    axes[-1].set_xlim(lo * dt, hi * dt)
    axes[-1].set_xlabel("time in the episode (s)")
    shown = sources[list(sel)]
    extracted = shown[shown >= 0]  # the legend's I_k swatch: the first I_k played here
    handles = [Line2D([], [], color=RANDOM_PIECE_COLOUR, lw=3,
                      label=f"$f_{{rnd}}(l_g)$, probability $r_r$ = {r_r:g}"),
               Line2D([], [], color=piece_colour(int(extracted[0]) if len(extracted) else 0), lw=3,
                      label="$I_k \\in U_I$, probability $(1 - r_r) / n(U_I)$ each")]
    axes[1].legend(handles=handles, loc="upper right", fontsize=7.5, framealpha=0.85)
    fig.suptitle("Fig. 2b — Generation: $F_p = \\sum_j g(j)$, each piece a random fragment or an "
                 "extracted one (eqs 15–17)", fontsize=11)
    note = _record_note(record, lo, hi)
    if not len(extracted):
        note += "; no extracted fragment played in this stretch (U_I empty or not drawn)"
    _footnote(fig, note)
    return fig


# --------------------------------------------------------------------------- Fig 3

_DISCARD_TEXT = MappingProxyType({
    "never": "never discarded (Algorithm A')",
    "literal": "after each play: $w_k < w$ → discard $I_k$",
    "after_window": "once a play's credit window ($l_u$ steps) has closed: $w_k \\leq w$ → discard $I_k$",
    "after_plays": "as after_window, from judged play {g} on: $w_k \\leq w$ → discard $I_k$",
    "birth_credit": "$u_k = v_k = l_u$ at birth; after the window: $w_k < w$ → discard $I_k$",
    "base_rate": "after the window, once $u_k P(A) \\geq k$: $w_k < P(A)$ → discard $I_k$",
    "lifetime_rate": "after the window, once $u_k P(A) \\geq k$: $w_k < P(A)$ since $I_k$'s "
                     "extraction → discard $I_k$",
    "window_rate": "after the window, once $u_k P(A) \\geq k$: $w_k < P(A)$ of the last episodes "
                   "→ discard $I_k$",
    "noise_rate": "after the window, once $u_k P(A) \\geq k$: $w_k < P(A | f_{rnd})$ since $I_k$'s "
                  "extraction → discard $I_k$",
})


def fig03_flowchart(discard: str | None = None, grace_plays: int | None = None) -> Figure:
    """Fig 3: the flowchart of the proposed algorithm (sections 2.4-2.5), boxes and arrows.

    discard: the reading of the discard rule shown in the judge box (ExplorerParams.discard;
    default: A's reading, params.A_READING); the paper's words "w_i < w, w = 0" are shown
    beside it.
    """
    discard = A_READING["discard"] if discard is None else discard
    grace_plays = ExplorerParams().grace_plays if grace_plays is None else int(grace_plays)
    if discard not in _DISCARD_TEXT:
        raise ValueError(f"discard must be one of {', '.join(_DISCARD_TEXT)}, got {discard!r}")
    fig = Figure(figsize=(9, 10.5))
    ax = fig.add_axes((0.0, 0.0, 1.0, 0.95))
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 17)
    ax.axis("off")
    _flowchart_boxes(ax, discard, grace_plays)
    _flowchart_arrows(ax)
    fig.suptitle("Fig. 3 — Flowchart of the proposed algorithm (Algorithm A, sections 2.4–2.5)",
                 fontsize=12)
    return fig


_CX, _EX = 4.0, 8.05  # centres of the flowchart's main column and of its extraction box


def _flow_box(ax, x, y, w, h, text, kind="process", colour=FLOWCHART_COLOURS["process"],
              gid=None) -> None:
    """A flowchart box centred at (x, y): a process box, a rounder terminal or a decision diamond."""
    if kind == "decision":
        patch = Polygon([(x - w / 2, y), (x, y + h / 2), (x + w / 2, y), (x, y - h / 2)],
                        closed=True, facecolor=FLOWCHART_COLOURS["decision"],
                        edgecolor=FLOWCHART_COLOURS["decision_edge"], lw=1.3, gid=gid)
    else:
        style = "round,pad=0.02,rounding_size=0.38" if kind == "terminal" else "round,pad=0.02,rounding_size=0.15"
        patch = FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle=style, facecolor=colour,
                               edgecolor=FLOWCHART_COLOURS["edge"], lw=1.3, gid=gid)
    ax.add_patch(patch)
    ax.text(x, y, text, ha="center", va="center", fontsize=8.6, wrap=False)


def _flow_arrow(ax, points, label=None, label_at=0, offset=(0.15, 0.12)) -> None:
    """A polyline through ``points`` with an arrowhead on its last leg, labelled near
    ``points[label_at]``."""
    pts = np.asarray(points, dtype=float)
    if len(pts) > 2:
        ax.plot(pts[:-1, 0], pts[:-1, 1], color=FLOWCHART_COLOURS["arrow"], lw=1.2)
    ax.add_patch(FancyArrowPatch(tuple(pts[-2]), tuple(pts[-1]), arrowstyle="-|>",
                                 mutation_scale=12, color=FLOWCHART_COLOURS["arrow"], lw=1.2,
                                 shrinkA=0, shrinkB=0))
    if label:
        x, y = pts[label_at]
        ax.text(x + offset[0], y + offset[1], label, fontsize=8.5, color=FLOWCHART_COLOURS["arrow"],
                fontweight="bold")


def _flowchart_boxes(ax, discard: str, grace_plays: int) -> None:
    """The boxes of Fig 3, top to bottom; the judge box shows the ``discard`` reading."""
    cx, ex = _CX, _EX
    _flow_box(ax, cx, 16.1, 5.6, 0.9, "Start: $D_m$ empty, $U_I = \\emptyset$; boxes and robot at their start",
              kind="terminal", colour=FLOWCHART_COLOURS["terminal"], gid="start")
    _flow_box(ax, cx, 14.2, 6.4, 1.8,
              "Generate the next piece $g(j)$ (eqs 15–17)\n"
              "probability $r_r$: $f_{rnd}(l_g)$, $l_g \\in [l_{min}, l_{max}]$ (eq 14)\n"
              "probability $(1 - r_r)/n(U_I)$ each: an $I_k \\in U_I$\n"
              "($f_{rnd}$ whenever $U_I$ is empty)", gid="generate")
    _flow_box(ax, cx, 12.25, 6.0, 0.9, "Play the piece; read $s(t)$ after every step", gid="play")
    _flow_box(ax, cx, 10.4, 4.0, 1.9, "$s(t)$ undiscovered?\n$n_b(s(t)) = 0$ in $D_m(t-1)$",
              kind="decision", gid="undiscovered")
    _flow_box(ax, ex, 10.4, 3.2, 1.9,
              "Extract $I_i = F[t - l_u : t]$\ninto $U_I$; credit $v_k$ to\nthe $I_k$ steps played in\n"
              "$[t - l_u, t]$ (each once)", colour=FLOWCHART_COLOURS["extract"], gid="extract")
    _flow_box(ax, cx, 8.4, 6.0, 0.95, "Add $s(t)$ to $D_m$; $u_k$ += steps of $I_k$ played", gid="update")
    rule = _DISCARD_TEXT[discard].format(g=grace_plays)
    _flow_box(ax, cx, 6.55, 7.2, 1.5,
              f"Judge: $w_k = v_k / u_k$ (eqs 18–19)\n{rule}\n"
              f"(reading '{discard}'; paper: $w_i < w$, $w = 0$)", colour=FLOWCHART_COLOURS["judge"],
              gid="judge")
    _flow_box(ax, cx, 4.55, 4.0, 1.7, "50,000 steps\nsince the reset?", kind="decision", gid="reset?")
    _flow_box(ax, cx, 2.55, 5.4, 0.95, "Reset boxes and robot ($D_m$, $U_I$ are kept)", gid="reset")
    _flow_box(ax, cx, 0.8, 3.6, 0.8, "End after 200 resets", kind="terminal",
              colour=FLOWCHART_COLOURS["terminal"], gid="end")


def _flowchart_arrows(ax) -> None:
    """The arrows of Fig 3 between the boxes of ``_flowchart_boxes``, with their labels."""
    cx, ex = _CX, _EX
    _flow_arrow(ax, [(cx, 15.65), (cx, 15.1)])
    _flow_arrow(ax, [(cx, 13.3), (cx, 12.7)])
    _flow_arrow(ax, [(cx, 11.8), (cx, 11.35)])
    _flow_arrow(ax, [(cx + 2.0, 10.4), (ex - 1.6, 10.4)], label="yes", label_at=0, offset=(0.08, 0.15))
    _flow_arrow(ax, [(ex, 9.45), (ex, 8.4), (cx + 3.0, 8.4)])
    _flow_arrow(ax, [(cx, 9.45), (cx, 8.88)], label="no", label_at=0, offset=(0.12, -0.3))
    _flow_arrow(ax, [(cx, 7.93), (cx, 7.3)])
    _flow_arrow(ax, [(cx, 5.8), (cx, 5.4)])
    _flow_arrow(ax, [(cx, 3.7), (cx, 3.03)], label="yes", label_at=0, offset=(0.12, -0.3))
    _flow_arrow(ax, [(cx, 2.08), (cx, 1.2)], label="after 200", label_at=0, offset=(0.12, -0.35))
    _flow_arrow(ax, [(cx - 2.0, 4.55), (0.3, 4.55), (0.3, 14.2), (cx - 3.2, 14.2)], label="no",
                label_at=0, offset=(-0.55, 0.15))
    _flow_arrow(ax, [(cx + 2.7, 2.55), (9.85, 2.55), (9.85, 14.2), (cx + 3.2, 14.2)],
                label="next episode", label_at=1, offset=(-1.6, 0.15))


# --------------------------------------------------------------------------- Figs 4-5

def _render():
    from .. import render  # drawing the world is sandbox.render's job
    return render


def fig04a_environment(params=None) -> Figure:
    """Fig 4a: the experimental environment (field, walls, robot, boxes; unit m) — sandbox.render."""
    render = _render()
    return render.environment_figure() if params is None else render.environment_figure(params)


def fig04b_regions(params=None) -> Figure:
    """Fig 4b: the nine sensor regions of the boxes — sandbox.render."""
    render = _render()
    return render.regions_figure() if params is None else render.regions_figure(params)


def fig05_frame(record, step: int) -> Figure:
    """Fig 5: a frame of the simulation at one step of an EpisodeRecord — sandbox.render."""
    return _render().frame_figure(record, step)


# --------------------------------------------------------------------------- Fig 6

_Q_PREV_COLOUR, _Q_COLOUR = OKABE_ITO["blue"], OKABE_ITO["vermillion"]  # q(t - t'), q(t)
_ZOOM_COLOUR = DISCOVERY_COLOUR  # the outline of the zoomed stretch: Fig 2a's red

def _pick_triple(p: np.ndarray) -> int | None:
    """Index i of p(t) for the drawn triple p[i-2], p[i-1], p[i]: the one with the longest
    shorter vector among clear turns (30-150 degrees), else among all; None if too short."""
    if len(p) < 3:
        return None
    q = np.diff(p, axis=0)
    prev, cur = q[:-1], q[1:]
    lp, lc = np.hypot(*prev.T), np.hypot(*cur.T)
    ok = (lp > 0) & (lc > 0)
    if not ok.any():
        return None
    theta = np.abs(np.arctan2(prev[:, 0] * cur[:, 1] - prev[:, 1] * cur[:, 0], (prev * cur).sum(1)))
    score = np.where(ok, np.minimum(lp, lc), -1.0)
    turn = ok & (theta > np.pi / 6) & (theta < 5 * np.pi / 6)
    if turn.any():
        score = np.where(turn, score, -1.0)
    return int(np.argmax(score)) + 2


def fig06_motion_vectors(xy, t_prime: int = T_PRIME, sample_every: int = 10, *,
                         index: int | None = None, dt: float = WorldParams.dt) -> Figure:
    """Fig 6 / eq 21: a real trajectory with p(t - 2t'), p(t - t'), p(t), the vectors
    q(t - t') and q(t) and the angle theta between them; the trajectory faint.

    Args:
        xy: (J, 2) positions sampled after steps sample_every, 2 sample_every, ... of one
            episode, or a TrialSummary / TrialResult (its sample_trajectory is used).
        t_prime: t' in steps (a multiple of sample_every).
        index: which p(t) to draw, counted in the p sequence (t = (index + 1) t'); by default
            a clear turn with long vectors.
    """
    if isinstance(xy, (TrialSummary, TrialResult)):
        s = analysis.as_summary(xy)
        xy, sample_every, dt = s.sample_trajectory, s.sample_every, s.dt
    xy = np.asarray(xy, dtype=float)
    stride = motion.check_stride(t_prime, sample_every)
    if xy.ndim != 2 or xy.shape[1] < 2:
        raise ValueError(f"xy must have shape (J, 2), got {xy.shape}")
    xy = xy[:, :2]
    p = xy[stride - 1::stride]
    i = _pick_triple(p) if index is None else int(index)
    if i is not None and not 2 <= i < len(p):
        raise ValueError(f"index must be in [2, {len(p) - 1}] for this trajectory, got {index!r}")

    fig = _figure(11, 5.4)
    ax_all, ax = fig.subplots(1, 2, width_ratios=[1, 1.25])
    _trajectory_panel(ax_all, xy, sample_every, dt)
    fig.suptitle(f"Fig. 6 — Motion vectors of the robot (eq 21): "
                 f"$q(t) = p(t) - p(t - t')$, t' = {t_prime} steps = {t_prime * dt:g} s",
                 fontsize=11)
    if i is None:
        ax.text(0.5, 0.5, "trajectory too short for two motion vectors\n(needs 3 t')",
                transform=ax.transAxes, ha="center", va="center")
        ax.set_axis_off()
        return fig

    pts = np.array([p[i - 2], p[i - 1], p[i]])
    span = max(np.ptp(pts, axis=0).max(), 0.05)
    lo, hi = pts.min(axis=0) - 0.3 * span, pts.max(axis=0) + 0.3 * span
    ax_all.add_patch(Rectangle(lo, *(hi - lo), fill=False, edgecolor=_ZOOM_COLOUR, lw=1.0))
    ax_all.legend(loc="best", fontsize=8)

    j0, j1 = (i - 2 + 1) * stride - 1, (i + 1) * stride  # samples from p(t - 2t') to p(t)
    ax.plot(xy[max(0, j0 - stride):j1 + stride, 0], xy[max(0, j0 - stride):j1 + stride, 1],
            color=PATH_COLOUR, lw=1.0, alpha=0.7, gid="path")
    theta = _draw_motion_vectors(ax, *pts)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.25, lw=0.5)
    ax.set_title(f"t = {(i + 1) * t_prime * dt:g} s: |q(t)| = {np.hypot(*(pts[2] - pts[1])):.2f} m, "
                 f"θ = {theta:+.2f} rad (counter-clockwise > 0)", fontsize=10)
    return fig


def _trajectory_panel(ax, xy: np.ndarray, sample_every: int, dt: float) -> None:
    """Fig 6, left: the whole sampled trajectory (m) and its start."""
    if len(xy):
        ax.plot(xy[:, 0], xy[:, 1], color=TRAJECTORY_COLOUR, lw=0.7, alpha=0.6, gid="trajectory")
        ax.plot(*xy[0], "o", color=OKABE_ITO["bluish_green"], ms=5, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"trajectory, {len(xy) * sample_every * dt:g} s", fontsize=10)
    ax.grid(alpha=0.25, lw=0.5)


def _signed_angle(q_prev: np.ndarray, q: np.ndarray) -> float:
    """theta of eq 21: the angle from q(t - t') to q(t), rad, counter-clockwise > 0, in (-pi, pi]."""
    theta = math.atan2(q_prev[0] * q[1] - q_prev[1] * q[0], float(q_prev @ q))
    return math.pi if theta <= -math.pi else theta


def _draw_motion_vectors(ax, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Fig 6, right: the points p(t - 2t') = a, p(t - t') = b, p(t) = c, the vectors
    q(t - t') = b - a and q(t) = c - b, and the arc of theta between them; returns theta (rad)."""
    q_prev, q = b - a, c - b
    theta = _signed_angle(q_prev, q)
    pts = np.array([a, b, c])
    ax.plot(pts[:, 0], pts[:, 1], "o", color=MARK_COLOUR, ms=6, zorder=5, gid="points")
    for point, label in zip(pts, ["$p(t - 2t')$", "$p(t - t')$", "$p(t)$"]):
        ax.annotate(label, point, xytext=(6, 6), textcoords="offset points", fontsize=10)
    for start, vec, colour, gid, name in ((a, q_prev, _Q_PREV_COLOUR, "q_prev", "$q(t - t')$"),
                                          (b, q, _Q_COLOUR, "q_now", "$q(t)$")):
        ax.add_patch(FancyArrowPatch(tuple(start), tuple(start + vec), arrowstyle="-|>",
                                     mutation_scale=16, color=colour, lw=2.2, gid=gid,
                                     shrinkA=0, shrinkB=0))
        mid = start + vec / 2
        normal = np.array([-vec[1], vec[0]]) / max(np.hypot(*vec), 1e-12)
        ax.annotate(name, mid, xytext=tuple(-14 * normal), textcoords="offset points",
                    color=colour, fontsize=10, ha="center", va="center")
    # the dashed continuation of q(t - t') and the arc of theta from it to q(t)
    ext = q_prev / np.hypot(*q_prev) * np.hypot(*q)
    ax.plot([b[0], b[0] + ext[0]], [b[1], b[1] + ext[1]], ls="--", color=_Q_PREV_COLOUR, lw=1.0,
            alpha=0.7, gid="continuation")
    r = 0.35 * min(np.hypot(*q_prev), np.hypot(*q))
    a0 = math.degrees(math.atan2(q_prev[1], q_prev[0]))
    a1 = a0 + math.degrees(theta)
    ax.add_patch(Arc(tuple(b), 2 * r, 2 * r, theta1=min(a0, a1), theta2=max(a0, a1),
                     color=INK_COLOUR, lw=1.3, gid="theta"))
    mid_angle = math.radians((a0 + a1) / 2)
    ax.text(b[0] + 1.35 * r * math.cos(mid_angle), b[1] + 1.35 * r * math.sin(mid_angle),
            f"θ = {math.degrees(theta):+.0f}°", fontsize=10, ha="center", va="center",
            gid="theta_label")
    return theta
