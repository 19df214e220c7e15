"""plots.py: each figure is a Figure with the expected axes, titles citing the paper, and the
data drawn equal to the analysis of its inputs. Tiny real runs; no display."""

import csv
import io
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from sandbox import analysis as an  # noqa: E402
from sandbox import motion  # noqa: E402
from sandbox import plots  # noqa: E402
from sandbox.algorithm import Explorer  # noqa: E402
from sandbox.params import A_READING, preset
from sandbox.episodes import first_pieces  # noqa: E402
from sandbox.experiment import DEFAULT_SETTING, Config, record_episode, run_trial, setting  # noqa: E402
from sandbox.style import ALGORITHM_COLOURS, DISCARD_COLOURS, RANDOM_PIECE_COLOUR  # noqa: E402

SIZE = dict(resets=2, steps_per_reset=3000)  # 2 episodes of 60 s


@pytest.fixture(scope="module")
def groups():
    return {name: [an.summarize(run_trial(name, seed, **SIZE)) for seed in (0, 1)]
            for name in ("A", "A'", "Random")}


@pytest.fixture(scope="module")
def tiny():
    """1 trial of 1 episode of 2 s: too short for any motion vector at t' = 50."""
    return {"A": [an.summarize(run_trial("A", 0, resets=1, steps_per_reset=100))]}


@pytest.fixture(scope="module")
def record():
    """An A' episode after one learned episode, with extractions and replayed fragments."""
    for seed in range(20):
        r = record_episode("A'", seed, steps=1500, learned_resets=1, steps_per_reset=3000)
        if r.extracted and (r.source >= 0).any():
            return r
    pytest.fail("no seed gave an episode with an extraction and a replayed fragment")


def suptitle(fig: Figure) -> str:
    return fig._suptitle.get_text() if fig._suptitle is not None else ""


def footnote(fig: Figure) -> str:
    return " ".join(t.get_text() for t in fig.texts if t.get_gid() == "footnote")


def by_gid(artists, prefix):
    return [a for a in artists if (a.get_gid() or "").startswith(prefix)]


def heat_axes(fig):
    return [ax for ax in fig.axes if ax.images and ax.get_label() != "<colorbar>"]


# --------------------------------------------------------------------------- Figs 1-3

def _random_explorer_pieces(seed, n):
    """The algorithm's own draws: an Explorer on the Random preset of the frozen setting
    (eq 14 as configured there) handing out its first ``n`` pieces."""
    config = setting(DEFAULT_SETTING).config("random")
    w = config.world
    explorer = Explorer(config.explorer, n_sensors=w.n_boxes, n_values=w.n_regions,
                        rng=np.random.default_rng(seed))
    explorer.start_episode(np.ones(w.n_boxes, dtype=np.int64))
    pieces = [explorer.next_piece() for _ in range(n)]
    assert all(piece.source == -1 for piece in pieces)  # every one is f_rnd (U_I is empty)
    return [piece.actions for piece in pieces]


def test_fig01_draws_fresh_f_rnd_fragments_back_to_back():
    fig = plots.fig01_random_motion(seed=4, n_fragments=5)
    assert isinstance(fig, Figure) and "Fig. 1" in suptitle(fig) and "eq 14" in suptitle(fig)
    assert len(fig.axes) == 2
    pieces = _random_explorer_pieces(4, 5)
    want = np.concatenate(pieces)
    for j, ax in enumerate(fig.axes):
        (line,) = by_gid(ax.lines, f"a{j + 1}")
        np.testing.assert_array_equal(line.get_ydata(), want[:, j])
        np.testing.assert_allclose(line.get_xdata(), np.arange(len(want)) * 0.02)
        bounds = sorted(b.get_xdata()[0] for b in by_gid(ax.lines, "boundary"))
        np.testing.assert_allclose(bounds, np.cumsum([len(x) for x in pieces])[:-1] * 0.02)
    labels = [t.get_text() for t in fig.axes[0].texts]
    assert labels == [f"$f_{{rnd}}({len(x)})$" for x in pieces]
    assert not np.allclose(pieces[0][:10], pieces[1][:10])  # fresh coefficients per fragment
    assert "time (s)" in fig.axes[1].get_xlabel()


