"""The slider panel answers from a stored grid: a planted grid with known values must be drawn
cell by cell, the sliders snap to it, a pinned cell stays, a live run is drawn on the same
axes, and with no grid the live panel takes over and says so."""

from pathlib import Path

import numpy as np
import PIL.Image
import pytest

from sandbox.slider_grid import Cell, GridScale, SliderGrid, compare_cells
from sandbox.widgets import ExperimentPanel
from sandbox.widgets.grid import NO_GRID, GridPanel, slider_panel
from sandbox.widgets.live_files import _CAPTION_PX

SPEC = GridScale("planted", r_r=(0.1, 0.3, 0.5), l_u=(25, 50), seeds=(7, 8), resets=1,
                steps_per_reset=1600, n_times=11, reference=(0.3, 50))
T_PRIMES = (20, 50)


def _cell(label: str, level: float, ui: float, hot: tuple[int, int]) -> Cell:
    mean = np.linspace(0.0, level, SPEC.n_times)
    cover = np.stack([mean, mean - 0.01, mean + 0.01, mean - 0.03, mean + 0.03])
    heat = np.zeros((len(T_PRIMES), 40, 72), np.int32)
    heat[0][hot] = 5
    heat[1][hot[0] + 1, hot[1]] = 9
    return Cell(label, cover, np.stack([np.full(SPEC.n_times, ui), np.zeros(SPEC.n_times),
                                        np.full(SPEC.n_times, 2 * ui)]),
                np.array([level, level - 0.01, level + 0.01]), heat, n=2)


@pytest.fixture
def grid():
    rows = tuple(tuple(_cell(f"A {r} {l}", 0.1 * (i + 1) + 0.01 * j, i + j + 1, (3 * i, 10 * j + 5))
                       for j, l in enumerate(SPEC.l_u)) for i, r in enumerate(SPEC.r_r))
    times = np.linspace(0.0, SPEC.resets * SPEC.steps_per_reset * 0.02, SPEC.n_times)
    criterion = {"diff": 0.16, "lo": 0.15, "hi": 0.17, "excludes_zero": True}
    return SliderGrid(SPEC, times, T_PRIMES, (1.0, 2.0), rows, _cell("Random", 0.05, 0, (0, 0)),
                      criterion, {"a_reading": "base_rate (k = 3)"})


def test_each_move_draws_the_chosen_cells_numbers(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.1, l_u=25, t_prime=20, live_out=tmp_path)
    a = panel.artists
    for (r_r, l_u), (i, j) in {(0.3, 50): (1, 1), (0.5, 25): (2, 0), (0.1, 50): (0, 1)}.items():
        panel.select(r_r, l_u)
        planted = grid.a[i][j]
        np.testing.assert_allclose(a["cell_mean"].get_ydata(), planted.cover[0])
        np.testing.assert_allclose(a["ui_cell_mean"].get_ydata(), planted.ui[0])
        assert a["final_cell_mean"].get_xdata()[0] == pytest.approx(planted.final[0])
        assert list(a["final_cell_ci"].get_xdata()) == pytest.approx([planted.final[1], planted.final[2]])
        heat = a["heat"].get_array()
        assert np.unravel_index(np.argmax(heat), heat.shape) == (3 * i, 10 * j + 5)
        assert f"r_r = {r_r:g}, l_u = {l_u}" in a["title_r"].get_text()
        assert f"{planted.final[0]:.3f}" in panel.status.value
    # Random and the paper's setting stay where they are
    np.testing.assert_allclose(a["Random_mean"].get_ydata(), grid.random.cover[0])
    np.testing.assert_allclose(a["paper_mean"].get_ydata(), grid.a[1][1].cover[0])


def test_bands_are_the_cells_intervals(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.5, l_u=50, live_out=tmp_path)
    planted = grid.a[2][1]
    ci = panel.artists["cell_ci"].get_paths()[0].vertices
    trials = panel.artists["cell_trials"].get_paths()[0].vertices
    assert ci[:, 1].max() == pytest.approx(planted.cover[2].max())
    assert trials[:, 1].min() == pytest.approx(planted.cover[3].min())


def test_sliders_move_on_the_grid_values_and_snap(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.27, l_u=60, live_out=tmp_path)
    assert panel.index == (1, 1)
    assert [v for _, v in panel.controls["r_r"].options] == list(SPEC.r_r)
    assert [v for _, v in panel.controls["l_u"].options] == list(SPEC.l_u)
    assert panel.select(0.44, 30) == (2, 0)
    with pytest.raises(Exception):
        panel.controls["r_r"].value = 0.2  # not a grid value: a SelectionSlider refuses it


