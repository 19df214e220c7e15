"""The live experiment panel: sliders that rerun one small trial and redraw what it found.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

``ExperimentPanel``: sliders for r_r (eq 17), l_u (sec 2.4), w (eq 18), the seed, t' (eq 21)
and the run length; a matplotlib Figure with the sensor cover rate r_s over time (eq 20,
Fig 7) and the motion-vector heat map (eq 21, Fig 8), shown as a PNG in an
``ipywidgets.Image`` (no ipympl, no display server). A slider move reruns the trial (t' only
redraws the heat map, since it does not change the run) and UPDATES the existing line and
image artists. ``continuous_update=False``: a run starts when the slider is released. While
U_I has held no fragment in the run, r_r changes nothing (eq 17 only chooses between f_rnd
and U_I), and the panel says so (``UI_EMPTY``). The panel builds the paper's parameters
(``algorithm.preset``), runs ``experiment.run_trial`` and draws what it returns with
``analysis`` in the house style (``style``); it decides no physics and no algorithm behaviour.
One short run is one number against Random: its status says in the one voice that it cannot
tell, and quotes the stored paper-scale trials at the same length (``stored.py``), so a run
that contradicts them never stands alone.
"""

from __future__ import annotations

import math
import time
from typing import Sequence

from pathlib import Path

import ipywidgets
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import PowerNorm
from matplotlib.figure import Figure

from .. import motion, voice
from ..params import T_PRIME, ExplorerParams, preset
from ..experiment import (DEFAULT_SETTING, PRESET_LABELS, SAMPLE_EVERY, Config, TrialResult,
                          run_trial, setting, validate_run_size)
from ..notebook import PANEL_EPISODES
from ..plots import heat_map_guides
from ..style import ALGORITHM_COLOURS, HEAT_GAMMA, HEATMAP_CMAP, ON_DARK_COLOUR, PI_TICKS, WARNING_COLOURS
from .snapshot import figure_png, show_panel, snapshot_bundle
from .stored import StoredTrials

__all__ = ["ExperimentPanel", "CONTROLS", "UI_EMPTY"]

CONTROLS = ("algorithm", "r_r", "l_u", "w", "seed", "t_prime", "episodes")
_ALGORITHMS = tuple((PRESET_LABELS[name], name) for name in ("A", "A'", "random"))
UI_EMPTY = "U_I is empty: r_r has no effect yet"


def _shares(counts: np.ndarray) -> np.ndarray:
    """A heat map as the share of its vectors per bin (as plots draws them)."""
    counts = np.asarray(counts, dtype=float)
    total = counts.sum()
    return counts / total if total > 0 else np.zeros_like(counts)


