"""The classroom face: an ipywidgets panel that reruns a small experiment, and the helpers the
notebooks (``notebooks/*.ipynb``) call so that they stay narrative.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161.

This module decides no physics and no algorithm behaviour: the panel builds the paper's
parameters (``algorithm.preset``), runs ``experiment.run_trial`` and draws what it returns with
``analysis`` (eq 20, eq 21) and the colours of ``plots``.

ExperimentPanel
    Sliders for r_r (eq 17), l_u (sec 2.4), w (eq 18), the seed, t' (eq 21) and the run
    length; a matplotlib Figure with the sensor cover rate r_s over time (eq 20, Fig 7) and the
    motion-vector heat map (eq 21, Fig 8), shown as a PNG in an ``ipywidgets.Image`` (no
    ipympl, no display server). A slider move reruns the trial (t' only redraws the heat map,
    since it does not change the run) and UPDATES the existing line and image artists.
    ``continuous_update=False``: a run starts when the slider is released. While U_I has
    held no fragment in the run, r_r changes nothing (eq 17 only chooses between f_rnd and
    U_I), and the panel says so ("U_I is empty: r_r has no effect yet").
show_panel / snapshot_bundle
    Outside a live notebook (``jupyter nbconvert --to html``, offline, no kernel) a widget is
    blank. Displaying a panel therefore emits two outputs: a static picture of it as it is
    now (its figure as PNG, in HTML), then the live widget; the live widget hides that
    picture with a one-line ``<style>`` once a widget manager draws it, so a live notebook
    shows the panel once and an exported page still shows its figure.
NotebookScale / notebook_scale()
    The scale switch of the notebooks. ``SANDBOX_SCALE=quick`` (the tests set it) makes every
    heavy cell small; ``SANDBOX_FIGURES`` names the reproduction folder the figures are read
    from (default: ``figures/`` of the repository, found by walking up from the working
    directory to the folder holding ``pyproject.toml``).
compare_* / fragment_table / peak_table
    Markdown that sets our numbers (read from ``summary.json`` or from the stored trials at
    run time, never typed in) beside what the paper reports.
"""

from __future__ import annotations

import base64
import io
import json
import math
import os
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Mapping, Sequence

import ipywidgets
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import PowerNorm
from matplotlib.figure import Figure

from . import analysis, plots
from .algorithm import A_READING, ExplorerParams, preset
from .experiment import (DEFAULT_SETTING, SAMPLE_EVERY, Config, TrialResult, run_trial, setting,
                         validate_run_size)

__all__ = ["ExperimentPanel", "CONTROLS", "NotebookScale", "NOTEBOOK_SCALES", "notebook_scale",
           "find_repo_root", "figure_png", "snapshot_bundle", "show_panel", "UI_EMPTY", "PAPER",
           "compare_cover_rate", "compare_heatmaps", "compare_random_rate", "compare_discard",
           "compare_time_interval", "fragment_table", "peak_table"]

CONTROLS = ("algorithm", "r_r", "l_u", "w", "seed", "t_prime", "episodes")
_ALGORITHMS = (("A", "A"), ("A'", "A'"), ("Random", "random"))
_LABELS = MappingProxyType({"A": "A", "A'": "A'", "random": "Random"})
_DEFAULT_EPISODES = 4  # of 50,000 steps: a slider move answers in 1-2 s (bench: slider_response_s)
UI_EMPTY = "U_I is empty: r_r has no effect yet"


# --------------------------------------------------------------------------- static fallback

_SNAPSHOT = "sandbox-panel-snapshot"


def snapshot_bundle(png: bytes = b"", html: str = "", *, key: str = "") -> dict:
    """A display bundle (raw, for ``display(..., raw=True)``) with a static picture of a panel:
    ``png`` (its figure now) as ``image/png`` and, with the ``html`` below it, as ``text/html``
    in a ``<div class="sandbox-panel-snapshot" data-panel="key">``, which is what an exported
    page (nbconvert prefers text/html) shows."""
    parts = [f'<div class="{_SNAPSHOT}" data-panel="{key}">']
    bundle = {"text/plain": "<the panel as it was drawn; its controls need a running kernel>"}
    if png:
        encoded = base64.b64encode(bytes(png)).decode("ascii")
        bundle["image/png"] = encoded
        parts.append(f'<img src="data:image/png;base64,{encoded}" alt="the panel\'s figure" '
                     'style="display:block;max-width:100%">')
    if html:
        parts.append(f"<div>{html}</div>")
    parts.append("<div style='font-size:85%;color:#666'>A picture of the live panel as it was "
                 "run: its controls need a running kernel.</div></div>")
    bundle["text/html"] = "".join(parts)
    return bundle


