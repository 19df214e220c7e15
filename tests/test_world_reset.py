"""World.reset_in_place, the cheap reset (issue 29): what it keeps equal to a fresh space.

Finding: it starts every episode in exactly the state ``reset()`` builds, but it is not
bit-identical over whole episodes (the space's broad-phase tree of the last episode orders
later contacts differently). It is reproducible: the same episodes give the same results.
"""

import numpy as np
import pytest

from sandbox.experiment import DEFAULT_SETTING, setting
from sandbox.world import StartPose, World

PARAMS = setting(DEFAULT_SETTING).world()


def _episodes(n, seed=2, steps=3000):
    """n episodes of random constant-command pieces of 10-50 steps (f_rnd-like)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        pieces, total = [], 0
        while total < steps:
            length = int(rng.integers(10, 51))
            pieces.append(np.repeat(rng.uniform(-1, 1, (1, 2)), length, axis=0))
            total += length
        out.append(np.concatenate(pieces)[:steps])
    return out


def _play(world, episodes, cheap):
    trajectories = []
    for a in episodes:
        s0 = world.reset_in_place() if cheap else world.reset()
        sensors = world.run(a)
        trajectories.append((s0, sensors, world.pose_samples(), world.box_samples()))
    return trajectories


def _same(t, u):
    return all(np.array_equal(x, y) for x, y in zip(t, u))


def test_cheap_reset_restores_the_built_start_exactly():
    world, fresh = World(PARAMS), World(PARAMS)
    world.run(np.tile([1.0, 0.6], (400, 1)))  # push something somewhere
    s0 = world.reset_in_place()
    assert np.array_equal(s0, fresh.sensors())
    assert world.robot_pose() == fresh.robot_pose()
    assert np.array_equal(world.box_positions(), fresh.box_positions())
    assert np.array_equal(world.box_angles(), fresh.box_angles())
    for a, b in zip((world.robot, *world.boxes, *world._tracks), (fresh.robot, *fresh.boxes, *fresh._tracks)):
        assert (a.position, a.angle, a.velocity, a.angular_velocity) == \
            (b.position, b.angle, b.velocity, b.angular_velocity)
    assert [j.impulse for j in world.space.constraints] == [0.0] * len(world.space.constraints)
    assert world.steps == 0


def test_cheap_reset_is_not_bit_identical_to_a_fresh_space():
    """40 random 60 s episodes, compared step by step (sensors and every pose every 10
    steps): some end elsewhere. The count is exact for this pymunk / Chipmunk."""
    episodes = _episodes(40)
    fresh = _play(World(PARAMS, sample_every=10), episodes, cheap=False)
    cheap = _play(World(PARAMS, sample_every=10), episodes, cheap=True)
    same = [_same(f, c) for f, c in zip(fresh, cheap)]
    assert same[0]  # the first episode follows a build: nothing differs
    assert 0 < same.count(False) < 40
    differ = next(i for i, s in enumerate(same) if not s)
    assert np.abs(fresh[differ][3] - cheap[differ][3]).max() > 0  # the poses, not only a label


def test_cheap_reset_is_reproducible():
    episodes = _episodes(15, seed=5)
    one = _play(World(PARAMS, sample_every=10), episodes, cheap=True)
    two = _play(World(PARAMS, sample_every=10), episodes, cheap=True)
    assert all(_same(a, b) for a, b in zip(one, two))


def test_cheap_reset_to_a_given_start():
    world = World(PARAMS)
    world.run(np.tile([0.8, 1.0], (300, 1)))
    start = StartPose((4.8, 5.1, 2.0), ((5.1, 6.1), (4.0, 4.6), (6.0, 4.4)))
    s0 = world.reset_in_place(start)
    assert world.robot_pose() == pytest.approx((4.8, 5.1, 2.0), abs=1e-12)
    assert np.allclose(world.box_positions(), [(5.1, 6.1), (4.0, 4.6), (6.0, 4.4)], atol=1e-12)
    assert list(s0) == [5, 5, 5]
    # the robot drives along its new heading (2 rad): it moves north-west
    world.run(np.tile([0.5, 0.5], (50, 1)))
    x, y, _ = world.robot_pose()
    assert x < 4.8 and y > 5.1
