"""The notebook panel without a browser: a slider move reruns the trial and moves the drawn
artists to exactly what run_trial gives; the scale switch; the paper-vs-ours Markdown."""

import base64
import json
import math
import re
from types import SimpleNamespace

import ipywidgets
import numpy as np
import pytest

from sandbox import analysis, motion
from sandbox.params import A_READING, preset
from sandbox.experiment import DEFAULT_SETTING, run_trial, setting
from sandbox.notebook import (compare_cover_rate, compare_discard, compare_heatmaps,
                              compare_random_rate, compare_time_interval, find_repo_root,
                              fragment_table, notebook_scale, peak_table)
from sandbox.widgets import CONTROLS, UI_EMPTY, ClaimsMapPanel, ExperimentPanel, snapshot_bundle

# seed 3 finds new sensor values within 6000 steps, so r_r and l_u change what happens
SMALL = dict(seed=3, episodes=1, steps_per_reset=6000)
WIDGET = "application/vnd.jupyter.widget-view+json"


def drawn(panel):
    """(x, y) of the cover-rate line and the heat map's array, as drawn."""
    return (np.asarray(panel.line.get_xdata()), np.asarray(panel.line.get_ydata()),
            np.asarray(panel.heatmap.get_array()))


def expected(params, seed, episodes, steps, t_prime):
    result = run_trial(setting(DEFAULT_SETTING).config(params), seed, resets=episodes,
                       steps_per_reset=steps)
    t, r = result.cover_rate_curve()
    counts = motion.heatmap_counts(result.poses, t_prime, result.sample_every,
                                     motion.mag_max_for(result.config.world, t_prime))
    return t / 1000.0, r, counts / counts.sum()


def assert_shows(panel, params):
    x, y, image = drawn(panel)
    ex, ey, eimage = expected(params, panel.seed, panel.episodes, panel.steps_per_reset,
                              panel.t_prime)
    np.testing.assert_array_equal(x, ex)
    np.testing.assert_array_equal(y, ey)
    np.testing.assert_allclose(image, eimage)


def differs(a, b) -> bool:
    return any(p.shape != q.shape or not np.array_equal(p, q) for p, q in zip(a, b))


@pytest.fixture
def panel():
    return ExperimentPanel(**SMALL, baseline=False)


def test_first_draw_is_run_trial(panel):
    assert_shows(panel, preset("A"))
    assert bytes(panel.image.value).startswith(b"\x89PNG")


@pytest.mark.parametrize("name, value, params", [
    ("r_r", 0.0, preset("A", r_r=0.0)),
    ("l_u", 20, preset("A", l_u=20)),
    ("seed", 5, preset("A")),
    ("episodes", 2, preset("A")),
    ("algorithm", "A'", preset("A'")),
    ("algorithm", "random", preset("random")),
])
def test_a_slider_move_redraws_what_run_trial_gives(panel, name, value, params):
    before, png = drawn(panel), bytes(panel.image.value)
    line, image = panel.line, panel.heatmap
    panel.controls[name].value = value
    assert differs(before, drawn(panel)), f"moving {name} changed nothing drawn"
    assert_shows(panel, params)
    assert bytes(panel.image.value) != png
    # the same artists, updated in place (nothing cleared and redrawn)
    assert panel.line is line and panel.heatmap is image
    assert len(line.axes.lines) == 2 and len(image.axes.images) == 1


def test_w_slider_reruns_with_that_w(panel):
    panel.controls["w"].value = 0.3
    assert panel.result.config.explorer.w == pytest.approx(0.3)
    assert_shows(panel, preset("A", w=0.3))


def test_t_prime_redraws_the_heat_map_without_rerunning(panel):
    result = panel.result
    x, y, image = drawn(panel)
    panel.controls["t_prime"].value = 100
    assert panel.result is result
    nx, ny, nimage = drawn(panel)
    np.testing.assert_array_equal(nx, x)
    np.testing.assert_array_equal(ny, y)
    assert not np.array_equal(nimage, image)
    assert_shows(panel, preset("A"))
    assert panel.heatmap.get_extent()[3] == pytest.approx(
        motion.mag_max_for(result.config.world, 100))


def test_sliders_wait_for_release_and_cover_the_paper_symbols():
    p = ExperimentPanel(autorun=False)
    assert set(p.controls) == set(CONTROLS)
    for name in ("r_r", "l_u", "w", "seed", "t_prime", "episodes"):
        assert p.controls[name].continuous_update is False
    assert p.result is None and p.image.value == b""
    shown = ExperimentPanel(autorun=False, controls=("r_r", "seed")).widget.children
    assert shown[0] is not None and len(shown) == 2 + 2  # two sliders, status, image