class ExperimentPanel:
    """Sliders that rerun one small trial and redraw its cover-rate curve and heat map.

    Args:
        algorithm: "A", "A'" or "random" (``algorithm.preset``); r_r, l_u and w are the
            paper's symbols (Table 1), passed to the preset. Random ignores them.
        seed: the trial's seed.
        episodes: episodes (resets) of the small trial; steps_per_reset: steps of 0.02 s each.
        t_prime: t' of the heat map (eq 21), steps, a multiple of 10 (the pose sampling).
        discard: the reading of the discard rule (``ExplorerParams.discard``; default: the
            preset's).
        controls: which controls the panel shows, a subset of ``CONTROLS`` (all of them
            exist and can be set from code).
        baseline: also draw Random with the same seed and run length (grey, dashed); it does
            not depend on r_r, l_u, w, so it is run again only when the seed or length changes.
        autorun: run once now (False: call ``rerun()`` yourself).
        dpi: resolution of the PNG shown in the notebook.
        stored: the reproduction folder whose stored paper-scale trials the run is set beside
            (``StoredTrials``; default None: the repository's figures/; False: none). When the
            run's configuration and Random are stored, the status says in the one voice that
            one run cannot tell, and what the stored trials say at the same length
            (``comparison``).

    Attributes: ``widget`` (the VBox to display), ``figure`` (the matplotlib Figure),
    ``line`` / ``baseline_line`` (cover-rate Line2D), ``heatmap`` (the AxesImage),
    ``result`` / ``baseline_result`` (the TrialResults drawn), ``controls`` (name -> widget),
    ``image`` (the ipywidgets.Image), ``status`` (an HTML line), ``last_response_s``,
    ``comparison`` (the ``voice.Statement`` of this run against Random, or None).
    """

    def __init__(self, algorithm: str = "A", *, r_r: float = 0.3, l_u: int = 50, w: float = 0.0,
                 seed: int = 0, episodes: int = PANEL_EPISODES, steps_per_reset: int = 50_000,
                 t_prime: int = T_PRIME, discard: str | None = None, controls: Sequence[str] = CONTROLS,
                 baseline: bool = True, autorun: bool = True, dpi: float = 80,
                 stored: "str | Path | None | bool" = None):
        names = {v for _, v in _ALGORITHMS}
        if algorithm not in names:
            raise ValueError(f"algorithm must be one of {', '.join(sorted(names))}, got {algorithm!r}")
        unknown = [c for c in controls if c not in CONTROLS]
        if unknown:
            raise ValueError(f"controls must be a subset of {CONTROLS}, got {unknown}")
        validate_run_size(episodes, steps_per_reset)
        motion.check_stride(t_prime, SAMPLE_EVERY)
        extra = {} if discard is None else {"discard": discard}
        preset(algorithm, r_r=r_r, l_u=l_u, w=w, **extra)  # a ValueError names a bad parameter
        self.steps_per_reset = int(steps_per_reset)
        self.discard = discard
        self.baseline = bool(baseline)
        self.dpi = dpi
        self.result: TrialResult | None = None
        self.baseline_result: TrialResult | None = None
        self._baseline_key = None
        self.last_response_s = math.nan
        self.stored = None if stored is False else StoredTrials.load(None if stored in (None, True) else stored)
        self.comparison: voice.Statement | None = None

        slider = dict(continuous_update=False, style={"description_width": "14em"},
                      layout=ipywidgets.Layout(width="34em"))
        episode_s = self.steps_per_reset * setting(DEFAULT_SETTING).world().dt
        self.controls = {
            "algorithm": ipywidgets.ToggleButtons(options=_ALGORITHMS, value=algorithm,
                                                  description="algorithm",
                                                  style={"description_width": "14em",
                                                         "button_width": "6em"}),
            "r_r": ipywidgets.FloatSlider(value=r_r, min=0.0, max=1.0, step=0.05, readout_format=".2f",
                                          description="r_r, random rate (eq 17)", **slider),
            "l_u": ipywidgets.IntSlider(value=l_u, min=min(5, l_u), max=max(200, l_u), step=5,
                                        description="l_u, extraction length (steps)", **slider),
            "w": ipywidgets.FloatSlider(value=w, min=0.0, max=max(0.5, w), step=0.01,
                                        readout_format=".2f",
                                        description="w, discard threshold (eq 18)", **slider),
            "seed": ipywidgets.IntSlider(value=seed, min=0, max=max(49, seed), step=1,
                                         description="seed", **slider),
            "t_prime": ipywidgets.IntSlider(value=t_prime, min=min(20, t_prime),
                                            max=max(200, t_prime), step=SAMPLE_EVERY,
                                            description="t', motion-vector interval (steps)",
                                            **slider),
            "episodes": ipywidgets.IntSlider(value=episodes, min=1, max=max(20, episodes), step=1,
                                             description=f"episodes of {episode_s:g} s", **slider),
        }
        for name, control in self.controls.items():
            control.observe(self._redraw_only if name == "t_prime" else self._rerun_on_change,
                            names="value")

        self.figure, self.line, self.baseline_line, self.heatmap, self._texts = self._build_figure()
        self.image = ipywidgets.Image(format="png", layout=ipywidgets.Layout(max_width="100%"))
        self.status = ipywidgets.HTML()
        shown = [self.controls[c] for c in CONTROLS if c in controls]
        self.widget = ipywidgets.VBox([*shown, self.status, self.image])
        if autorun:
            self.rerun()

    # ----------------------------------------------------------------- what is run
    @property
    def algorithm(self) -> str:
        return self.controls["algorithm"].value

    @property
    def t_prime(self) -> int:
        return int(self.controls["t_prime"].value)

    @property
    def seed(self) -> int:
        return int(self.controls["seed"].value)

    @property
    def episodes(self) -> int:
        return int(self.controls["episodes"].value)

    def params(self) -> ExplorerParams:
        """The ExplorerParams the sliders stand for now."""
        c = self.controls
        extra = {} if self.discard is None else {"discard": self.discard}
        return preset(self.algorithm, r_r=float(c["r_r"].value), l_u=int(c["l_u"].value),
                      w=float(c["w"].value), **extra)

    def config(self) -> Config:
        return setting(DEFAULT_SETTING).config(self.params(), name=self._label())

    def _label(self) -> str:
        c = self.controls
        base = PRESET_LABELS[self.algorithm]
        if self.algorithm == "random":
            return base
        return f"{base} (r_r = {c['r_r'].value:.2f}, l_u = {c['l_u'].value}, w = {c['w'].value:.2f})"

    # ----------------------------------------------------------------- callbacks
    def _rerun_on_change(self, change) -> None:
        self.rerun()

    def _redraw_only(self, change) -> None:
        if self.result is not None:
            started = time.perf_counter()
            self.redraw()
            self.last_response_s = time.perf_counter() - started

    def rerun(self) -> TrialResult:
        """Run the trial the controls describe (and the Random baseline if needed), redraw."""
        started = time.perf_counter()
        self.status.value = "<i>running…</i>"
        size = dict(resets=self.episodes, steps_per_reset=self.steps_per_reset)
        self.result = run_trial(self.config(), self.seed, **size)
        if self.baseline and self.algorithm != "random":
            key = (self.seed, self.episodes, self.steps_per_reset)
            if key != self._baseline_key:
                self.baseline_result = run_trial(setting(DEFAULT_SETTING).config("random"),
                                                 self.seed, **size)
                self._baseline_key = key
        self.comparison = self._compare()
        self.redraw()
        self.last_response_s = time.perf_counter() - started
        self.status.value = self._status_html()
        return self.result

    def _compare(self) -> voice.Statement | None:
        """This run's final r_s against Random's (same seed and length): one number, so "one
        run cannot tell", with the stored trials' difference at the same length beside it."""
        r, b = self.result, self.baseline_result
        if not self.baseline or self.algorithm == "random" or b is None:
            return None
        names = (PRESET_LABELS[self.algorithm], "Random")
        stored = None if self.stored is None else self.stored.compare(
            r.config, b.config, r.resets, r.steps_per_reset, names)
        one = f"one run of {r.resets} episode{'s' if r.resets != 1 else ''}"
        return voice.cannot_tell(r.final_cover_rate - b.final_cover_rate, names=names,
                                 what="final r_s", one=one, stored=stored,
                                 stored_as=self.stored.describe(r.resets * r.steps_per_reset * r.dt)
                                 if stored is not None else "")

    # ----------------------------------------------------------------- drawing
    def _build_figure(self):
        fig = Figure(figsize=(10.5, 4.0), layout="constrained")
        FigureCanvasAgg(fig)
        ax_r, ax_h = fig.subplots(1, 2, width_ratios=[1.0, 1.15])
        baseline_line, = ax_r.plot([], [], color=ALGORITHM_COLOURS["Random"], lw=1.4,
                                   ls="--", drawstyle="steps-post", label="Random, same seed",
                                   gid="baseline")
        line, = ax_r.plot([], [], color=ALGORITHM_COLOURS["A"], lw=2.0,
                          drawstyle="steps-post", label="this run", gid="cover_rate")
        ax_r.set_xlabel("time (10³ s)")
        ax_r.set_ylabel("sensor cover rate $r_s = n_d / n_{bin}$ (eq 20)")
        ax_r.grid(alpha=0.3, lw=0.6)
        ax_r.legend(loc="upper left", fontsize=8)
        world = setting(DEFAULT_SETTING).world()
        n_bins = world.n_regions ** world.n_boxes  # n_bin of eq 20
        right = ax_r.secondary_yaxis("right", functions=(lambda r: r * n_bins, lambda n: n / n_bins))
        right.set_ylabel("bins found $n_d$", fontsize=8)
        right.tick_params(labelsize=7)
        self._bins_axis = right

        shape = (motion.MAG_BINS, motion.THETA_BINS)
        heat = ax_h.imshow(np.zeros(shape), origin="lower", extent=(-np.pi, np.pi, 0.0, 1.0),
                           aspect="auto", cmap=HEATMAP_CMAP, interpolation="nearest",
                           norm=PowerNorm(gamma=HEAT_GAMMA, vmin=0.0, vmax=1.0))
        ax_h.set_xticks(*PI_TICKS)
        ax_h.set_xlabel("relative angle θ (rad)")
        ax_h.set_ylabel("|q| (m)")
        heat_map_guides(ax_h)
        cb = fig.colorbar(heat, ax=ax_h, shrink=0.9, pad=0.02)
        cb.set_label("share of motion vectors per bin (√ scale)", fontsize=8)
        texts = {
            "n": ax_h.text(0.02, 0.97, "", transform=ax_h.transAxes, ha="left", va="top",
                           color=ON_DARK_COLOUR, fontsize=8, gid="heat_n"),
            "title_r": ax_r.set_title("", fontsize=9.5),
            "title_h": ax_h.set_title("", fontsize=9.5),
            "suptitle": fig.suptitle("", fontsize=10.5),
            "ui_empty": ax_r.text(0.5, 0.55, UI_EMPTY, transform=ax_r.transAxes, ha="center",
                                  va="center", fontsize=9, color=WARNING_COLOURS["text"],
                                  visible=False, bbox=dict(boxstyle="round",
                                                           fc=WARNING_COLOURS["fill"],
                                                           ec=WARNING_COLOURS["edge"]),
                                  gid="ui_empty"),
        }
        return fig, line, baseline_line, heat, texts

    def heatmap_counts(self, result: TrialResult | None = None) -> np.ndarray:
        """(MAG_BINS, THETA_BINS) counts of the drawn run's motion vectors at the current t'."""
        r = self.result if result is None else result
        return motion.heatmap_counts(r.poses, self.t_prime, r.sample_every,
                                       motion.mag_max_for(r.config.world, self.t_prime))

    def redraw(self) -> None:
        """Move the artists to the current result (no clearing) and refresh the PNG."""
        r = self.result
        if r is None:
            return
        ax_r, ax_h = self.line.axes, self.heatmap.axes
        t, rs = r.cover_rate_curve()
        self.line.set_data(t / 1000.0, rs)
        colour = ALGORITHM_COLOURS[PRESET_LABELS[self.algorithm]]
        self.line.set_color(colour)
        self.line.set_label(PRESET_LABELS[self.algorithm])
        top = float(rs.max())
        show_base = self.baseline and self.algorithm != "random" and self.baseline_result is not None
        self.baseline_line.set_visible(show_base)
        self.baseline_line.set_label("Random, same seed" if show_base else "_hidden")
        if show_base:
            bt, brs = self.baseline_result.cover_rate_curve()
            self.baseline_line.set_data(bt / 1000.0, brs)
            top = max(top, float(brs.max()))
        ax_r.legend(loc="upper left", fontsize=8)
        ax_r.set_xlim(0.0, r.total_steps * r.dt / 1000.0)
        ax_r.set_ylim(0.0, max(1.2 * top, 5 / r.n_bins))
        n_bins = r.n_bins
        self._bins_axis.set_functions((lambda x: x * n_bins, lambda n: n / n_bins))
        found = int(round(rs[-1] * n_bins))
        self._texts["title_r"].set_text(f"eq 20: {found} of {n_bins} bins found, "
                                        f"$r_s$ = {rs[-1]:.4f}")

        counts = self.heatmap_counts()
        mag_max = motion.mag_max_for(r.config.world, self.t_prime)
        shares = _shares(counts)
        self.heatmap.set_data(shares)
        self.heatmap.set_extent((-np.pi, np.pi, 0.0, mag_max))
        self.heatmap.set_clim(0.0, float(shares.max()) if shares.max() > 0 else 1.0)
        ax_h.set_ylim(0.0, mag_max)
        total = int(counts.sum())
        self._texts["n"].set_text(f"n = {total:,}" if total else
                                  "no motion vectors (episodes shorter than 3 t')")
        self._texts["title_h"].set_text(f"eq 21: motion vectors, t' = {self.t_prime} steps "
                                        f"= {self.t_prime * r.dt:g} s")
        self._texts["ui_empty"].set_visible(self.ui_stayed_empty())
        self._texts["suptitle"].set_text(f"{r.config.name}, seed {r.seed}: {r.resets} episode"
                                         f"{'s' if r.resets != 1 else ''} × "
                                         f"{r.steps_per_reset * r.dt:g} s")
        self.image.value = figure_png(self.figure, self.dpi)

    def ui_stayed_empty(self) -> bool:
        """True if the drawn run is A or A' and U_I held no fragment at any step of it: every
        piece was f_rnd, so r_r (eq 17) changed nothing."""
        r = self.result
        if r is None or self.algorithm == "random":
            return False
        sizes = np.asarray(r.ui_size)
        return len(r.fragments) == 0 and (sizes.size == 0 or int(sizes[:, 1].max()) == 0)

    def _status_html(self) -> str:
        r = self.result
        parts = [f"<b>{PRESET_LABELS[self.algorithm]}</b>: final r<sub>s</sub> = {r.final_cover_rate:.4f}"]
        if self.algorithm != "random":
            parts.append(f"n(U<sub>I</sub>) at the end = {len(r.fragments)}, "
                         f"discarded = {r.n_discarded}")
            if self.baseline_result is not None and self.baseline:
                parts.append(f"Random: {self.baseline_result.final_cover_rate:.4f}")
        parts.append(f"answered in {self.last_response_s:.1f} s")
        line = " · ".join(parts)
        if self.comparison is not None:
            line += f"<br><b>{self.comparison.verdict}</b>: {self.comparison.reason}"
        if self.ui_stayed_empty():
            line += (f"<br><b style='color:{WARNING_COLOURS['text']}'>U<sub>I</sub> is empty: r<sub>r</sub> has "
                     "no effect yet</b>: no fragment I<sub>i</sub> was extracted in this run, so "
                     "every piece was f<sub>rnd</sub> (eq 14) whatever r<sub>r</sub> is; more "
                     "episodes or another seed let the explorer extract one.")
        return line

    def _repr_mimebundle_(self, **kwargs):
        """The live widget, with the figure as image/png and static HTML beside it."""
        bundle = dict(self.widget._repr_mimebundle_(**kwargs) or {})
        static = snapshot_bundle(bytes(self.image.value), self.status.value)
        bundle.update({k: static[k] for k in ("image/png", "text/html") if k in static})
        return bundle

    def _ipython_display_(self):
        """A static picture of the panel (for an exported page), then the live panel."""
        show_panel(self.widget, bytes(self.image.value), self.status.value)