def _hide_snapshot(key: str) -> str:
    return f'<style>.{_SNAPSHOT}[data-panel="{key}"] {{display: none}}</style>'


def show_panel(widget, png: bytes = b"", html: str = "") -> None:
    """Display a static picture of a panel (``snapshot_bundle``), then the live ``widget``
    with an invisible HTML widget whose ``<style>`` hides that picture once the widget is
    drawn: a live notebook shows the panel once; an exported page, where the widget stays
    blank (offline, or no widget state), shows the picture."""
    from IPython.display import display

    key = uuid.uuid4().hex
    display(snapshot_bundle(png, html, key=key), raw=True)
    hide = ipywidgets.HTML(_hide_snapshot(key), layout=ipywidgets.Layout(display="none"))
    display(ipywidgets.VBox([hide, widget]))


# --------------------------------------------------------------------------- the panel

def figure_png(fig: Figure, dpi: float | None = None) -> bytes:
    """The Figure as PNG bytes (Agg, no display)."""
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi if dpi is not None else fig.dpi)
    return buf.getvalue()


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

    Attributes: ``widget`` (the VBox to display), ``figure`` (the matplotlib Figure),
    ``line`` / ``baseline_line`` (cover-rate Line2D), ``heatmap`` (the AxesImage),
    ``result`` / ``baseline_result`` (the TrialResults drawn), ``controls`` (name -> widget),
    ``image`` (the ipywidgets.Image), ``status`` (an HTML line), ``last_response_s``.
    """

    def __init__(self, algorithm: str = "A", *, r_r: float = 0.3, l_u: int = 50, w: float = 0.0,
                 seed: int = 0, episodes: int = _DEFAULT_EPISODES, steps_per_reset: int = 50_000,
                 t_prime: int = 50, discard: str | None = None, controls: Sequence[str] = CONTROLS,
                 baseline: bool = True, autorun: bool = True, dpi: float = 80):
        names = {v for _, v in _ALGORITHMS}
        if algorithm not in names:
            raise ValueError(f"algorithm must be one of {', '.join(sorted(names))}, got {algorithm!r}")
        unknown = [c for c in controls if c not in CONTROLS]
        if unknown:
            raise ValueError(f"controls must be a subset of {CONTROLS}, got {unknown}")
        validate_run_size(episodes, steps_per_reset)
        analysis._check_stride(t_prime, SAMPLE_EVERY)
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

        slider = dict(continuous_update=False, style={"description_width": "14em"},
                      layout=ipywidgets.Layout(width="34em"))
        episode_s = self.steps_per_reset * 0.02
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
        base = _LABELS[self.algorithm]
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
        self.redraw()
        self.last_response_s = time.perf_counter() - started
        self.status.value = self._status_html()
        return self.result

    # ----------------------------------------------------------------- drawing
    def _build_figure(self):
        fig = Figure(figsize=(10.5, 4.0), layout="constrained")
        FigureCanvasAgg(fig)
        ax_r, ax_h = fig.subplots(1, 2, width_ratios=[1.0, 1.15])
        baseline_line, = ax_r.plot([], [], color=plots.ALGORITHM_COLOURS["Random"], lw=1.4,
                                   ls="--", drawstyle="steps-post", label="Random, same seed",
                                   gid="baseline")
        line, = ax_r.plot([], [], color=plots.ALGORITHM_COLOURS["A"], lw=2.0,
                          drawstyle="steps-post", label="this run", gid="cover_rate")
        ax_r.set_xlabel("time (10³ s)")
        ax_r.set_ylabel("sensor cover rate $r_s = n_d / n_{bin}$ (eq 20)")
        ax_r.grid(alpha=0.3, lw=0.6)
        ax_r.legend(loc="upper left", fontsize=8)
        right = ax_r.secondary_yaxis("right", functions=(lambda r: r * 729, lambda n: n / 729))
        right.set_ylabel("bins found $n_d$", fontsize=8)
        right.tick_params(labelsize=7)
        self._bins_axis = right

        shape = (analysis.MAG_BINS, analysis.THETA_BINS)
        heat = ax_h.imshow(np.zeros(shape), origin="lower", extent=(-np.pi, np.pi, 0.0, 1.0),
                           aspect="auto", cmap=plots.HEATMAP_CMAP, interpolation="nearest",
                           norm=PowerNorm(gamma=0.5, vmin=0.0, vmax=1.0))
        ax_h.set_xticks([-np.pi, -np.pi / 2, 0.0, np.pi / 2, np.pi], ["−π", "−π/2", "0", "π/2", "π"])
        ax_h.set_xlabel("relative angle θ (rad)")
        ax_h.set_ylabel("|q| (m)")
        plots.heat_map_guides(ax_h)
        cb = fig.colorbar(heat, ax=ax_h, shrink=0.9, pad=0.02)
        cb.set_label("share of motion vectors per bin (√ scale)", fontsize=8)
        texts = {
            "n": ax_h.text(0.02, 0.97, "", transform=ax_h.transAxes, ha="left", va="top",
                           color="white", fontsize=8, gid="heat_n"),
            "title_r": ax_r.set_title("", fontsize=9.5),
            "title_h": ax_h.set_title("", fontsize=9.5),
            "suptitle": fig.suptitle("", fontsize=10.5),
            "ui_empty": ax_r.text(0.5, 0.55, UI_EMPTY, transform=ax_r.transAxes, ha="center",
                                  va="center", fontsize=9, color="#8a4b00", visible=False,
                                  bbox=dict(boxstyle="round", fc="#fff4e0", ec="#e0a040"),
                                  gid="ui_empty"),
        }
        return fig, line, baseline_line, heat, texts

    def heatmap_counts(self, result: TrialResult | None = None) -> np.ndarray:
        """(MAG_BINS, THETA_BINS) counts of the drawn run's motion vectors at the current t'."""
        r = self.result if result is None else result
        return analysis.heatmap_counts(r.poses, self.t_prime, r.sample_every,
                                       analysis.mag_max_for(r.config.world, self.t_prime))

    def redraw(self) -> None:
        """Move the artists to the current result (no clearing) and refresh the PNG."""
        r = self.result
        if r is None:
            return
        ax_r, ax_h = self.line.axes, self.heatmap.axes
        t, rs = r.cover_rate_curve()
        self.line.set_data(t / 1000.0, rs)
        colour = plots.ALGORITHM_COLOURS[_LABELS[self.algorithm]]
        self.line.set_color(colour)
        self.line.set_label(_LABELS[self.algorithm])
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
        mag_max = analysis.mag_max_for(r.config.world, self.t_prime)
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
        parts = [f"<b>{_LABELS[self.algorithm]}</b>: final r<sub>s</sub> = {r.final_cover_rate:.4f}"]
        if self.algorithm != "random":
            parts.append(f"n(U<sub>I</sub>) at the end = {len(r.fragments)}, "
                         f"discarded = {r.n_discarded}")
            if self.baseline_result is not None and self.baseline:
                parts.append(f"Random: {self.baseline_result.final_cover_rate:.4f}")
        parts.append(f"answered in {self.last_response_s:.1f} s")
        line = " · ".join(parts)
        if self.ui_stayed_empty():
            line += ("<br><b style='color:#8a4b00'>U<sub>I</sub> is empty: r<sub>r</sub> has "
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


# --------------------------------------------------------------------------- scale switch

@dataclass(frozen=True)
class NotebookScale:
    """How big the heavy cells of a notebook are.

    name: "full" (the classroom) or "quick" (the tests; ``SANDBOX_SCALE=quick``).
    root: the repository (the folder holding pyproject.toml).
    figures: the reproduction folder whose data/ and summary.json the figures are read from.
    panel_episodes, panel_steps: size of the ExperimentPanel's trial (episodes x steps).
    record_steps: steps of the recorded episode behind Figs 2, 5 and the animations.
    record_learned, record_steps_per_reset: episodes of learning (x steps) before it.
    anim_every: record steps per animation frame; anim_dpi: its resolution.
    """

    name: str
    root: Path
    figures: Path
    panel_episodes: int
    panel_steps: int
    record_steps: int
    record_learned: int
    record_steps_per_reset: int
    anim_every: int
    anim_dpi: float

    @property
    def quick(self) -> bool:
        return self.name == "quick"

    def panel(self, **kwargs) -> dict:
        """Keyword arguments of ExperimentPanel for this scale (kwargs win)."""
        return {"episodes": self.panel_episodes, "steps_per_reset": self.panel_steps, **kwargs}

    def record(self) -> dict:
        """Keyword arguments of experiment.record_episode for this scale."""
        return {"steps": self.record_steps, "learned_resets": self.record_learned,
                "steps_per_reset": self.record_steps_per_reset}

    def summary(self) -> dict:
        """The reproduction's summary.json (FileNotFoundError with the command to make it)."""
        path = self.figures / "summary.json"
        if not path.exists():
            raise FileNotFoundError(f"{path} not found: run `python -m sandbox reproduce --scale "
                                    f"paper` (or set SANDBOX_FIGURES to a reproduction folder)")
        return json.loads(path.read_text())

    def _repr_markdown_(self) -> str:
        return (f"**scale `{self.name}`** — figures from `{self.figures}`; live panel: "
                f"{self.panel_episodes} episode(s) × {self.panel_steps * 0.02:g} s; recorded "
                f"episode: {self.record_steps * 0.02:g} s after {self.record_learned} episode(s) "
                f"of learning. Set `SANDBOX_SCALE=quick` for a small run.")


