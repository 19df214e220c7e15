"""The learning time-lapse (docs/gifs.md): its counters against the recorded trial and the
store, the closing card's numbers against the store, determinism, and the text-size rule."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sandbox import gifs, render
from sandbox.experiment import DEFAULT_SETTING, record_episode, run_trial, setting
from sandbox.render.text import MIN_TEXT_PX, glyph_px, min_fontsize_pt, smallest_text_px

FIGURES = Path(__file__).resolve().parent.parent / "figures"
HAS_STORE = (FIGURES / "summary.json").exists() and (FIGURES / "data" / "trials").is_dir()
SMALL = gifs.LearningRequest(seed=1, learned_episodes=1, episodes=2, steps_per_reset=1000,
                             frames_per_episode=5, dpi=40, store=None)


def config(name="A"):
    return setting(DEFAULT_SETTING).config(name, name={"A": "A", "random": "Random"}[name])


@pytest.mark.parametrize("name", ["A", "random"])
def test_last_counters_equal_the_trials_episode(name):
    """The last frame's counters of episode 2 equal what run_trial records for that episode:
    its discoveries and (as the store measures it) each box's path."""
    steps = 1500
    trial = run_trial(config(name), 2, resets=2, steps_per_reset=steps)
    record = record_episode(config(name), 2, steps=steps, learned_resets=1, steps_per_reset=steps)
    found, travel = render.episode_counters(record, [steps - 1])
    in_episode = np.count_nonzero(trial.discoveries[:, 0] // steps == 1)
    assert found[0] == in_episode == len(record.discoveries)
    np.testing.assert_allclose(render.box_travel_until(record, [steps - 1])[0],
                               trial.box_travel[1], rtol=1e-12)
    assert travel[0] == pytest.approx(trial.box_travel[1].mean())


def test_counters_run_up_with_the_episode():
    record = record_episode(config("A"), 0, steps=2000, learned_resets=0, steps_per_reset=2000)
    steps = render.timelapse.frame_steps(2000, 300)
    assert steps[-1] == 1999 and steps[0] == 299 and len(steps) == 7
    found, travel = render.episode_counters(record, steps)
    assert list(found) == [int(np.sum(record.discoveries <= s)) for s in steps]
    assert np.all(np.diff(travel) >= 0) and np.all(np.diff(found) >= 0)


def test_stored_counters_are_the_store_and_the_issues_numbers():
    """Per-episode means of the stored paper-scale trials, computed again here from the raw
    discoveries and box travel; and the figures issue 25 quotes (5.4 / 4.6 / 2.7 / 1.9)."""
    if not HAS_STORE:
        pytest.skip("no stored paper-scale trials in figures/")
    from sandbox.reproduce import load_results
    groups = load_results(FIGURES).main
    a, random = groups["A"], groups["Random"]
    assert len(a) == len(random) == 10 and {s.resets for s in a + random} == {200}
    found, travel = gifs.stored_counters(a, range(21, 25))
    by_hand = [np.mean([np.count_nonzero(s.discoveries[:, 0] // s.steps_per_reset == e)
                        for e in range(20, 24)]) for s in a]
    np.testing.assert_allclose(found.per_trial, by_hand)
    np.testing.assert_allclose(travel.per_trial, [s.box_travel[20:24].mean() for s in a], rtol=1e-6)
    assert found.low < found.mean < found.high and travel.low < travel.mean < travel.high
    quoted = {(1, 21): (5.4, 2.7), (21, 41): (4.6, 1.9)}
    for (lo, hi), (a_rate, r_rate) in quoted.items():
        assert round(gifs.stored_counters(a, range(lo, hi))[0].mean, 1) == a_rate
        assert round(gifs.stored_counters(random, range(lo, hi))[0].mean, 1) == r_rate
    assert round(gifs.stored_counters(a, range(1, 201))[1].mean, 1) == 11.8  # m per box, issue 25


def test_closing_card_shows_the_stored_numbers():
    if not HAS_STORE:
        pytest.skip("no stored paper-scale trials in figures/")
    from sandbox.reproduce import load_results
    groups = load_results(FIGURES).main
    request = gifs.LearningRequest()
    stored = tuple(gifs.stored_counters(groups[k], request.shown) for k in ("A", "Random"))
    _, closing = gifs.learning_cards(request, "A", {"A": (1.0, 2.0), "Random": (3.0, 4.0)}, stored)
    cells = [cell for row in closing.table for cell in row]
    for stats in (s for pair in stored for s in pair):
        assert f"{stats.mean:.1f} [{stats.low:.1f}, {stats.high:.1f}]" in cells
    assert {"1.0", "2.0", "3.0", "4.0"} <= set(cells)
    assert "figures/data/trials" in closing.footer and "episodes 21-24" in closing.footer


def test_paper_scale_seed_0_episode_21_is_the_stored_one():
    """The GIF's first A episode (seed 0, after 20 episodes) is the stored trial's episode 21:
    the same discoveries and box travel (a 20-episode learning run, about 10 s)."""
    if not HAS_STORE:
        pytest.skip("no stored paper-scale trials in figures/")
    from sandbox.reproduce import load_results
    stored = load_results(FIGURES).main["A"][0]
    assert stored.seed == 0
    record = record_episode(config("A"), 0, steps=50_000, learned_resets=20)
    found, counts = render.episode_counters(record, [49_999])[0][0], gifs.episode_counts(stored)
    assert found == counts[0][20]
    np.testing.assert_allclose(render.box_travel_until(record, [49_999])[0], stored.box_travel[20],
                               rtol=1e-6)


def test_small_learning_gif_is_deterministic_and_framed(tmp_path):
    paths = [gifs.learning_gif(SMALL, tmp_path / f"run{k}" / "learn.gif") for k in range(2)]
    assert paths[0].read_bytes() == paths[1].read_bytes()
    with Image.open(paths[0]) as im:
        # title card, 5 frames per episode x 2 episodes, closing card
        assert im.n_frames == 1 + 2 * 5 + 1
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
    assert durations[0] == 5000 and durations[-1] == 10000
    assert durations[5] == 1000 and durations[1] == 100  # the episode's end held 1 s, 10 fps


def test_bad_learning_request_names_its_parameter():
    with pytest.raises(ValueError, match="episodes"):
        gifs.LearningRequest(episodes=0)
    with pytest.raises(ValueError, match="algorithm"):
        gifs.LearningRequest(algorithm="random")


# ----------------------------------------------------------------------------- text size

def test_digit_height_rule_matches_rendered_ink():
    """At the smallest allowed size a rendered digit is at least MIN_TEXT_PX rows of ink."""
    from matplotlib.figure import Figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    for dpi in (70, 80, 100):
        for family in ("sans-serif", "monospace"):
            fig = Figure(figsize=(3, 1), dpi=dpi, facecolor="white")
            FigureCanvasAgg(fig)
            fig.text(0.05, 0.3, "0123456789", fontsize=min_fontsize_pt(dpi), family=family)
            fig.canvas.draw()
            ink = np.flatnonzero((np.asarray(fig.canvas.buffer_rgba())[..., 0] < 128).any(axis=1))
            assert ink.max() - ink.min() + 1 >= MIN_TEXT_PX
    assert glyph_px(7.5, 70) < MIN_TEXT_PX  # the wheel values of the old GIFs: 5.3 px
    assert min_fontsize_pt(100) == 8.89 and glyph_px(8.89, 100) >= MIN_TEXT_PX


@pytest.mark.parametrize("dpi", [100, 120])
def test_every_gif_layout_meets_the_text_rule(dpi):
    """The layouts of the GIF writers, after ``make_readable``, at a committed dpi (>= 100):
    the time-lapse and its cards, and the one-episode frame (wheel values included)."""
    from sandbox.render.view import _frame_layout
    from sandbox.world import WorldParams
    record = record_episode(config("A"), 0, steps=200, learned_resets=0, steps_per_reset=200)
    panel = render.Panel("A", (record,), (1,))
    figures = [render.timelapse.timelapse_figure([panel, panel], dpi)[0],
               render.card_figure(render.Card("h", "body", (("a", "b"),), note="n", footer="foot"), dpi)]
    fig, view, bars = _frame_layout(WorldParams(), dpi)
    view.update(record.robot[0], record.boxes[0], source=-1, time_s=0.02)
    bars.update((0.5, -0.5))
    bars.note.set_text("new s(t)\nfound: 0")
    before, _ = smallest_text_px(fig)
    assert before < MIN_TEXT_PX or dpi > 100  # at dpi 100 the 7.5 pt wheel values fall short
    figures.append(render.make_readable(fig))
    for fig in figures:
        px, text = smallest_text_px(fig)
        assert px >= MIN_TEXT_PX, (px, text)


# Frame width of each committed GIF at dpi 100 (the text rule holds at dpi >= 100).
COMMITTED = {"gif_learning_A_vs_random.gif": 960, "gif_A_vs_random.gif": 1040,
             "gif_A_learned.gif": 660, "gif_random.gif": 660, "gif_A_base_actions.gif": 660}


@pytest.mark.parametrize("name", sorted(COMMITTED))
def test_committed_gifs_are_drawn_at_the_readable_dpi(name):
    """Each committed GIF of the gif command is at least as wide as its layout at dpi 100, and
    at most a few MB."""
    path = FIGURES / name
    with Image.open(path) as im:
        assert im.size[0] >= COMMITTED[name]
    assert path.stat().st_size < 3_000_000


def test_readme_quotes_the_closing_cards_numbers():
    """The README's GIF paragraph quotes the stored means that the closing card shows."""
    if not HAS_STORE:
        pytest.skip("no stored paper-scale trials in figures/")
    from sandbox.reproduce import load_results
    groups = load_results(FIGURES).main
    readme = " ".join((FIGURES.parent / "README.md").read_text().split())
    assert gifs.LEARNING_GIF in readme
    for stats in (s for k in ("A", "Random") for s in gifs.stored_counters(groups[k], range(21, 25))):
        assert gifs._fmt(stats) in readme, gifs._fmt(stats)
    single = [gifs.episode_counts(s)[0][20:24] for k in ("A", "Random") for s in groups[k]]
    assert f"from {min(map(min, single)):.0f} to {max(map(max, single)):.0f} here" in readme
    seed0 = [gifs.episode_counts(groups[k][0])[0][20:24] for k in ("A", "Random")]
    assert "A finds {:.0f} new sensor values s(t) ({:.0f}, {:.0f}, {:.0f} and {:.0f})".format(
        seed0[0].sum(), *seed0[0]) in readme


def test_title_card_is_one_more_frame_that_says_what_is_shown(tmp_path):
    plain = gifs.GifRequest("A", seconds=0.4, every=4, learned_episodes=1, steps_per_reset=500, dpi=30)
    titled = gifs.dataclasses.replace(plain, title_card=True)
    counts = []
    for request, name in ((plain, "plain.gif"), (titled, "titled.gif")):
        with Image.open(gifs.make_gif(request, tmp_path / name)) as im:
            counts.append(im.n_frames)
            durations = [im.info["duration"]]
    assert counts == [5, 6] and durations == [5000]
    assert "--title-card" in gifs._producer(titled).command
    record = gifs._record(plain)
    card = gifs.title_card(plain, record, 0, 20)
    assert card.heading == "A, 0.4 s of one episode"
    assert f"New s(t) found in these 0.4 s: {int(np.sum(record.discoveries < 20))}." in card.body
    assert gifs.LEARNING_GIF in card.body