def test_first_pieces_are_what_algorithm_random_plays_first():
    """episodes.first_pieces (Fig 1's pieces): f_rnd fragments of eq 14, l_g in [l_min, l_max],
    a_j in [-1, 1], exactly the actions Algorithm Random's episode plays with that seed."""
    random = setting(DEFAULT_SETTING).config("random")
    pieces = first_pieces(random.explorer, random.world, 5, 6)
    p = random.explorer
    assert all(p.l_min <= len(x) <= p.l_max and np.abs(x).max() <= 1.0 for x in pieces)
    drawn = np.concatenate(pieces)
    np.testing.assert_array_equal(drawn, record_episode("random", 5, steps=len(drawn)).actions)
    assert not np.array_equal(pieces[0], first_pieces(p, random.world, 6, 1)[0])  # the seed counts


def test_fig01_is_what_algorithm_random_plays_first():
    fig = plots.fig01_random_motion(seed=2, n_fragments=4)
    drawn = by_gid(fig.axes[0].lines, "a1")[0].get_ydata()
    played = record_episode("random", 2, steps=len(drawn)).actions[:, 0]
    np.testing.assert_array_equal(drawn, played)


def test_fig02a_shades_the_extracted_windows_and_marks_discoveries(record):
    fig = plots.fig02a_extraction(record)
    assert "Fig. 2a" in suptitle(fig) and len(fig.axes) == 3
    ax = fig.axes[0]
    lo, hi = (round(x / record.dt) for x in ax.get_xlim())
    (a1,) = by_gid(ax.lines, "a1")
    np.testing.assert_array_equal(a1.get_ydata(), record.actions[lo:hi, 0])
    windows = [w for w in record.extracted if w["end"] >= lo and w["start"] < hi]
    assert windows and len(by_gid(ax.patches, "window:")) == len(windows)
    found = [d for d in record.discoveries if lo <= d < hi]
    marks = by_gid(ax.lines, "discovery")
    assert len(marks) == len(found)
    # each window I_i = F[t - l_u : t] ends where its discovery is marked: at the end of step t
    w = windows[0]
    span = by_gid(ax.patches, f"window:{w['id']}")[0].get_extents()  # display coords
    x0, x1 = ax.transData.inverted().transform([[span.x0, 0], [span.x1, 0]])[:, 0]
    assert x0 == pytest.approx(w["start"] * record.dt, abs=1e-6)
    assert x1 == pytest.approx((w["end"] + 1) * record.dt, abs=1e-6)
    assert w["end"] - w["start"] + 1 <= record.config.explorer.l_u
    assert any(m.get_xdata()[0] == pytest.approx(x1) for m in marks)


def test_fig02b_colours_each_piece_by_its_source(record):
    fig = plots.fig02b_generation(record, n_pieces=8)
    assert "Fig. 2b" in suptitle(fig) and "eqs 15–17" in suptitle(fig) and len(fig.axes) == 3
    pieces = by_gid(fig.axes[1].lines, "piece:")
    assert len(pieces) == 8
    sources = [int(p.get_gid().split(":")[1]) for p in pieces]
    assert any(s >= 0 for s in sources)  # by default the stretch shows a replayed I_k
    for p, s in zip(pieces, sources):
        is_grey = matplotlib.colors.same_color(p.get_color(), RANDOM_PIECE_COLOUR)
        assert is_grey == (s < 0)
    starts = np.flatnonzero(record.piece_start)
    first = round(pieces[0].get_xdata()[0] / record.dt)
    i0 = int(np.flatnonzero(starts == first)[0])
    drawn = np.concatenate([p.get_ydata() for p in pieces])
    np.testing.assert_array_equal(drawn, record.actions[starts[i0]:starts[i0 + 8], 0])
    assert sources == record.source[starts[i0:i0 + 8]].tolist()
    labels = [t.get_text() for t in fig.axes[0].texts]
    assert any("I_{" in t for t in labels) and any("f_{rnd}" in t for t in labels)


def test_fig03_flowchart_shows_the_reading_of_the_discard_rule():
    fig = plots.fig03_flowchart()
    assert "Fig. 3" in suptitle(fig) and len(fig.axes) == 1
    gids = {p.get_gid() for p in fig.axes[0].patches}
    assert {"start", "generate", "play", "undiscovered", "extract", "update", "judge",
            "reset?", "reset", "end"} <= gids
    text = " ".join(t.get_text() for t in fig.axes[0].texts)
    default = A_READING["discard"]
    assert "eqs 15–17" in text and "eq 14" in text and f"'{default}'" in text and "w = 0" in text
    never = " ".join(t.get_text() for t in plots.fig03_flowchart("never").axes[0].texts)
    assert "never discarded" in never
    with pytest.raises(ValueError, match="discard must be one of"):
        plots.fig03_flowchart("sometimes")


# --------------------------------------------------------------------------- Figs 4-5

