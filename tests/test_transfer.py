"""The transfer study (sandbox/studies/transfer/, docs/transfer.md): the learner on a hand-computed
SMDP, the pose discretisation, task success against physics, determinism, the store, and the
verdict table recomputed from stored per-seed values."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sandbox.cli import main
from sandbox.studies.env import Outcome, PoseGrid
from sandbox.store import Store
from sandbox.studies.transfer import (LEARNING_RUNS, BOX_TASKS, NOVELTY, BudgetParams, LearnJob, PoseTask,
                              TransferRun, Values, hand_set, random_set_for,
                              read_part, recompute, tabular_run, verdict_doc)
from sandbox.studies.transfer.learner import auc_of, run_episode
from sandbox.studies.transfer.notebook import answer, ranking, row
from sandbox.studies.transfer.sets import a_set
from sandbox.studies.transfer.table import MARGINS
from sandbox.verdicts import TestSpec
from sandbox.world import WorldParams, region_of

DT = WorldParams().dt


class Chain:
    """A hand-computable SMDP: state 0 -(2 s, reward 0)-> state 1 -(1 s, reward 1)-> goal."""

    n_states, n_actions = 2, 1

    class task:
        time_limit_steps = 10**6

    def reset(self, limit_steps=None):
        self.at, self.steps = 0, 0
        return 0

    def step(self, action):
        if self.at == 0:
            self.at, self.steps = 1, self.steps + 100
            return Outcome(1, 0.0, 2.0, False, False, 100, self.steps * DT)
        self.steps += 50
        return Outcome(1, 1.0, 1.0, True, False, 50, self.steps * DT)


def test_the_smdp_update_on_a_hand_computed_chain():
    q, rng, alpha, gamma = np.zeros((2, 1)), np.random.default_rng(0), 0.5, 0.9
    assert run_episode(Chain(), q, rng, 0.0, alpha, gamma) == (1.0, 150)
    assert q[:, 0].tolist() == [0.0, 0.5]  # Q(0) += 0.5 (0 + 0.9^2 * 0 - 0); Q(1) += 0.5 (1 - 0)
    run_episode(Chain(), q, rng, 0.0, alpha, gamma)
    assert q[0, 0] == pytest.approx(0.5 * 0.9**2 * 0.5)  # gamma^tau with tau = 2 s
    assert q[1, 0] == pytest.approx(0.75)


def test_the_budget_is_physics_time_and_evaluations_fall_on_their_points():
    params = BudgetParams(budget_s=30.0, eval_every_s=6.0, eval_episodes=2)
    run, q = tabular_run(Chain(), params, np.random.default_rng(0))
    assert run.points_s.tolist() == [0.0, 6.0, 12.0, 18.0, 24.0, 30.0]
    assert run.episodes == 10  # 30 s / 3 s per episode (150 steps of 0.02 s)
    assert run.at_s.tolist() == [0.0, 6.0, 12.0, 18.0, 24.0, 30.0]
    assert run.scores.tolist() == [1.0] * 6 and run.auc == 1.0 and run.final == 1.0
    assert auc_of(np.array([0.0, 1.0, 1.0]), np.array([0.0, 1.0, 2.0])) == pytest.approx(0.75)


@pytest.mark.parametrize("pose, index", [
    ((5.0, 5.0, 0.0), (5 + 10 * 5) * 8 + 0), ((5.0, 5.0, math.pi / 2), (5 + 50) * 8 + 2),
    ((0.5, 9.5, math.pi), (0 + 90) * 8 + 4), ((10.0, -0.1, -math.pi / 2), (9 + 0) * 8 + 6),
    ((3.2, 7.9, math.radians(22.4)), (3 + 70) * 8 + 0), ((3.2, 7.9, math.radians(22.6)), (3 + 70) * 8 + 1),
    ((1.0, 1.0, math.radians(-22.6)), (1 + 10) * 8 + 7)])
def test_the_pose_discretisation(pose, index):
    grid = PoseGrid()
    assert grid.pose_index(*pose, WorldParams()) == index
    assert grid.n_poses(WorldParams()) == 800


def test_box1_north_is_reached_by_a_turn_and_pushes_and_the_clock_stops_at_the_goal_step():
    hand = hand_set()
    env = PoseTask(BOX_TASKS[0], hand)
    env.reset()
    assert not env.step(hand.labels.index("turn left 90°")).terminal
    outcomes = []
    while not outcomes or not (outcomes[-1].terminal or outcomes[-1].truncated):
        before_y = env.world.box_positions()[0, 1]
        outcomes.append(env.step(hand.labels.index("forward")))
    last = outcomes[-1]
    assert last.terminal and last.reward == 1.0
    assert before_y < 10 / 3 * 2 and region_of(env.world.box_positions()[0]) == 2
    assert last.steps < 50 and env.steps == 50 + 50 * (len(outcomes) - 1) + last.steps
    assert all(o.reward == 0.0 for o in outcomes[:-1])


def test_novelty_rewards_each_new_sensor_value_of_the_episode_once():
    fs = random_set_for(0)
    env = PoseTask(NOVELTY, fs)
    seen = {tuple(env.world.reset())}
    env.reset()
    rng, total, rows = np.random.default_rng(1), 0.0, set()
    for _ in range(40):
        k = int(rng.integers(len(fs)))
        out = env.step(k)
        total += out.reward
        assert not out.terminal
        rows.add(tuple(env.world.sensors()))
    assert rows - seen <= env.novelty.seen and total == len(env.novelty.seen) - 1


def test_two_runs_with_one_seed_are_identical():
    params = BudgetParams(budget_s=240.0, eval_every_s=120.0, eval_episodes=1)
    runs = [tabular_run(PoseTask(BOX_TASKS[0], hand_set()), params, np.random.default_rng(3))
            for _ in range(2)]
    assert np.array_equal(runs[0][0].scores, runs[1][0].scores)
    assert runs[0][0].episodes == runs[1][0].episodes and np.array_equal(runs[0][1], runs[1][1])


def test_the_sets_have_eight_members_and_the_hand_designed_turns_are_calibrated():
    from sandbox.studies.actions import measure_effect
    hand = hand_set()
    assert len(hand) == 8 and set(hand.lengths) == {50}
    turn = hand.fragments[hand.labels.index("turn left 90°")]
    assert math.degrees(measure_effect(turn).turn_rad) == pytest.approx(90.0, abs=0.2)
    a, b = random_set_for(7000), random_set_for(7001)
    assert len(a) == 8 and all(10 <= n <= 50 for n in a.lengths)
    assert np.array_equal(a.fragments[0], random_set_for(7000).fragments[0])
    assert not np.array_equal(a.fragments[0], b.fragments[0])


class _Summary:
    def __init__(self, fragments):
        self.fragments, self.world = fragments, WorldParams().to_dict()
        self.seed, self.resets, self.steps_per_reset = 0, 1, 1


def test_a_set_with_fewer_members_is_filled_then_smaller():
    forward, left = np.tile([0.5, 0.5], (40, 1)), np.tile([-0.2, 0.2], (40, 1))
    frags = [{"id": i, "actions": a, "u": 40, "v": v, "plays": p, "born_step": 0}
             for i, (a, v, p) in enumerate([(forward, 9, 5), (forward * 0.99, 1, 9), (left, 5, 2)])]
    full = a_set(_Summary(frags), k=8)
    assert len(full) == 3  # U_I holds 3: a smaller set
    assert sorted(full.sources) == [0, 1, 2] and "variant" in full.labels[-1]
    assert len(a_set(_Summary(frags), k=2)) == 2 and a_set(_Summary([]), k=8) is None


def _values(rng):
    rows = []
    for task in ("box1-north", "novelty"):
        for name, shift in (("A (discovered)", 0.3), ("A' (kept, most played)", 0.1), ("random f_rnd", 0.0)):
            for s in (7000, 7001, 7002, 7003):
                for seed in range(3):
                    rows.append(("tabular", task, name, s, seed, shift + 0.1 * rng.random()))
        for seed in range(3):
            rows.append(("tabular", task, "hand-designed", -1, seed, 0.5 + 0.1 * rng.random()))
    cols = list(zip(*rows))
    auc = np.array(cols[5])
    return Values(np.array(cols[0]), np.array(cols[1]), np.array(cols[2]), np.array(cols[3]),
                  np.array(cols[4]), auc, auc * 0.5, np.repeat(auc[:, None], 2, axis=1), np.array([0.0, 1.0]))


def test_the_verdict_table_is_recomputed_from_the_stored_per_seed_values():
    values = _values(np.random.default_rng(0))
    tasks = (BOX_TASKS[0], NOVELTY)
    doc = json.loads(json.dumps(verdict_doc(values, tasks, (7000, 7001, 7002, 7003), TestSpec(n_boot=2000))))
    assert recompute(doc) == [f["verdict"] for f in doc["families"]]
    fam = doc["families"][0]
    x, y, paired = fam["description"]["arguments"]["pairs"][0][1:]
    m = (values.task == "box1-north") & (values.set == "A (discovered)")
    by_hand = [values.auc[m & (values.source == s)].mean() for s in (7000, 7001, 7002, 7003)]
    assert x == pytest.approx(by_hand) and paired
    first = fam["rows"][0]
    assert first["effect"] == pytest.approx(np.mean(x) - np.mean(y))
    assert first["verdict"] == "holds"  # A's 0.3 above random's 0.0 on every source seed
    assert row(doc, "box1-north: A vs hand-designed")["verdict"] == "fails"  # 0.35 vs 0.55
    assert "**✓ holds**: A − other = +0.294" in answer(doc, "box1-north: A > random f_rnd")
    assert ranking(values, "box1-north")[0][0] == "hand-designed"


def test_a_comparison_is_read_from_its_holm_p_values_and_its_margin():
    part = {"p_greater_holm": 0.2, "p_less_holm": 0.2, "equiv_ci_low": -0.01, "equiv_ci_high": 0.02}
    assert read_part(part, 0.05, MARGINS["box"]) == "fails"  # inside +-0.05
    assert read_part({**part, "equiv_ci_high": 0.2}, 0.05, 0.05) == "undecided"
    assert read_part({**part, "p_greater_holm": 0.01}, 0.05, 0.05) == "holds"
    assert read_part({**part, "p_less_holm": 0.04, "equiv_ci_high": 0.2}, 0.05, 0.05) == "fails"


def test_the_store_keeps_a_run_and_moves_a_damaged_one_aside(tmp_path, capsys):
    job = LearnJob("tabular", BOX_TASKS[0], hand_set(), 0, -1, BudgetParams())
    run = TransferRun(np.array([0.0, 1.0]), np.array([0.0, 1.0]), np.array([0.0, 1.0]), 3, 1.5)
    store = Store(tmp_path, LEARNING_RUNS)
    store.save(job, run)
    back = store.load(job)
    assert back.scores.tolist() == [0.0, 1.0] and back.episodes == 3
    other = LearnJob("tabular", BOX_TASKS[0], hand_set(), 1, -1, BudgetParams())
    assert other.key != job.key and store.load(other) is None
    (tmp_path / f"{job.key}.npz").write_bytes(b"not an npz")
    assert store.load(job) is None
    assert "damaged stored learning run" in capsys.readouterr().err
    assert len(list((tmp_path / "damaged").iterdir())) == 2


@pytest.mark.parametrize("argv, words", [(["--workers", "0"], "--workers"),
                                         (["--scale", "huge"], "--scale")])
def test_bad_options_are_one_line_and_exit_2(argv, words, capsys, tmp_path):
    assert main(["transfer", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and not (tmp_path / "o").exists()


def test_sb3_check_env_passes_on_the_wrapped_environments():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env
    from sandbox.studies.transfer.deep import deep_run, make_env
    check_env(make_env(BOX_TASKS[0], hand_set()), warn=True)
    check_env(make_env(BOX_TASKS[0], None), warn=True)
    job = LearnJob("dqn", BOX_TASKS[0], hand_set(), 0, -1, BudgetParams(budget_s=120.0, eval_every_s=60.0))
    run = deep_run(job)
    assert run.points_s.tolist() == [0.0, 60.0, 120.0] and set(run.scores) <= {0.0, 1.0}
    assert np.array_equal(deep_run(job).scores, run.scores)  # seeded: the same run twice


def test_the_notebook_answers_come_from_the_stored_files(tmp_path):
    from sandbox.studies.transfer.notebook import (HINT, answer_or_hint, load_results, ranking_markdown,
                                           sets_markdown)
    assert load_results(tmp_path) is None and answer_or_hint(None, "x") == HINT
    values = _values(np.random.default_rng(0))
    doc = verdict_doc(values, (BOX_TASKS[0], NOVELTY), (7000, 7001, 7002, 7003), TestSpec(n_boot=500))
    doc["sets"] = [{"name": "hand-designed", "source": -1, "labels": ["forward"]}]
    (tmp_path / "transfer_verdicts.json").write_text(json.dumps(doc))
    np.savez(tmp_path / "transfer_values.npz", **values.arrays())
    results = load_results(tmp_path)
    assert answer_or_hint(results, "novelty: A > random f_rnd") == answer(doc, "novelty: A > random f_rnd")
    assert "1. **hand-designed**" in ranking_markdown(results, "box1-north")
    assert "| hand-designed | — | 1 | forward |" in sets_markdown(results)
