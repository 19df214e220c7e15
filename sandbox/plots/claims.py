"""The figures of the fidelity protocol (docs/protocol.md), drawn from ``figures/claims.json``.

claims_map_figure     the seven claims' verdicts over the grid of open choices (stage ``map``),
                      beside the decisive 30-trial verdicts (stage ``claims``)
calibration_figure    the world's calibration on Random alone (stage ``calibrate``): R1-R3
lock_in_figure        per trial, the most played lineage's share of plays and n(U_I) (``claims``)

Each takes the plain dicts that ``studies.protocols.run_claims`` writes (no trials, no physics: every
number drawn is read from the dict) and returns a ``matplotlib.figure.Figure`` made without
pyplot, in the house style (``sandbox.style``: its Okabe-Ito palette; plots' footnote).

Finding what was drawn: ``fig.cells[(claim, setting, column)]`` is the Rectangle of a map cell
(missing cells included, hatched), ``fig.decisive[claim]`` the Rectangle of the 30-trial
column, ``fig.chosen_outline`` the outline of the chosen column; ``fig.points[(panel,
setting)]`` (panel "R1R2" or "R3") is the Line2D marker of a calibration row and
``fig.chosen_ring`` its ring. Every artist also carries a gid (``cell:C1:<setting>:<column>``,
``decisive:C1``, ``point:R1R2:<setting>``, ...).
"""

from __future__ import annotations

import textwrap
from types import MappingProxyType
from typing import Mapping, NamedTuple

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.transforms import offset_copy

from ..style import (ALGORITHM_COLOURS, LABEL_COLOUR, MARK_COLOUR, MISSING_COLOUR,
                     MISSING_HATCH_COLOUR, OKABE_ITO, ORIGINAL_COLOUR, OTHER_GROUP_COLOUR,
                     PAPER_COLOUR, POINT_NUMBER_COLOUR, REFERENCE_COLOUR, VERDICT_COLOURS,
                     VERDICT_SYMBOLS, VERDICT_TEXT_COLOURS)
from .common import _figure, _footnote, wrap_parts

__all__ = ["R3_COLOURS", "claims_map_figure", "calibration_figure", "lock_in_figure"]

# VERDICT_COLOURS, VERDICT_SYMBOLS (style): Okabe-Ito green / vermillion, a light grey for
# "undecided"; a cell not run is MISSING_COLOUR, with a grey hatch and the words "not run".
# Calibration markers: R3 (richness) met = filled blue circle, not met = open vermillion triangle.
R3_COLOURS = MappingProxyType({True: ALGORITHM_COLOURS["A"], False: OKABE_ITO["vermillion"]})
_R3_MARKERS = MappingProxyType({True: "o", False: "^"})
_PASS_SHADE = OKABE_ITO["bluish_green"]


# --------------------------------------------------------------------------- claims map

def _verdict_word(value) -> str | None:
    """"holds" / "fails" / "undecided" from a plain word or a stored Verdict dict; None if absent.
    Any other word (not a verdict) is drawn as undecided."""
    while isinstance(value, Mapping):
        value = value.get("verdict")
    if value is None:
        return None
    return value if value in VERDICT_COLOURS else "undecided"


def _short_claim(cid: str, text: str, width: int) -> str:
    """Row label: the id in bold, then the text on at most two lines of about ``width``
    characters (no orphan word on the second line; shortened with "…" if still too long)."""
    for old, new in ((" x 10^3", "×10³"), ("+-", "±"), (" deg", "°"), ("pi/2", "π/2"),
                     ("r_r", "$r_r$"), ("r_s", "$r_s$"), ("t' =", "t′ ="), ("l_u", "$l_u$")):
        text = text.replace(old, new)
    head = f"{cid}  "
    for w in range(width - 6, width + 5):
        lines = textwrap.wrap(text, w, initial_indent=head)
        if len(lines) == 1 or (len(lines) == 2 and len(lines[1]) >= 12):
            break
    if len(lines) > 2:
        lines = textwrap.wrap(text, width, initial_indent=head)
        lines = [lines[0], textwrap.shorten(" ".join(lines[1:]), width, placeholder=" …")]
    lines[0] = rf"$\bf{{{cid}}}$  " + lines[0][len(head):]
    return "\n".join(lines)


