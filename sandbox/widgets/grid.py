"""The r_r / l_u panel that answers from the stored grid (``slider_grid.py``), instantly and
with its uncertainty, and runs one live trial to watch on request.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161: r_r is the random rate of eq 17, l_u the extraction length
of sec 2.4, r_s the sensor cover rate of eq 20, the heat map that of eq 21.

A slider move reads one cell of the grid (10 seeds of A at that r_r and l_u) and moves the
figure's artists to it (nothing is run or reread). Drawn:

    cover rate   the cell's mean r_s over time, its 95 % interval of the mean (dark band), the
                 range of single trials (2.5-97.5 %, light band); Random, our run at the paper's
                 values (r_r = 0.3, l_u = 50; not the paper's data) and a pinned cell beside it
    n(U_I)       the fragments in U_I over time: mean and single-trial range
    heat map     the cell's motion vectors (eq 21) at the chosen t', summed over its seeds
    final r_s    mean and 95 % interval of this cell, the pinned one, the paper's, Random

"this cell − Random" (and "this cell − the pinned cell") is decided by the 95 % interval of
the DIFFERENCE (``slider_grid.compare_cells``), never by two intervals' overlap.

"Run live" runs one fresh trial of the chosen cell with ``experiment.run_trial`` (a seed no
grid trial used), draws it on the same time axis (only while the sliders stand on its cell),
then replays its last episode with ``experiment.record_episode`` and animates its last 30 s,
saying each step; "Export GIF" writes that animation under ``runs/grid-panel/``
(``live_files.py``). ``slider_panel()`` falls back to the live ``ExperimentPanel``
(experiment.py) when there is no grid, and says so in one line.
"""

from __future__ import annotations

import html
import io
import tempfile
import time
from pathlib import Path

import ipywidgets
import numpy as np
import PIL.Image
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import PowerNorm, to_rgba
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from matplotlib.axes._secondary_axes import SecondaryAxis

from .. import plots, render, voice
from ..params import T_PRIME, preset
from ..episodes import EpisodeRecord
from ..experiment import TrialResult, record_episode, run_trial, setting
from ..slider_grid import Cell, SliderGrid, compare_cells
from ..style import GRID_PANEL_COLOURS, HEAT_GAMMA, HEATMAP_CMAP, MARK_COLOUR, PI_TICKS
from .experiment import ExperimentPanel, _shares
from .live_files import (LIVE_DPI, _captioned_gif, _check_outside_figures, _shown_path, live_gif_name,
                         runs_folder)
from .snapshot import show_panel

__all__ = ["GridPanel", "slider_panel", "runs_folder", "LIVE_TAIL_S", "LIVE_DPI", "NO_GRID",
           "PAPER_VALUES", "difference_title", "live_gif_name", "legend_html"]

LIVE_TAIL_S = 30.0  # s of the live run's last episode that are animated
# The reference curve is our run of A at the paper's parameter values, not the paper's data.
PAPER_VALUES = "our A at the paper's r_r = 0.3, l_u = 50 (not the paper's data)"
NO_GRID = "no slider grid in {folder} (make it: python -m sandbox slider-grid): each move runs one small live trial instead"


