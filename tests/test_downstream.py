"""Downstream learning: the SMDP update, determinism, the task's goal check, the hand-designed
set, and the command line at a tiny scale."""


import numpy as np
import pytest

from sandbox.studies.actions import FragmentSet, measure_effect
from sandbox.cli import main
from sandbox.studies.env import Outcome
from sandbox.studies.transfer.downstream_run import greedy_record
from sandbox.studies.transfer.learner import LearnerParams, greedy_action, q_learning, smdp_update
from sandbox.studies.transfer.sensor_comparison import Comparison, compare
from sandbox.studies.transfer.sensor_task import BoxTask, TaskParams
from sandbox.studies.transfer.sets import hand_designed_set, kept_set, random_set
from sandbox.episodes import cut_at_limit, play_fragments, play_until
from sandbox.studies.tasks import BoxToRegion, Novelty, box_to_region, start_region
from sandbox.world import World, WorldParams


# ------------------------------------------------------------------ the update, no physics

class Chain:
    """States 0 -> 1 -> 2 (terminal goal). Fragment 0 "short": 0.5 s, one state to the right.
    Fragment 1 "long": 2 s, also one to the right. Reward 1 on reaching state 2, else 0."""

    n_states, n_actions = 3, 2
    durations = (0.5, 2.0)

    def reset(self):
        self.s = 0
        return 0

    def step(self, action):
        self.s += 1
        done = self.s == 2
        return Outcome(self.s, 1.0 if done else 0.0, self.durations[action], done, False)


def test_one_update_by_hand():
    q = np.zeros((3, 2))
    q[1] = [0.5, 0.2]
    delta = smdp_update(q, 0, 1, Outcome(1, 0.3, 2.5, False, False), alpha=0.5, gamma=0.9)
    target = 0.3 + 0.9 ** 2.5 * 0.5  # R + gamma^tau max_a' Q(s', a'), tau = 2.5 s
    assert delta == pytest.approx(target)
    assert q[0, 1] == pytest.approx(0.5 * target)
    # terminal: no bootstrap, even though Q(s', .) is not zero
    q[2] = [7.0, 7.0]
    smdp_update(q, 1, 0, Outcome(2, 1.0, 0.5, True, False), alpha=0.5, gamma=0.9)
    assert q[1, 0] == pytest.approx(0.5 + 0.5 * (1.0 - 0.5))
    # a truncation is not terminal: it bootstraps
    q2 = np.zeros((3, 2))
    q2[2] = [0.0, 4.0]
    smdp_update(q2, 1, 1, Outcome(2, 0.0, 1.0, False, True), alpha=1.0, gamma=0.5)
    assert q2[1, 1] == pytest.approx(0.5 * 4.0)


def test_q_learning_reaches_the_hand_computed_values_on_the_chain():
    # Q*(1, a) = 1 (either fragment ends at the goal); Q*(0, a) = gamma^tau_a * 1.
    # Counting one discount per action instead of gamma^tau would give 0.8 for both.
    learner = LearnerParams(episodes=300, alpha=0.5, gamma=0.8, epsilon=1.0, eval_episodes=0)
    run = q_learning(Chain(), learner, np.random.default_rng(3))
    expected = np.array([[0.8 ** 0.5, 0.8 ** 2.0], [1.0, 1.0], [0.0, 0.0]])
    np.testing.assert_allclose(run.q, expected, atol=1e-6)
    assert run.success.all() and run.actions.min() == 2


def test_the_greedy_policy_prefers_the_short_fragment():
    learner = LearnerParams(episodes=40, alpha=0.5, gamma=0.8, epsilon=0.5, eval_every=40,
                            eval_episodes=3)
    run = q_learning(Chain(), learner, np.random.default_rng(0))
    assert run.q[0, 0] > run.q[0, 1]
    assert run.eval_success.tolist() == [1.0]


# ------------------------------------------------------------------ determinism

TINY_TASK = TaskParams(time_limit_steps=400)
TINY_LEARNER = LearnerParams(episodes=4, eval_every=2, eval_episodes=1)