def _wrap_name(name: str, chars: int) -> str:
    """A setting name split at its hyphens into lines of at most ``chars`` characters."""
    if len(name) <= chars:
        return name
    return "\n".join(wrap_parts(name.split("-"), "-", chars))


def _draw_cell(ax, x: int, y: int, verdict: str | None, gid: str, symbol_size: float,
               note_size: float) -> Rectangle:
    """One cell at column x, row y (axes in cell units): coloured by verdict, symbol inside;
    absent (None): white, hatched, "not run"."""
    if verdict is None:
        rect = Rectangle((x + 0.05, y + 0.05), 0.9, 0.9, facecolor=MISSING_COLOUR,
                         edgecolor=MISSING_HATCH_COLOUR, hatch="////", lw=0.6, gid=gid)
        ax.add_patch(rect)
        ax.text(x + 0.5, y + 0.5, "not\nrun", ha="center", va="center", fontsize=note_size,
                color=LABEL_COLOUR, linespacing=0.95, gid=gid + ":label",
                bbox=dict(boxstyle="round,pad=0.12", facecolor=MISSING_COLOUR, edgecolor="none"))
        return rect
    rect = Rectangle((x + 0.05, y + 0.05), 0.9, 0.9, facecolor=VERDICT_COLOURS[verdict],
                     edgecolor="none", gid=gid)
    ax.add_patch(rect)
    ax.text(x + 0.5, y + 0.52, VERDICT_SYMBOLS[verdict], ha="center", va="center",
            fontsize=symbol_size, fontweight="bold", color=VERDICT_TEXT_COLOURS[verdict],
            gid=gid + ":label")
    return rect


def _panel_axes(ax, n_columns: int, n_claims: int) -> None:
    ax.set_xlim(0, n_columns)
    ax.set_ylim(n_claims, 0)  # C1 on top
    for spine in ax.spines.values():
        spine.set_visible(False)
    ax.tick_params(length=0, labelsize=8.5)


class _MapGrid(NamedTuple):
    """What the claims map shows, read from a claims.json dict (nothing is computed)."""

    stage: dict  # claims["map"] (or {})
    decisive_stage: dict  # claims["claims"] (or {})
    decisive: dict  # claim id -> verdict word of the decisive stage (None: absent)
    cells: dict  # (setting, column) -> the map's cell dict
    settings: list  # panels, left to right
    columns: list  # columns of each panel
    texts: dict  # claim id -> its text
    ids: list  # the rows, C1 on top
    chosen: dict  # {"setting", "column"} of the chosen cell (or {})
    decisive2: dict  # claim id -> verdict word of protocol 2's claims stage (or {})


def _map_grid(claims: dict) -> _MapGrid:
    """Rows, panels and columns of the map: those listed, then any a cell or verdict names."""
    m = claims.get("map") or {}
    decisive_stage = claims.get("claims") or {}
    decisive = {cid: _verdict_word(v) for cid, v in (decisive_stage.get("verdicts") or {}).items()}
    cells = {(c["setting"], c["column"]): c for c in m.get("cells", [])}
    second = (claims.get("protocol_2") or {}).get("map") or {}  # protocol 2's reading: a column more
    cells.update({(c["setting"], f"{c['column']} (protocol 2)"): c for c in second.get("cells", [])})
    settings = list(dict.fromkeys([*m.get("settings", []), *(s for s, _ in cells)]))
    columns = list(dict.fromkeys([*m.get("columns", []), *(c for _, c in cells)]))
    texts = dict(claims.get("claims_text") or {})
    for cid, v in (decisive_stage.get("verdicts") or {}).items():
        if isinstance(v, Mapping) and "text" in v:
            texts.setdefault(cid, v["text"])
    ids = list(dict.fromkeys([*texts, *decisive,
                              *(k for c in cells.values() for k in c.get("verdicts", {}))]))
    if not ids:
        raise ValueError("no claims to draw: claims_text, claims.verdicts and map.cells are empty")
    stage2 = (claims.get("protocol_2") or {}).get("claims") or {}
    decisive2 = {cid: _verdict_word(v) for cid, v in (stage2.get("verdicts") or {}).items()}
    return _MapGrid(m, decisive_stage, decisive, cells, settings, columns, texts, ids,
                    m.get("chosen") or {}, decisive2)