def test_baseline_is_random_and_rerun_only_when_seed_or_length_change():
    p = ExperimentPanel(**SMALL)
    base = p.baseline_result
    assert base.config.explorer == setting(DEFAULT_SETTING).config("random").explorer
    np.testing.assert_array_equal(p.baseline_line.get_ydata(), base.cover_rate_curve()[1])
    p.controls["r_r"].value = 0.0
    assert p.baseline_result is base
    p.controls["seed"].value = 8
    assert p.baseline_result is not base and p.baseline_result.seed == 8
    p.controls["algorithm"].value = "random"
    assert not p.baseline_line.get_visible()


def test_panels_share_nothing():
    a, b = ExperimentPanel(**SMALL, baseline=False), ExperimentPanel(**SMALL, baseline=False)
    y = np.array(b.line.get_ydata())
    a.controls["seed"].value = 3
    np.testing.assert_array_equal(b.line.get_ydata(), y)
    assert a.figure is not b.figure


@pytest.mark.parametrize("kwargs, names", [
    (dict(r_r=1.5), "r_r must be in [0, 1]"),
    (dict(l_u=0), "l_u must be"),
    (dict(w=-1), "w must be in [0, 1]"),
    (dict(t_prime=25), "t_prime must be a positive multiple of sample_every=10"),
    (dict(episodes=0), "resets must be"),
    (dict(algorithm="B"), "algorithm must be one of"),
    (dict(controls=("speed",)), "controls must be a subset"),
])
def test_bad_parameters_name_themselves(kwargs, names):
    with pytest.raises(ValueError, match=names.replace("[", r"\[").replace("]", r"\]")):
        ExperimentPanel(autorun=False, **kwargs)


# --------------------------------------------------------------------------- scale switch

def test_scale_defaults_to_paper_and_the_repo_figures(tmp_path):
    (tmp_path / "pyproject.toml").write_text("")
    deep = tmp_path / "notebooks" / "sub"
    deep.mkdir(parents=True)
    s = notebook_scale({}, start=deep)
    assert s.name == "paper" and not s.quick
    assert s.root == tmp_path.resolve() and s.figures == tmp_path.resolve() / "figures"
    assert s.panel()["steps_per_reset"] == 50_000


def test_quick_scale_and_figures_folder_from_the_environment(tmp_path):
    (tmp_path / "pyproject.toml").write_text("")
    s = notebook_scale({"SANDBOX_SCALE": "quick", "SANDBOX_FIGURES": "elsewhere"}, start=tmp_path)
    assert s.quick and s.figures == tmp_path.resolve() / "elsewhere"
    full = notebook_scale({}, start=tmp_path)
    assert s.panel_episodes * s.panel_steps < full.panel_episodes * full.panel_steps / 100
    assert s.record()["steps"] < full.record()["steps"]
    absolute = notebook_scale({"SANDBOX_FIGURES": str(tmp_path / "abs")}, start=tmp_path)
    assert absolute.figures == tmp_path / "abs"
    assert s.panel(seed=3) == {"episodes": s.panel_episodes, "steps_per_reset": s.panel_steps,
                               "seed": 3}


@pytest.mark.parametrize("name", ["huge", "full"])  # "full": the old name of the paper scale
def test_bad_scale_names_the_variable(name):
    with pytest.raises(ValueError, match=f"SANDBOX_SCALE must be one of paper, quick, got '?{name}"):
        notebook_scale({"SANDBOX_SCALE": name})


def test_repo_root_without_pyproject_falls_back_to_the_package(tmp_path):
    assert (find_repo_root(tmp_path) / "sandbox" / "widgets" / "__init__.py").exists()


def test_missing_summary_says_how_to_make_it(tmp_path):
    (tmp_path / "pyproject.toml").write_text("")
    with pytest.raises(FileNotFoundError, match="python -m sandbox reproduce"):
        notebook_scale({}, start=tmp_path).summary()


# --------------------------------------------------------------------------- paper vs ours

def _summary(a, ap, rnd, holds, rr=None):
    def config(mean, std=0.01):
        return {"final_cover_rate": {"mean": mean, "std": std, "min": mean, "max": mean},
                "final_n_fragments": [1, 2]}
    rr = rr or {}
    configs = {"A": config(a, 0.02), "A'": config(ap, 0.1), "Random": config(rnd, 0.005)}
    configs.update({f"A r_r={k}": config(v) for k, v in rr.items()})
    peaks = {"0.0": 0.2, repr(math.pi / 2): 0.15, repr(-math.pi / 2): 0.15, repr(math.pi): 0.1}
    flat = {k: 0.083 for k in peaks}
    return json.loads(json.dumps({
        "scale": "paper", "trials": 10, "resets": 200, "steps_per_reset": 50_000, "dt_s": 0.02,
        "n_bins": 729, "configs": configs, "gap_A_minus_Random_final": a - rnd,
        "gap_A_minus_Random_bins": (a - rnd) * 729,
        "order_A_gt_Aprime_gt_Random": {"holds_at_every_time": holds, "share_of_times": 1.0 if holds else 0.4,
                                        "times_checked": 200},
        "heatmap_peak_mass_t50": {"A": peaks, "A'": flat, "Random": flat},
        "discard_study": {"trials": 2, "resets": 3, "readings": {
            "discard=never": config(0.05), "Random": config(0.02)}},
    }))


