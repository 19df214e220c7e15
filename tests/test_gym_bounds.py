"""Issue 28: the Gymnasium env's inputs are bounded and typed (sandbox/studies/gym.py)."""

import numpy as np
import pytest

gym = pytest.importorskip("sandbox.studies.gym")


@pytest.mark.parametrize("kwargs, message", [
    (dict(frame_skip=10**12), r"frame_skip must be an integer in \[1, 1,000,000\]"),
    (dict(max_episode_steps=10**20), r"max_episode_steps must be an integer in \[1, 100,000,000\]"),
    (dict(observe_pose="False"), "observe_pose must be True or False, got 'False'"),
    (dict(random_start=1), "random_start must be True or False, got 1"),
    (dict(task="box_to_region", target_box=99), r"target_box must be an integer in \[0, 2\], got 99"),
    (dict(task="box_to_region", target_box=True), r"target_box must be an integer in \[0, 2\], got True"),
], ids=lambda v: next(iter(v)) if isinstance(v, dict) else None)
def test_the_env_refuses_what_it_cannot_mean(kwargs, message):
    """frame_skip = 10**12 was a MemoryError; 'False' was read as True; box 99 was accepted."""
    with pytest.raises(ValueError, match=message):
        gym.BoxPushEnv(**kwargs)


def test_a_vector_env_is_bounded():
    """num_envs = 10**5 died with SIGSEGV."""
    with pytest.raises(ValueError, match=r"num_envs must be an integer in \[1, 1,024\], got 100000"):
        gym.make_vector_env(10**5)


@pytest.mark.parametrize("options, message", [
    ([1], "options must be a dict"),
    ({"forget": True}, "options has unknown keys 'forget'"),
    ({"forget_seen": "yes"}, r"options\['forget_seen'\] must be True or False"),
])
def test_reset_options_are_checked(options, message):
    """reset(options=[1]) was an AttributeError; unknown keys were accepted silently."""
    env = gym.BoxPushEnv()
    with pytest.raises(ValueError, match=message):
        env.reset(options=options)
    env.reset(options={"forget_seen": True})  # the one option still works


def test_a_bool_array_is_not_a_wheel_command():
    env = gym.BoxPushEnv()
    env.reset(seed=0)
    for bad in (np.array([True, False]), ["a", "b"]):
        with pytest.raises(ValueError, match="must hold real numbers"):
            env.step(bad)
    with pytest.raises(ValueError, match="actions must hold real numbers"):
        env.play(np.ones((3, 2), dtype=bool))
    assert env.step(np.array([1, 0]))[4]["steps"] == 1  # integers are numbers