def _decisive_panel(fig: Figure, ax, grid: _MapGrid, symbol_size: float,
                    note_size: float) -> None:
    """The decisive column (stage "claims"), with the row labels on its left; with protocol 2
    run, its decisive verdicts in a second column (``fig.decisive2``)."""
    n_claims, n_columns = len(grid.ids), 2 if grid.decisive2 else 1
    _panel_axes(ax, n_columns, n_claims)
    fig.decisive2 = {}
    for y, cid in enumerate(grid.ids):
        fig.decisive[cid] = _draw_cell(ax, 0, y, grid.decisive.get(cid), f"decisive:{cid}",
                                       symbol_size, note_size)
        if grid.decisive2:
            fig.decisive2[cid] = _draw_cell(ax, 1, y, grid.decisive2.get(cid), f"decisive2:{cid}",
                                            symbol_size, note_size)
    n_trials = grid.decisive_stage.get("trials")
    ax.set_title(f"{n_trials} trials" if n_trials else "decisive", fontsize=9, fontweight="bold",
                 gid="decisive_header")
    ax.set_xticks(np.arange(n_columns) + 0.5, ["decisive", "protocol 2"][:n_columns], rotation=90)
    labels = [_short_claim(cid, grid.texts.get(cid, ""), 42) for cid in grid.ids]
    ax.set_yticks(np.arange(n_claims) + 0.5, labels, fontsize=8.5)
    for label in ax.get_yticklabels():
        label.set_multialignment("left")
    ax.add_patch(Rectangle((0, 0), n_columns, n_claims, fill=False, edgecolor=REFERENCE_COLOUR, lw=1.0,
                           ls=(0, (2, 2)), clip_on=False, gid="decisive_frame"))


def _setting_panel(fig: Figure, ax, s: str, grid: _MapGrid, symbol_size: float,
                   note_size: float, chars: int) -> None:
    """The panel of setting ``s``: a cell per (claim, column); the chosen column outlined."""
    columns, n_claims = grid.columns, len(grid.ids)
    _panel_axes(ax, len(columns), n_claims)
    ax.tick_params(labelleft=False)
    for x, column in enumerate(columns):
        cell = grid.cells.get((s, column))
        verdicts = (cell or {}).get("verdicts") or {}
        for y, cid in enumerate(grid.ids):
            verdict = _verdict_word(verdicts.get(cid)) if cell is not None else None
            fig.cells[(cid, s, column)] = _draw_cell(
                ax, x, y, verdict, f"cell:{cid}:{s}:{column}", symbol_size, note_size)
    ax.set_xticks(np.arange(len(columns)) + 0.5, columns, rotation=90)
    is_chosen = s == grid.chosen.get("setting")
    ax.set_title(_wrap_name(s, chars), fontsize=9, gid=f"header:{s}",
                 fontweight="bold" if is_chosen else "normal")
    if is_chosen and grid.chosen.get("column") in columns:
        x = columns.index(grid.chosen["column"])
        fig.chosen_outline = Rectangle((x, 0), 1, n_claims, fill=False, edgecolor=MARK_COLOUR,
                                       lw=2.6, clip_on=False, zorder=5, gid="chosen")
        ax.add_patch(fig.chosen_outline)
        ax.get_xticklabels()[x].set_fontweight("bold")