class GridPanel:
    """Sliders on the grid's r_r and l_u values (and its stored t'), answered from the grid.

    Args:
        grid: a loaded ``SliderGrid``.
        r_r, l_u, t_prime: where the sliders start (snapped to the grid).
        live_out: folder for "Export GIF" (default ``runs_folder()``: the repository's
            runs/grid-panel, absolute; never inside figures/).
        live_tail_s: s of the live run's last episode that are animated (default 30).
        dpi: resolution of the PNG shown in the notebook.

    Attributes: ``widget`` (to display), ``figure``, ``artists`` (name -> matplotlib artist),
    ``controls`` (name -> widget), ``image``, ``heading`` and ``legend`` (HTML above and under
    the picture), ``status``, ``provenance``, ``progress``, ``animation`` (an Output),
    ``live`` / ``live_record`` / ``live_cell`` (the last live run and its (r_r, l_u)),
    ``pinned`` ((i, j) or None), ``last_response_s``.
    """

    def __init__(self, grid: SliderGrid, *, r_r: float = 0.3, l_u: int = 50, t_prime: int = T_PRIME,
                 live_out: "str | Path | None" = None, live_tail_s: float = LIVE_TAIL_S,
                 dpi: float = 80):
        live_out = runs_folder() if live_out is None else Path(live_out)
        self.grid, self.dpi, self.live_out, self.live_tail_s = grid, dpi, live_out.resolve(), float(live_tail_s)
        _check_outside_figures(self.live_out)
        self.pinned: tuple[int, int] | None = None
        self.live: TrialResult | None = None
        self.live_record: EpisodeRecord | None = None
        self.live_cell: tuple[float, int] | None = None  # (r_r, l_u) the live run was run at
        self._live_seed = max(grid.spec.seeds) + 1  # a seed no trial of the grid used
        self.last_response_s = float("nan")
        i, j = grid.snap(r_r, l_u)
        spec = grid.spec
        layout = dict(style={"description_width": "16em"}, layout=ipywidgets.Layout(width="38em"))
        self.controls = {
            "r_r": ipywidgets.SelectionSlider(options=[(f"{v:g}", v) for v in spec.r_r], value=spec.r_r[i],
                                              description="r_r, random rate (eq 17)", **layout),
            "l_u": ipywidgets.SelectionSlider(options=[(str(v), v) for v in spec.l_u], value=spec.l_u[j],
                                              description="l_u, extraction length (steps)", **layout),
            "t_prime": ipywidgets.ToggleButtons(options=[(f"t' = {t}", t) for t in grid.t_primes],
                                                value=min(grid.t_primes, key=lambda t: abs(t - t_prime)),
                                                description="heat map (eq 21)",
                                                style={"description_width": "16em", "button_width": "6em"}),
            "pin": ipywidgets.ToggleButton(value=False, description="Pin this cell",
                                           tooltip="keep this cell drawn (purple) while you move on"),
            "run_live": ipywidgets.Button(description="Run live", button_style="info",
                                          tooltip="run one fresh trial of this cell, then animate its end"),
            "export_gif": ipywidgets.Button(description="Export GIF", disabled=True,
                                            tooltip=f"write the live animation under {_shown_path(self.live_out)}/"),
        }
        for name in ("r_r", "l_u", "t_prime"):
            self.controls[name].observe(self._on_move, names="value")
        self.controls["pin"].observe(self._on_pin, names="value")
        self.controls["run_live"].on_click(lambda _: self.run_live())
        self.controls["export_gif"].on_click(lambda _: self.export_gif())

        self.figure, self.artists = self._build_figure()
        spec = grid.spec
        self.heading = ipywidgets.HTML(
            f"<b>The grid: A over r<sub>r</sub> × l<sub>u</sub>, {spec.resets} episodes × "
            f"{spec.steps_per_reset * setting(spec.setting).world().dt:,.0f} s, "
            f"{len(spec.seeds)} seeds per cell</b>")
        self.legend = ipywidgets.HTML(legend_html())
        self.image = ipywidgets.Image(format="png", layout=ipywidgets.Layout(max_width="100%"))
        self.status, self.progress = ipywidgets.HTML(), ipywidgets.HTML()
        self.provenance = ipywidgets.HTML(f"<small>{grid.provenance_line()}</small>")
        self.animation = ipywidgets.Output()
        c = self.controls
        buttons = ipywidgets.HBox([c["pin"], c["run_live"], c["export_gif"]])
        self.widget = ipywidgets.VBox([c["r_r"], c["l_u"], c["t_prime"], buttons, self.status,
                                       self.heading, self.image, self.legend, self.provenance,
                                       self.progress, self.animation])
        self.redraw()

    # ----------------------------------------------------------------- the chosen cell
    @property
    def index(self) -> tuple[int, int]:
        """(i, j) of the chosen cell: r_r[i], l_u[j]."""
        return self.grid.snap(self.controls["r_r"].value, self.controls["l_u"].value)

    @property
    def cell(self) -> Cell:
        i, j = self.index
        return self.grid.a[i][j]

    def select(self, r_r: float, l_u: float) -> tuple[int, int]:
        """Move the sliders to the grid values nearest (r_r, l_u) (one redraw); return (i, j)."""
        i, j = self.grid.snap(r_r, l_u)
        with self.controls["l_u"].hold_trait_notifications():
            self.controls["l_u"].value = self.grid.spec.l_u[j]
        self.controls["r_r"].value = self.grid.spec.r_r[i]
        self.redraw()
        return i, j

    # ----------------------------------------------------------------- callbacks
    def _on_move(self, change) -> None:
        self.redraw()

    def _on_pin(self, change) -> None:
        self.pinned = self.index if change["new"] else None
        self.controls["pin"].description = "Unpin" if self.pinned else "Pin this cell"
        self.redraw()

    # ----------------------------------------------------------------- drawing
    def _build_figure(self):
        """The four panels and their artists (``self.artists``), all animated: each move draws
        them over one kept background (``_render``). The layout is fixed by hand (a
        constrained layout cost 0.6 s on the first draw); the y axes whose range follows l_u
        (n(U_I)) or t' (the heat map's |q|) are left out of the background and drawn onto a
        copy of it when their range changes, so no move redraws the whole figure."""
        fig = Figure(figsize=(10.5, 5.9))
        FigureCanvasAgg(fig)
        grid = fig.add_gridspec(2, 2, width_ratios=[1.35, 1.0], height_ratios=[1.25, 1.0],
                                left=0.065, right=0.985, top=0.915, bottom=0.1,
                                wspace=0.2, hspace=0.45)
        ax_r, ax_h = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
        ax_u, ax_f = fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
        a = {}
        self._cover_panel(ax_r, a)
        self._ui_panel(ax_u, a)
        guides = self._heat_panel(fig, ax_h, a)
        self._final_panel(ax_f, a)
        self._fix_limits(ax_r, ax_u, ax_f)
        # few ticks: tick labels are most of the first draw's cost (bench: grid_first_draw_s)
        for axis in (ax_r.xaxis, ax_u.xaxis):
            axis.set_major_locator(MaxNLocator(5, steps=[1, 2, 2.5, 5, 10]))
        for axis, n in ((ax_r.yaxis, 4), (ax_u.yaxis, 4), (ax_h.yaxis, 4), (ax_f.xaxis, 5)):
            axis.set_major_locator(MaxNLocator(n, steps=[1, 2, 2.5, 5, 10]))
        self._colorbar.set_ticks([0.0, 0.1, 0.4, 1.0])
        # the heading and the legend are HTML beside the picture (``heading``, ``legend``):
        # as matplotlib text they were a quarter of the first draw
        self._axes_layer = [ax_u.yaxis, ax_h.yaxis]
        # the guides' lines lie over the moving heat map; their top axis (outside it) stays
        self._moving = [artist for artist in [*a.values(), *guides] if not isinstance(artist, SecondaryAxis)]
        for artist in self._axes_layer + self._moving:
            artist.set_animated(True)
        self._base = self._background = self._background_key = None
        return fig, a

    def _cover_panel(self, ax, a: dict) -> None:
        """Top left, eq 20: r_s over time (10^3 s) of the cell, the pinned cell and Random
        (mean, 95 % interval of the mean, single-trial range), the paper's setting, the live run."""
        t = self.grid.times_s / 1000.0
        zeros = np.zeros_like(t)
        for key, label in (("Random", "Random"), ("pinned", "pinned"), ("cell", "this cell")):
            colour = GRID_PANEL_COLOURS[key]
            a[f"{key}_trials"] = ax.fill_between(t, zeros, zeros, color=colour, alpha=0.13, lw=0,
                                                 label=f"{label}: single trials, 2.5-97.5 %")
            a[f"{key}_ci"] = ax.fill_between(t, zeros, zeros, color=colour, alpha=0.35, lw=0,
                                             label=f"{label}: 95 % interval of the mean")
            a[f"{key}_mean"], = ax.plot(t, zeros, color=colour, lw=2.0 if key == "cell" else 1.4,
                                        label=f"{label}: mean")
        a["paper_mean"], = ax.plot(t, zeros, color=GRID_PANEL_COLOURS["paper"], lw=1.2, ls="--",
                                   label=f"{PAPER_VALUES}: mean")
        a["live"], = ax.plot([], [], color=GRID_PANEL_COLOURS["live"], lw=1.0, drawstyle="steps-post",
                             label="live run", visible=False)
        ax.set_xlim(t[0], t[-1])
        ax.set_xlabel("time (10³ s)")
        ax.set_ylabel("sensor cover rate r_s (eq 20)")
        ax.grid(alpha=0.3, lw=0.6)
        a["title_r"] = ax.set_title("", fontsize=9.5, y=1.0)

    def _ui_panel(self, ax, a: dict) -> None:
        """Bottom left: n(U_I) over time, mean and single-trial range."""
        t = self.grid.times_s / 1000.0
        zeros = np.zeros_like(t)
        for key in ("pinned", "cell"):
            colour = GRID_PANEL_COLOURS[key]
            a[f"ui_{key}_trials"] = ax.fill_between(t, zeros, zeros, color=colour, alpha=0.18, lw=0)
            a[f"ui_{key}_mean"], = ax.plot(t, zeros, color=colour, lw=1.8 if key == "cell" else 1.3)
        a["ui_paper"], = ax.plot(t, zeros, color=GRID_PANEL_COLOURS["paper"], lw=1.1, ls="--")
        a["ui_live"], = ax.plot([], [], color=GRID_PANEL_COLOURS["live"], lw=1.0, drawstyle="steps-post",
                                visible=False)
        ax.set_xlim(t[0], t[-1])
        ax.set_xlabel("time (10³ s)")
        ax.set_ylabel("fragments in U_I, n(U_I)")
        ax.grid(alpha=0.3, lw=0.6)
        ax.set_title("n(U_I): mean and single-trial range (Random keeps none)", fontsize=9, y=1.0)

    def _heat_panel(self, fig, ax, a: dict) -> list:
        """Top right, eq 21: the cell's heat map; returns the guides drawn over it (they move
        with it)."""
        first = self.grid.random.heat[0]
        a["heat"] = ax.imshow(np.zeros_like(first, dtype=float), origin="lower", aspect="auto",
                              extent=(-np.pi, np.pi, 0.0, 1.0), cmap=HEATMAP_CMAP,
                              interpolation="nearest",
                              norm=PowerNorm(gamma=HEAT_GAMMA, vmin=0.0, vmax=1.0))
        ax.set_xticks(*PI_TICKS)
        ax.set_xlabel("relative angle θ (rad)")
        ax.set_ylabel("|q| (m)")
        before = set(ax.get_children())
        plots.heat_map_guides(ax)
        guides = [c for c in ax.get_children() if c not in before]  # drawn over the moving map
        self._colorbar = fig.colorbar(a["heat"], ax=ax, shrink=0.9, pad=0.02)
        self._colorbar.set_label("vectors per bin / the cell's peak bin (√ scale)", fontsize=8)
        a["title_h"] = ax.set_title("", fontsize=9.5, y=1.0, pad=17)  # above the guides' top axis
        return guides

    @staticmethod
    def _final_panel(ax, a: dict) -> None:
        """Bottom right: final r_s, mean and 95 % interval, one row per cell drawn."""
        rows = ("this cell", "pinned", "our A at the\npaper's values", "Random")
        for k, key in enumerate(("cell", "pinned", "paper", "Random")):
            a[f"final_{key}_ci"], = ax.plot([0, 0], [k, k], color=GRID_PANEL_COLOURS[key], lw=4,
                                             solid_capstyle="butt")
            a[f"final_{key}_mean"], = ax.plot([0], [k], "o", color=MARK_COLOUR, ms=5)
            a[f"final_{key}_text"] = ax.text(0, k - 0.32, "", fontsize=7.5, ha="center", va="bottom")
        a["final_live"], = ax.plot([], [], "D", color=GRID_PANEL_COLOURS["live"], ms=6, visible=False,
                                   label="live run")
        ax.set_yticks(range(len(rows)), rows)
        ax.set_ylim(len(rows) - 0.4, -0.6)
        ax.set_xlabel("final r_s: mean and 95 % interval")
        ax.grid(axis="x", alpha=0.3, lw=0.6)
        a["title_f"] = ax.set_title("", fontsize=8.5, y=1.0, linespacing=1.15)

    def _fix_limits(self, ax_r, ax_u, ax_f) -> None:
        """One scale for every cell (a move shows a change, not a rescaled axis)."""
        cells = [c for row in self.grid.a for c in row] + [self.grid.random]
        ax_r.set_ylim(0.0, 1.05 * max(float(c.cover[4].max()) for c in cells) + 1e-3)
        # n(U_I) spans 0-70 at l_u = 10 and 0-15 at l_u >= 50: one scale per l_u column,
        # kept while r_r moves (the background is redrawn when l_u changes)
        self._ui_top = [1.1 * max(float(row[j].ui[2].max()) for row in self.grid.a) + 1.0
                        for j in range(len(self.grid.spec.l_u))]
        low = min(float(c.final[1]) for c in cells)
        high = max(max(float(c.final[2]) for c in cells), float(max(c.cover[4][-1] for c in cells)))
        span = high - low
        ax_f.set_xlim(low - 0.1 * span - 1e-3, high + 0.1 * span + 1e-3)

    def redraw(self) -> None:
        """Move every artist to the chosen cell (and the pinned one); refresh the PNG."""
        started = time.perf_counter()
        a, grid, t = self.artists, self.grid, self.grid.times_s / 1000.0
        cell, reference = self.cell, grid.reference
        pinned = None if self.pinned is None else grid.a[self.pinned[0]][self.pinned[1]]
        for key, c in (("cell", cell), ("pinned", pinned), ("Random", grid.random)):
            for part in ("trials", "ci", "mean"):
                a[f"{key}_{part}"].set_visible(c is not None)
            if c is None:
                continue
            a[f"{key}_trials"].set_data(t, c.cover[3], c.cover[4])
            a[f"{key}_ci"].set_data(t, c.cover[1], c.cover[2])
            a[f"{key}_mean"].set_ydata(c.cover[0])
        a["paper_mean"].set_ydata(reference.cover[0])
        for key, c in (("cell", cell), ("pinned", pinned)):
            a[f"ui_{key}_trials"].set_visible(c is not None)
            a[f"ui_{key}_mean"].set_visible(c is not None)
            if c is not None:
                a[f"ui_{key}_trials"].set_data(t, c.ui[1], c.ui[2])
                a[f"ui_{key}_mean"].set_ydata(c.ui[0])
        a["ui_paper"].set_ydata(reference.ui[0])
        k = grid.t_primes.index(int(self.controls["t_prime"].value))
        shares = _shares(cell.heat[k])
        a["heat"].set_data(shares / shares.max() if shares.max() > 0 else shares)  # 1 = the cell's peak
        a["heat"].set_extent((-np.pi, np.pi, 0.0, grid.mag_max[k]))
        a["heat"].axes.set_ylim(0.0, grid.mag_max[k])
        a["title_h"].set_text(f"eq 21 at t' = {grid.t_primes[k]} steps: this cell, {cell.n} seeds "
                              f"({int(cell.heat[k].sum()):,} vectors)")

        finals = {"cell": cell, "pinned": pinned, "paper": reference, "Random": grid.random}
        for key, c in finals.items():
            for part in ("ci", "mean", "text"):
                a[f"final_{key}_{part}"].set_visible(c is not None)
            if c is None:
                continue
            row = list(finals).index(key)
            a[f"final_{key}_ci"].set_data([c.final[1], c.final[2]], [row, row])
            a[f"final_{key}_mean"].set_data([c.final[0]], [row])
            a[f"final_{key}_text"].set_position((c.final[0], row - 0.2))
            a[f"final_{key}_text"].set_text(f"{c.final[0]:.3f} [{c.final[1]:.3f}, {c.final[2]:.3f}]")
        r_r, l_u = self.controls["r_r"].value, self.controls["l_u"].value
        a["title_r"].set_text(f"A at r_r = {r_r:g}, l_u = {l_u}: {cell.n} seeds")
        a["title_f"].set_text(difference_title(compare_cells(cell, grid.random, ("this cell", "Random"))))
        j = self.index[1]
        a["ui_cell_mean"].axes.set_ylim(0.0, self._ui_top[j])
        self._draw_live()
        self.image.value = self._render()
        self.last_response_s = time.perf_counter() - started
        self.status.value = self._status_html()

    def _render(self) -> bytes:
        """The figure as PNG (matplotlib's blitting). Everything but the moving artists and
        the two y axes is drawn once (``_base``); the y axes are drawn onto a copy of it
        whenever their ranges change (``_background``); each call restores that and draws
        the moving artists over it."""
        canvas = self.figure.canvas
        if self._base is None:
            canvas.draw()  # everything not animated: axes, ticks, labels, legend
            self._base = canvas.copy_from_bbox(self.figure.bbox)
        key = tuple(axis.axes.get_ylim() for axis in self._axes_layer)
        if key != self._background_key:
            canvas.restore_region(self._base)
            for axis in self._axes_layer:
                self.figure.draw_artist(axis)
            self._background, self._background_key = canvas.copy_from_bbox(self.figure.bbox), key
        else:
            canvas.restore_region(self._background)
        for artist in self._moving:
            if artist.get_visible():
                self.figure.draw_artist(artist)
        buffer = io.BytesIO()
        rgb = np.ascontiguousarray(np.asarray(canvas.buffer_rgba())[..., :3])  # opaque: no alpha to encode
        PIL.Image.fromarray(rgb).save(buffer, format="PNG", compress_level=1)
        return buffer.getvalue()

    def _status_html(self) -> str:
        cell, grid = self.cell, self.grid
        r_r, l_u = self.controls["r_r"].value, self.controls["l_u"].value
        line = (f"<b>A, r<sub>r</sub> = {r_r:g}, l<sub>u</sub> = {l_u}</b>: final r<sub>s</sub> = "
                f"{cell.final[0]:.3f} [{cell.final[1]:.3f}, {cell.final[2]:.3f}] · Random "
                f"{grid.random.final[0]:.3f} [{grid.random.final[1]:.3f}, {grid.random.final[2]:.3f}]"
                f" · n(U<sub>I</sub>) at the end {cell.ui[0][-1]:.1f}")
        if self.pinned is not None:
            p = grid.a[self.pinned[0]][self.pinned[1]]
            line += (f" · pinned r<sub>r</sub> = {grid.spec.r_r[self.pinned[0]]:g}, "
                     f"l<sub>u</sub> = {grid.spec.l_u[self.pinned[1]]}: {p.final[0]:.3f} "
                     f"[{p.final[1]:.3f}, {p.final[2]:.3f}]")
            if self.pinned != self.index:
                said = compare_cells(cell, p, ("this cell", "the pinned cell"))
                line += f"<br><b>{said.verdict}</b>: {said.reason}"
        if self.live is not None and not self.live_shown():
            line += (f"<br>the live run (r<sub>r</sub> = {self.live_cell[0]:g}, l<sub>u</sub> = "
                     f"{self.live_cell[1]}, seed {self.live.seed}) is hidden: it belongs to that cell")
        return line + f" · answered from the grid in {self.last_response_s:.2f} s"

    def live_shown(self) -> bool:
        """The live run is drawn only over its own cell's bands (a move elsewhere hides it)."""
        return self.live is not None and self.live_cell == (self.controls["r_r"].value,
                                                            self.controls["l_u"].value)

    def _draw_live(self) -> None:
        a, r = self.artists, self.live
        shown = self.live_shown()
        for name in ("live", "ui_live", "final_live"):
            a[name].set_visible(shown)
        if not shown:
            return
        t, rs = r.cover_rate_curve()
        a["live"].set_data(t / 1000.0, rs)
        times = self.grid.times_s
        a["ui_live"].set_data(times / 1000.0, r.ui_size_at(times))
        a["final_live"].set_data([r.final_cover_rate], [0])

    # ----------------------------------------------------------------- live run
    def live_config(self):
        """The chosen cell's config, exactly as the grid's sweep built it."""
        r_r, l_u = self.controls["r_r"].value, self.controls["l_u"].value
        return setting(self.grid.spec.setting).config(preset("A", r_r=r_r, l_u=l_u),
                                                      name=f"A r_r={r_r:g} l_u={l_u} (live)")

    def run_live(self, seed: int | None = None) -> TrialResult:
        """One fresh trial of the chosen cell at the grid's size (``run_trial``, progress per
        episode), drawn over the bands; then its last episode replayed (``record_episode``,
        which continues exactly that trial) and its last 30 s animated."""
        spec, config = self.grid.spec, self.live_config()
        seed = self._live_seed if seed is None else int(seed)
        self._live_seed = max(self._live_seed, seed) + 1
        started = time.perf_counter()

        def progress(episode: int) -> None:
            left = (time.perf_counter() - started) / (episode + 1) * (spec.resets - episode - 1)
            self.progress.value = (f"live run, seed {seed}: episode {episode + 1} of {spec.resets} "
                                   f"done, about {left:.0f} s left")

        cell = (self.controls["r_r"].value, self.controls["l_u"].value)
        self.controls["run_live"].disabled = True
        self.controls["export_gif"].disabled = True
        try:
            live = run_trial(config, seed, spec.resets, spec.steps_per_reset, on_episode=progress)
            self.live, self.live_cell, self.live_record = live, cell, None
            self.redraw()
            run_s = time.perf_counter() - started
            q_lo, q_hi = self.cell.cover[3][-1], self.cell.cover[4][-1]
            inside = q_lo <= live.final_cover_rate <= q_hi
            result = (f"live run, seed {seed}: final r<sub>s</sub> = {live.final_cover_rate:.3f}, "
                      f"{'inside' if inside else 'outside'} the cell's single-trial range "
                      f"[{q_lo:.3f}, {q_hi:.3f}] (drawn in red; {run_s:.0f} s)")
            self.progress.value = (f"{result}<br>step 2 of 3, the animation: replaying episode "
                                   f"{spec.resets} (its {spec.resets - 1} episodes of learning are "
                                   f"played again first, about {run_s:.0f} s)…")
            self.live_record = record_episode(config, seed, steps=spec.steps_per_reset,
                                              learned_resets=spec.resets - 1,
                                              steps_per_reset=spec.steps_per_reset)
            start, every = self._tail()
            frames = len(range(start, len(self.live_record.actions), every))
            self.progress.value = (f"{result}<br>step 3 of 3, the animation: drawing its last "
                                   f"{self.live_tail_s:g} s ({frames} frames)…")
            self._animate()
        finally:
            self.controls["run_live"].disabled = False
        self.controls["export_gif"].disabled = False
        self.progress.value = f"{result}; animation of its last {self.live_tail_s:g} s below ({time.perf_counter() - started:.0f} s in all)"
        return self.live

    def _tail(self) -> tuple[int, int]:
        """(start, every) of the animated last ``live_tail_s`` seconds of the live record."""
        n = len(self.live_record.actions)
        return max(0, n - int(round(self.live_tail_s / self.live_record.config.world.dt))), 10

    def _animate(self) -> None:
        from IPython.display import HTML, display
        start, every = self._tail()
        anim = render.animate(self.live_record, every=every, start=start, dpi=LIVE_DPI)
        self.animation.clear_output()
        with self.animation:
            display(HTML(render.to_jshtml(anim)))

    def live_caption(self) -> str:
        """The caption written into the exported GIF: the run it shows, not the sliders."""
        (r_r, l_u), r, spec = self.live_cell, self.live, self.grid.spec
        return (f"live run of A: r_r = {r_r:g}, l_u = {l_u}, seed {r.seed}; last {self.live_tail_s:g} s "
                f"of episode {spec.resets} of {spec.resets}")

    def export_gif(self, path: "str | Path | None" = None) -> Path:
        """The live run's animated tail as a GIF (default under ``live_out``, named after the
        run: ``live_gif_name``), captioned with its r_r, l_u and seed; its absolute path (the
        progress line shows it relative to the repository)."""
        if self.live_record is None:
            raise ValueError("nothing to export yet: press 'Run live' first")
        r_r, l_u = self.live_cell
        path = Path(path) if path is not None else self.live_out / live_gif_name(r_r, l_u, self.live.seed)
        _check_outside_figures(path)
        start, every = self._tail()
        path = path.resolve()
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
            plain = render.save_gif(self.live_record, Path(tmp) / path.name, every=every, start=start,
                                    dpi=LIVE_DPI)
            written = _captioned_gif(plain, path, self.live_caption())
        self.progress.value = f"GIF written to <code>{html.escape(_shown_path(written))}</code>"
        return written

    # ----------------------------------------------------------------- display
    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def _ipython_display_(self):
        """A static picture (for an exported page), then the live panel."""
        show_panel(self.widget, bytes(self.image.value),
                   f"{self.heading.value}<br>{self.status.value}<br>{self.legend.value}"
                   f"<small>{self.provenance.value}</small>")


