"""Physics tests of ``sandbox/world.py`` (section 3.1 of the paper: a differential-drive robot
pushing three boxes on a 10 m x 10 m field cut into 3 x 3 sensor regions).

Every expected value is computed here from ``WorldParams`` with the formula named in the test's
docstring, never copied from a run. Helpers at the top build scenarios through pymunk's public
API (``body.position``, ``body.velocity``, ...).

Run:  cd /work/main && /tmp/venv/bin/python -m pytest tests/test_world.py -q
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # so plain `pytest` works too

from sandbox.world import World, WorldParams, region_of  # noqa: E402

P = WorldParams()
KEYPAD = np.array([[1, 2, 3],  # north row (the phone keypad of Fig 4b)
                   [4, 5, 6],
                   [7, 8, 9]])  # south row


# ---------------------------------------------------------------------------------- helpers
def n_steps(seconds: float, p: WorldParams = P) -> int:
    return int(round(seconds / p.dt))


def drive(world: World, command, steps: int) -> np.ndarray:
    """Hold one (left, right) command for ``steps`` steps; return the sensors."""
    return world.run(np.tile(np.asarray(command, dtype=float), (steps, 1)))


def park_boxes(world: World) -> None:
    """Move the boxes to the field's corners, out of the robot's way (robot tests only)."""
    L, m = world.params.field_size, 1.0
    spots = [(m, m), (m, L - m), (L - m, L - m), (L - m, m)]
    for box, spot in zip(world.boxes, spots):
        box.position = spot


def unit(theta: float) -> tuple[np.ndarray, np.ndarray]:
    """(heading, left normal) unit vectors of a heading angle."""
    h = np.array([math.cos(theta), math.sin(theta)])
    return h, np.array([-h[1], h[0]])


def robot_speed(world: World) -> float:
    """Robot centre velocity along its heading, m/s."""
    h, _ = unit(world.robot.angle)
    return float(np.array(world.robot.velocity) @ h)


def wheel_point_velocities(world: World) -> np.ndarray:
    """(2, 2): for the left then right wheel contact point, its (along-heading, sideways)
    velocity, from the rigid-body formula v_point = v + omega x r."""
    p, robot = world.params, world.robot
    h, n = unit(robot.angle)
    v, omega = np.array(robot.velocity), robot.angular_velocity
    out = []
    for side in (+1, -1):  # left wheel is on the +y side of the robot frame
        r = side * p.wheel_track / 2 * n
        v_point = v + omega * np.array([-r[1], r[0]])
        out.append((v_point @ h, v_point @ n))
    return np.array(out)


def corners(body, half_x: float, half_y: float) -> np.ndarray:
    return np.array([tuple(body.local_to_world((sx * half_x, sy * half_y)))
                     for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


def piecewise_random_commands(rng: np.random.Generator, steps: int) -> np.ndarray:
    """Random (left, right) commands in [-1, 1], each held for 10..200 steps."""
    pieces, total = [], 0
    while total < steps:
        hold = int(rng.integers(10, 201))
        pieces.append(np.tile(rng.uniform(-1.0, 1.0, 2), (hold, 1)))
        total += hold
    return np.concatenate(pieces)[:steps]


def state(world: World) -> dict:
    """Everything that defines the world's state, for bit-exact comparisons."""
    r = world.robot
    return {
        "robot": np.array([*r.position, r.angle, *r.velocity, r.angular_velocity]),
        "boxes": np.array([[*b.position, b.angle, *b.velocity, b.angular_velocity]
                           for b in world.boxes]),
        "sensors": world.sensors(),
    }


def assert_same_state(a: World, b: World) -> None:
    sa, sb = state(a), state(b)
    for key in sa:
        assert np.array_equal(sa[key], sb[key]), key


# --------------------------------------------------------------- 0. derived quantities
def test_derived_quantities_follow_their_formulas():
    """N_wheel = m g share / 2, F_max = min(tau/r, mu_w N_wheel), region side = L / n."""
    for p in (P, dataclasses.replace(P, max_wheel_torque=2.0)):  # friction- / torque-limited
        n_wheel = p.robot_mass * p.gravity * p.drive_load_share / 2
        assert p.wheel_normal_force == pytest.approx(n_wheel, rel=1e-12)
        assert p.wheel_max_force == pytest.approx(
            min(p.max_wheel_torque / p.wheel_radius, p.wheel_friction * n_wheel), rel=1e-12)
    assert P.wheel_max_force < P.max_wheel_torque / P.wheel_radius  # default: traction-limited
    assert P.region_size == pytest.approx(P.field_size / P.regions_per_side)
    assert WorldParams.from_dict(P.to_dict()) == P