NOTEBOOK_SCALES = MappingProxyType({
    "full": MappingProxyType(dict(panel_episodes=_DEFAULT_EPISODES, panel_steps=50_000,
                                  record_steps=1500, record_learned=10,
                                  record_steps_per_reset=50_000, anim_every=6, anim_dpi=60)),
    "quick": MappingProxyType(dict(panel_episodes=1, panel_steps=1000, record_steps=200,
                                   record_learned=1, record_steps_per_reset=2000, anim_every=20,
                                   anim_dpi=40)),
})


def find_repo_root(start: "str | Path | None" = None) -> Path:
    """The nearest folder at or above ``start`` (default: the working directory) that holds
    pyproject.toml; failing that, the folder above this package (an editable install)."""
    here = Path(start if start is not None else Path.cwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "pyproject.toml").is_file():
            return folder
    return Path(__file__).resolve().parent.parent


def notebook_scale(environ: Mapping[str, str] | None = None,
                   start: "str | Path | None" = None) -> NotebookScale:
    """The notebooks' scale from ``SANDBOX_SCALE`` ("full", the default, or "quick") and
    ``SANDBOX_FIGURES`` (default: ``<repo>/figures``). ``environ`` defaults to os.environ."""
    env = os.environ if environ is None else environ
    name = env.get("SANDBOX_SCALE", "").strip() or "full"
    if name not in NOTEBOOK_SCALES:
        raise ValueError(f"SANDBOX_SCALE must be one of {', '.join(NOTEBOOK_SCALES)}, got {name!r}")
    root = find_repo_root(start)
    figures = env.get("SANDBOX_FIGURES", "").strip()
    figures = Path(figures).expanduser() if figures else root / "figures"
    if not figures.is_absolute():
        figures = root / figures
    return NotebookScale(name=name, root=root, figures=figures, **NOTEBOOK_SCALES[name])


