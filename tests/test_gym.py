"""Tests of ``sandbox/studies/gym.py``: the Gymnasium face of the world (optional extra).

Skipped when gymnasium is not installed, so the core suite runs without it. Expected values
are computed here from ``WorldParams`` or read from ``World`` itself, never copied from a run.

Run:  cd /work/main && /tmp/venv/bin/python -m pytest tests/test_gym.py -q
"""

from __future__ import annotations

import importlib
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # so plain `pytest` works too

from gymnasium.utils.env_checker import check_env  # noqa: E402

from sandbox.studies import gym as sgym  # noqa: E402
from sandbox.fragments import ActionFragment  # noqa: E402
from sandbox.render import render_rgb  # noqa: E402
from sandbox.world import World, WorldParams, region_of  # noqa: E402

P = WorldParams()
FORWARD = np.ones(2, dtype=np.float32)
WRAPPER_NOTE = "is different from the unwrapped version"  # check_env's note on any wrapper


def checked(env) -> list[str]:
    """Run check_env on env; return the messages of every warning it raised."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    return [str(w.message) for w in caught]


def fragments(lengths=(10, 25, 40), seed=0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1, 1, (n, 2)) for n in lengths]


# ----------------------------------------------------------------------------- the API
@pytest.mark.parametrize("kwargs", [{}, {"observe_pose": True},
                                    {"observe_pose": True, "task": "box_to_region"},
                                    {"task": "novelty", "random_start": True, "frame_skip": 3}])
def test_check_env_passes_without_a_warning(kwargs):
    """gymnasium's own checker, through gymnasium.make so that it has a spec and also checks
    the rgb_array render mode: no error and no warning."""
    env = gymnasium.make(sgym.ENV_ID, **kwargs).unwrapped
    assert isinstance(env, sgym.BoxPushEnv)
    assert checked(env) == []


def test_check_env_passes_on_the_fragment_wrapper():
    """The only warning is check_env's generic note that it was given a wrapper; the wrapper
    can also be rebuilt from its spec (gymnasium.make(env.spec))."""
    env = sgym.FragmentActions(gymnasium.make(sgym.ENV_ID, observe_pose=True), fragments())
    messages = checked(env)
    assert all(WRAPPER_NOTE in m for m in messages), messages
    remade = gymnasium.make(env.spec)
    assert isinstance(remade, sgym.FragmentActions)
    assert all(np.array_equal(a, b) for a, b in zip(remade.fragments, env.fragments))


def test_spaces():
    env = sgym.BoxPushEnv()
    assert env.action_space == gymnasium.spaces.Box(-1, 1, (2,), np.float32)
    assert env.observation_space == gymnasium.spaces.MultiDiscrete([9, 9, 9])
    env = sgym.BoxPushEnv(observe_pose=True)
    assert set(env.observation_space.spaces) == {"regions", "pose"}
    pose = env.observation_space["pose"]
    assert pose.shape == (4,) and pose.dtype == np.float32
    np.testing.assert_array_equal(pose.low, [0, 0, -1, -1])
    np.testing.assert_array_equal(pose.high, [P.field_size, P.field_size, 1, 1])


def test_registered_once_and_reimport_is_silent():
    assert sgym.ENV_ID in gymnasium.registry
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.reload(sgym)
    env = gymnasium.make(sgym.ENV_ID)
    assert env.spec.max_episode_steps is None  # exploration: no time limit by default


def test_the_core_package_never_imports_gymnasium():
    """The floors: only sandbox/studies/gym.py imports gymnasium."""
    code = ("import sys, sandbox.cli, sandbox.reproduce, sandbox.plots, sandbox.render, "
            "sandbox.experiment, sandbox.analysis, sandbox.store, sandbox.widgets, sandbox.bench, "
            "sandbox.gifs; "
            "print('gymnasium' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[1], check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("kwargs", [{"render_mode": "human"}, {"frame_skip": 0},
                                    {"task": "push"}, {"max_episode_steps": 0},
                                    {"task": "box_to_region", "target_box": 3},
                                    {"task": "box_to_region", "target_region": 10},
                                    {"task": "box_to_region", "target_region": 5},  # start region
                                    {"heading_jitter": 4.0}, {"render_size": 8}])
def test_bad_options_raise(kwargs):
    with pytest.raises(ValueError):
        sgym.BoxPushEnv(**kwargs)


# ----------------------------------------------------------------------------- reset and seeds
def test_reset_is_the_papers_fixed_start_whatever_the_seed():
    env, world = sgym.BoxPushEnv(observe_pose=True), World(P)
    for seed in (None, 0, 1, 12345):
        obs, info = env.reset(seed=seed)
        np.testing.assert_array_equal(obs["regions"], world.sensors() - 1)
        np.testing.assert_array_equal(info["robot_pose"], world.robot_pose())
        np.testing.assert_array_equal(info["box_positions"], world.box_positions())
        np.testing.assert_array_equal(info["sensors"], world.sensors())
        assert info["steps"] == info["episode_steps"] == 0


def rollout(env, seed: int, steps: int = 120) -> list:
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append((obs, reward, terminated, truncated))
    return out


def test_seeded_rollouts_are_identical_step_by_step():
    a = rollout(sgym.BoxPushEnv(observe_pose=True, random_start=True, task="novelty"), 7)
    b = rollout(sgym.BoxPushEnv(observe_pose=True, random_start=True, task="novelty"), 7)
    for x, y in zip(a, b):
        assert gymnasium.utils.env_checker.data_equivalence(x, y, exact=True)


def test_random_start_draws_the_heading_from_the_seed():
    env = sgym.BoxPushEnv(observe_pose=True, random_start=True, heading_jitter=1.0)
    start = {seed: env.reset(seed=seed)[1]["robot_pose"] for seed in (1, 2, 3)}
    again = env.reset(seed=2)[1]["robot_pose"]
    np.testing.assert_array_equal(again, start[2])
    headings = [pose[2] for pose in start.values()]
    assert len(set(headings)) == 3 and all(abs(h) <= 1.0 for h in headings)
    for pose in start.values():  # only the heading moves
        np.testing.assert_array_equal(pose[:2], [P.field_size / 2, P.field_size / 2])
    # the same draw as gymnasium's seeded generator gives
    expected = np.random.Generator(np.random.PCG64(2)).uniform(-1.0, 1.0)
    assert start[2][2] == pytest.approx(expected, abs=1e-12)


def test_random_start_heading_is_driven():
    """Full forward from a random heading goes along that heading."""
    env = sgym.BoxPushEnv(random_start=True)
    _, info = env.reset(seed=5)
    x0, y0, h = info["robot_pose"]
    for _ in range(10):
        _, _, _, _, info = env.step(FORWARD)
    d = info["robot_pose"][:2] - (x0, y0)
    assert np.linalg.norm(d) > 0.05
    assert math.atan2(d[1], d[0]) == pytest.approx(h, abs=0.02)


# --------------------------------------------------------------------- observations, physics
def test_observation_is_the_world_sensor_minus_one():
    env = sgym.BoxPushEnv(observe_pose=True)
    env.reset(seed=0)
    env.action_space.seed(0)
    for t in range(200):
        if t == 100:  # make a region change happen
            env.unwrapped.world.boxes[1].position = (1.0, 1.0)
        obs, *_, info = env.step(env.action_space.sample())
        world = env.unwrapped.world
        np.testing.assert_array_equal(obs["regions"], world.sensors() - 1)
        np.testing.assert_array_equal(obs["regions"], region_of(world.box_positions(), P) - 1)
        x, y, h = world.robot_pose()
        np.testing.assert_allclose(obs["pose"], [x, y, math.cos(h), math.sin(h)], rtol=1e-6)
        assert info["episode_steps"] == t + 1
    assert obs["regions"][1] == 7 - 1  # (1, 1) is in region 7, the south-west corner


def test_full_forward_for_50_steps_moves_east_as_the_params_predict():
    """A ramp at a = 2 F_max / m up to v_max, then cruising: d = v_max (T - t_ramp / 2)."""
    env = sgym.BoxPushEnv()
    _, info = env.reset()
    x0, y0, _ = info["robot_pose"]
    for _ in range(50):
        _, _, _, _, info = env.step(FORWARD)
    x, y, heading = info["robot_pose"]
    T = 50 * P.dt
    t_ramp = P.robot_mass * P.max_wheel_speed / (2 * P.wheel_max_force)
    assert t_ramp < T
    assert abs((x - x0) - P.max_wheel_speed * (T - t_ramp / 2)) <= P.max_wheel_speed * P.dt
    assert abs(y - y0) < 1e-6 and abs(heading) < 1e-6


def test_frame_skip_holds_the_action_for_several_physics_steps():
    a, b = sgym.BoxPushEnv(frame_skip=5, observe_pose=True), sgym.BoxPushEnv(observe_pose=True)
    a.reset(), b.reset()
    action = np.array([0.7, -0.2], dtype=np.float32)
    for _ in range(4):
        obs_a, *_, info = a.step(action)
        assert info["steps"] == 5
    for _ in range(20):
        obs_b, *_ = b.step(action)
    np.testing.assert_array_equal(obs_a["pose"], obs_b["pose"])
    assert a.metadata["render_fps"] == pytest.approx(1 / (5 * P.dt))


def test_out_of_range_actions_raise():
    env = sgym.BoxPushEnv()
    env.reset()
    with pytest.raises(ValueError):
        env.step(np.array([1.5, 0.0], dtype=np.float32))
    with pytest.raises(ValueError):
        env.step(np.zeros(3, dtype=np.float32))


# --------------------------------------------------------------------- episode length, tasks
def test_no_truncation_by_default_and_max_episode_steps_counts_physics_steps():
    env = sgym.BoxPushEnv()
    env.reset()
    assert not any(env.step(FORWARD)[3] for _ in range(300))
    env = sgym.BoxPushEnv(max_episode_steps=10, frame_skip=3)
    env.reset()
    played = [env.step(FORWARD)[3:] for _ in range(4)]
    assert [t for t, _ in played] == [False, False, False, True]
    assert [i["steps"] for _, i in played] == [3, 3, 3, 1]  # the last hold is cut at the limit
    assert played[-1][1]["episode_steps"] == 10


def test_timelimit_from_make_counts_env_steps():
    env = gymnasium.make(sgym.ENV_ID, max_episode_steps=5)
    env.reset(seed=0)
    assert [env.step(FORWARD)[3] for _ in range(5)] == [False] * 4 + [True]


def test_box_to_region_terminates_when_the_box_is_teleported_there():
    env = sgym.BoxPushEnv(task="box_to_region", target_box=0, target_region=2)
    env.reset()
    _, reward, terminated, _, _ = env.step(np.zeros(2, np.float32))
    assert (reward, terminated) == (0.0, False)
    # the centre of region 2 (north row, middle column)
    s = P.region_size
    env.unwrapped.world.boxes[0].position = (1.5 * s, P.field_size - 0.5 * s)
    obs, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    assert (reward, terminated, truncated) == (1.0, True, False)
    assert obs[0] == 2 - 1 and info["sensors"][0] == 2


def test_box_to_region_terminates_when_the_robot_pushes_the_box():
    """A box straight ahead (bearing 0) is pushed east from region 5 into region 6."""
    params = WorldParams(box_start_angles_deg=(0.0, 120.0, 240.0))
    env = sgym.BoxPushEnv(params=params, task="box_to_region", target_box=0, target_region=6)
    env.reset()
    rewards = []
    for t in range(300):
        obs, reward, terminated, _, info = env.step(FORWARD)
        rewards.append(reward)
        if terminated:
            break
    assert terminated and rewards[-1] == 1.0 and sum(rewards) == 1.0
    assert info["box_positions"][0, 0] >= 2 * params.region_size  # its centre crossed x = 2L/3
    # it needed at least the gap between the robot's nose and the box plus the way to the line
    gap = params.box_start_radius - params.robot_length / 2 - params.box_size / 2
    way = 2 * params.region_size - (params.field_size / 2 + params.box_start_radius)
    assert (t + 1) * params.dt * params.max_wheel_speed >= gap + way


def test_novelty_rewards_each_new_sensor_value_once_in_the_envs_lifetime():
    env = sgym.BoxPushEnv(task="novelty")
    env.reset()
    zero = np.zeros(2, np.float32)
    assert env.step(zero)[1] == 0.0  # the start state is seen at the reset
    box = env.unwrapped.world.boxes[2]
    box.position = (1.0, 1.0)  # region 7: s = (5, 5, 7), new
    assert env.step(zero)[1:3] == (1.0, False)
    assert env.step(zero)[1] == 0.0  # still (5, 5, 7): seen
    env.reset()
    box = env.unwrapped.world.boxes[2]
    box.position = (1.0, 1.0)
    assert env.step(zero)[1] == 0.0  # seen before the reset: memory survives it
    env.reset(options={"forget_seen": True})
    env.unwrapped.world.boxes[2].position = (1.0, 1.0)
    assert env.step(zero)[1] == 1.0


# ----------------------------------------------------------------------------- render
def test_render_is_the_projects_picture():
    env = sgym.BoxPushEnv(render_mode="rgb_array")
    env.reset()
    for _ in range(30):
        env.step(np.array([1.0, 0.3], np.float32))
    for _ in range(2):  # the reused renderer draws the same picture every time
        image = env.render()
        assert image.shape == (400, 400, 3) and image.dtype == np.uint8
        w = env.unwrapped.world
        boxes = np.column_stack([w.box_positions(), w.box_angles()])
        expected = render_rgb(P, w.robot_pose(), boxes, sensors=w.sensors())
        np.testing.assert_array_equal(image, expected)
    assert sgym.BoxPushEnv(render_mode="rgb_array", render_size=64).render().shape == (64, 64, 3)
    env.close()


def test_render_without_a_mode_warns_and_returns_none():
    env = sgym.BoxPushEnv()
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


# ----------------------------------------------------------------------------- FragmentActions
def test_fragment_actions_play_exactly_the_fragment():
    frags = fragments()
    env = sgym.FragmentActions(sgym.BoxPushEnv(observe_pose=True), frags)
    ref = sgym.BoxPushEnv(observe_pose=True)
    assert env.action_space == gymnasium.spaces.Discrete(len(frags))
    assert env.observation_space == ref.observation_space
    env.reset(seed=0), ref.reset(seed=0)
    for k in (2, 0, 1, 1):
        before = env.unwrapped.world.steps
        obs, reward, terminated, truncated, info = env.step(k)
        assert info["steps"] == len(frags[k]) == env.unwrapped.world.steps - before
        for row in frags[k]:  # the same rows, one env step each
            ref_obs, *_ = ref.step(row.astype(np.float32))
        np.testing.assert_allclose(obs["pose"], ref_obs["pose"], atol=1e-5)  # float32 actions
        np.testing.assert_array_equal(obs["regions"], ref_obs["regions"])
        assert (reward, terminated, truncated) == (0.0, False, False)
    np.testing.assert_array_equal(env.unwrapped.world.sensors() - 1, obs["regions"])


def test_fragment_actions_is_the_same_as_playing_the_piece_in_the_world():
    frags = fragments()
    env, world = sgym.FragmentActions(sgym.BoxPushEnv(), frags), World(P)
    env.reset()
    for k in (1, 2, 0):
        obs, *_ = env.step(np.int64(k))
        sensors = world.run(frags[k])
        np.testing.assert_array_equal(obs, sensors[-1] - 1)
        assert env.unwrapped.world.robot_pose() == world.robot_pose()


def test_fragment_actions_accept_fragment_objects_and_action_sets():
    frags = fragments((12, 7))

    class ActionSet:  # a base action set: anything with .actions
        actions = frags

    class Result:  # a TrialResult: .fragments as dicts
        fragments = [{"id": 3, "actions": frags[0]}, {"id": 9, "actions": frags[1]}]

    class Group:  # one base action: its representative fragment in .actions
        def __init__(self, actions):
            self.actions = actions

    class Groups:  # a set of base actions, iterable like actions.BaseActionSet
        def __iter__(self):
            return iter([Group(f) for f in frags])

    objects = [ActionFragment(np.full((len(f), 3), 5), f) for f in frags]
    stacked = np.stack([frags[1][:7], frags[1]])  # (K, l, 2)
    for source in (frags, objects, ActionSet(), Result(), Groups(), stacked):
        env = sgym.FragmentActions(sgym.BoxPushEnv(), source)
        assert env.action_space.n == 2
        env.reset()
        assert env.step(1)[4]["steps"] == 7
    for bad in ([], [np.zeros((0, 2))], [np.full((3, 2), 2.0)], [np.zeros((3, 3))], frags[0]):
        with pytest.raises((ValueError, TypeError)):
            sgym.FragmentActions(sgym.BoxPushEnv(), bad)


def test_fragment_actions_take_the_fragment_set_downstream_learns_with():
    from sandbox.studies.actions import FragmentSet
    from sandbox.studies.transfer.sets import random_set

    assert type(random_set(2, np.random.default_rng(0))) is FragmentSet  # one type for gym and downstream
    fs = FragmentSet("two", ("short", "long"), fragments((7, 12)))
    env = sgym.FragmentActions(sgym.BoxPushEnv(), fs)
    assert env.fragment_set is fs and env.fragments is fs.fragments
    env.reset()
    assert [env.step(k)[4]["steps"] for k in (1, 0)] == [12, 7]


def test_fragment_actions_sum_rewards_and_respect_the_episode_limit():
    env = sgym.FragmentActions(sgym.BoxPushEnv(task="novelty", max_episode_steps=50),
                               [np.ones((30, 2))])
    env.reset()
    env.unwrapped.world.boxes[0].position = (1.0, 1.0)  # the first piece finds s = (7, 5, 5)
    _, reward, _, truncated, info = env.step(0)
    assert (reward, truncated, info["steps"]) == (1.0, False, 30)
    _, _, _, truncated, info = env.step(0)
    assert (truncated, info["steps"], info["episode_steps"]) == (True, 20, 50)
    with pytest.raises(ValueError):
        env.step(1)


def test_fragment_actions_refuse_wrappers_they_would_bypass():
    with pytest.raises(TypeError, match="TimeLimit"):
        sgym.FragmentActions(gymnasium.make(sgym.ENV_ID, max_episode_steps=10), fragments())
    with pytest.raises(TypeError):
        sgym.FragmentActions(gymnasium.make("CartPole-v1"), fragments())
    inner = sgym.FragmentActions(sgym.BoxPushEnv(), fragments())
    outside = gymnasium.wrappers.TimeLimit(inner, 2)
    outside.reset()
    assert [outside.step(0)[3] for _ in range(2)] == [False, True]  # counts fragments


def test_make_vec_through_the_vector_entry_point_steps_like_single_envs():
    vec = gymnasium.make_vec(sgym.ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    single = sgym.BoxPushEnv()
    obs, _ = vec.reset(seed=0)
    first, _ = single.reset(seed=0)
    assert obs.shape == (2, 3) and (obs == first).all()
    actions = np.array([[1.0, 1.0], [-1.0, 1.0]], dtype=np.float32)
    for _ in range(50):
        obs, *_ = vec.step(actions)
    for _ in range(50):
        alone, *_ = single.step(actions[0])
    np.testing.assert_array_equal(obs[0], alone)
    assert vec.unwrapped.envs[1].unwrapped.world.robot_pose()[2] != single.world.robot_pose()[2]
    vec.close()


def test_flatten_observation_turns_the_pose_dict_into_one_box_for_an_mlp_policy():
    """What the README tells Stable-Baselines3 users with observe_pose=True (MlpPolicy needs a Box)."""
    from gymnasium.wrappers import FlattenObservation
    env = FlattenObservation(gymnasium.make(sgym.ENV_ID, observe_pose=True))
    assert isinstance(env.observation_space, gymnasium.spaces.Box)
    assert env.observation_space.shape == (4 + 3 * 9,)  # x, y, cos, sin, then one-hot regions
    obs, _ = env.reset(seed=0)
    assert obs[:2] == pytest.approx([5.0, 5.0]) and obs[2:4] == pytest.approx([1.0, 0.0])
    assert obs[4:].reshape(3, 9).sum(axis=1).tolist() == [1, 1, 1]