# ---------------------------------------------------------------------- 1. top speed
@pytest.mark.parametrize("u", [1.0, -1.0, 0.5, -0.5])
def test_top_speed_straight(u):
    """Command (u, u) for 2 s: speed u * v_max (1 %), heading unchanged, and the distance of
    a ramp at a = 2 F_max / m followed by cruising: d = u v_max (T - t_ramp / 2)."""
    p = P
    world = World(p)
    park_boxes(world)
    x0, y0, _ = world.robot_pose()
    T = 2.0
    drive(world, (u, u), n_steps(T))
    v_max = p.max_wheel_speed
    assert robot_speed(world) == pytest.approx(u * v_max, rel=0.01)
    x, y, heading = world.robot_pose()
    assert abs(heading) < 1e-9
    assert abs(world.robot.angular_velocity) < 1e-9
    assert abs(y - y0) < 1e-9
    t_ramp = p.robot_mass * abs(u) * v_max / (2 * p.wheel_max_force)
    # Chipmunk integrates positions with the velocity of the step before, so the travelled
    # distance lags the continuous formula by at most one step of cruising.
    assert abs((x - x0) - u * v_max * (T - t_ramp / 2)) <= abs(u) * v_max * p.dt


# ------------------------------------------------------- 2. acceleration of the motor model
@pytest.mark.parametrize("p", [P, dataclasses.replace(P, max_wheel_torque=2.0)],
                         ids=["traction-limited", "torque-limited"])
def test_acceleration_from_rest(p):
    """From rest under (1, 1) the speed follows v(t) = min(a t, v_max) with a = 2 F_max / m,
    so v_max is reached at t = m v_max / (2 F_max)."""
    world = World(p)
    park_boxes(world)
    a = 2 * p.wheel_max_force / p.robot_mass
    v_max = p.max_wheel_speed
    t_reach = v_max / a
    speeds = []
    for _ in range(n_steps(2 * t_reach, p) + 3):
        drive(world, (1.0, 1.0), 1)
        speeds.append(robot_speed(world))
    speeds = np.array(speeds)
    t = p.dt * np.arange(1, len(speeds) + 1)
    few = max(1, int(0.5 * t_reach / p.dt))  # a few steps, well before saturation
    assert speeds[few - 1] == pytest.approx(a * t[few - 1], rel=0.02)
    np.testing.assert_allclose(speeds, np.minimum(a * t, v_max), atol=0.02 * v_max)
    first_at_top = int(np.argmax(speeds >= 0.99 * v_max)) + 1  # steps
    assert speeds[first_at_top - 1] >= 0.99 * v_max
    assert first_at_top <= math.ceil(t_reach / p.dt) + 2


# ---------------------------------------------------------------------- 3. turning in place
@pytest.mark.parametrize("sign", [+1, -1])
def test_turn_in_place(sign):
    """(-1, +1) turns left (omega > 0) at omega = 2 v_max / track, reached at the angular
    acceleration alpha = F_max * track / I with I = m (l^2 + w^2) / 12; the centre stays put.
    (+1, -1) is the mirror image."""
    p = P
    world = World(p)
    park_boxes(world)
    x0, y0, _ = world.robot_pose()
    inertia = p.robot_mass * (p.robot_length**2 + p.robot_width**2) / 12
    alpha = 2 * p.wheel_max_force * (p.wheel_track / 2) / inertia
    omega_max = 2 * p.max_wheel_speed / p.wheel_track
    omegas = []
    for _ in range(n_steps(1.0)):
        drive(world, (-sign, sign), 1)
        omegas.append(world.robot.angular_velocity)
        x, y, _ = world.robot_pose()
        assert math.hypot(x - x0, y - y0) < 1e-6
    t = p.dt * np.arange(1, len(omegas) + 1)
    np.testing.assert_allclose(omegas, sign * np.minimum(alpha * t, omega_max),
                               atol=0.01 * omega_max)
    assert omegas[-1] == pytest.approx(sign * omega_max, rel=0.01)
    assert np.linalg.norm(world.robot.velocity) < 1e-6