# --------------------------------------------------------------------------- paper vs ours

PAPER = MappingProxyType({
    # section 4, Fig 7, Table 2: at t = 200 x 10^3 s, ten trials
    "gap_A_minus_Random_final": 0.092,
    "gap_A_minus_Random_bins": 67,
    "table2_std": MappingProxyType({"A": 0.0261, "A'": 0.1443, "Random": 0.0102}),
    "duration_s": 200_000.0,
    "trials": 10,
})
_PEAK_NAMES = (("0.0", "forward"), (repr(math.pi / 2), "turn left"),
               (repr(-math.pi / 2), "turn right"), (repr(math.pi), "backward"))


def _scale_line(summary: Mapping) -> str:
    return (f"Our run: {summary['trials']} trials × {summary['resets']} episodes × "
            f"{summary['steps_per_reset'] * summary['dt_s']:g} s (scale `{summary['scale']}`); "
            f"the paper: 10 trials × 200 episodes × 1000 s.")


def _final(summary: Mapping, name: str) -> tuple[float, float]:
    s = summary["configs"][name]["final_cover_rate"]
    return float(s["mean"]), float(s["std"])


def compare_cover_rate(summary: Mapping) -> str:
    """Markdown: the paper's eq 22 (A > A' > Random at every time), its final gap and
    Table 2, beside ours from summary.json."""
    order = summary["order_A_gt_Aprime_gt_Random"]
    gap, bins = summary["gap_A_minus_Random_final"], summary["gap_A_minus_Random_bins"]
    rows = ["| | paper | ours |", "|---|---:|---:|"]
    for name in ("A", "A'", "Random"):
        mean, std = _final(summary, name)
        rows.append(f"| final $r_s$ of {name}: mean ± std | not given ± {PAPER['table2_std'][name]:.4f} "
                    f"| {mean:.4f} ± {std:.4f} |")
    rows.append(f"| A − Random at the end | {PAPER['gap_A_minus_Random_final']:.3f} "
                f"({PAPER['gap_A_minus_Random_bins']} bins) | {gap:.4f} ({bins:.1f} bins) |")
    rows.append(f"| A > A' > Random (eq 22) | at every time | at {100 * order['share_of_times']:.0f} % "
                f"of the {order['times_checked']} episode ends |")
    holds = order["holds_at_every_time"]
    a, ap, rnd = (_final(summary, k)[0] for k in ("A", "A'", "Random"))
    ranking = " > ".join(k for k, _ in sorted({"A": a, "A'": ap, "Random": rnd}.items(),
                                               key=lambda kv: -kv[1]))
    verdict = ("**Agrees with the paper**: the order of eq 22 holds at every episode end."
               if holds else
               f"**Differs from the paper**: eq 22 does not hold at every time; at the end our "
               f"order is {ranking}.")
    stds = [_final(summary, k)[1] for k in ("A", "A'", "Random")]
    table2 = ("Table 2's pattern (A' the largest spread, Random the smallest) "
              + ("holds here." if stds[1] == max(stds) and stds[2] == min(stds) else
                 "does not hold here."))
    return "\n".join([verdict + " " + table2, "", *rows, "", _scale_line(summary)])