def _map_legend_and_caption(fig: Figure, claims: dict, grid: _MapGrid, width: float,
                            legend_rows: int) -> None:
    """Title, footnote and, in a band of its own between the panels and the footnote, the
    legend (one or two lines)."""
    handles = [Patch(facecolor=VERDICT_COLOURS[v], label=f"{VERDICT_SYMBOLS[v]} {v}")
               for v in ("holds", "fails", "undecided")]
    handles += [Patch(facecolor=MISSING_COLOUR, edgecolor=MISSING_HATCH_COLOUR, hatch="////", lw=0.6,
                      label="not run"),
                Patch(fill=False, edgecolor=MARK_COLOUR, lw=2.4, label="chosen setting & reading")]
    title = ("Claims map — the seven claims' verdicts across the open choices "
             "(docs/protocol.md §4)")
    fig.suptitle("\n".join(textwrap.wrap(title, int(width * 11.5))), fontsize=11)
    _footnote(fig, _map_caption(claims, grid.stage, grid.decisive_stage))
    engine = fig.get_layout_engine()
    bottom, band = engine.get()["rect"][1], (0.1 + 0.2 * legend_rows) / fig.get_size_inches()[1]
    engine.set(rect=(0, bottom + band, 1, 1 - bottom - band))
    fig.legend(handles=handles, loc="center", bbox_to_anchor=(0.5, bottom + band / 2),
               ncol=5 if legend_rows == 1 else 3,
               fontsize=8, frameon=False, handlelength=1.6, columnspacing=1.2)


def claims_map_figure(claims: dict) -> Figure:
    """The claims map: one cell per (claim, setting, column), coloured by the verdict.

    ``claims`` is the content of ``figures/claims.json``: ``claims["map"]`` (settings, columns,
    chosen, cells with verdicts), ``claims["claims_text"]`` (row labels) and, if present,
    ``claims["claims"]["verdicts"]`` (the decisive verdicts, drawn as a separate first column).
    Rows are the claims (C1 on top); one panel per setting, left to right in ``settings`` order,
    its columns in ``columns`` order. Green ✓ holds, vermillion ✗ fails, grey ? undecided;
    a cell absent from ``cells`` is white, hatched, "not run". The chosen setting's chosen
    column has a thick black outline. Nothing is computed: the verdicts are read.
    """
    grid = _map_grid(claims)
    n_decisive = 2 if grid.decisive2 else 1
    n_claims, n_cells = len(grid.ids), len(grid.settings) * len(grid.columns) + n_decisive

    # Sizes (in): about 2.9 for the row labels, cells up to 0.46 wide, shrinking so that the
    # figure stays about 9 wide (legible at a notebook's 900 px); 0.44 per claim row, 3.0 for
    # title, headers, column labels, legend and caption.
    cell_w = float(np.clip(6.0 / n_cells, 0.22, 0.46))
    width = max(2.9 + cell_w * n_cells + 0.16 * len(grid.settings), 4.5)
    height = 0.44 * n_claims + 3.0
    legend_rows = 1 if width >= 7.0 else 2
    fig = _figure(width, height + 0.2 * (legend_rows - 1))
    fig.get_layout_engine().set(wspace=0.03, w_pad=0.06)
    axes = fig.subplots(1, 1 + len(grid.settings), sharey=True, squeeze=False,
                        width_ratios=[n_decisive] + [max(len(grid.columns), 1)] * len(grid.settings))[0]
    symbol_size = 12 if cell_w >= 0.34 else 10
    note_size = 7.5 if cell_w >= 0.34 else 6.5
    fig.cells, fig.decisive, fig.chosen_outline = {}, {}, None

    _decisive_panel(fig, axes[0], grid, symbol_size, note_size)
    chars = max(6, int(cell_w * len(grid.columns) * 72 / (9 * 0.58)))  # of a panel's header
    for ax, s in zip(axes[1:], grid.settings):
        _setting_panel(fig, ax, s, grid, symbol_size, note_size, chars)
    _map_legend_and_caption(fig, claims, grid, width, legend_rows)
    return fig