# ---------------------------------------------------------------------- 4. no sideways slip
@pytest.mark.parametrize("command", [(1.0, 1.0), (0.5, 1.0), (1.0, -0.3), (-1.0, -0.5)])
def test_no_sideways_slip_and_arc_radius(command):
    """Once settled, each wheel contact point moves at its commanded speed u v_max along the
    heading and ~0 sideways (v + omega x r); the centre runs on a circle of radius
    R = (track / 2) (v_r + v_l) / (v_r - v_l) at yaw rate (v_r - v_l) / track."""
    p = P
    world = World(p)
    park_boxes(world)
    world.robot.position = (2.0, p.field_size / 2)  # room to drive east for 3 s
    v_l, v_r = (c * p.max_wheel_speed for c in command)
    drive(world, command, n_steps(1.0))  # settle
    centres = []
    for _ in range(n_steps(2.0)):
        drive(world, command, 1)
        wheels = wheel_point_velocities(world)
        assert np.abs(wheels[:, 1]).max() < 1e-3  # sideways
        np.testing.assert_allclose(wheels[:, 0], [v_l, v_r], atol=1e-3)  # along the heading
        centres.append(world.robot_pose()[:2])
    assert world.robot.angular_velocity == pytest.approx((v_r - v_l) / p.wheel_track, abs=1e-6)
    if v_r == v_l:
        return
    R = p.wheel_track / 2 * (v_r + v_l) / (v_r - v_l)
    xy = np.array(centres)  # least-squares circle through the centre's path
    A = np.c_[2 * xy, np.ones(len(xy))]
    (cx, cy, c), *_ = np.linalg.lstsq(A, (xy**2).sum(axis=1), rcond=None)
    radius = math.sqrt(c + cx**2 + cy**2)
    assert radius == pytest.approx(abs(R), rel=0.02)
    # The centre of curvature lies R along the robot's left normal (on the right if R < 0).
    _, n = unit(world.robot.angle)
    assert (np.array([cx, cy]) - xy[-1]) @ n == pytest.approx(R, rel=0.02)


def shove_robot(bearing_deg: float, v0: float) -> tuple[World, np.ndarray]:
    """A robot facing east, all commands 0, shoved at v0 along a bearing."""
    world = World(P)
    park_boxes(world)
    direction = np.array([math.cos(math.radians(bearing_deg)), math.sin(math.radians(bearing_deg))])
    world.robot.velocity = tuple(v0 * direction)
    return world, direction


@pytest.mark.parametrize("bearing_deg", [0.0, 90.0, 180.0, 270.0])
def test_shoved_robot_slides_at_the_friction_limit(bearing_deg):
    """A robot shoved at v0 along or across its heading with (0, 0) commanded slips: both
    wheels push at their limit, deceleration 2 F_max / m along -v, straight path, stop after
    t = m v0 / (2 F_max), no rotation. (No sideways slip holds only up to F_max.)"""
    p, v0 = P, 1.5
    world, direction = shove_robot(bearing_deg, v0)
    decel = 2 * p.wheel_max_force / p.robot_mass
    for k in range(1, n_steps(v0 / decel) + 3):
        drive(world, (0.0, 0.0), 1)
        v = np.array(world.robot.velocity)
        assert np.linalg.norm(v) == pytest.approx(max(v0 - decel * k * p.dt, 0.0), abs=1e-9)
        assert abs(v @ np.array([-direction[1], direction[0]])) < 1e-9  # straight
        assert abs(world.robot.angular_velocity) < 1e-9
    assert np.linalg.norm(world.robot.velocity) < 1e-9


@pytest.mark.parametrize("bearing_deg", [30.0, 200.0])
def test_oblique_shove_slips_on_the_friction_circle(bearing_deg):
    """Shoved obliquely, the wheels' total force while slipping still has the magnitude of the
    friction circle, |dv/dt| = 2 F_max / m, every step until the robot stops."""
    p, v0 = P, 1.5
    world, _ = shove_robot(bearing_deg, v0)
    decel = 2 * p.wheel_max_force / p.robot_mass
    v_prev = np.array(world.robot.velocity)
    for _ in range(n_steps(2 * v0 / decel)):
        drive(world, (0.0, 0.0), 1)
        v = np.array(world.robot.velocity)
        if np.linalg.norm(v) < 1e-9:
            break
        assert np.linalg.norm(v - v_prev) / p.dt == pytest.approx(decel, rel=1e-4)
        v_prev = v
    assert np.linalg.norm(world.robot.velocity) < 1e-9


@pytest.mark.xfail(strict=True, reason="model limitation: the PivotJoint clamps the impulse "
                   "K^-1 v (anisotropic effective mass of an off-centre anchor), so the limited "
                   "wheel force is not opposite to the slip; the path bends towards the heading")
def test_oblique_shove_stops_in_a_straight_line():
    """Coulomb friction at the limit opposes the slip velocity, so a robot shoved at 30 deg
    to its heading slides straight and stops after v0^2 / (4 F_max / m)."""
    p, v0 = P, 1.5
    world, direction = shove_robot(30.0, v0)
    start = np.array(world.robot_pose()[:2])
    drive(world, (0.0, 0.0), n_steps(2 * v0 * p.robot_mass / (2 * p.wheel_max_force)))
    offset = np.array(world.robot_pose()[:2]) - start
    assert abs(offset @ np.array([-direction[1], direction[0]])) < 1e-3
    assert np.linalg.norm(offset) == pytest.approx(
        v0**2 * p.robot_mass / (4 * p.wheel_max_force), rel=0.05)