def _peaks(summary: Mapping, name: str) -> dict:
    masses = summary["heatmap_peak_mass_t50"][name]
    return {label: float(masses[key]) for key, label in _PEAK_NAMES if key in masses}


def peak_table(heatmaps: Mapping[str, np.ndarray]) -> str:
    """Markdown: for each heat map (name -> counts), the share of its vectors within ±15° of
    go forward (θ = 0), turn left (π/2), turn right (−π/2) and go backward (π)
    (``analysis.peak_mass``); a uniform θ would put 8.3 % in each."""
    rows = ["| | forward | turn left | turn right | backward | all four |",
            "|---|---:|---:|---:|---:|---:|"]
    for name, counts in heatmaps.items():
        m = list(analysis.peak_mass(counts).values())
        cells = " | ".join("n/a" if not np.isfinite(x) else f"{100 * x:.1f} %" for x in m)
        total = sum(m)
        rows.append(f"| {name} | {cells} | {'n/a' if not np.isfinite(total) else f'{100 * total:.1f} %'} |")
    rows.append("")
    rows.append("Share of the motion vectors whose angle θ lies within ±15° of each direction "
                "(6 of the 72 columns; a uniform θ puts 8.3 % in each, 33 % in all four).")
    return "\n".join(rows)


def compare_heatmaps(summary: Mapping) -> str:
    """Markdown: the paper's Fig 8 (A: four strong responses; Random: spread evenly over
    −π/2 .. π/2) beside our peak shares at t' = 50 from summary.json."""
    peaks = {name: _peaks(summary, name) for name in ("A", "A'", "Random")}
    rows = ["| t' = 50 | forward | turn left | turn right | backward | all four |",
            "|---|---:|---:|---:|---:|---:|"]
    for name, p in peaks.items():
        rows.append(f"| {name} | " + " | ".join(f"{100 * v:.1f} %" for v in p.values())
                    + f" | {100 * sum(p.values()):.1f} % |")
    a, rnd = sum(peaks["A"].values()), sum(peaks["Random"].values())
    turn_a = peaks["A"].get("turn left", 0) + peaks["A"].get("turn right", 0)
    turn_r = peaks["Random"].get("turn left", 0) + peaks["Random"].get("turn right", 0)
    if a > 1.2 * rnd and turn_a > turn_r:
        verdict = ("**Agrees with the paper in direction**: A puts more of its motion into the "
                   "four base actions than Random does, turns included.")
    elif a > 1.2 * rnd:
        verdict = ("**Partly agrees**: A concentrates more of its motion on the four directions "
                   "than Random, but not on the 90° turns the paper reports.")
    else:
        verdict = ("**Differs from the paper**: A's heat map is not more concentrated on go "
                   "forward / backward / turn 90° than Random's.")
    return "\n".join([verdict + " The paper: A shows four strong responses (forward, "
                      "backward, 90° right, 90° left); Random spreads evenly from −π/2 to π/2.",
                      "", *rows, "", "Share of vectors within ±15° of each direction; a "
                      "uniform θ gives 8.3 % each.", "", _scale_line(summary)])


