"""Issue 25: the grid panel decides "higher / lower / no difference" from the interval of the
DIFFERENCE between two cells, never from whether their intervals overlap; a live run is drawn
only over its own cell; Export GIF is named and captioned after the run it shows."""

from pathlib import Path

import numpy as np
import PIL.Image
import PIL.ImageSequence
import pytest

from sandbox import voice
from sandbox.slider_grid import Cell, GridScale, SliderGrid, compare_cells
from sandbox.widgets.grid import GridPanel, difference_title, live_gif_name
from sandbox.widgets.live_files import _CAPTION_PX

SPEC = GridScale("planted", r_r=(0.1, 0.3), l_u=(25, 50), seeds=(7, 8), resets=1,
                 steps_per_reset=1600, n_times=11, reference=(0.3, 50))


def _cell(label, final, seeds=None):
    mean = np.linspace(0.0, final[0], SPEC.n_times)
    cover = np.stack([mean, mean - 0.01, mean + 0.01, mean - 0.03, mean + 0.03])
    ui = np.stack([np.ones(SPEC.n_times), np.zeros(SPEC.n_times), np.full(SPEC.n_times, 2.0)])
    heat = np.ones((2, 40, 72), np.int32)
    return Cell(label, cover, ui, np.array(final, dtype=float), heat, n=2,
                final_seeds=None if seeds is None else np.array(seeds, dtype=float))


def _grid(cell_final, random_final=(0.07, 0.05, 0.09)):
    rows = tuple(tuple(_cell(f"A {r} {l}", cell_final) for l in SPEC.l_u) for r in SPEC.r_r)
    times = np.linspace(0.0, SPEC.resets * SPEC.steps_per_reset * 0.02, SPEC.n_times)
    criterion = {"diff": 0.03, "lo": 0.001, "hi": 0.06, "excludes_zero": True}
    return SliderGrid(SPEC, times, (20, 50), (1.0, 2.0), rows, _cell("Random", random_final),
                      criterion, {"a_reading": "planted"})


Z = 1.959963984540054  # the 97.5 % normal quantile


def test_overlapping_intervals_whose_difference_excludes_zero_are_a_difference(tmp_path):
    """By hand: 0.10 [0.08, 0.12] against 0.07 [0.05, 0.09] overlap (0.08 < 0.09). Each
    half-width 0.02 is z standard errors, so the difference +0.030 has the interval
    0.030 -/+ z * sqrt(2) * 0.02 / z = 0.030 -/+ 0.0283 = [+0.0017, +0.0583]: higher. The
    overlap rule called this "no difference"."""
    said = compare_cells(_cell("x", (0.10, 0.08, 0.12)), _cell("y", (0.07, 0.05, 0.09)), ("x", "y"))
    assert (said.effect, said.low, said.high) == pytest.approx((0.030, 0.030 - 0.02 * 2 ** 0.5, 0.030 + 0.02 * 2 ** 0.5))
    panel = GridPanel(_grid((0.10, 0.08, 0.12)), live_out=tmp_path)
    assert panel.artists["title_f"].get_text() == ("this cell − Random = +0.030 [+0.002, +0.058]\n"
                                                   "(95 % interval of the difference): this cell higher")
    old = voice.say(means=((0.10, 0.08, 0.12), (0.07, 0.05, 0.09)), names=("this cell", "Random"))
    assert old.verdict == voice.NO_DIFFERENCE  # what the title used to say


def test_a_difference_whose_interval_spans_zero_is_no_difference(tmp_path):
    # 0.08 [0.06, 0.10] - 0.07 [0.05, 0.09] = +0.010, interval +0.010 -/+ 0.028
    panel = GridPanel(_grid((0.08, 0.06, 0.10)), live_out=tmp_path)
    assert panel.artists["title_f"].get_text() == ("this cell − Random = +0.010 [−0.018, +0.038]\n"
                                                   "(95 % interval of the difference): "
                                                   "no difference at this size")


def test_without_per_seed_values_each_half_width_is_a_standard_error():
    # (0.5 [0.2, 0.6]) - (0.1 [0.05, 0.4]): se = sqrt((0.4 / 2z)^2 + (0.35 / 2z)^2)
    said = compare_cells(_cell("x", (0.5, 0.2, 0.6)), _cell("y", (0.1, 0.05, 0.4)), ("x", "y"))
    half = Z * np.hypot(0.4 / (2 * Z), 0.35 / (2 * Z))
    assert (said.low, said.high) == pytest.approx((0.4 - half, 0.4 + half))
    assert said == voice.say_between(((0.5, 0.2, 0.6), (0.1, 0.05, 0.4)), names=("x", "y"), what="final r_s",
                                     n="2 seeds each; interval from the two cells' intervals")