# ------------------------------------------------------------------ 5. box floor friction
@pytest.mark.parametrize("bearing_deg", [0.0, 53.13, 225.0])
def test_sliding_box_stops_at_coulomb_distance(bearing_deg):
    """A box sliding at v0 decelerates at mu_b g and stops after d = v0^2 / (2 mu_b g),
    t = v0 / (mu_b g), on a straight line and without turning."""
    p = P
    world = World(p)
    box = world.boxes[0]
    start = np.array([2.0, 2.0])  # far from the robot and the other boxes
    box.position = tuple(start)
    v0 = 2.0
    direction = np.array([math.cos(math.radians(bearing_deg)), math.sin(math.radians(bearing_deg))])
    box.velocity = tuple(v0 * direction)
    g_mu = p.box_floor_friction * p.gravity
    path = []
    for _ in range(n_steps(2 * v0 / g_mu)):
        drive(world, (0.0, 0.0), 1)
        path.append(world.box_positions()[0])
        if np.linalg.norm(box.velocity) < 1e-12:
            break
    steps_to_stop = len(path)
    offsets = np.array(path) - start
    distance = np.linalg.norm(offsets[-1])
    # Positions are integrated with the pre-solve velocity, so the discrete distance
    # overshoots the formula by about v0 dt / 2 (2 % here).
    assert distance == pytest.approx(v0**2 / (2 * g_mu), rel=0.05)
    assert steps_to_stop * p.dt == pytest.approx(v0 / g_mu, rel=0.05)
    normal = np.array([-direction[1], direction[0]])
    assert np.abs(offsets @ normal).max() < 1e-9
    assert abs(world.box_angles()[0]) < 1e-12


def test_spinning_box_stops_at_the_torque_limit():
    """A box spinning at omega0 (no translation) decelerates at the torque limit
    mu_b m g r_eff, so omega falls linearly and stops after t = I omega0 / (mu_b m g r_eff),
    with I = m s^2 / 6 and r_eff = s (sqrt 2 + asinh 1) / 6 (mean distance of a square's
    points from its centre, = 0.3826 s); the centre does not move."""
    p = P
    world = World(p)
    box = world.boxes[0]
    box.position = (2.0, 2.0)
    omega0 = 5.0
    box.angular_velocity = omega0
    inertia = p.box_mass * p.box_size**2 / 6
    assert box.moment == pytest.approx(inertia, rel=1e-12)
    r_eff = p.box_size * (math.sqrt(2) + math.asinh(1)) / 6
    assert r_eff / p.box_size == pytest.approx(0.3826, abs=1e-4)
    torque = p.box_floor_friction * p.box_mass * p.gravity * r_eff
    t_stop = inertia * omega0 / torque
    omegas = []
    for _ in range(n_steps(2 * t_stop)):
        drive(world, (0.0, 0.0), 1)
        omegas.append(box.angular_velocity)
        if abs(omegas[-1]) < 1e-12:
            break
    assert len(omegas) * p.dt == pytest.approx(t_stop, rel=0.10)
    t = p.dt * np.arange(1, len(omegas) + 1)
    np.testing.assert_allclose(omegas, np.maximum(omega0 - torque / inertia * t, 0.0),
                               atol=0.01 * omega0)
    assert np.abs(world.box_positions()[0] - (2.0, 2.0)).max() < 1e-12


# ------------------------------------------------------------------------ 6. at rest
def test_everything_at_rest_stays_at_rest():
    """With (0, 0) commanded and nothing moving, no body drifts in 1000 steps (< 1e-9 m)."""
    world = World(P)
    pose0, boxes0, angles0 = world.robot_pose(), world.box_positions(), world.box_angles()
    sensors = drive(world, (0.0, 0.0), 1000)
    assert np.abs(np.subtract(world.robot_pose(), pose0)).max() < 1e-9
    assert np.abs(world.box_positions() - boxes0).max() < 1e-9
    assert np.abs(world.box_angles() - angles0).max() < 1e-9
    assert np.linalg.norm(world.robot.velocity) < 1e-9
    assert (sensors == region_of(boxes0, P)).all()


# ------------------------------------------------------- 7. pushing a box across a boundary
@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 180.0, 270.0],
                         ids=["east 5->6", "north 5->2", "west 5->4", "south 5->8"])