CLAIMS = json.loads((find_repo_root() / "figures" / "claims.json").read_text())
FORBIDDEN = ("Agrees", "Differs", "agrees", "beats")  # no verdict decided on point estimates


def trials(*finals, heat=None):
    """Stand-ins for stored trials: final r_s (and heat maps at t' = 50) per trial."""
    return [SimpleNamespace(final_cover_rate=f, heatmaps={50: heat[k]} if heat is not None else {})
            for k, f in enumerate(finals)]


def test_cover_rate_compares_only_through_intervals():
    summary = _summary(0.3, 0.25, 0.2, True)
    runs = {"A": trials(0.30, 0.31, 0.29, 0.30), "A'": trials(0.30, 0.29, 0.31, 0.30),
            "Random": trials(0.20, 0.21, 0.19, 0.20)}
    text = compare_cover_rate(summary, runs, CLAIMS)
    assert "0.092 (67 bins)" in text and not any(w in text for w in FORBIDDEN)
    assert "final r_s: A − A′: **no difference at this size**" in text  # equal means
    assert "final r_s: A − Random: **A higher**" in text
    assert "- **C1** — A ahead of A′ and A′ ahead of Random at every checkpoint (eq 22). **✓ holds**:" in text
    assert "Under protocol 1 (A's reading `base_rate k=3`): fails." in text
    bare = compare_cover_rate(summary)
    assert "Description" not in bare and "`claims.json`, which is not there yet" in bare


def test_heatmap_shares_compared_per_trial_and_peak_table():
    summary = _summary(0.3, 0.25, 0.2, True)
    text = compare_heatmaps(summary)
    assert "| A | 20.0 % |" in text and not any(w in text for w in FORBIDDEN)
    uniform = np.ones((motion.MAG_BINS, motion.THETA_BINS))
    ahead = uniform.copy()
    ahead[:, motion.THETA_BINS // 2] += 50  # the straight-ahead column
    runs = {"A": trials(0, 0, 0, heat=[ahead * k for k in (1, 1.1, 1.2)]),
            "Random": trials(0, 0, 0, heat=[uniform * k for k in (1, 2, 3)])}
    text = compare_heatmaps(summary, runs, CLAIMS)
    assert "share forward: A − Random: **A higher**" in text and "- **C4**" in text
    table = peak_table({"uniform": uniform, "empty": np.zeros_like(uniform)})
    assert "| uniform | 8.3 % | 8.3 % | 8.3 % | 8.3 % | 33.3 % |" in table
    assert "| empty | n/a" in table


def test_random_rate_compared_through_intervals():
    s = _summary(0.30, 0.25, 0.10, True, rr={0.1: 0.305, 0.5: 0.2, 0.7: 0.15})
    by_rr = {0.1: trials(0.30, 0.31, 0.30), 0.3: trials(0.30, 0.30, 0.31), 0.5: trials(0.2, 0.21, 0.2),
             0.7: trials(0.15, 0.16, 0.15)}
    text = compare_random_rate(s, by_rr, CLAIMS)
    assert "final r_s: r_r = 0.3 − r_r = 0.7: **r_r = 0.3 higher**" in text
    assert "final r_s: r_r = 0.1 − r_r = 0.3: **no difference at this size**" in text
    assert "- **C6**" in text and "**? undecided**" in text and not any(w in text for w in FORBIDDEN)


def test_discard_table_and_time_interval():
    text = compare_discard(_summary(0.3, 0.25, 0.2, True))
    assert "| discard=never | 0.0500 ± 0.0100 | 1, 2 |" in text and f"`discard = {A_READING['discard']}" in text
    runs = [analysis.summarize(run_trial("A", 7, resets=1, steps_per_reset=6000))]
    text = compare_time_interval(runs)
    assert "| t' = 150 (3 s) |" in text and not any(w in text for w in FORBIDDEN)
    assert "one number, no interval" in text  # one trial: no difference stated
    assert "- **C7**" in compare_time_interval(runs, claims=CLAIMS)


def test_fragment_table():
    assert "U_I is empty" in fragment_table([])
    frags = [{"id": 4, "actions": np.zeros((50, 2)), "u": 100, "v": 25, "plays": 2},
             {"id": 9, "actions": np.zeros((30, 2)), "u": 0, "v": 0, "plays": 0}]
    table = fragment_table(frags)
    assert "| I_4 | 50 | 2 | 100 | 25 | 0.250 |" in table and "| I_9 | 30 | 0 | 0 | 0 | n/a |" in table
    assert table.index("I_4") < table.index("I_9")


# --------------------------------------------------------------------------- U_I empty, export

QUICK = dict(seed=0, episodes=1, steps_per_reset=1000)  # the quick scale: U_I stays empty


def test_panel_says_when_r_r_has_no_effect():
    p = ExperimentPanel(**QUICK, baseline=False)
    assert p.result.fragments == [] and int(p.result.ui_size[:, 1].max()) == 0
    note = [t for t in p.line.axes.texts if t.get_gid() == "ui_empty"]
    assert len(note) == 1 and note[0].get_visible() and note[0].get_text() == UI_EMPTY
    assert "has no effect yet" in p.status.value
    before = p.result.poses
    p.controls["r_r"].value = 0.9  # the very same run: said again, not silently redrawn
    np.testing.assert_array_equal(p.result.poses, before)
    assert note[0].get_visible() and "has no effect yet" in p.status.value


def test_no_such_note_once_U_I_held_a_fragment():
    p = ExperimentPanel(**SMALL, baseline=False)  # seed 3 extracts within 6000 steps
    assert int(p.result.ui_size[:, 1].max()) > 0
    assert not p.ui_stayed_empty() and "no effect yet" not in p.status.value
    assert not [t for t in p.line.axes.texts if t.get_gid() == "ui_empty" and t.get_visible()]
    p.controls["algorithm"].value = "random"  # Random ignores r_r anyway: nothing to say
    assert not p.ui_stayed_empty()


def test_panel_bundle_carries_the_figure_as_png():
    p = ExperimentPanel(**QUICK, baseline=False)
    bundle = p._repr_mimebundle_()
    png = base64.b64decode(bundle["image/png"])
    assert png == bytes(p.image.value) and png.startswith(b"\x89PNG")
    assert WIDGET in bundle
    assert f'src="data:image/png;base64,{bundle["image/png"]}"' in bundle["text/html"]


def shown(monkeypatch, panel):
    """What displaying the panel in a notebook sends: [(object, kwargs), ...]."""
    import IPython.display

    calls = []
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: calls.append((obj, kw)))
    panel._ipython_display_()
    return calls