def _map_caption(claims: dict, m: dict, decisive_stage: dict) -> str:
    scale = claims.get("scale")
    parts = []
    if m:
        size = (f"map: {m.get('trials', '?')} trials per cell × {m.get('resets', '?')} episodes "
                f"of {m.get('episode_s', float('nan')):g} s")
        parts.append(size + (f" ({scale} scale)" if scale else ""))
    else:
        parts.append("map: not run yet")
    if decisive_stage:
        where = " / ".join(str(decisive_stage[k]) for k in ("setting", "reading")
                           if decisive_stage.get(k))
        parts.append(f"first column: {decisive_stage.get('trials', '?')} trials on fresh seeds"
                     + (f" ({where})" if where else "") + ", the decisive verdicts")
        second = (claims.get("protocol_2") or {}).get("claims") or {}
        if second:
            parts.append(f"'protocol 2' column: protocol 2's decisive verdicts, {second.get('trials', '?')} "
                         f"trials on fresh seeds ({second.get('setting')} / {second.get('reading')})")
    else:
        parts.append("first column (decisive claims stage): not run yet")
    parts.append("A' column = A without discard")
    if (claims.get("protocol_2") or {}).get("map"):
        parts.append("'(protocol 2)' columns: A under protocol 2's reading, the map's seeds "
                     "(the outline marks protocol 1's choice)")
    parts.append("α = 0.05 per claim, Holm")
    return "; ".join(parts)


# --------------------------------------------------------------------------- calibration

_R1, _R2 = "theta_share_within_90deg", "share_episodes_box_near_wall"
_TRAVEL, _DISC = "box_travel_m_per_episode", "discoveries_per_episode"


def _limits(values, threshold: float, low: float | None = None, high: float | None = None):
    """Axis limits covering the values and the threshold with a 8 % margin (clipped)."""
    v = [x for x in values if x is not None and np.isfinite(x)] + [threshold]
    lo, hi = min(v), max(v)
    pad = 0.08 * (hi - lo) if hi > lo else 0.1 * max(abs(hi), 1.0)
    lo, hi = lo - pad, hi + pad
    if low is not None:
        lo = max(lo, low)
    if high is not None:
        hi = min(hi, high)
    return lo, hi


# Directions tried for a marker's number, in order: upper right first, then around.
_DIRECTIONS = ((0.7, 0.7), (0.7, -0.7), (-0.7, 0.7), (-0.7, -0.7), (1, 0), (-1, 0), (0, 1), (0, -1))


def _place_numbers(fig: Figure, ax, xy: list, labels: list[str], radii: list[float],
                   fontsize: float) -> list:
    """Number each marker just outside its radius (pt), choosing per marker the direction whose
    label box overlaps least the markers, the labels already placed and the axes' edges
    (display coordinates: call once the layout is done). Returns the Annotations."""
    to_pt = 72.0 / fig.dpi
    pts = ax.transData.transform(np.asarray(xy, dtype=float)) * to_pt
    frame = ax.get_window_extent().bounds
    x0, y0 = frame[0] * to_pt, frame[1] * to_pt
    x1, y1 = x0 + frame[2] * to_pt, y0 + frame[3] * to_pt
    obstacles = [(q[0] - r, q[1] - r, q[0] + r, q[1] + r) for q, r in zip(pts, radii)]
    out = []
    for p, text, r, point in zip(pts, labels, radii, xy):
        w, h = 0.6 * fontsize * len(text) + 1, 0.85 * fontsize
        best = None
        for gap in (2.0, 7.0):
            for ux, uy in _DIRECTIONS:
                dx, dy = ux * (r + gap), uy * (r + gap)
                left = p[0] + dx - (0 if ux > 0 else w if ux < 0 else w / 2)
                low = p[1] + dy - (0 if uy > 0 else h if uy < 0 else h / 2)
                box = (left, low, left + w, low + h)
                cost = sum(_overlap(box, o) for o in obstacles)
                cost += w * h - _overlap(box, (x0, y0, x1, y1))  # outside the axes
                if best is None or cost < best[0] - 1e-9:
                    best = (cost, dx, dy, ux, uy, box)
            if best[0] == 0:
                break
        _, dx, dy, ux, uy, box = best
        obstacles.append(box)
        out.append(ax.annotate(text, point, xytext=(dx, dy), textcoords="offset points",
                               fontsize=fontsize, color=POINT_NUMBER_COLOUR, gid=f"number:{text}",
                               ha="left" if ux > 0 else "right" if ux < 0 else "center",
                               va="bottom" if uy > 0 else "top" if uy < 0 else "center"))
    return out


