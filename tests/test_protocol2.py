"""Protocol 2 (docs/protocol.md, addendum): its rule by hand, the figures it reports per
candidate, and claims.json at quick scale with protocol 1's content left as it was."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sandbox.experiment import CoverRate
from sandbox.plots.lineage import ui_life
from sandbox.studies.protocols import PROTOCOL2_SCALES, choose_reading, plan_protocol2, reading_row


def row(reading, keeping, mean, n=10):
    return {"reading": reading, "seeds": list(range(n)), "seeds_keeping": keeping,
            "final_cover_rate_mean": mean}


def test_the_rule_takes_the_most_seeds_keeping_then_the_best_mean_with_a_tie_margin():
    rows = [row("lifetime_rate", 10, 0.700), row("window_rate", 6, 0.90),
            row("noise_rate", 10, 0.676), row("base_rate k=3", 3, 0.95)]
    choice = choose_reading(rows, protocol=2)
    assert choice["reading"] == "lifetime_rate" and choice["keeps_on_every_seed"]
    rows[2]["final_cover_rate_mean"] = 0.704  # within 0.005 of the best: the first listed
    assert choose_reading(rows, protocol=2)["reading"] == "lifetime_rate"
    rows[2]["final_cover_rate_mean"] = 0.706
    assert choose_reading(rows, protocol=2)["reading"] == "noise_rate"
    short = [row("lifetime_rate", 8, 0.5), row("noise_rate", 9, 0.4), row("base_rate k=3", 9, 0.45)]
    choice = choose_reading(short, protocol=2)  # none keeps on every seed: the most seeds, then the mean
    assert choice["reading"] == "base_rate k=3" and not choice["keeps_on_every_seed"]
    assert "on 9 of 10 seeds" in choice["reason"]


class Trial(CoverRate):
    """A trial of 12 episodes x 100 steps (dt 0.02 s) with n(U_I) and the lineage given."""

    def __init__(self, seed, ui_size, lineage, resets=12):
        self.seed, self.resets, self.steps_per_reset, self.dt = seed, resets, 100, 0.02
        self.episode_s = 100 * 0.02
        self.ui_size = np.array(ui_size, dtype=np.int64)
        self.lineage = np.array(lineage, dtype=np.int64).reshape(-1, 7)
        self.n_fragments = int(self.ui_size[-1, 1])
        self.discoveries = np.zeros((0, 2), np.int64)
        self.initial_bins = np.zeros(1, np.int64)
        self.n_bins = 729

    @property
    def total_steps(self):
        return self.resets * self.steps_per_reset

    def top_lineage_share(self):
        return 1.0


def test_a_seed_keeps_a_set_only_if_u_i_is_never_empty_at_an_episode_end_from_10_on():
    # U_I: 1 fragment from step 50 (episode 1) on; on seed 1 it is gone at step 1050
    # (episode 11) and a new one comes at step 1150 (episode 12): empty at the end of 11.
    rows = [(50, 1)], [(50, 1), (1050, 0), (1150, 1)]
    lineage = [[0, -1, 5, 10, 0, 50, -1]], [[0, -1, 5, 10, 0, 50, 1050], [1, -1, 1, 2, 2, 1150, -1]]
    trials = [Trial(s, [(0, 0), *r], l) for s, (r, l) in enumerate(zip(rows, lineage))]
    r = reading_row("lifetime_rate", trials, protocol=2)
    assert r["keeps_a_set"] == [True, False] and r["seeds_keeping"] == 1
    assert r["n_fragments_at_episode_end"]["10"] == {"min": 1, "median": 1.0, "max": 1}
    assert r["max_held"] == [1, 1] and r["discards_in_second_half"] == [0, 1]
    life = ui_life(trials[1])  # per episode: n(U_I) at the end, born, discarded
    np.testing.assert_array_equal(life["size"], [1] * 10 + [0, 1])
    np.testing.assert_array_equal(life["born"], [1] + [0] * 10 + [1])
    np.testing.assert_array_equal(life["discarded"], [0] * 10 + [1, 0])


@pytest.fixture(scope="module")
def quick_protocol2(quick_reproduction):
    out = quick_reproduction.out
    return out, quick_reproduction.protocol1_claims, quick_reproduction.claims


def test_protocol_2_is_added_beside_protocol_1_which_stays_as_it_was(quick_protocol2):
    out, before, _ = quick_protocol2
    stored = json.loads((out / "claims.json").read_text())
    stamp = {"protocol_2", "commit", "date", "wall_time_s", "cores"}  # a rerun re-stamps them
    assert {k: v for k, v in stored.items() if k not in stamp} == \
        {k: v for k, v in before.items() if k not in stamp}
    p2 = stored["protocol_2"]
    assert p2["stages_done"] == ["select", "claims", "map"]
    assert [r["reading"] for r in p2["selection"]["rows"]] == ["lifetime_rate", "window_rate",
                                                              "noise_rate", "base_rate k=3"]
    assert p2["reading"] == p2["selection"]["choice"]["reading"]
    scale = PROTOCOL2_SCALES["quick"]
    assert p2["claims"]["seeds"] == list(range(6000, 6000 + scale.claim_trials))
    assert sorted(p2["claims"]["verdicts"]) == sorted(before["claims"]["verdicts"])
    assert {c["setting"] for c in p2["map"]["cells"]} == set(before["map"]["settings"])


def test_protocol_2_needs_protocol_1s_claims_json(tmp_path):
    with pytest.raises(ValueError, match="holds no claims.json"):
        plan_protocol2("quick", tmp_path, None)


def test_rerunning_protocol_1_keeps_protocol_2(quick_protocol2):
    from sandbox.studies.protocols import plan_claims, run_claims
    out, _, doc = quick_protocol2
    again = run_claims(plan_claims("quick", out, None, workers=1))
    assert again["protocol_2"] == json.loads((out / "claims.json").read_text())["protocol_2"]
    assert again["protocol_2"]["claims"]["verdicts"] == doc["protocol_2"]["claims"]["verdicts"]