@pytest.mark.parametrize("fig_name, render_name, args", [
    ("fig04a_environment", "environment_figure", ("params",)),
    ("fig04b_regions", "regions_figure", ("params",)),
    ("fig05_frame", "frame_figure", ("record", 7)),
])
def test_figs_4_and_5_call_through_to_render(monkeypatch, fig_name, render_name, args):
    from sandbox import render

    sentinel = Figure()
    seen = []
    monkeypatch.setattr(render, render_name, lambda *a: seen.append(a) or sentinel)
    assert getattr(plots, fig_name)(*args) is sentinel
    assert seen == [args]


def test_figs_4_and_5_with_the_real_render(record):
    from sandbox import render

    for name in ("environment_figure", "regions_figure", "frame_figure"):
        assert callable(getattr(render, name)), f"sandbox.render has no {name}"
    from sandbox.world import WorldParams
    for fig in (plots.fig04a_environment(), plots.fig04b_regions(WorldParams()),
                plots.fig05_frame(record, 100)):
        assert isinstance(fig, Figure)


# --------------------------------------------------------------------------- Fig 6

def test_fig06_draws_the_vectors_and_angle_of_eq_21(groups):
    s = groups["A"][0]
    xy = s.sample_trajectory
    fig = plots.fig06_motion_vectors(xy, t_prime=50, sample_every=10, index=6)
    assert "Fig. 6" in suptitle(fig) and len(fig.axes) == 2
    zoom = fig.axes[1]
    (points,) = by_gid(zoom.lines, "points")
    p = xy[4::5].astype(float)
    np.testing.assert_allclose(np.column_stack(points.get_data()), p[4:7])
    theta, _ = motion.motion_vectors(xy, 50, 10)
    (label,) = by_gid(zoom.texts, "theta_label")
    assert label.get_text() == f"θ = {math.degrees(theta[4]):+.0f}°"  # the angle at p index 6
    (q_prev,), (q_now,) = by_gid(zoom.patches, "q_prev"), by_gid(zoom.patches, "q_now")
    np.testing.assert_allclose(q_prev._posA_posB, p[4:6])  # q(t - t') = p(t - t') - p(t - 2t')
    np.testing.assert_allclose(q_now._posA_posB, p[5:7])  # q(t) = p(t) - p(t - t')
    (traj,) = by_gid(fig.axes[0].lines, "trajectory")
    np.testing.assert_allclose(np.column_stack(traj.get_data()), xy)
    # a summary works as well, and a trajectory too short for two vectors does not crash
    assert "Fig. 6" in suptitle(plots.fig06_motion_vectors(s))
    short = plots.fig06_motion_vectors(xy[:12], 50, 10)
    assert "too short" in " ".join(t.get_text() for t in short.axes[1].texts)
    with pytest.raises(ValueError, match="t_prime"):
        plots.fig06_motion_vectors(xy, t_prime=45)


# --------------------------------------------------------------------------- Fig 7, Table 2

def test_fig07_lines_are_the_mean_cover_rate(groups):
    fig = plots.fig07_cover_rate(groups)
    assert "Fig. 7" in suptitle(fig) and len(fig.axes) == 1
    ax = fig.axes[0]
    lines = by_gid(ax.lines, "mean:")
    assert [ln.get_gid() for ln in lines] == ["mean:A", "mean:A'", "mean:Random"]
    for line, (name, runs) in zip(lines, groups.items()):
        times = plots.band_times(runs)
        mean, std = an.cover_rate_band(runs, times)
        np.testing.assert_array_equal(line.get_xdata(), times / 1000)
        np.testing.assert_array_equal(line.get_ydata(), mean)
        assert matplotlib.colors.same_color(line.get_color(), ALGORITHM_COLOURS[name])
        assert times[-1] == 120.0 and line.get_ydata()[-1] == an.final_mean(runs)
    assert len(by_gid(ax.collections, "band:")) == 3  # +-1 std, two trials each
    assert "10³ s" in ax.get_xlabel()
    assert "2 trials × 2 episodes × 60 s" in footnote(fig)


def test_band_times_give_the_exact_mean_step_function(groups):
    runs = groups["A'"]
    t = plots.band_times(runs)
    for s in runs:  # every point of every trial's step function is a grid point
        assert np.isin(s.cover_rate_curve()[0], t).all()