def _overlap(a, b) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if w > 0 and h > 0 else 0.0


def _size_note(rows: list[dict]) -> str:
    sizes = {(r.get("trials"), r.get("episodes_per_trial")) for r in rows}
    if len(sizes) == 1 and None not in next(iter(sizes)):
        t, e = next(iter(sizes))
        return f"{t} trials × {e} episodes per setting"
    return "one marker per setting"


def _calibration_marker(fig: Figure, ax, panel: str, row: dict, x: float, y: float,
                        chosen) -> float:
    """One setting's marker (R3 met: filled circle, else open triangle), with the chosen
    setting's ring and "original"'s square; returns the radius (pt) its number keeps clear of."""
    ok = bool(row.get("R3"))
    (mark,) = ax.plot([x], [y], linestyle="none", marker=_R3_MARKERS[ok], ms=7.5,
                      mfc=R3_COLOURS[ok] if ok else PAPER_COLOUR, mec=R3_COLOURS[ok], mew=1.6,
                      zorder=4, gid=f"point:{panel}:{row['setting']}")
    fig.points[(panel, row["setting"])] = mark
    if row["setting"] == chosen:
        (ring,) = ax.plot([x], [y], linestyle="none", marker="o", ms=17, mfc="none",
                          mec=MARK_COLOUR, mew=2.0, zorder=5, gid=f"chosen:{panel}")
        if panel == "R1R2":
            fig.chosen_ring = ring
    if row["setting"] == "original":
        (sq,) = ax.plot([x], [y], linestyle="none", marker="s", ms=14, mfc="none",
                        mec=ORIGINAL_COLOUR, mew=1.2, zorder=5, gid=f"original:{panel}")
        if panel == "R1R2":
            fig.original_mark = sq
    # the ring, the square or the marker alone
    return 9.5 if row["setting"] == chosen else 8.0 if row["setting"] == "original" else 4.5


def _calibration_panel(fig: Figure, ax, panel: str, keys: tuple, thresholds: tuple,
                       highs: tuple, rows: list[dict], numbers: list[str], chosen):
    """One scatter panel: the pass region, the criteria (dashed) and a marker per row with
    both figures; (axes, marker positions, numbers, radii) to number them later, or None."""
    (kx, ky), (tx, ty), (xhi, yhi) = keys, thresholds, highs
    xs = [r.get(kx) for r in rows]
    ys = [r.get(ky) for r in rows]
    ax.set_xlim(*_limits(xs, tx, 0.0, None if xhi is None else xhi + 0.03))
    ax.set_ylim(*_limits(ys, ty, 0.0, None if yhi is None else yhi + 0.03))
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    ax.add_patch(Rectangle((tx, ty), max(x1 - tx, 0), max(y1 - ty, 0), facecolor=_PASS_SHADE,
                           alpha=0.10, lw=0, zorder=0, gid=f"pass_region:{panel}"))
    ax.axvline(tx, color=REFERENCE_COLOUR, ls="--", lw=1.0, zorder=1, gid=f"threshold:{panel}:x")
    ax.axhline(ty, color=REFERENCE_COLOUR, ls="--", lw=1.0, zorder=1, gid=f"threshold:{panel}:y")
    drawn, drawn_numbers, radii = [], [], []
    for row, number, x, y in zip(rows, numbers, xs, ys):
        if x is None or y is None:
            continue
        drawn.append((x, y))
        drawn_numbers.append(number)
        radii.append(_calibration_marker(fig, ax, panel, row, x, y, chosen))
    ax.grid(alpha=0.3, lw=0.6)
    ax.tick_params(labelsize=8.5)
    return (ax, drawn, drawn_numbers, radii) if drawn else None