def test_same_seed_same_run_other_seed_other_run():
    fs = random_set(4, np.random.default_rng(0))
    runs = [q_learning(BoxTask(TINY_TASK, fs), TINY_LEARNER, np.random.default_rng(s))
            for s in (5, 5, 6)]
    a, b, c = runs
    for field in ("q", "success", "time_s", "actions", "eval_success", "eval_time_s"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert not np.array_equal(a.actions, c.actions)


def test_compare_does_not_depend_on_the_workers():
    sets = [random_set(3, np.random.default_rng(1)), random_set(3, np.random.default_rng(2))]
    one = compare(sets, TINY_TASK, TINY_LEARNER, [0, 1], workers=1)
    two = compare(sets, TINY_TASK, TINY_LEARNER, [0, 1], workers=2)
    assert one.success.shape == (2, 2, 4) and one.eval_success.shape == (2, 2, 2)
    np.testing.assert_array_equal(one.time_s, two.time_s)
    np.testing.assert_array_equal(one.q[1][1], two.q[1][1])


# ------------------------------------------------------------------ the task

def _still(steps=5):
    return FragmentSet("still", ("stay",), (np.zeros((steps, 2)),))


def test_box_teleported_into_the_goal_region_is_success_and_terminal():
    env = BoxTask(TaskParams(), _still())
    env.reset()
    env.world.boxes[0].position = (5.0, 8.5)  # the middle of region 2
    out = env.step(0)
    assert out.terminal and not out.truncated
    assert out.reward == 1.0
    assert out.steps == 1 and out.duration == pytest.approx(0.02)  # the clock stops at the goal
    assert env.success(np.array([2, 5, 5])) and not env.success(np.array([5, 2, 2]))


def test_box_elsewhere_is_no_success_and_the_time_limit_truncates():
    env = BoxTask(TaskParams(time_limit_steps=8), _still(5))
    env.reset()
    env.world.boxes[0].position = (1.5, 5.0)  # region 4: not the goal
    first, second = env.step(0), env.step(0)
    assert not first.terminal and not first.truncated and first.reward == 0.0
    assert not second.terminal and second.truncated
    assert second.steps == 3 and second.time_s == pytest.approx(8 * 0.02)


def test_state_with_the_last_action():
    fs = random_set(3, np.random.default_rng(0))
    plain, memory = BoxTask(TaskParams(), fs), BoxTask(TaskParams(last_action=True), fs)
    s0 = plain.reset()
    assert memory.n_states == plain.n_states * 4
    assert memory.reset() == s0 * 4  # no action yet
    assert memory.step(2).state == plain.step(2).state * 4 + 3


def test_task_rejects_a_goal_the_box_starts_in():
    with pytest.raises(ValueError, match="starts in region 5"):
        TaskParams(goal_region=5)
    with pytest.raises(ValueError, match="goal_region must be a region 1..9"):
        TaskParams(goal_region=10)


# ------------------------------------------------------------------ the rules (tasks.py), by hand

def test_box_to_region_is_reached_row_by_row():
    rows = np.array([[5, 5, 5], [2, 5, 5], [5, 2, 2], [2, 2, 2]])
    assert BoxToRegion(0, 2).reached(rows).tolist() == [False, True, False, True]
    assert BoxToRegion(2, 2).reached(rows).tolist() == [False, False, True, True]
    assert BoxToRegion(1, 5).reached(np.array([9, 5, 1]))  # one s(t): one answer
    assert BoxToRegion(0, 2).reached(np.zeros((0, 3), np.int64)).shape == (0,)
    assert TaskParams().goal == BoxToRegion(0, 2)
    for box, region in ((-1, 2), (0, 0), (True, 2), (0, 2.0)):
        with pytest.raises(ValueError):
            BoxToRegion(box, region)


def test_start_regions_and_the_rule_checked_against_a_world():
    # default: 1 m from the centre (5, 5) at 90, 210, 330 degrees: (5, 6), (4.13, 4.5),
    # (5.87, 4.5), all in the middle square [3.33, 6.67]^2 = region 5
    assert [start_region(WorldParams(), k) for k in range(3)] == [5, 5, 5]
    # 3 m out: box 0 at (5, 8): column 1, row 0 -> region 2; boxes 1, 2 at (2.40, 3.50) and
    # (7.60, 3.50): y = 3.50 > 10/3, so the middle row: columns 0 and 2 -> regions 4 and 6
    far = WorldParams(box_start_radius=3.0)
    assert [start_region(far, k) for k in range(3)] == [2, 4, 6]
    np.testing.assert_array_equal(World(far).sensors(), [2, 4, 6])  # the world agrees
    assert box_to_region(0, 4, far) == BoxToRegion(0, 4)
    with pytest.raises(ValueError, match="box 0 starts in region 2: choose another goal"):
        box_to_region(0, 2, far, region_name="goal")
    with pytest.raises(ValueError, match="target_box must be an index 0..2, got 3"):
        box_to_region(3, 1, far, box_name="target_box")
    with pytest.raises(ValueError, match="region must be a region 1..9, got 10"):
        box_to_region(0, 10, far)


def test_novelty_counts_each_new_sensor_value_once():
    novelty, other = Novelty(), Novelty()
    novelty.see(np.array([5, 5, 5]))  # the state after a reset: seen, unrewarded
    rows = np.array([[5, 5, 5], [5, 5, 7], [5, 5, 7], [5, 5, 5], [7, 5, 5], [5, 5, 7]])
    assert novelty.reward(rows) == 2  # (5, 5, 7) and (7, 5, 5)
    assert novelty.seen == {(5, 5, 5), (5, 5, 7), (7, 5, 5)}
    assert novelty.reward(rows[1:2]) == 0 and novelty.reward(np.zeros((0, 3))) == 0
    assert other.reward(rows) == 3  # a memory per owner: nothing shared
    novelty.forget()
    assert novelty.reward(rows[:1]) == 1


# ------------------------------------------------------------------ whole fragments (episodes.py)

class Corridor:
    """A fake world: the sensor is the number of steps played so far, as s(t) = (t,)."""

    def __init__(self):
        self.t = 0

    def sensors(self):
        return np.array([self.t])

    def run(self, actions):
        rows = np.arange(self.t + 1, self.t + 1 + len(actions))[:, None]
        self.t += len(actions)
        return rows


def test_play_until_stops_the_clock_at_the_goal_step():
    sensors, n, reached = play_until(Corridor(), np.zeros((5, 2)), lambda s: s[:, 0] >= 3)
    assert sensors[:, 0].tolist() == [1, 2, 3, 4, 5] and (n, reached) == (3, True)
    assert play_until(Corridor(), np.zeros((5, 2)), lambda s: s[:, 0] > 9)[1:] == (5, False)
    assert play_until(Corridor(), np.zeros((4, 2)))[1:] == (4, False)


def test_play_fragments_by_hand():
    """Fragments of 2 and 3 steps; the policy alternates 1, 0, 1, ...; goal: s >= 7."""
    calls, played = [], []

    def policy(s, last):
        calls.append((int(s[0]), last))
        return 1 if last != 1 else 0

    def hook(k, actions, sensors, start):
        played.append((k, len(actions), sensors[:, 0].tolist(), start))

    frags = [np.zeros((2, 2)), np.ones((3, 2))]
    t, reached = play_fragments(Corridor(), frags, policy, 100, goal=lambda s: s[:, 0] >= 7,
                                on_fragment=hook)
    assert (t, reached) == (7, True)
    assert calls == [(0, -1), (3, 1), (5, 0)]  # s after each fragment, the fragment played last
    assert played == [(1, 3, [1, 2, 3], 0), (0, 2, [4, 5], 3), (1, 2, [6, 7], 5)]  # cut at the goal
    world = Corridor()
    assert play_fragments(world, frags, lambda s, last: 1, 8) == (8, False)  # 3 + 3 + 2 (cut)
    assert world.t == 8


def test_the_limit_cuts_the_last_piece():
    """One rule for every loop (episodes.play, play_fragments, BoxTask.step, gym's play)."""
    piece = np.arange(10).reshape(5, 2)
    assert cut_at_limit(piece, 0, 8).tolist() == piece.tolist()  # fits whole
    assert cut_at_limit(piece, 6, 8).tolist() == piece[:2].tolist()  # cut at the limit
    assert cut_at_limit(piece, 8, 8).shape == (0, 2) == cut_at_limit(piece, 9, 8).shape


def _turn_left_then_forward(task, fs):
    """Q of a policy that turns left after the reset, then drives forward: box 1, 1 m north of
    the robot, is pushed north into region 2."""
    q = np.zeros((BoxTask(task, fs).n_states, len(fs)))
    after_reset = np.arange(len(q)) % (len(fs) + 1) == 0  # last action: none
    q[after_reset, 2] = q[~after_reset, 0] = 1.0
    return q


@pytest.mark.parametrize("to_goal", [False, True])
def test_greedy_record_is_the_learners_own_stepping(to_goal):
    """The record of ``greedy_record`` (episodes.record_fragments) is what stepping BoxTask
    with the greedy policy gives, step for step, with the same random tie-breaks."""
    fs = hand_designed_set()
    task = TaskParams(time_limit_steps=330, last_action=True)
    q = np.random.default_rng(3).integers(0, 2, (BoxTask(task, fs).n_states, len(fs))).astype(float)
    q = _turn_left_then_forward(task, fs) if to_goal else q
    record, reached = greedy_record(task, fs, q, np.random.default_rng(1))
    env, rng = BoxTask(task, fs, sample_every=1), np.random.default_rng(1)
    state, acts, sens = env.reset(), [], []
    while True:
        k = greedy_action(q[state], rng)
        out = env.step(k)
        acts.append(fs.fragments[k][:out.steps])
        sens.append(env.last_sensors)
        state = out.state
        if out.terminal or out.truncated:
            break
    np.testing.assert_array_equal(record.actions, np.concatenate(acts))
    np.testing.assert_array_equal(record.sensors, np.concatenate(sens))
    np.testing.assert_array_equal(record.robot, env.world.pose_samples()[:env.steps])
    assert reached == out.terminal == to_goal and len(record.actions) == env.steps
    assert record.source.tolist() == [-1] * env.steps and record.piece_start.sum() == len(acts)
    if to_goal:  # the record ends at the goal step, the first with box 1 in region 2
        assert np.flatnonzero(record.sensors[:, 0] == 2).tolist() == [env.steps - 1]
        assert env.steps < 330
    else:
        assert env.steps == 330


# ------------------------------------------------------------------ the action sets

def test_the_hand_designed_set_does_what_its_names_say():
    fs = hand_designed_set()
    assert fs.labels == ("forward", "backward", "turn left 90°", "turn right 90°")
    assert fs.lengths.tolist() == [50] * 4
    fwd, back, left, right = (measure_effect(a) for a in fs.fragments)
    assert fwd.forward_m > 0.5 and abs(fwd.sideways_m) < 0.01 and abs(fwd.turn_deg) < 1
    assert back.forward_m < -0.5 and abs(back.turn_deg) < 1
    assert left.turn_deg == pytest.approx(90, abs=15) and left.distance_m < 0.05
    assert right.turn_deg == pytest.approx(-90, abs=15) and right.distance_m < 0.05


def test_kept_set_takes_the_most_played():
    class Trial:
        fragments = [{"id": i, "plays": p, "v": v, "actions": np.full((10, 2), 0.1 * i)}
                     for i, (p, v) in enumerate([(3, 0), (9, 1), (3, 5), (1, 9)])]
    fs = kept_set(Trial(), 3)
    assert fs.sources == (1, 2, 0)  # 9 plays, then 3 plays with more credit, then 3 plays
    assert fs.labels[0] == "I_1 (9 plays)"


# ------------------------------------------------------------------ the command line

def test_cli_at_a_tiny_scale_writes_the_figure_and_the_gifs(tmp_path, capsys):
    out, cache = tmp_path / "out", tmp_path / "cache"
    code = main(["downstream", "--scale", "quick", "--seeds", "1", "--episodes", "3",
                 "--workers", "1", "--out", str(out), "--cache", str(cache)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "| A (discovered) |" in printed and "state = s(t) + last action" in printed
    png = out / "downstream_learning.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    gifs = sorted(out.glob("gif_base_action_*.gif"))
    assert gifs and (out / "gif_downstream_policy.gif").exists()
    assert all(p.read_bytes()[:6] == b"GIF89a" and p.stat().st_size < 1_000_000
               for p in [*gifs, out / "gif_downstream_policy.gif"])
    c = Comparison.load(cache / "comparison_quick_sensor")
    assert c.names[0] == "A (discovered)" and c.success.shape == (4, 1, 3)


@pytest.mark.parametrize("args, must_name", [
    (["--seeds", "0"], "--seeds must be an integer in [1, 1,000], got 0"),
    (["--episodes", "-3"], "--episodes must be an integer in [1, 100,000]"),
    (["--workers", "0"], "--workers must be an integer in [1, "),
    (["--scale", "huge"], "--scale must be one of paper, quick, got 'huge'"),
    (["--seeds", "many"], "invalid int value: 'many'"),
])
def test_cli_bad_input_exits_2_with_one_line(tmp_path, capsys, args, must_name):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as stop:
        raise SystemExit(main(["downstream", *args, "--out", str(out), "--cache", str(tmp_path / "c")]))
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert must_name in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_cli_unwritable_out(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["downstream", "--out", str(blocker / "sub"), "--cache", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert "--out must be a writable folder" in err and len(err.strip().splitlines()) == 1


def test_a_second_run_reads_the_learning_runs_back_and_draws_the_same_bytes(tmp_path):
    """Same sets, task, learner and seeds: the stored comparison is reused, and what it draws
    is byte-identical; other seeds (another key) learn again; a damaged one is moved aside."""
    from dataclasses import replace

    from sandbox.studies.transfer.downstream_run import (_comparisons, _source_trials, plan_downstream,
                                                         run_downstream)
    from sandbox.studies.transfer.sets import build_sets
    plan = plan_downstream("quick", tmp_path / "out", tmp_path / "cache", seeds=1, episodes=3, workers=1)
    said = []
    run_downstream(plan, log=said.append)
    first = {p.name: p.read_bytes() for p in (tmp_path / "out").glob("*.*") if p.suffix != ".json"}
    assert not any(line.startswith("learning runs of state") for line in said)
    said.clear()
    run_downstream(plan, log=said.append)
    assert sum(line.startswith("learning runs of state") for line in said) == 2  # both state readings
    assert {p.name: p.read_bytes() for p in (tmp_path / "out").glob("*.*") if p.suffix != ".json"} == first
    # the cache alone from here (what run_downstream learns or reads back; drawing is checked above)
    two = plan_downstream("quick", tmp_path / "out", tmp_path / "cache", seeds=2, episodes=3, workers=1,
                          replace=True)
    sets, _ = build_sets(*_source_trials(two.scale, two.cache, 1, None), two.scale.random_seed, two.task.world)
    tasks = [replace(two.task, last_action=False), replace(two.task, last_action=True)]
    said.clear()
    _comparisons(two, sets, tasks, said.append)
    assert not any(line.startswith("learning runs of state") for line in said)  # two seeds: another key
    stem = tmp_path / "cache" / "comparison_quick_sensor"
    assert Comparison.load(stem).key and len(Comparison.load(stem).seeds) == 2
    stem.with_name(stem.name + ".npz").write_bytes(b"not a zip")
    said.clear()
    _comparisons(two, sets, tasks, said.append)
    assert sum(line.startswith("learning runs of state") for line in said) == 1  # the damaged one learned again
    assert list((tmp_path / "cache" / "damaged").glob("*comparison_quick_sensor.npz"))