def test_push_box_across_region_boundary(heading_deg):
    """The robot, facing a box whose centre is 0.3 m before a region boundary, pushes it
    across; the sensor switches to the neighbouring region (keypad numbering) at exactly the
    step after which box_positions() is past the line.

    Exact, not "within one step": Chipmunk's step integrates positions first, then runs the
    collision detection (which fires the region-sensor callbacks) on those positions, then
    solves velocities; positions do not change again within the step, so the callbacks and
    box_positions() see the same centre.
    """
    p = P
    s, L = p.region_size, p.field_size
    h, _ = unit(math.radians(heading_deg))
    h = np.round(h)  # exactly axis-aligned
    axis = int(np.argmax(np.abs(h)))  # 0: x, 1: y
    sign = h[axis]
    line = 2 * s if sign > 0 else s  # the boundary of the centre region ahead of the robot
    box_start = np.array([L / 2, L / 2])
    box_start[axis] = line - sign * 0.3
    start_region = int(region_of(box_start, p))
    beyond = box_start.copy()
    beyond[axis] = line + sign * 0.01
    expected = int(region_of(beyond, p))
    row, col = divmod(start_region - 1, p.regions_per_side)
    assert start_region == KEYPAD[row, col] == 5
    assert expected == KEYPAD[row - int(h[1]), col + int(h[0])]  # north is row - 1

    def setup() -> World:
        world = World(p)
        park_boxes(world)
        world.boxes[0].position = tuple(box_start)
        gap = 0.05
        world.robot.position = tuple(box_start - h * (p.box_size / 2 + p.robot_length / 2 + gap))
        world.robot.angle = math.radians(heading_deg)
        drive(world, (0.0, 0.0), 1)  # let the teleported boxes register with the sensors
        assert world.sensors()[0] == start_region
        return world

    world = setup()
    steps = n_steps(1.5)
    reported, crossed = None, None
    for k in range(steps):
        sensor = drive(world, (1.0, 1.0), 1)[0, 0]
        centre = world.box_positions()[0]
        if crossed is None and sign * (centre[axis] - line) > 0:
            crossed = k
        if reported is None and sensor != start_region:
            reported = k
            assert sensor == expected
        assert sensor == region_of(centre, p)
    assert crossed is not None, "the robot did not push the box across the line"
    assert reported == crossed

    # The same drive in a single run() reports the change at the same index of its output.
    sensors = drive(setup(), (1.0, 1.0), steps)[:, 0]
    assert int(np.argmax(sensors != start_region)) == crossed
    assert (sensors[crossed:] == expected).all()


# ------------------------------------------------------------------- 8. sensor correctness
def test_region_of_keypad_numbering():
    """region_of: the four corners of every region (inset by 1 um) get its keypad number
    (1 = north-west, 3 = north-east, 7 = south-west, 9 = south-east); the field's own corners
    and edges are clipped into the edge regions; it is vectorised."""
    p, eps = P, 1e-6
    s, L = p.region_size, p.field_size
    for row in range(3):
        for col in range(3):
            x0, x1 = col * s + eps, (col + 1) * s - eps
            y1, y0 = L - row * s - eps, L - (row + 1) * s + eps  # row 0 is the north row
            pts = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
            assert (region_of(pts, p) == KEYPAD[row, col]).all(), (row, col)
    field_corners = np.array([(0, L), (L, L), (0, 0), (L, 0), (L / 2, L / 2)])
    assert region_of(field_corners, p).tolist() == [1, 3, 7, 9, 5]
    grid = np.stack(np.meshgrid([s / 2, 1.5 * s, 2.5 * s], [L - s / 2, L - 1.5 * s, L - 2.5 * s]),
                    axis=-1)  # (3, 3, 2), laid out like the keypad
    assert np.array_equal(region_of(grid, p), KEYPAD)
    p4 = dataclasses.replace(P, regions_per_side=4)
    assert region_of(np.array([(0.1, L - 0.1), (L - 0.1, 0.1)]), p4).tolist() == [1, 16]