def test_per_seed_values_when_stored_are_bootstrapped_and_survive_a_save(tmp_path):
    x = _cell("x", (0.2, 0.1, 0.3), seeds=[0.19, 0.21])
    y = _cell("y", (0.1, 0.0, 0.2), seeds=[0.09, 0.11])
    said = compare_cells(x, y, ("x", "y"))
    assert said == voice.say(x=[0.19, 0.21], y=[0.09, 0.11], names=("x", "y"), what="final r_s")
    grid = _grid((0.1, 0.08, 0.12))
    rows = tuple(tuple(Cell(c.label, c.cover, c.ui, c.final, c.heat, c.n, np.array([0.1, 0.12]))
                       for c in row) for row in grid.a)
    random = Cell("Random", grid.random.cover, grid.random.ui, grid.random.final, grid.random.heat, 2,
                  np.array([0.05, 0.06]))
    stored = SliderGrid(grid.spec, grid.times_s, grid.t_primes, grid.mag_max, rows, random,
                        grid.criterion, grid.meta)
    stored.save(tmp_path)
    back = SliderGrid.load(tmp_path)
    np.testing.assert_array_equal(back.a[1][0].final_seeds, [0.1, 0.12])
    np.testing.assert_array_equal(back.random.final_seeds, [0.05, 0.06])


def test_the_committed_grid_has_no_per_seed_values_and_falls_back_to_the_intervals():
    """Said in the report: figures/data/slider_grid.npz predates final_seeds."""
    from sandbox.notebook import find_repo_root
    grid = SliderGrid.load(find_repo_root() / "figures" / "data")
    assert grid.random.final_seeds is None
    said = compare_cells(grid.reference, grid.random, ("A", "Random"))
    # the registered per-seed bootstrap gives [+0.053, +0.103]; the intervals' [+0.054, +0.106]
    assert said.low == pytest.approx(grid.criterion["lo"], abs=0.002)
    assert said.high == pytest.approx(grid.criterion["hi"], abs=0.004)


def test_the_pinned_cell_is_compared_by_the_difference(tmp_path):
    panel = GridPanel(_grid((0.10, 0.08, 0.12)), r_r=0.1, l_u=25, live_out=tmp_path)
    panel.controls["pin"].value = True
    assert "the pinned cell" not in panel.status.value  # a cell against itself: nothing to say
    panel.select(0.3, 50)
    assert "this cell − the pinned cell = 0.000" in panel.status.value


def test_the_live_run_is_drawn_only_over_its_own_cell_and_the_gif_is_named_after_it(tmp_path):
    grid = _grid((0.10, 0.08, 0.12))
    panel = GridPanel(grid, r_r=0.3, l_u=50, live_out=tmp_path, live_tail_s=1.0)
    live = panel.run_live()
    assert panel.artists["live"].get_visible() and panel.live_cell == (0.3, 50)
    panel.select(0.1, 25)  # the sliders leave the run's cell
    assert not panel.artists["live"].get_visible() and not panel.artists["final_live"].get_visible()
    assert "is hidden: it belongs to that cell" in panel.status.value
    path = panel.export_gif()  # exported with the sliders elsewhere: still the run's name
    assert path.name == live_gif_name(0.3, 50, live.seed) == f"live_A_rr0.3_lu50_seed{live.seed}.gif"
    assert panel.live_caption() == f"live run of A: r_r = 0.3, l_u = 50, seed {live.seed}; last 1 s of episode 1 of 1"
    with PIL.Image.open(path) as im:
        frames = [np.asarray(f.convert("L")) for f in PIL.ImageSequence.Iterator(im)]
    assert len(frames) == 5  # 1 s, every 10 steps of 0.02 s
    strip = frames[0][:_CAPTION_PX]
    assert strip.min() < 100 and strip.max() > 200  # dark caption text on a light strip
    assert all(np.array_equal(f[:_CAPTION_PX], strip) for f in frames)  # the same caption on every frame
    panel.select(0.3, 50)
    assert panel.artists["live"].get_visible()


def test_run_live_says_each_step(tmp_path, monkeypatch):
    from sandbox.widgets import grid as grid_module
    said = []
    panel = GridPanel(_grid((0.10, 0.08, 0.12)), live_out=tmp_path, live_tail_s=1.0)
    real = grid_module.record_episode

    def spy(*args, **kwargs):
        said.append(panel.progress.value)
        return real(*args, **kwargs)

    monkeypatch.setattr(grid_module, "record_episode", spy)
    animate = panel._animate
    monkeypatch.setattr(panel, "_animate", lambda: (said.append(panel.progress.value), animate()))
    panel.run_live()
    assert "single-trial range" in said[0] and "step 2 of 3" in said[0]
    assert "step 3 of 3" in said[1] and "5 frames" in said[1]
    assert "animation of its last 1 s below" in panel.progress.value