def test_table2_lists_final_std_and_the_papers_values(groups):
    text, md = plots.table2(groups)
    rows = list(csv.DictReader(io.StringIO(text)))
    assert [r["algorithm"] for r in rows] == ["A", "A'", "Random"]
    for r in rows:
        runs = groups[r["algorithm"]]
        assert float(r["final_std"]) == pytest.approx(an.final_std(runs), abs=1e-6)
        assert float(r["final_mean"]) == pytest.approx(an.final_mean(runs), abs=1e-6)
        assert r["trials"] == "2" and r["t_max_s"] == "120"
    assert [float(r["paper_std"]) for r in rows] == [0.0261, 0.1443, 0.0102]
    assert "| A' | 2 |" in md and "0.1443" in md and "ddof = 1" in md
    one_text, one_md = plots.table2({"A r_r=0.5": groups["A"][:1]})
    row = next(csv.DictReader(io.StringIO(one_text)))
    assert row["final_std"] == "" and row["paper_std"] == "" and "n/a" in one_md


# --------------------------------------------------------------------------- heat maps

def test_fig08_images_are_the_share_of_vectors_per_bin(groups):
    fig = plots.fig08_heatmaps(groups, t_prime=50)
    assert "Fig. 8" in suptitle(fig)
    axes = heat_axes(fig)
    assert len(axes) == 3 and len(fig.axes) == 3  # each panel its own scale: no colour bar
    for ax, (name, runs) in zip(axes, groups.items()):
        counts = sum(s.heatmaps[50] for s in runs)
        im = ax.images[0]
        np.testing.assert_allclose(im.get_array(), counts / counts.sum())
        assert np.asarray(im.get_array()).sum() == pytest.approx(1.0)
        np.testing.assert_allclose(im.get_extent(), (-np.pi, np.pi, 0.0, 2.0))  # v_max t' dt
        assert name in ax.get_title()
        share = counts / counts.sum()  # the panel's own scale saturates at its 99.5th percentile
        top = np.quantile(share, plots.PER_PANEL_QUANTILE)
        assert im.norm.vmax == pytest.approx(top if top > 0 else share.max())
    assert "colour scale per panel" in footnote(fig)
    np.testing.assert_allclose(axes[0].get_xticks(), [-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi])
    assert "|q| (m)" in axes[0].get_ylabel() and "θ (rad)" in axes[0].get_xlabel()


def test_fig09_one_panel_per_trial(groups):
    fig = plots.fig09_heatmaps_per_trial(groups)
    assert "Fig. 9" in suptitle(fig)
    axes = heat_axes(fig)
    trials = [s for runs in groups.values() for s in runs]
    assert len(axes) == len(trials) == 6
    for ax, s in zip(axes, trials):
        h = s.heatmaps[50]
        np.testing.assert_allclose(ax.images[0].get_array(), h / h.sum())
        assert f"seed {s.seed}" in ax.get_title()


def test_fig10_quarters_of_the_run(groups):
    runs = groups["A"]
    fig = plots.fig10_quarters(runs)
    assert "Fig. 10" in suptitle(fig)
    axes = heat_axes(fig)
    assert len(axes) == 4
    q = sum(s.quarter_heatmaps for s in runs)
    for k, ax in enumerate(axes):
        np.testing.assert_allclose(ax.images[0].get_array(), q[k] / q[k].sum())
    assert "[0, 0.03] 10³ s" in axes[0].get_title()  # t_max = 120 s: quarters of 30 s


def test_fig13_one_panel_per_t_prime_with_its_own_magnitude_axis(groups):
    runs = groups["A"]
    fig = plots.fig13_heatmaps_tprime(runs)
    assert "Fig. 13" in suptitle(fig)
    axes = heat_axes(fig)
    assert len(axes) == 4
    for ax, t_prime in zip(axes, motion.T_PRIMES):
        h = sum(s.heatmaps[t_prime] for s in runs)
        np.testing.assert_allclose(ax.images[0].get_array(), h / h.sum())
        assert ax.images[0].get_extent()[3] == pytest.approx(2.0 * t_prime * 0.02)
        assert f"t' = {t_prime} steps" in ax.get_title()


@pytest.fixture(scope="module")
def rr_groups(groups):
    half = [an.summarize(run_trial(Config(preset("A", r_r=0.5), name="A r_r=0.5"), s, **SIZE))
            for s in (0, 1)]
    return {1.0: groups["Random"], 0.3: groups["A"], 0.5: half}