def _calibration_labels(ax_l, ax_r, r1: float, r2: float, r3t: float, r3d: float) -> None:
    """Axis labels and titles of the two panels, with the criteria's numbers."""
    ax_l.set_xlabel("R1: share of motion vectors with |θ| < π/2 (t′ = 50)", fontsize=9)
    ax_l.set_ylabel("R2: share of episodes with a box\nwithin 1 m of a wall", fontsize=9)
    ax_l.set_title(f"motion (R1 ≥ {r1:g}) and boxes at the walls (R2 ≥ {r2:g})", fontsize=10)
    ax_r.set_xlabel("R3: box travel per box per episode (m)", fontsize=9)
    ax_r.set_ylabel("R3: discoveries per episode", fontsize=9)
    ax_r.set_title(f"richness (R3: ≥ {r3t:g} m and ≥ {r3d:g} discoveries)", fontsize=10)


def _calibration_legend(ax_k) -> None:
    """The markers' legend, on the first line of the key's axes."""
    handles = [Line2D([], [], ls="none", marker="o", ms=7, mfc=R3_COLOURS[True],
                      mec=R3_COLOURS[True], label="R3 met"),
               Line2D([], [], ls="none", marker="^", ms=7, mfc=PAPER_COLOUR, mec=R3_COLOURS[False],
                      mew=1.6, label="R3 not met"),
               Line2D([], [], ls="none", marker="o", ms=12, mfc="none", mec=MARK_COLOUR, mew=2.0,
                      label="chosen"),
               Line2D([], [], ls="none", marker="s", ms=10, mfc="none", mec=ORIGINAL_COLOUR, mew=1.2,
                      label="original"),
               Patch(facecolor=_PASS_SHADE, alpha=0.15, label="meets the criteria")]
    ax_k.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 1.0), ncol=5, fontsize=8,
                frameon=False, columnspacing=1.6, handletextpad=0.4)


def _calibration_key(fig: Figure, ax_k, rows: list[dict], numbers: list[str], n_key_rows: int,
                     chosen) -> None:
    """The key below the legend: number, setting, R1 R2 R3 outcome (chosen in bold)."""
    ax_k.axis("off")
    mark = {True: "✓", False: "✗"}
    for i, (row, number) in enumerate(zip(rows, numbers)):
        col, line = divmod(i, n_key_rows)
        flags = "  ".join(f"{k}{mark[bool(row.get(k))]}" for k in ("R1", "R2", "R3"))
        below = offset_copy(ax_k.transAxes, fig=fig, y=-(0.35 + 0.2 * line), units="inches")
        ax_k.text(0.02 + 0.33 * col, 1.0, f"{number:>2}  {row['setting']}   {flags}",
                  transform=below, ha="left", va="center", fontsize=8, gid=f"key:{row['setting']}",
                  fontweight="bold" if row["setting"] == chosen else "normal")