def compare_random_rate(summary: Mapping) -> str:
    """Markdown: the paper's Fig 11 (r_s rises as r_r falls from 0.7 to 0.3, about the same
    from 0.3 to 0.1) beside our final r_s per r_r (Random = r_r 1.0)."""
    names = {0.1: "A r_r=0.1", 0.3: "A", 0.5: "A r_r=0.5", 0.7: "A r_r=0.7", 1.0: "Random"}
    finals = {rr: _final(summary, n) for rr, n in names.items() if n in summary["configs"]}
    rows = ["| r_r | final $r_s$ (mean ± std) |", "|---:|---:|"]
    rows += [f"| {rr:g}{' (Random)' if rr == 1.0 else ''} | {m:.4f} ± {s:.4f} |"
             for rr, (m, s) in finals.items()]
    m = {rr: v[0] for rr, v in finals.items()}
    falling = all(k in m for k in (0.3, 0.5, 0.7)) and m[0.3] > m[0.5] > m[0.7]
    spread = max((s for _, s in finals.values()), default=0.0)
    flat = 0.1 in m and 0.3 in m and abs(m[0.1] - m[0.3]) <= spread
    if falling and flat:
        verdict = ("**Agrees with the paper**: r_s rises as r_r falls from 0.7 to 0.3 and is "
                   "about the same at 0.1 (within one standard deviation).")
    elif falling:
        verdict = ("**Partly agrees**: r_s rises as r_r falls from 0.7 to 0.3, but 0.1 and 0.3 "
                   "differ by more than a standard deviation.")
    else:
        verdict = ("**Differs from the paper**: r_s does not rise steadily as r_r falls from "
                   "0.7 to 0.3.")
    return "\n".join([verdict, "", *rows, "", _scale_line(summary)])


def compare_time_interval(summaries, t_primes: Sequence[int] = analysis.T_PRIMES) -> str:
    """Markdown: the paper's Fig 13 (strong responses only when t' = l_u = 50) beside the
    share of our vectors near the four directions at each t' (``peak_table``)."""
    runs = analysis._summaries(summaries)
    l_u = int(runs[0].explorer["l_u"])
    heat = {int(t): analysis.total_heatmap(runs, t) for t in t_primes}
    share = {t: sum(analysis.peak_mass(c).values()) for t, c in heat.items()}
    best = max(share, key=lambda t: share[t] if np.isfinite(share[t]) else -1.0)
    if best == l_u:
        verdict = (f"**Agrees with the paper**: the motion is most concentrated on the four "
                   f"directions at t' = l_u = {l_u} steps.")
    else:
        verdict = (f"**Differs from the paper**: the four directions hold the largest share at "
                   f"t' = {best}, not at t' = l_u = {l_u} steps.")
    table = peak_table({f"t' = {t} ({t * runs[0].dt:g} s)": c for t, c in heat.items()})
    return "\n".join([verdict, "", table])


def compare_discard(summary: Mapping) -> str:
    """Markdown: the project's study of the discard readings (eq 18 with w = 0): final r_s and
    n(U_I) per reading, from summary.json."""
    study = summary["discard_study"]
    rows = ["| reading | final $r_s$ (mean ± std) | n(U_I) at the end |", "|---|---:|---:|"]
    for name, d in study["readings"].items():
        s = d["final_cover_rate"]
        rows.append(f"| {name} | {s['mean']:.4f} ± {s['std']:.4f} | "
                    f"{', '.join(str(n) for n in d['final_n_fragments'])} |")
    default = ", ".join(f"{k} = {v}" for k, v in A_READING.items())
    return "\n".join([f"Algorithm A's reading in this project is `{default}` "
                      f"(``algorithm.A_READING``, chosen by the protocol's selection stage).", "",
                      *rows, "",
                      f"Study: {study['trials']} trials × {study['resets']} episodes × "
                      f"{summary['steps_per_reset'] * summary['dt_s']:g} s per reading "
                      f"(scale `{summary['scale']}`; not in the paper)."])