def test_displaying_a_panel_sends_a_picture_then_the_live_widget(monkeypatch):
    p = ExperimentPanel(**QUICK, baseline=False)
    (picture, kw), (live, _) = shown(monkeypatch, p)
    assert kw == {"raw": True}
    assert base64.b64decode(picture["image/png"]) == bytes(p.image.value)
    html = picture["text/html"]
    key = re.search(r'<div class="sandbox-panel-snapshot" data-panel="(\w+)">', html).group(1)
    assert f'data:image/png;base64,{picture["image/png"]}' in html and "no effect yet" in html
    assert isinstance(live, ipywidgets.VBox) and live.children[1] is p.widget
    hide = live.children[0]
    assert hide.layout.display == "none"  # takes no room; its <style> hides the picture
    assert hide.value == f'<style>.sandbox-panel-snapshot[data-panel="{key}"] {{display: none}}</style>'
    (again, _), _ = shown(monkeypatch, p)  # each display hides only its own picture
    assert key not in again["text/html"]


def test_snapshot_bundle_without_a_figure():
    bundle = snapshot_bundle(html="<table></table>", key="k")
    assert "image/png" not in bundle and "<table></table>" in bundle["text/html"]
    assert 'data-panel="k"' in bundle["text/html"]


def test_claims_map_panel_displays_its_table_as_a_picture_too(monkeypatch):
    p = ClaimsMapPanel(CLAIMS)
    assert (p.setting.value, p.column.value) == ("seconds-symmetric-speed", "lifetime_rate")  # protocol 2's cell
    assert p.setting.style.button_width == "auto" and "periods-symmetric-speed" in p.setting.options
    (picture, kw), (live, _) = shown(monkeypatch, p)
    assert kw == {"raw": True} and p.table.value in picture["text/html"]
    assert "✓ holds" in picture["text/html"] and "✗ fails" in picture["text/html"]
    assert "equivalence rule" in p.table.value and "protocol 2, 30 trials" in p.table.value
    assert p.table in live.children[1].children
    p.column.value = "after_plays"
    assert p.verdicts() == next(c["verdicts"] for c in CLAIMS["map"]["cells"]
                                if (c["setting"], c["column"]) == ("seconds-symmetric-speed", "after_plays"))