def _kicked_drive(world: World, rng: np.random.Generator, chunk: int, steps: int,
                  check_after_each_run: bool) -> np.ndarray:
    """Random wheel commands, and every 100 steps each box kicked to a random velocity of up
    to 3 m/s, so the boxes cross many region boundaries (plain driving rarely moves them)."""
    commands = piecewise_random_commands(rng, steps)
    kicks = rng.uniform(-3.0, 3.0, (steps // 100 + 1, world.params.n_boxes, 2))
    out = []
    for k in range(0, steps, chunk):
        if k % 100 == 0:
            for box, v in zip(world.boxes, kicks[k // 100]):
                box.velocity = tuple(v)
        s = world.run(commands[k:k + chunk])
        if check_after_each_run:
            assert np.array_equal(s[-1], region_of(world.box_positions(), world.params)), k
        out.append(s)
    return np.concatenate(out)


def test_sensors_match_region_of_during_a_kicked_random_drive():
    """After every step of a 5000-step random drive with kicked boxes, the event-driven sensor
    equals region_of(box_positions()); the (k, 3) array of one run() per 100 steps equals the
    step-by-step one; the drive really changes regions (all 9 seen, >= 20 changes)."""
    stepwise = World(P)
    s1 = _kicked_drive(stepwise, np.random.default_rng(7), chunk=1, steps=5000,
                       check_after_each_run=True)
    assert (np.diff(s1, axis=0) != 0).sum() >= 20
    assert set(np.unique(s1)) == set(range(1, 10))
    chunked = World(P)
    s100 = _kicked_drive(chunked, np.random.default_rng(7), chunk=100, steps=5000,
                         check_after_each_run=True)
    assert np.array_equal(s1, s100)
    assert np.array_equal(s100[-1], region_of(chunked.box_positions(), P))
    assert np.array_equal(chunked.sensors(), s100[-1])


@pytest.mark.parametrize("velocity", [(0.5, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.0, -0.5)],
                         ids=["east", "west", "north", "south"])
def test_box_sliding_off_a_boundary_line(velocity):
    """A box whose centre sits exactly on a region boundary (x = 2 L / 3 or y = 2 L / 3, so it
    overlaps two region sensors) and then slides off it ends up with region_of's region on
    the side it moved to: the sensor must fall back to the remaining overlap when the region
    it reported is left without a new one being entered."""
    p, s = P, P.region_size
    world = World(p)
    axis = 0 if velocity[0] else 1
    on_line = np.array([1.5 * s, 1.5 * s])  # centre of region 5 ...
    on_line[axis] = 2 * s  # ... moved onto its east or north edge
    world.boxes[0].position = tuple(on_line)
    drive(world, (0.0, 0.0), 1)
    world.boxes[0].velocity = velocity
    sensors = drive(world, (0.0, 0.0), 10)[:, 0]
    centre = world.box_positions()[0]
    assert abs(centre[axis] - 2 * s) > 0.05  # it really left the line
    assert sensors[-1] == region_of(centre, p)
    assert world.sensors()[0] == region_of(centre, p)


# --------------------------------------------------------------------- 9. long random run
def test_long_random_run_stays_in_the_field():
    """20,000 steps of piecewise-constant random commands: every state stays finite, the
    robot and box centres stay in [0, L], no corner sinks into a wall deeper than one step of
    top-speed travel (v_max dt), the sensors stay in 1..9 and agree with region_of."""
    p = P
    world = World(p)
    commands = piecewise_random_commands(np.random.default_rng(2019), 20_000)
    L, depth = p.field_size, p.max_wheel_speed * p.dt
    for k in range(0, len(commands), 10):
        sensors = world.run(commands[k:k + 10])
        st = state(world)
        assert np.isfinite(st["robot"]).all() and np.isfinite(st["boxes"]).all(), k
        centres = np.vstack([world.robot_pose()[:2], world.box_positions()])
        assert ((centres >= 0) & (centres <= L)).all(), k
        body_corners = np.vstack(
            [corners(world.robot, p.robot_length / 2, p.robot_width / 2)]
            + [corners(b, p.box_size / 2, p.box_size / 2) for b in world.boxes])
        assert ((body_corners >= -depth) & (body_corners <= L + depth)).all(), k
        assert ((sensors >= 1) & (sensors <= p.n_regions)).all(), k
        assert np.array_equal(sensors[-1], region_of(world.box_positions(), p)), k
    assert world.steps == 20_000


# ------------------------------------------------------------- 10. reset and determinism
def test_reset_restores_the_exact_start():
    """reset() after a drive gives a state bit-identical to a fresh World, and returns s(0)."""
    fresh = World(P)
    world = World(P, sample_every=10)
    world.run(piecewise_random_commands(np.random.default_rng(1), 1500))
    s0 = world.reset()
    assert_same_state(world, fresh)
    assert np.array_equal(s0, fresh.sensors())
    assert np.array_equal(s0, region_of(fresh.box_positions(), P))
    assert world.steps == 0 and len(world.pose_samples()) == 0
    commands = piecewise_random_commands(np.random.default_rng(2), 1500)
    assert np.array_equal(world.run(commands), fresh.run(commands))
    assert_same_state(world, fresh)


def test_determinism_independent_of_chunking():
    """Two worlds fed the same commands (one run() call vs runs of 7 steps) end bit-identical
    in poses, velocities and sensors, step for step."""
    commands = piecewise_random_commands(np.random.default_rng(3), 4000)
    a, b = World(P), World(P)
    sa = a.run(commands)
    sb = np.concatenate([b.run(commands[k:k + 7]) for k in range(0, len(commands), 7)])
    assert np.array_equal(sa, sb)
    assert_same_state(a, b)


def test_pose_samples_every_10_steps_across_odd_runs():
    """sample_every=10: one pose per 10 steps since the reset, whatever the run() lengths,
    equal to the pose (and box_samples to the box centres) after steps 10, 20, ...; sampling
    does not change the physics."""
    commands = piecewise_random_commands(np.random.default_rng(4), 103)
    sampled = World(P, sample_every=10)
    k = 0
    for length in (7, 13, 1, 29, 50, 3):
        sampled.run(commands[k:k + length])
        k += length
    reference, poses = World(P), []
    for i in range(len(commands)):
        reference.run(commands[i:i + 1])
        if (i + 1) % 10 == 0:
            poses.append(reference.robot_pose())
            boxes_at_100 = np.column_stack([reference.box_positions(), reference.box_angles()])
    samples = sampled.pose_samples()
    assert samples.shape == (len(commands) // 10, 3)
    assert np.array_equal(samples, np.array(poses))
    assert sampled.box_samples().shape == (len(commands) // 10, P.n_boxes, 3)
    assert np.array_equal(sampled.box_samples()[-1], boxes_at_100)
    assert_same_state(sampled, reference)
    assert World(P).pose_samples().shape == (0, 3)


# -------------------------------------------------------------------------- 11. bad input
@pytest.mark.parametrize("actions", [
    np.zeros((5, 3)), np.zeros(5), np.zeros((5, 2, 1)), [[np.nan, 0.0]], [[0.0, np.inf]],
    [[1.0 + 1e-9, 0.0]], [[0.0, -1.5]], [[0.0, 0.0], [2.0, 0.0]],
], ids=["k x 3", "1-d", "3-d", "nan", "inf", "just above 1", "below -1", "second row bad"])
def test_run_rejects_bad_actions(actions):
    """run() raises ValueError on a wrong shape, a non-finite value or a value outside
    [-1, 1], and leaves the world untouched."""
    world, fresh = World(P), World(P)
    with pytest.raises(ValueError):
        world.run(actions)
    assert world.steps == 0
    assert_same_state(world, fresh)


def test_run_accepts_the_edges_of_the_range():
    """+-1 exactly and an empty (0, 2) piece are valid; the output has shape (k, n_boxes)."""
    world = World(P)
    assert world.run(np.zeros((0, 2))).shape == (0, P.n_boxes)
    out = world.run([[-1.0, 1.0], [1.0, -1.0]])
    assert out.shape == (2, P.n_boxes) and out.dtype.kind == "i"


@pytest.mark.parametrize("name, value", [
    ("robot_mass", -10.0), ("box_mass", 0.0), ("dt", -0.02), ("field_size", 0.0),
    ("wheel_track", -0.4), ("max_wheel_torque", 0.0), ("gravity", -9.81), ("robot_mass", np.nan),
    ("regions_per_side", 0), ("solver_iterations", 0), ("elasticity", 2.0), ("elasticity", -0.1),
    ("wheel_friction", -0.1), ("box_floor_friction", np.nan), ("drive_load_share", 0.0),
    ("drive_load_share", 1.5), ("box_start_angles_deg", (0.0, 90.0)),
    ("box_start_radius", 0.1), ("box_start_radius", 5.0),
])
def test_world_params_rejects_bad_values(name, value):
    """WorldParams raises ValueError whose message names the offending parameter."""
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(P, **{name: value})


def test_world_rejects_bad_constructor_arguments():
    """World() needs a WorldParams and sample_every >= 0."""
    with pytest.raises(TypeError):
        World(P.to_dict())
    with pytest.raises(ValueError, match="sample_every"):
        World(P, sample_every=-1)


# ------------------------------------------------- known bugs (see the report; not fixed)
@pytest.mark.parametrize("name", ["robot_mass", "box_mass", "dt", "max_wheel_speed"])
def test_world_params_rejects_infinite_values(name):
    """Non-finite constants must be rejected (never build the World here: Chipmunk would
    abort the whole test process on an infinite mass)."""
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(P, **{name: math.inf})


def test_box_at_rest_on_a_boundary_keeps_its_reset_sensor_value():
    """A box whose centre starts exactly on the x = 2 L / 3 line: reset() reports
    region_of (the east region), and the sensor must not change while nothing moves."""
    r = 2 * P.region_size - P.field_size / 2  # puts box 0 at x = 2 s exactly
    p = dataclasses.replace(P, box_start_radius=r, box_start_angles_deg=(0.0, 90.0, 180.0))
    world = World(p)
    assert world.box_positions()[0, 0] == 2 * p.region_size
    s0 = world.reset()
    sensors = drive(world, (0.0, 0.0), 5)
    assert (sensors == s0).all()


# ------------------------------------------------------------- DC motor (motor = "dc")
DC = dataclasses.replace(P, motor="dc")


def test_dc_derived_quantities():
    """F_stall = tau / r; tau_v = m v_max / (2 F_stall); tau_w = 2 I v_max / (F_stall b^2)."""
    f = DC.max_wheel_torque / DC.wheel_radius
    moment = DC.robot_mass * (DC.robot_length**2 + DC.robot_width**2) / 12
    assert DC.stall_force == pytest.approx(100.0) == pytest.approx(f)
    tau_v, tau_w = DC.dc_time_constants
    assert tau_v == pytest.approx(DC.robot_mass * DC.max_wheel_speed / (2 * f))
    assert tau_w == pytest.approx(2 * moment * DC.max_wheel_speed / (f * DC.wheel_track**2))
    assert WorldParams.from_dict(DC.to_dict()) == DC
    assert "motor" not in P.to_dict() and DC.to_dict()["motor"] == "dc"


@pytest.mark.parametrize("u", [1.0, -0.5])
def test_dc_top_speed_is_u_v_max(u):
    """Held for 1.5 s (15 tau_v), the DC-driven robot runs at u v_max, heading unchanged."""
    world = World(DC)
    park_boxes(world)
    drive(world, (u, u), n_steps(1.5))
    assert robot_speed(world) == pytest.approx(u * DC.max_wheel_speed, rel=1e-3)
    assert abs(world.robot.angle) < 1e-9


def test_dc_time_constant_below_the_traction_limit():
    """From u = 0.5 cruising to u = 0.7, the force 2 F_stall (0.7 - v / v_max) < 2 mu N, so
    v(t) = v1 + (v0 - v1) exp(-t / tau_v) exactly (no saturation)."""
    world = World(DC)
    park_boxes(world)
    drive(world, (0.5, 0.5), n_steps(3.0))
    v0, v1 = 0.5 * DC.max_wheel_speed, 0.7 * DC.max_wheel_speed
    tau_v = DC.dc_time_constants[0]
    assert DC.stall_force * 0.2 < DC.wheel_max_force
    for k in range(1, 26):
        drive(world, (0.7, 0.7), 1)
        expected = v1 + (v0 - v1) * math.exp(-k * DC.dt / tau_v)
        assert robot_speed(world) == pytest.approx(expected, rel=1e-3)


def test_dc_stall_force_sets_the_first_acceleration():
    """From rest, a wheel pushes with F_stall u (below traction at u = 0.2: a = 2 F_stall u / m)
    or with mu N where F_stall u exceeds it (u = 1: a = 2 mu N / m)."""
    for u, force in ((0.2, DC.stall_force * 0.2), (1.0, DC.wheel_max_force)):
        world = World(DC)
        park_boxes(world)
        drive(world, (u, u), 1)
        a = robot_speed(world) / DC.dt
        tau_v = DC.dc_time_constants[0]
        # one exact DC step averages the falling force over dt: factor (1 - e^-x) / x
        x = DC.dt / tau_v
        expected = 2 * force / DC.robot_mass * ((1 - math.exp(-x)) / x if u < 1 else 1.0)
        assert a == pytest.approx(expected, rel=1e-3)


def test_dc_yaw_rate_and_turning_time_constant():
    """(-u, u) turns in place; the spin approaches 2 u v_max / b with tau_w."""
    world = World(DC)
    park_boxes(world)
    u = 0.2  # F_stall u < mu N: no saturation
    w1 = 2 * u * DC.max_wheel_speed / DC.wheel_track
    tau_w = DC.dc_time_constants[1]
    for k in range(1, 11):
        drive(world, (-u, u), 1)
        # 0.5 %: the wheels are aimed along a heading one step ahead, a discretisation error
        assert world.robot.angular_velocity == pytest.approx(w1 * (1 - math.exp(-k * DC.dt / tau_w)),
                                                              rel=5e-3)
    drive(world, (-u, u), n_steps(2.0))
    assert world.robot.angular_velocity == pytest.approx(w1, rel=1e-4)
    x, y, _ = world.robot_pose()
    assert math.hypot(x - 5.0, y - 5.0) < 1e-3  # m, after 2 s of spinning in place