def test_fig11_one_line_per_r_r_on_a_sequential_palette(rr_groups):
    fig = plots.fig11_cover_rate_rr(rr_groups)
    assert "Fig. 11" in suptitle(fig)
    lines = by_gid(fig.axes[0].lines, "mean:")
    assert [ln.get_gid() for ln in lines] == ["mean:0.3", "mean:0.5", "mean:1.0"]  # sorted
    for line, r_r in zip(lines, (0.3, 0.5, 1.0)):
        runs = rr_groups[r_r]
        np.testing.assert_array_equal(line.get_ydata(), an.cover_rate_band(runs, plots.band_times(runs))[0])
        assert matplotlib.colors.same_color(line.get_color(), plots.rr_colour(r_r))
    assert lines[2].get_linestyle() == "--" and "Random" in lines[2].get_label()


def test_fig12_one_heat_map_per_r_r(rr_groups):
    fig = plots.fig12_heatmaps_rr(rr_groups)
    assert "Fig. 12" in suptitle(fig)
    axes = heat_axes(fig)
    assert [ax.get_title() for ax in axes] == ["$r_r$ = 0.3", "$r_r$ = 0.5", "$r_r$ = 1 (Random)"]
    h = sum(s.heatmaps[50] for s in rr_groups[0.5])
    np.testing.assert_allclose(axes[1].images[0].get_array(), h / h.sum())


def test_fig_discard_readings_draws_cover_rate_and_n_ui(groups):
    study = {"A": groups["A"], "A'": groups["A'"], "Random": groups["Random"]}
    fig = plots.fig_discard_readings(study)
    assert len(fig.axes) == 2 and "discard" in suptitle(fig) and "eq 18" in suptitle(fig)
    ax_r, ax_u = fig.axes
    assert len(by_gid(ax_r.lines, "mean:")) == len(by_gid(ax_u.lines, "mean:")) == 3
    for line, runs in zip(by_gid(ax_u.lines, "mean:"), study.values()):
        t = line.get_xdata() * 1000
        np.testing.assert_allclose(line.get_ydata(), an.ui_size_band(runs, t)[0])
    (a_prime,) = by_gid(ax_r.lines, "mean:A'")
    assert matplotlib.colors.same_color(a_prime.get_color(), DISCARD_COLOURS["never"])
    assert "never" in a_prime.get_label()
    (rnd_u,) = by_gid(ax_u.lines, "mean:Random")
    assert np.all(rnd_u.get_ydata() == 0)  # Random keeps no fragments


# --------------------------------------------------------------------------- tiny runs

def test_every_figure_survives_one_tiny_trial(tiny):
    runs = tiny["A"]
    assert runs[0].heatmaps[50].sum() == 0  # 2 s: not even two motion vectors
    figs = [plots.fig07_cover_rate(tiny), plots.fig08_heatmaps(tiny), plots.fig09_heatmaps_per_trial(tiny),
            plots.fig10_quarters(runs), plots.fig11_cover_rate_rr({0.3: runs}), plots.fig12_heatmaps_rr({0.3: runs}),
            plots.fig13_heatmaps_tprime(runs), plots.fig_discard_readings(tiny), plots.fig06_motion_vectors(runs[0])]
    for fig in figs:
        assert isinstance(fig, Figure)
        fig.canvas.draw()  # lays out and renders without a display
    assert "1 trial × 1 episode × 2 s" in footnote(figs[0])
    assert by_gid(figs[0].axes[0].collections, "band:") == []  # no std with one trial
    assert "no motion vectors" in " ".join(t.get_text() for t in heat_axes(figs[1])[0].texts)
    assert plots.table2(tiny)[0].count("\n") == 2
    with pytest.raises(ValueError, match="at least one"):
        plots.fig07_cover_rate({})


def test_figures_accept_trial_results_and_flat_lists(groups):
    result = run_trial("A", 0, resets=1, steps_per_reset=1000)
    fig = plots.fig07_cover_rate([result, result])
    assert [ln.get_gid() for ln in by_gid(fig.axes[0].lines, "mean:")] == ["mean:A"]
    flat = [s for runs in groups.values() for s in runs]
    assert len(heat_axes(plots.fig08_heatmaps(flat))) == 3


def test_wrap_parts_keeps_lines_within_the_limit_and_marks_the_breaks():
    from sandbox.plots.common import wrap_parts
    assert wrap_parts("a; bb; ccc; dddd".split("; "), "; ", 7) == ["a; bb;", "ccc;", "dddd"]
    assert wrap_parts("first-reading-of-eq14".split("-"), "-", 8) == ["first-", "reading-", "of-eq14"]
    assert wrap_parts(["much-too-long-part"], "-", 4) == ["much-too-long-part"]  # never split inside
    assert wrap_parts(["a", "b"], "; ", 100) == ["a; b"]