def calibration_figure(calibration: dict) -> Figure:
    """The calibration of the world on Random alone (stage ``calibrate``), one marker per setting.

    Left: R1, the share of Random's motion vectors with |θ| < π/2 at t′ = 50 (x), against R2,
    the share of episodes in which some box comes within 1 m of a wall (y). Right: R3, box
    travel per box per episode (m, x) against discoveries per episode (y). Dashed lines are the
    criteria (``calibration["criteria"]``), the lightly shaded corner passes them. Markers: blue
    circle = R3 met, vermillion triangle = R3 not met; black ring = the chosen setting, grey
    square = "original". Markers are numbered; the key below names each number with its
    R1/R2/R3 outcome. Nothing is computed: all figures are read from ``calibration["rows"]``.
    """
    rows = list(calibration.get("rows") or [])
    if not rows:
        raise ValueError("no calibration rows to draw")
    crit = calibration.get("criteria") or {}
    r1, r2 = crit.get("R1_theta_share_min", 0.9), crit.get("R2_near_wall_episodes_min", 0.5)
    r3t, r3d = crit.get("R3_box_travel_min_m", 3.0), crit.get("R3_discoveries_min", 1.5)
    choice = calibration.get("choice") or {}
    chosen = choice.get("setting")

    n_key_rows = int(np.ceil(len(rows) / 3))
    key_h = 0.35 + 0.2 * n_key_rows  # in: the legend's line, then 0.2 in per line of the key
    fig = _figure(9.0, 4.6 + key_h)
    ax_l, ax_r, ax_k = fig.subplot_mosaic([["R1R2", "R3"], ["key", "key"]],
                                          height_ratios=[4.0, key_h]).values()
    fig.points, fig.chosen_ring, fig.original_mark = {}, None, None
    numbers = [str(i + 1) for i in range(len(rows))]
    # R1 and R2 are shares (at most 1); R3's figures have no top
    panels = [_calibration_panel(fig, ax_l, "R1R2", (_R1, _R2), (r1, r2), (1.0, 1.0), rows,
                                 numbers, chosen),
              _calibration_panel(fig, ax_r, "R3", (_TRAVEL, _DISC), (r3t, r3d), (None, None),
                                 rows, numbers, chosen)]
    _calibration_labels(ax_l, ax_r, r1, r2, r3t, r3d)
    _calibration_legend(ax_k)
    _calibration_key(fig, ax_k, rows, numbers, n_key_rows, chosen)

    fig.suptitle(f"Calibration of the world — Random only, {_size_note(rows)} "
                 "(docs/protocol.md §1)", fontsize=11)
    passes = choice.get("passes")
    verdict = "passes R1–R3" if passes else "does not pass R1–R3" if passes is False else ""
    _footnote(fig, f"chosen: {chosen} ({verdict}): {choice.get('reason', '')}; "
                   "R1 and R2 read from the paper's Fig 8c, Fig 12 and Sec 3.1; R3 guards richness")
    fig.draw_without_rendering()  # the layout, so that the numbers see the final axes
    for ax, drawn, drawn_numbers, radii in (p for p in panels if p is not None):
        _place_numbers(fig, ax, drawn, drawn_numbers, radii, 8.5)
    return fig


# --------------------------------------------------------------------------- lock-in

def lock_in_figure(claims: dict) -> Figure:
    """Lock-in per trial (claims.json "claims" "lock_in"): for each group, the share of all
    plays of extracted fragments taken by its most played lineage (left; 1 = one fragment
    and its copies did everything) and n(U_I) at the end of the run (right), one dot a trial."""
    stage = claims["claims"]
    groups = stage["lock_in"]
    fig = _figure(10, 3.6)
    left, right = fig.subplots(1, 2)
    rng = np.random.default_rng(0)  # horizontal jitter only
    for k, (name, g) in enumerate(groups.items()):
        share = np.array([np.nan if x is None else x for x in g["top_lineage_share"]], dtype=float)
        sizes = np.asarray(g["final_n_fragments"], dtype=float)
        colour = ALGORITHM_COLOURS.get(name.split()[0], OTHER_GROUP_COLOUR)
        for ax, values in ((left, share), (right, sizes)):
            x = k + rng.uniform(-0.18, 0.18, len(values))
            ax.scatter(x, values, s=14, color=colour, alpha=0.75, lw=0, gid=f"lock:{name}")
            finite = values[np.isfinite(values)]
            if finite.size:
                ax.hlines(np.median(finite), k - 0.3, k + 0.3, color=MARK_COLOUR, lw=1.5)
    for ax, label in ((left, "most played lineage's share of plays"), (right, "n(U_I) at the end")):
        ax.set_xticks(range(len(groups)), list(groups), fontsize=9)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    left.set_ylim(0, 1.05)
    right.set_yscale("symlog", linthresh=10)
    top = max((max(g["final_n_fragments"], default=0) for g in groups.values()), default=0)
    right.set_ylim(0, max(top, 1) * 1.5)
    fig.suptitle(f"Lock-in: {stage['trials']} trials per group × {stage['resets']} episodes "
                 f"(bars: medians)", fontsize=11)
    _footnote(fig, f"setting {stage['setting']}, A's reading {stage['reading']}; a lineage is a "
                   f"fragment cut from f_rnd material and every fragment cut from its copies")
    return fig