def test_t_prime_chooses_among_the_stored_heat_maps(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.1, l_u=25, t_prime=20, live_out=tmp_path)
    panel.controls["t_prime"].value = 50
    heat = panel.artists["heat"].get_array()
    assert np.unravel_index(np.argmax(heat), heat.shape) == (1, 5)
    assert panel.artists["heat"].get_extent()[3] == 2.0  # that t''s |q| range


def test_a_pinned_cell_stays_while_the_sliders_move(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.1, l_u=25, live_out=tmp_path)
    assert not panel.artists["pinned_mean"].get_visible()
    panel.controls["pin"].value = True
    panel.select(0.5, 50)
    assert panel.artists["pinned_mean"].get_visible()
    np.testing.assert_allclose(panel.artists["pinned_mean"].get_ydata(), grid.a[0][0].cover[0])
    np.testing.assert_allclose(panel.artists["cell_mean"].get_ydata(), grid.a[2][1].cover[0])
    assert "pinned r<sub>r</sub> = 0.1" in panel.status.value
    panel.controls["pin"].value = False
    assert not panel.artists["pinned_mean"].get_visible()


def test_a_move_changes_the_picture_and_the_axes_stay(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.1, l_u=25, live_out=tmp_path)
    before, limits = bytes(panel.image.value), panel.artists["cell_mean"].axes.get_ylim()
    panel.select(0.5, 50)
    assert bytes(panel.image.value) != before and bytes(panel.image.value)[:4] == b"\x89PNG"
    assert panel.artists["cell_mean"].axes.get_ylim() == limits  # one scale for the whole grid
    panel.select(0.1, 25)
    assert bytes(panel.image.value) == before  # the same cell, the same picture


def test_run_live_draws_a_fresh_trial_and_exports_its_gif_under_runs(grid, tmp_path):
    panel = GridPanel(grid, r_r=0.3, l_u=50, live_out=tmp_path / "runs", live_tail_s=2.0)
    assert panel.controls["export_gif"].disabled
    live = panel.run_live()
    assert live.seed == 9 and live.resets == 1 and live.steps_per_reset == 1600  # not a grid seed
    assert live.config.explorer.r_r == 0.3 and live.config.explorer.l_u == 50
    t, rs = live.cover_rate_curve()
    np.testing.assert_allclose(panel.artists["live"].get_ydata(), rs)
    assert panel.artists["live"].get_visible()
    assert "single-trial range" in panel.progress.value
    assert len(panel.live_record.actions) == 1600 and panel._tail() == (1500, 10)  # the last 2 s
    path = panel.export_gif()
    assert path.parent == tmp_path / "runs" and path.read_bytes()[:6] == b"GIF89a"
    with pytest.raises(ValueError, match="not into"):
        panel.export_gif(Path(__file__).resolve().parent.parent / "figures" / "x.gif")
    assert panel.run_live().seed == 10  # each press: a new seed


def test_without_a_grid_the_live_panel_answers_and_says_so(tmp_path):
    panel = slider_panel(tmp_path, episodes=1, steps_per_reset=1000)
    assert isinstance(panel, ExperimentPanel)
    assert panel.widget.children[0].value == f"<b>{NO_GRID.format(folder=tmp_path)}</b>"


def test_the_final_panels_title_is_decided_by_the_interval_of_the_difference():
    """Issue 25: the title used to say "no difference" whenever the two intervals overlapped.
    Now it quotes the 95 % interval of the DIFFERENCE (from the two stored intervals, each
    half-width z standard errors, when the grid keeps no per-seed values), checked on every
    committed cell against the formula, and at least one committed cell overlaps Random's
    interval yet differs."""
    from sandbox.notebook import find_repo_root
    from sandbox.widgets.grid import difference_title
    panel = slider_panel(find_repo_root() / "figures" / "data")
    grid, overlapping_but_higher = panel.grid, 0
    for i, r_r in enumerate(grid.spec.r_r):
        for j, l_u in enumerate(grid.spec.l_u):
            panel.select(r_r, l_u)
            (m, lo, hi), (rm, rlo, rhi) = grid.a[i][j].final, grid.random.final
            d = m - rm
            half = np.hypot(hi - lo, rhi - rlo) / 2  # z x sqrt(se^2 + se^2), se = width / 2z
            low, high = d - half, d + half
            expected = ("this cell higher" if low > 0 else "this cell lower" if high < 0
                        else "no difference at this size")
            title = panel.artists["title_f"].get_text()
            assert title.endswith(f": {expected}"), title
            said = compare_cells(grid.a[i][j], grid.random, ("this cell", "Random"))
            assert (said.low, said.high) == pytest.approx((low, high))
            assert title == difference_title(said)
            overlapping_but_higher += lo <= rhi and low > 0
    assert overlapping_but_higher >= 1  # where the overlap rule said "no difference"