def fragment_table(fragments: Sequence[Mapping], limit: int = 12) -> str:
    """Markdown: the extracted fragments I_i in U_I with u_i, v_i and w_i = v_i / u_i (eq 18),
    most played first. ``fragments``: dicts as in EpisodeRecord.fragments / TrialResult.fragments."""
    if not fragments:
        return "U_I is empty: every extracted fragment has been discarded (or none was extracted)."
    rows = ["| I_i | length (steps) | plays | u_i (steps played) | v_i (steps credited) | "
            "w_i = v_i / u_i |", "|---:|---:|---:|---:|---:|---:|"]
    ordered = sorted(fragments, key=lambda f: (-int(f["u"]), int(f["id"])))
    for f in ordered[:limit]:
        u, v = int(f["u"]), int(f["v"])
        w = f"{v / u:.3f}" if u else "n/a"
        rows.append(f"| I_{f['id']} | {len(f['actions'])} | {f['plays']} | {u} | {v} | {w} |")
    if len(ordered) > limit:
        rows.append(f"| … {len(ordered) - limit} more | | | | | |")
    return "\n".join(rows)


# --------------------------------------------------------------------------- the claims (notebook 09)

_SYMBOL = MappingProxyType({"holds": "✓ holds", "fails": "✗ fails", "undecided": "? undecided"})


def _num(x, digits: int = 3) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{digits}f}"


def calibration_table(claims: Mapping) -> str:
    """Markdown: every world tried on Random (claims.json "calibration"), R1-R3, the choice,
    and the descriptive probes (which choose nothing)."""
    cal = claims["calibration"]
    c = cal["criteria"]
    mark = {True: "✓", False: "✗"}
    lines = [f"| setting | θ share (R1 ≥ {c['R1_theta_share_min']:g}) | box near a wall "
             f"(R2 ≥ {c['R2_near_wall_episodes_min']:g}) | box travel, m (R3 ≥ {c['R3_box_travel_min_m']:g}) "
             f"| discoveries (R3 ≥ {c['R3_discoveries_min']:g}) | passes |", "|---|---:|---:|---:|---:|:---:|"]
    rows = [(r, "") for r in cal["rows"]] + [(r, " (probe)") for r in cal.get("probes", [])]
    for r, note in rows:
        name = f"**{r['setting']}**" if r["setting"] == cal["choice"]["setting"] else r["setting"]
        lines.append(f"| {name}{note} | {r['theta_share_within_90deg']:.3f} {mark[r['R1']]} | "
                     f"{r['share_episodes_box_near_wall']:.2f} {mark[r['R2']]} | "
                     f"{r['box_travel_m_per_episode']:.2f} | {r['discoveries_per_episode']:.2f} "
                     f"{mark[r['R3']]} | {mark[r['passes']]} |")
    first = cal["rows"][0]
    lines.append("")
    lines.append(f"Random only, {first['trials']} trials × {first['episodes_per_trial']} episodes per "
                 f"setting (seeds {cal['seeds'][0]}–{cal['seeds'][-1]}). Frozen: "
                 f"**{cal['choice']['setting']}** — {cal['choice']['reason']}.")
    return "\n".join(lines)


def selection_table(claims: Mapping) -> str:
    """Markdown: A with each candidate discard reading on the selection seeds, and the choice."""
    sel = claims["selection"]
    lines = ["| reading | mean final r_s | median final n(U_I) | n(U_I) per trial | "
             "most played lineage's share of plays (median) |", "|---|---:|---:|---|---:|"]
    for r in sel["rows"]:
        name = f"**{r['reading']}**" if r["reading"] == sel["choice"]["reading"] else r["reading"]
        shares = [x for x in r["top_lineage_share"] if x is not None and math.isfinite(x)]
        lines.append(f"| {name} | {r['final_cover_rate_mean']:.3f} | {r['median_final_n_fragments']:g} | "
                     f"{', '.join(map(str, r['final_n_fragments']))} | "
                     f"{_num(float(np.median(shares)) if shares else None, 2)} |")
    lines.append("")
    lines.append(f"Algorithm A on `{sel['setting']}`, seeds {sel['rows'][0]['seeds'][0]}–"
                 f"{sel['rows'][0]['seeds'][-1]}. Frozen: **{sel['choice']['reading']}** — "
                 f"{sel['choice']['reason']}.")
    return "\n".join(lines)


