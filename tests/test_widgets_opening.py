"""Issue 25: a live panel never opens on a result that contradicts the stored one without
saying so. One run of 4 episodes gives one number, so the panel says in the one voice that it
cannot tell, and quotes the stored paper-scale trials' difference at the same length. The
seeds lesson's 1-seed row says "one seed cannot tell", not "no difference"."""

import json

import numpy as np
import pytest

from sandbox import voice
from sandbox.notebook import find_repo_root
from sandbox.widgets import ExperimentPanel, seeds
from sandbox.widgets.stored import StoredTrials

FIGURES = find_repo_root() / "figures"


def test_the_default_opening_run_contradicts_the_stored_trials_and_says_so():
    """The case of the issue: notebooks 03-07 open on A, seed 0, 4 episodes of 1000 s, where A
    ends below Random (0.0137 against 0.0219) while the 10 stored paper-scale trials each put
    A above Random at 4 x 10^3 s."""
    panel = ExperimentPanel()
    r, b = panel.result.final_cover_rate, panel.baseline_result.final_cover_rate
    assert (round(r, 4), round(b, 4)) == (0.0137, 0.0219)
    said = panel.comparison
    assert said.verdict == "one run of 4 episodes cannot tell" and not said.differs
    assert "A − Random = −0.008 from one run of 4 episodes" in said.reason
    assert "it points the other way from the 10 stored paper-scale trials" in said.reason
    assert "read at 4 × 10³ s" in said.reason
    # the stored difference quoted is the bootstrap of the stored trials at 4 x 10^3 s
    stored = StoredTrials.load(FIGURES)
    a, rnd = stored.cover_rates_at("A", 4000.0), stored.cover_rates_at("Random", 4000.0)
    expected = voice.say(x=a, y=rnd, names=("A", "Random"), what="r_s")
    assert expected.verdict == "A higher"
    assert expected.text in said.reason
    assert "one run of 4 episodes cannot tell" in panel.status.value
    assert "no difference" not in panel.status.value


def test_a_run_agreeing_with_the_stored_trials_is_still_one_run(monkeypatch):
    stored = voice.say(x=[0.3, 0.31, 0.32], y=[0.1, 0.11, 0.12], names=("A", "Random"))
    monkeypatch.setattr(StoredTrials, "compare", lambda self, *a, **k: stored)
    panel = ExperimentPanel(episodes=1, steps_per_reset=1000, seed=3)
    d = panel.result.final_cover_rate - panel.baseline_result.final_cover_rate
    said = panel.comparison
    assert said.verdict == "one run of 1 episode cannot tell" and said.effect == pytest.approx(d)
    assert stored.text in said.reason
    assert ("points the other way" in said.reason) == (d <= 0)


def test_no_stored_trials_of_this_configuration_means_no_quote():
    panel = ExperimentPanel(r_r=0.85, episodes=1, steps_per_reset=1000)  # a configuration not stored
    assert panel.comparison.verdict == "one run of 1 episode cannot tell"
    assert "stored" not in panel.comparison.reason
    assert ExperimentPanel("random", episodes=1, steps_per_reset=1000).comparison is None
    assert ExperimentPanel(episodes=1, steps_per_reset=1000, stored=False).stored is None


def test_stored_trials_match_configurations_and_refuse_other_lengths():
    stored = StoredTrials.load(FIGURES)
    panel = ExperimentPanel(episodes=1, steps_per_reset=1000, stored=False)
    a, rnd = panel.result.config, panel.baseline_result.config
    assert stored.name_of(a) == "A" and stored.name_of(rnd) == "Random"
    assert stored.compare(a, rnd, 4, 1000, ("A", "Random")) is None  # not the stored episode length
    assert stored.compare(a, rnd, 201, 50_000, ("A", "Random")) is None  # longer than stored
    end = stored.compare(a, rnd, 200, 50_000, ("A", "Random"))
    summary = json.loads((FIGURES / "summary.json").read_text())
    assert end.effect == pytest.approx(summary["gap_A_minus_Random_final"])  # the stored end: +0.395
    assert StoredTrials.load(FIGURES / "no-such-folder") is None


def test_one_seed_cannot_tell():
    rows = seeds.compare_by_seeds(np.array([0.317, 0.3, 0.31]), np.array([0.239, 0.25, 0.26]), (1, 3))
    one = seeds.row_statement(rows[0], "r_r = 0.3", "r_r = 0.7")
    assert one.verdict == "one seed cannot tell" and not one.differs
    assert "r_r = 0.3 − r_r = 0.7 = +0.078 from one seed" in one.reason
    table = seeds.seeds_markdown(rows, "r_r = 0.3", "r_r = 0.7")
    first = table.splitlines()[2]
    assert first.startswith("| 1 |") and "**one seed cannot tell**" in first and "no difference" not in first
    assert seeds.row_statement(rows[1], "r_r = 0.3", "r_r = 0.7").verdict != "one seed cannot tell"


def test_cannot_tell_is_never_a_difference():
    s = voice.cannot_tell(float("nan"), names=("x", "y"))
    assert s.verdict == "one run cannot tell" and not s.differs and "n/a" in s.reason