def difference_title(said: voice.Statement) -> str:
    """The final-r_s panel's title: the difference, its 95 % interval and the verdict the
    interval of the DIFFERENCE decides (``slider_grid.compare_cells``)."""
    return (f"this cell − Random = {voice.num(said.effect)} {voice.interval(said.low, said.high)}\n"
            f"(95 % interval of the difference): {said.verdict}")


# the legend's entries: (label, colour key, kind, alpha); kind "line", "dashed" or "band"
_LEGEND = (("this cell: mean", "cell", "line", 1.0), ("95 % interval of the mean", "cell", "band", 0.35),
           ("single trials, 2.5-97.5 %", "cell", "band", 0.13), (PAPER_VALUES, "paper", "dashed", 1.0),
           ("Random", "Random", "line", 1.0), ("pinned cell", "pinned", "line", 1.0),
           ("live run", "live", "line", 1.0))


def legend_html() -> str:
    """The figure's legend as HTML under the picture (its samples drawn with CSS in the
    figure's colours, ``style.GRID_PANEL_COLOURS``)."""
    items = []
    for label, key, kind, alpha in _LEGEND:
        r, g, b, _ = (round(255 * v) for v in to_rgba(GRID_PANEL_COLOURS[key]))
        colour = f"rgba({r},{g},{b},{alpha})"
        if kind == "band":
            sample = f"width:16px;height:10px;background:{colour}"
        else:
            sample = f"width:22px;height:0;border-top:2px {'dashed' if kind == 'dashed' else 'solid'} {colour}"
        items.append(f"<span style='white-space:nowrap;margin-right:14px'><span style='display:inline-block;"
                     f"vertical-align:middle;margin-right:4px;{sample}'></span>{html.escape(label)}</span>")
    return f"<div style='font-size:85%;line-height:1.8'>{''.join(items)}</div>"


def slider_panel(folder: "str | Path", **kwargs):
    """A ``GridPanel`` on the grid in ``folder`` (figures/data), or, with no grid there, the
    live ``ExperimentPanel`` headed by one line saying so. kwargs go to the panel built."""
    try:
        grid = SliderGrid.load(folder)
    except FileNotFoundError:
        live = {k: v for k, v in kwargs.items() if k not in ("live_out", "live_tail_s")}
        panel = ExperimentPanel(**live)
        note = ipywidgets.HTML(f"<b>{html.escape(NO_GRID.format(folder=_shown_path(folder)))}</b>")
        panel.widget.children = (note, *panel.widget.children)
        panel.note = note
        return panel
    return GridPanel(grid, **{k: v for k, v in kwargs.items()
                              if k in ("r_r", "l_u", "t_prime", "live_out", "live_tail_s", "dpi")})