def claims_table(claims: Mapping, sensitivity: bool = True) -> str:
    """Markdown: the seven verdicts of the 30-trial stage with effect, 95 % CI and rule."""
    stage = claims["claims"]
    lines = ["| claim | the paper says | verdict | effect [95 % CI] | statistic |", "|---|---|---|---|---|"]
    for cid, item in stage["verdicts"].items():
        v = item["verdict"]
        lines.append(f"| {cid} | {item['text']} | {_SYMBOL[v['verdict']]} | {_num(v['effect'])} "
                     f"[{_num(v['ci_low'])}, {_num(v['ci_high'])}] | {v['statistic']} |")
    lines.append("")
    lines.append(f"{stage['trials']} fresh trials per configuration (seeds {stage['seeds'][0]}–"
                 f"{stage['seeds'][-1]}) × {stage['resets']} episodes of "
                 f"{stage['steps_per_reset'] * 0.02:g} s, on `{stage['setting']}` with A's reading "
                 f"`{stage['reading']}`; bootstrap B = {claims['bootstrap']['B']:,}, seed "
                 f"{claims['bootstrap']['seed']}, α = {claims['bootstrap']['alpha']} per claim (Holm). "
                 f"For a claim in parts the effect is its first part's.")
    if sensitivity and "sensitivity" in stage:
        extra = ", ".join(f"{cid} {_SYMBOL[x['verdict']['verdict']]}"
                          for cid, x in stage["sensitivity"]["verdicts"].items())
        lines.append(f"Sensitivity ({stage['sensitivity']['note']}): {extra}.")
    return "\n".join(lines)


class ClaimsMapPanel:
    """Pick a setting and a discard reading: the seven verdicts of that cell of the claims map
    (claims.json "map", 10 trials per cell) beside the decisive 30-trial verdicts. It reads
    the stored verdicts; nothing is rerun."""

    def __init__(self, claims: Mapping):
        self.claims = claims
        m = claims["map"]
        self.cells = {(c["setting"], c["column"]): c for c in m["cells"]}
        style = {"description_width": "initial"}
        self.setting = ipywidgets.ToggleButtons(options=list(m["settings"]), value=m["chosen"]["setting"],
                                                description="setting", style=style)
        self.column = ipywidgets.ToggleButtons(options=list(m["columns"]), value=m["chosen"]["column"],
                                               description="discard reading", style=style)
        self.table = ipywidgets.HTML()
        for w in (self.setting, self.column):
            w.observe(lambda change: self.redraw(), names="value")
        self.redraw()

    def verdicts(self) -> dict:
        """{claim: verdict} of the chosen cell; {} if that cell was not run."""
        cell = self.cells.get((self.setting.value, self.column.value))
        return dict(cell["verdicts"]) if cell else {}

    def redraw(self) -> None:
        cell = self.verdicts()
        decisive = self.claims.get("claims", {}).get("verdicts", {})
        colour = {"holds": "#c7ead9", "fails": "#f6d0bd", "undecided": "#eeeeee"}
        rows = []
        for cid, text in self.claims["claims_text"].items():
            here = cell.get(cid, "not run")
            best = decisive.get(cid, {}).get("verdict", {}).get("verdict", "not run")
            rows.append(f"<tr><td><b>{cid}</b></td><td>{text}</td>"
                        f"<td style='background:{colour.get(here, '#fff')}'>{_SYMBOL.get(here, here)}</td>"
                        f"<td style='background:{colour.get(best, '#fff')}'>{_SYMBOL.get(best, best)}</td></tr>")
        m = self.claims["map"]
        self.table.value = (
            "<table><tr><th>claim</th><th>the paper says</th>"
            f"<th>{self.setting.value} / {self.column.value}<br>({m['trials']} trials)</th>"
            "<th>decisive<br>(30 trials)</th></tr>" + "".join(rows) + "</table>")

    def _repr_mimebundle_(self, **kwargs):
        """The live widgets, with the chosen cell's table as static HTML for an exported page."""
        bundle = ipywidgets.VBox([self.setting, self.column, self.table])._repr_mimebundle_(**kwargs)
        bundle = dict(bundle) if bundle else {}
        bundle["text/html"] = self.table.value
        return bundle

    def _ipython_display_(self):
        """The chosen cell's table as a static output (kept by an exported page even when the
        notebook saved its widget state), then the live widgets (``show_panel``)."""
        show_panel(ipywidgets.VBox([self.setting, self.column, self.table]), html=self.table.value)