def test_the_committed_grid_opens_in_the_panel():
    from sandbox.notebook import find_repo_root
    panel = slider_panel(find_repo_root() / "figures" / "data")
    assert isinstance(panel, GridPanel)
    assert panel.grid.spec == GridScale() and len(panel.grid.a) == 9 and panel.grid.random.n == 10
    assert "seeds 4000-4009" in panel.provenance.value



def test_export_goes_under_the_repositorys_runs_whatever_the_working_folder(grid, tmp_path, monkeypatch):
    """The default folder is <repository>/runs/grid-panel (git-ignored), found from the
    package, not from the kernel's working folder (a notebook runs in notebooks/)."""
    from sandbox.widgets.grid import runs_folder
    root = Path(__file__).resolve().parent.parent
    monkeypatch.chdir(tmp_path)
    panel = GridPanel(grid)
    assert panel.live_out == root / "runs" / "grid-panel" == runs_folder()
    assert panel.live_out.is_absolute()
    assert "/runs/" in (root / ".gitignore").read_text().splitlines()


def test_export_message_shows_the_absolute_path_and_the_live_frames_are_readable(grid, tmp_path,
                                                                                 monkeypatch):
    from sandbox import render
    from sandbox.widgets.grid import LIVE_DPI
    seen = {}
    animate = render.animate

    def spy(record, **kwargs):
        seen.update(kwargs)
        return animate(record, **kwargs)

    monkeypatch.setattr(render, "animate", spy)
    monkeypatch.chdir(tmp_path)
    panel = GridPanel(grid, live_out="runs", live_tail_s=1.0)  # a relative folder, made absolute
    panel.run_live()
    path = panel.export_gif()
    assert path.is_absolute() and path.parent == tmp_path / "runs"
    assert f"<code>{path}</code>" in panel.progress.value  # outside the repository: as it is
    # an 8 pt counter is at least 8 / 72 x LIVE_DPI = 8.9 px high (at the old 55 dpi: 6.1 px)
    assert seen["dpi"] == LIVE_DPI >= 80
    with PIL.Image.open(path) as im:  # the frame, with the caption strip above it
        width, height = (round(side * LIVE_DPI) for side in render.FRAME_SIZE_IN)
        assert im.size == (width, height + _CAPTION_PX)


def test_no_move_redraws_the_whole_figure(grid, tmp_path, monkeypatch):
    """r_r, l_u and t' moves blit over one kept background: the figure is drawn whole once,
    and yet the n(U_I) axis follows l_u and the |q| axis follows t'."""
    panel = GridPanel(grid, r_r=0.1, l_u=25, t_prime=20, live_out=tmp_path)
    canvas, draws = panel.figure.canvas, []
    full_draw = canvas.draw
    monkeypatch.setattr(canvas, "draw", lambda *a, **k: (draws.append(1), full_draw(*a, **k)))
    ax_u = panel.artists["ui_cell_mean"].axes
    before = ax_u.get_ylim()
    panel.select(0.5, 50)
    panel.controls["t_prime"].value = 50
    panel.controls["r_r"].value = 0.3
    assert draws == []
    assert ax_u.get_ylim() != before and ax_u.yaxis.get_animated()
    assert panel.artists["heat"].axes.get_ylim() == (0.0, 2.0)


def test_the_reference_says_it_is_our_run_not_the_papers_data(grid, tmp_path):
    panel = GridPanel(grid, live_out=tmp_path)
    legend = panel.legend.value  # HTML under the picture (issue 25: a cheaper first draw)
    assert "not the paper&#x27;s data" in legend and "paper&#x27;s setting" not in legend
    assert panel.figure.legends == [] and panel.legend in panel.widget.children
