"""Golden digests of the learners' environments, taken on the code before the environments were
made one (issue 27, section 2): the paper-sensor task of the downstream study (s(t), and s(t) +
last action), the transfer study's pose task (a box task and novelty), protocol 2's varied starts
on the cheap reset, and one quick learning run of each learner. Every stored result of those
studies (runs/downstream, runs/transfer, runs/transfer2) was computed by that code: while these
digests hold, the same seeds give the same numbers, bit for bit, and the stores stay valid.

Each digest is the sha256 of what a seeded random policy saw over a few hundred actions:
the states, rewards, durations tau (s), terminal and truncated flags, physics steps, time since
the reset (s) and the world's s(t) after every action. A digest that changes means a result
changes: find out why before touching the numbers here.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from sandbox.studies.actions import FragmentSet
from sandbox.studies.transfer.learner import BudgetParams, LearnerParams, tabular_run
from sandbox.studies.transfer.pose_task import PoseTask
from sandbox.studies.transfer.sensor_comparison import compare
from sandbox.studies.transfer.sensor_task import BoxTask, TaskParams
from sandbox.studies.transfer.sets import hand_designed_set, random_set
from sandbox.studies.transfer.tasks import TransferTask
from sandbox.studies.transfer.varied import StartDistribution, VariedPoseTask, varied_run

ACTIONS = 300  # actions of the seeded random policy per environment


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


@pytest.fixture(scope="module")
def fragments() -> FragmentSet:
    """The hand-designed set (long pushes: the goal is reached now and then) and six f_rnd."""
    hand, rnd = hand_designed_set(), random_set(6, np.random.default_rng(3))
    return FragmentSet("golden", hand.labels + rnd.labels, hand.fragments + rnd.fragments)


def _play(env, rng: np.random.Generator, reset, n: int = ACTIONS) -> tuple[str, dict]:
    """``n`` uniformly random actions; ``reset(episode)`` starts each episode (its state is
    recorded with reward nan). Returns the digest and the counts of goal steps and cuts."""
    states, rewards, durations, terminal, truncated, steps, times, sensors = ([] for _ in range(8))

    def record(state, reward, duration, term, trunc, played, time_s):
        states.append(state), rewards.append(reward), durations.append(duration)
        terminal.append(term), truncated.append(trunc), steps.append(played), times.append(time_s)
        sensors.append(np.asarray(env.world.sensors(), dtype=np.int64))

    episode = 0
    record(reset(episode), np.nan, 0.0, False, False, 0, 0.0)
    for _ in range(n):
        o = env.step(int(rng.integers(env.n_actions)))
        record(o.state, o.reward, o.duration, o.terminal, o.truncated, o.steps, o.time_s)
        if o.terminal or o.truncated:
            episode += 1
            record(reset(episode), np.nan, 0.0, False, False, 0, 0.0)
    digest = _digest(np.array(states, np.int64), np.array(rewards), np.array(durations),
                     np.array(terminal), np.array(truncated), np.array(steps, np.int64),
                     np.array(times), np.array(sensors))
    return digest, {"goals": int(sum(terminal)), "cuts": int(sum(truncated)), "episodes": episode}


def _box(limit: int = 400) -> TransferTask:
    return TransferTask("golden-box1-north", "box", 0, 2, time_limit_steps=limit)


GOLDEN = {
    "box_sensor": "b7f02375d419c46df874b99d2d93be162e9b19c0f8ae746c8408ce37a7c1c838",
    "box_sensor_last": "b663a9fe4c2c436f934e4511627081299ece74843c8acf6fbb981fe4ab8cbc87",
    "pose_box": "3c609d88e60e2937052b696e48aed3bca60b1f9cec8b1b2e29a0fa6d346c207f",
    "pose_novelty": "aa4f6d39f41691051349763ebfd037da310ad06062df7694727f42511efeafe2",
    "varied_box": "8809e3eb32bd05511de6bc0b6a137808e19d611e34962d481982447a334491a1",
    "compare": "58b795384dd3b9175d55f396af4d8841e434b61933bbd6a95e5f3edf33217bbe",
    "tabular_run": "35fec3bde4efbf3517a5ac7233676f27f88bc7a7d7028532fddb52171ecb9297",
    "varied_run": "a81767ff983e1746e9cbde8dcf25c2f7fd96c56d4d6d01a1d5b4a80500a9f94f",
    "gym_box": "34705e54a55bb4607c460cabbc222727089810c02c331e1259fe6cbb0f23495a",
    "gym_novelty": "87996a1b83f442ff808971761a4fd3e2e2337a353afaf115f9cbe3956afcb752",
}


@pytest.mark.parametrize("last_action, name", [(False, "box_sensor"), (True, "box_sensor_last")])
def test_the_paper_sensor_task_plays_as_it_did(fragments, last_action, name):
    env = BoxTask(TaskParams(time_limit_steps=400, last_action=last_action), fragments)
    digest, counts = _play(env, np.random.default_rng(11), lambda e: env.reset())
    assert counts["goals"] > 0 and counts["cuts"] > 0  # both ends of an episode are covered
    assert digest == GOLDEN[name]


def test_the_pose_task_plays_a_box_task_as_it_did(fragments):
    env = PoseTask(_box(), fragments)
    # every third episode is cut shorter by the caller (a training budget's last episode)
    digest, counts = _play(env, np.random.default_rng(12),
                           lambda e: env.reset(250 if e % 3 == 2 else None))
    assert counts["goals"] > 0 and counts["cuts"] > 0
    assert digest == GOLDEN["pose_box"]


def test_the_pose_task_plays_novelty_as_it_did(fragments):
    env = PoseTask(TransferTask("golden-novelty", "novelty", time_limit_steps=400), fragments)
    digest, counts = _play(env, np.random.default_rng(13), lambda e: env.reset())
    assert counts["goals"] == 0 and counts["cuts"] > 0  # novelty never ends at a goal
    assert digest == GOLDEN["pose_novelty"]


def test_the_varied_task_draws_its_starts_as_it_did(fragments):
    starts, draws = StartDistribution(), np.random.default_rng([29, 2, 5])
    evals = [starts.draw(draws, PoseTask(_box(), fragments).params) for _ in range(2)]
    env = VariedPoseTask(_box(), fragments, starts, np.random.default_rng([29, 1, 5]), evals)

    def reset(episode):  # every fourth episode from an evaluation start, in turn
        env.evaluating = episode % 4 == 3
        return env.reset()

    digest, counts = _play(env, np.random.default_rng(14), reset)
    assert counts["goals"] > 0 and counts["cuts"] > 0
    assert digest == GOLDEN["varied_box"]


def test_a_quick_comparison_learns_as_it_did(fragments):
    sets = [hand_designed_set(), fragments]
    c = compare(sets, TaskParams(time_limit_steps=1500),
                LearnerParams(episodes=8, eval_every=4, eval_episodes=2), range(2), workers=1)
    assert c.success.sum() > 0  # the goal was reached: Q holds more than zeros
    digest = _digest(c.k, c.seeds, c.success, c.time_s, c.eval_at, c.eval_success, c.eval_time_s,
                     *[q for row in c.q for q in row], np.frombuffer(c.key.encode(), np.uint8))
    assert digest == GOLDEN["compare"]


QUICK = BudgetParams(budget_s=600.0, eval_every_s=200.0, eval_episodes=1)


def test_a_quick_tabular_run_learns_as_it_did():
    run, q = tabular_run(PoseTask(_box(1500), hand_designed_set()), QUICK, np.random.default_rng(15))
    assert run.scores.max() > 0 and np.any(q)
    assert _digest(run.points_s, run.at_s, run.scores, np.int64(run.episodes), q) == GOLDEN["tabular_run"]


def test_a_quick_varied_run_learns_as_it_did():
    hand, starts, draws = hand_designed_set(), StartDistribution(), np.random.default_rng([29, 2, 6])
    evals = [starts.draw(draws, PoseTask(_box(), hand).params) for _ in range(2)]
    novelty = TransferTask("golden-novelty", "novelty", time_limit_steps=1500)
    env = VariedPoseTask(novelty, hand, starts, np.random.default_rng([29, 1, 6]), evals)
    run = varied_run(env, QUICK, np.random.default_rng(16))
    assert run.scores.max() > 0
    assert _digest(run.points_s, run.at_s, run.scores, np.int64(run.episodes)) == GOLDEN["varied_run"]


@pytest.mark.parametrize("kwargs, name", [
    ({"task": "box_to_region", "observe_pose": True, "max_episode_steps": 400}, "gym_box"),
    ({"task": "novelty", "max_episode_steps": 400, "random_start": True}, "gym_novelty")])
def test_the_gymnasium_env_plays_as_it_did(fragments, kwargs, name):
    """BoxPushEnv (extra gym) played whole fragments through FragmentActions, and wheel commands
    step by step (frame_skip 5) in between."""
    pytest.importorskip("gymnasium")
    from sandbox.studies.gym import BoxPushEnv, FragmentActions

    raw = BoxPushEnv(frame_skip=5, **kwargs)
    env, rng = FragmentActions(raw, fragments), np.random.default_rng(17)
    rows, ends = [], 0
    obs, info = env.reset(seed=3)
    for i in range(ACTIONS):
        if i % 5 == 4:
            obs, reward, term, trunc, info = raw.step(rng.uniform(-1, 1, 2))
        else:
            obs, reward, term, trunc, info = env.step(int(rng.integers(len(fragments))))
        pose = obs["pose"] if isinstance(obs, dict) else np.zeros(4, np.float32)
        regions = obs["regions"] if isinstance(obs, dict) else obs
        rows.append(np.concatenate([np.asarray(regions, float), pose.astype(float),
                                    [reward, term, trunc, info["steps"], info["episode_steps"]],
                                    info["robot_pose"], info["sensors"]]))
        if term or trunc:
            ends += 1
            obs, info = env.reset(options={"forget_seen": bool(ends % 2)})
    assert ends > 0
    assert _digest(np.array(rows)) == GOLDEN[name]


def test_the_tabular_studies_run_without_gymnasium():
    """gymnasium is an optional extra: the one environment, the paper-sensor task and the pose
    task import and play in a process where it cannot be imported."""
    import subprocess
    import sys
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import numpy as np\n"
        "from sandbox.studies.env import TaskEnv\n"
        "from sandbox.studies.transfer.sensor_task import BoxTask, TaskParams\n"
        "from sandbox.studies.transfer.sets import hand_designed_set\n"
        "from sandbox.studies.transfer.pose_task import PoseTask\n"
        "from sandbox.studies.transfer.tasks import NOVELTY\n"
        "import sandbox.studies.transfer, sandbox.cli\n"
        "hand = hand_designed_set()\n"
        "for env in (BoxTask(TaskParams(), hand), PoseTask(NOVELTY, hand)):\n"
        "    env.reset(); assert env.step(0).steps == 50\n"
        "assert 'sandbox.studies.gym' not in sys.modules\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
