"""The top-down world of section 3.1: a differential-wheeled robot pushing three boxes.

Paper: "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values",
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, section 3.1, Figs 4-5.

SI units throughout (m, kg, s, N). The field is the square [0, L] x [0, L] with L = 10 m,
x to the east, y to the north, closed by four walls. One physics step is dt = 0.02 s.

Robot (Fig 4a, "two drive wheels and one caster wheel", 10 kg, 10 Nm per wheel): one
    rigid body with two wheel contact points on its axle; each wheel drives its contact point
    towards the commanded rim speed u * v_max (u = a_j in [-1, 1], j = 1 left, 2 right), held
    against sideways slip, the force limited by a friction circle F_max = min(tau_max /
    r_wheel, mu_w N_wheel). ``motor = "dc"`` makes each wheel a voltage-controlled DC motor.
    How this is built in Chipmunk, the DC model and a known limit: docs/decisions.md, "The
    world's wheels".
Boxes: 1 kg squares with Coulomb floor friction, mu_b * m * g for sliding and
    mu_b * m * g * r_eff for turning (the pymunk "tank trick": a PivotJoint and a GearJoint to
    the static body with max_bias = 0), plus contact friction with the robot, the walls and
    each other.
Sensor (Fig 4b): the field is cut into 3 x 3 equal square regions numbered like a phone
    keypad, 1 2 3 on the north row, 4 5 6 in the middle, 7 8 9 on the south row. s(t) is the
    region of each box's centre. It is event-driven: a point sensor at each box centre and
    a sensor square per region report region changes through collision callbacks, so no
    per-step Python work is spent on sensing.

The hot loop (World.run) calls Chipmunk through pymunk's cffi layer directly for the three
calls it makes per step; everything else uses pymunk's public API.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from types import MappingProxyType

import numpy as np
import pymunk
from pymunk._chipmunk_cffi import lib as _cp

from .limits import DT, check_choice, check_int, check_real

__all__ = ["WorldParams", "World", "region_of", "MOTORS", "StartPose"]

# Collision filter categories: solid bodies collide with solid bodies; region sensors only
# with box-centre points.
_SOLID, _REGION, _POINT = 0b001, 0b010, 0b100
# (low, high, low excluded) of the bounded numbers of WorldParams; every other one is > 0.
_RANGES = MappingProxyType({"wheel_friction": (0.0, None, False),
                            "box_floor_friction": (0.0, None, False),
                            "contact_friction": (0.0, None, False),
                            "elasticity": (0.0, 1.0, False), "drive_load_share": (0.0, 1.0, True)})
MOTORS = ("speed", "dc")  # speed-controlled wheels, or voltage-controlled DC motors
# Fields added after the first stored trials, with the value those trials implied.
LEGACY = MappingProxyType({"motor": "speed"})
_REGION_TYPE0 = 100  # collision_type of region r is _REGION_TYPE0 + r
_POINT_TYPE0 = 200  # collision_type of box i's centre point is _POINT_TYPE0 + i


@dataclass(frozen=True)
class WorldParams:
    """Every physical constant of the world, in SI units. Validated on creation.

    The sizes and friction coefficients are physically plausible choices (the paper gives
    only the field, the masses, the torque and dt); they were fixed before any algorithm was
    compared and are documented in the README.
    """

    dt: float = DT  # s, one physics step, 0.02 s (section 3.1; limits.DT)
    field_size: float = 10.0  # m, side L of the square field (Fig 4a)
    regions_per_side: int = 3  # 3 x 3 = 9 regions (Fig 4b)

    robot_mass: float = 10.0  # kg (section 3.1)
    robot_length: float = 0.5  # m, along the heading
    robot_width: float = 0.4  # m
    wheel_track: float = 0.4  # m, distance between the two wheel contact points
    wheel_radius: float = 0.1  # m
    max_wheel_torque: float = 10.0  # N m per drive wheel (section 3.1)
    max_wheel_speed: float = 2.0  # m/s, v_max: rim speed at command u = 1
    drive_load_share: float = 0.8  # share of the robot's weight on the two drive wheels
    wheel_friction: float = 0.8  # mu_w, rubber tyre on the floor
    motor: str = "speed"  # one of MOTORS: "speed" (servo) or "dc" (F = F_stall (u - v / v_max))

    n_boxes: int = 3
    box_mass: float = 1.0  # kg (section 3.1)
    box_size: float = 0.5  # m, side of a square box
    box_floor_friction: float = 0.2  # mu_b, plastic box on a smooth floor (Coulomb)
    contact_friction: float = 0.5  # mu between robot, boxes and walls
    elasticity: float = 0.3  # restitution of the contacts
    box_start_radius: float = 1.0  # m, boxes start this far from the field centre ...
    box_start_angles_deg: tuple[float, ...] = (90.0, 210.0, 330.0)  # ... at these bearings

    gravity: float = 9.81  # m/s^2
    solver_iterations: int = 5  # Chipmunk's velocity-solver iterations (the frozen setting's)
    collision_slop: float = 0.002  # m, allowed overlap of contacts

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "int":
                object.__setattr__(self, f.name, check_int(f.name, value, 1))
            elif f.type == "float":
                low, high, open_low = _RANGES.get(f.name, (0.0, None, True))
                checked = check_real(f.name, value, low, high, open_low=open_low)
                # a Python number stays as given (trial keys hold its JSON); others become floats
                if not isinstance(value, (int, float)):
                    object.__setattr__(self, f.name, checked)
        check_choice("motor", self.motor, MOTORS)
        if len(self.box_start_angles_deg) != self.n_boxes:
            raise ValueError(
                f"box_start_angles_deg must have n_boxes = {self.n_boxes} entries, "
                f"got {len(self.box_start_angles_deg)}"
            )
        half_robot = math.hypot(self.robot_length, self.robot_width) / 2
        half_box = self.box_size * math.sqrt(0.5)
        if self.box_start_radius < half_robot + half_box:
            raise ValueError(
                f"box_start_radius must be >= {half_robot + half_box:.3f} m so the boxes do not "
                f"overlap the robot, got {self.box_start_radius!r}"
            )
        if self.field_size / 2 < self.box_start_radius + half_box:
            raise ValueError("box_start_radius puts the boxes outside the field")

    # Derived quantities, named after the formulas in the module docstring.
    @property
    def wheel_normal_force(self) -> float:
        """N_wheel, N: normal load on each drive wheel."""
        return self.robot_mass * self.gravity * self.drive_load_share / 2

    @property
    def wheel_max_force(self) -> float:
        """F_max = min(tau_max / r_wheel, mu_w * N_wheel), N, per drive wheel."""
        return min(self.max_wheel_torque / self.wheel_radius,
                   self.wheel_friction * self.wheel_normal_force)

    @property
    def stall_force(self) -> float:
        """F_stall = tau_max / r_wheel, N: a DC wheel's force at standstill and u = 1."""
        return self.max_wheel_torque / self.wheel_radius

    @property
    def robot_moment(self) -> float:
        """I = m (length^2 + width^2) / 12, kg m^2: the robot's moment about its centre."""
        return self.robot_mass * (self.robot_length**2 + self.robot_width**2) / 12

    @property
    def dc_time_constants(self) -> tuple[float, float]:
        """(tau_v, tau_w), s: the DC-driven robot's driving and turning time constants."""
        f, v = self.stall_force, self.max_wheel_speed
        return (self.robot_mass * v / (2 * f),
                2 * self.robot_moment * v / (f * self.wheel_track**2))

    @property
    def region_size(self) -> float:
        """m, side of one of the square sensor regions."""
        return self.field_size / self.regions_per_side

    @property
    def n_regions(self) -> int:
        return self.regions_per_side**2

    def to_dict(self) -> dict:
        """Plain JSON-able dict; fields still at their ``LEGACY`` value are left out, so the
        keys of trials stored before those fields existed stay valid."""
        d = asdict(self)
        d["box_start_angles_deg"] = list(self.box_start_angles_deg)
        return {k: v for k, v in d.items() if k not in LEGACY or LEGACY[k] != v}

    @classmethod
    def from_dict(cls, d: dict) -> "WorldParams":
        """Inverse of ``to_dict``; a missing key takes its ``LEGACY`` value, else its default."""
        d = {**LEGACY, **d}
        if "box_start_angles_deg" in d:
            d["box_start_angles_deg"] = tuple(d["box_start_angles_deg"])
        return cls(**d)


def region_of(xy: np.ndarray, params: WorldParams = WorldParams()) -> np.ndarray:
    """Region number(s) 1..9 of point(s) xy (m), keypad order (1 = north-west, 9 = south-east)."""
    xy = np.asarray(xy, dtype=float)
    n = params.regions_per_side
    col = np.clip((xy[..., 0] // params.region_size).astype(int), 0, n - 1)
    row = np.clip(((params.field_size - xy[..., 1]) // params.region_size).astype(int), 0, n - 1)
    return 1 + col + n * row


@dataclass(frozen=True)
class StartPose:
    """A start state other than the built one: robot (x, y, heading) in m, m, rad and each
    box's centre (x, y) in m (boxes unrotated, everything at rest)."""

    robot: tuple[float, float, float]
    boxes: tuple[tuple[float, float], ...]


class World:
    """The pymunk world. ``reset()`` rebuilds it at the start; ``run(actions)`` plays a piece.

    Args:
        params: the physical constants.
        sample_every: if > 0, the robot and box poses are recorded after every step whose
            count since the reset is a multiple of it (``pose_samples()``, ``box_samples()``).
    """

    def __init__(self, params: WorldParams = WorldParams(), sample_every: int = 0):
        if not isinstance(params, WorldParams):
            raise TypeError("params must be a WorldParams")
        self.params = params
        self.sample_every = check_int("sample_every", sample_every, 0)
        self.reset()

    # ---------------------------------------------------------------- building
    def reset(self) -> np.ndarray:
        """Rebuild the world in its start state; return the sensor value s(0), shape (n_boxes,).

        A fresh ``pymunk.Space`` each time makes every episode independent of the last one
        (no cached contacts), so results are reproducible bit for bit.
        """
        p = self.params
        space = pymunk.Space()
        space.iterations = p.solver_iterations
        space.collision_slop = p.collision_slop
        self.space = space
        self._add_walls()
        self._add_robot()
        self._add_boxes()
        self._add_region_sensors()
        self.steps = 0  # steps since the reset
        self._samples: list[list[float]] = []
        self._sampled_bodies = [b._body for b in (self.robot, *self.boxes)]
        self._region = [int(r) for r in region_of(self.box_positions(), p)]
        self._built_start = StartPose(self.robot_pose(), tuple(map(tuple, self.box_positions())))
        return np.array(self._region, dtype=np.int64)

    def reset_in_place(self, start: StartPose | None = None) -> np.ndarray:
        """A cheap reset: the same space, its bodies put back at rest at ``start`` (a
        StartPose; None: the start ``reset()`` builds). Returns s(0), shape (n_boxes,).

        Every joint is replaced by a new one (a joint keeps its accumulated impulse, which
        Chipmunk warm-starts from), added in the build order (the solver's order). What stays
        is the space: its broad-phase tree and its cached contacts. **Not bit-identical to
        ``reset()``**: the tree of the last episode orders later contacts differently, so an
        episode with several contacts at once can end elsewhere (29 of 100 random 60 s
        episodes differ; tests/test_world_reset.py). A run of episodes that uses it only is
        still reproducible bit for bit (same seed, same results). docs/transfer.md,
        "Protocol 2", names the reset each study uses.
        """
        p, space = self.params, self.space
        if start is None:
            start = self._built_start
        for joint in reversed(self._joints):
            space.remove(joint)
        fresh = []
        for old in self._joints:
            if isinstance(old, pymunk.GearJoint):
                new = pymunk.GearJoint(old.a, old.b, old.phase, old.ratio)
            else:
                new = pymunk.PivotJoint(old.a, old.b, old.anchor_a, old.anchor_b)
                new.collide_bodies = old.collide_bodies
            new.max_bias, new.max_force = old.max_bias, old.max_force
            space.add(new)
            fresh.append(new)
        self._joints = fresh
        x, y, heading = start.robot
        for body, xy, angle in [(self.robot, (x, y), heading)] + [
                (b, xy, 0.0) for b, xy in zip(self.boxes, start.boxes)]:
            body.position, body.angle = tuple(xy), angle
            body.velocity, body.angular_velocity = (0.0, 0.0), 0.0
            body.force, body.torque = (0.0, 0.0), 0.0
        for side, track in zip((+1, -1), self._tracks):
            track.position = self.robot.local_to_world((0.0, side * p.wheel_track / 2))
            track.velocity, track.angular_velocity, track.angle = (0.0, 0.0), 0.0, 0.0
        for body in (self.robot, *self.boxes):
            space.reindex_shapes_for_body(body)
        self.steps = 0
        self._samples = []
        self._events.clear()
        self._region[:] = [int(r) for r in region_of(self.box_positions(), p)]
        return np.array(self._region, dtype=np.int64)

    def _solid(self, shape: pymunk.Shape, friction: float) -> None:
        shape.friction = friction
        shape.elasticity = self.params.elasticity
        shape.filter = pymunk.ShapeFilter(categories=_SOLID, mask=_SOLID)
        self.space.add(shape)

    def _add_walls(self) -> None:
        p, static = self.params, self.space.static_body
        r = 0.05  # m, half thickness; the inner faces lie on the field's edges
        lo, hi = -r, p.field_size + r
        for a, b in [((lo, lo), (hi, lo)), ((hi, lo), (hi, hi)),
                     ((hi, hi), (lo, hi)), ((lo, hi), (lo, lo))]:
            self._solid(pymunk.Segment(static, a, b, r), p.contact_friction)

    def _add_robot(self) -> None:
        p = self.params
        size = (p.robot_length, p.robot_width)
        robot = pymunk.Body(p.robot_mass, pymunk.moment_for_box(p.robot_mass, size))
        robot.position = (p.field_size / 2, p.field_size / 2)
        robot.angle = 0.0  # facing east
        self.space.add(robot)
        self._solid(pymunk.Poly.create_box(robot, size), p.contact_friction)
        self.robot = robot
        # One kinematic ground track per wheel; its velocity is the commanded wheel velocity.
        self._tracks = []
        for side in (+1, -1):  # left wheel (+y in the robot frame), then right
            anchor = (0.0, side * p.wheel_track / 2)
            track = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            track.position = robot.local_to_world(anchor)
            wheel = pymunk.PivotJoint(track, robot, (0, 0), anchor)
            wheel.max_bias = 0.0
            wheel.max_force = p.wheel_max_force
            wheel.collide_bodies = False
            self.space.add(track, wheel)
            self._tracks.append(track)
        self._joints = list(self.space.constraints)  # build order: wheels, then boxes

    def _add_boxes(self) -> None:
        p, static = self.params, self.space.static_body
        size = (p.box_size, p.box_size)
        moment = pymunk.moment_for_box(p.box_mass, size)
        slide = p.box_floor_friction * p.box_mass * p.gravity  # N, Coulomb sliding friction
        # Mean distance of a uniform square's points from its centre: 0.3826 * side.
        r_eff = 0.3826 * p.box_size
        self.boxes = []
        c = p.field_size / 2
        for i, deg in enumerate(p.box_start_angles_deg):
            box = pymunk.Body(p.box_mass, moment)
            box.position = (c + p.box_start_radius * math.cos(math.radians(deg)),
                            c + p.box_start_radius * math.sin(math.radians(deg)))
            self.space.add(box)
            self._solid(pymunk.Poly.create_box(box, size), p.contact_friction)
            for joint, limit in ((pymunk.PivotJoint(static, box, (0, 0), (0, 0)), slide),
                                 (pymunk.GearJoint(static, box, 0.0, 1.0), slide * r_eff)):
                joint.max_bias = 0.0
                joint.max_force = limit
                self.space.add(joint)
                self._joints.append(joint)
            point = pymunk.Circle(box, 0.0)
            point.sensor = True
            point.collision_type = _POINT_TYPE0 + i
            point.filter = pymunk.ShapeFilter(categories=_POINT, mask=_REGION)
            self.space.add(point)
            self.boxes.append(box)

    def _add_region_sensors(self) -> None:
        p, static = self.params, self.space.static_body
        n, s = p.regions_per_side, p.region_size
        self._events: list[tuple[int, int, int]] = []  # (step in piece, box, new region)
        self._step_in_piece = [0]
        for row in range(n):
            for col in range(n):
                region = 1 + col + n * row
                x0, y1 = col * s, p.field_size - row * s
                square = pymunk.Poly(static, [(x0, y1 - s), (x0 + s, y1 - s), (x0 + s, y1), (x0, y1)])
                square.sensor = True
                square.collision_type = _REGION_TYPE0 + region
                square.filter = pymunk.ShapeFilter(categories=_REGION, mask=_POINT)
                self.space.add(square)
                for box in range(p.n_boxes):
                    self.space.on_collision(_REGION_TYPE0 + region, _POINT_TYPE0 + box,
                                            begin=self._crossed, separate=self._crossed, data=box)

    def _crossed(self, arbiter, space, box: int) -> None:
        """A box centre touched or left a region square: re-read its region (rare, plain Python).

        The region is taken from the centre with the same rule as ``region_of``, so a centre
        lying exactly on a boundary line belongs to the east / south region either way.
        """
        if space is not self.space:  # an old space being torn down after a reset
            return
        x, y = self.boxes[box].position
        region = int(region_of((x, y), self.params))
        if self._region[box] != region:
            self._region[box] = region
            self._events.append((self._step_in_piece[0], box, region))

    # ---------------------------------------------------------------- stepping
    def run(self, actions) -> np.ndarray:
        """Play a piece of actuator signals; return the sensor value after each step.

        Args:
            actions: float array (k, 2) in [-1, 1]: per step the left and right wheel
                commands a_1(t), a_2(t) (fractions of v_max).
        Returns:
            int array (k, n_boxes): s(t), the region 1..9 of each box after step t.
        """
        a = np.asarray(actions, dtype=float)
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"actions must have shape (k, 2), got {a.shape}")
        if a.size and not np.abs(a).max() <= 1.0:  # also false for nan
            raise ValueError("actions must be finite and in [-1, 1]")
        start_region = list(self._region)
        self._events.clear()
        commands = (a * self.params.max_wheel_speed).tolist()
        if self.params.motor == "dc":
            self._advance_dc(commands)
        else:
            self._advance(commands)
        sensors = np.empty((len(a), self.params.n_boxes), dtype=np.int64)
        sensors[:] = start_region
        for step, box, region in self._events:
            sensors[step:, box] = region
        return sensors

    def _advance(self, commands: list) -> None:
        """The per-step loop: steer each wheel's ground track along the heading, then step.

        Chipmunk integrates positions before it solves velocities, so each track is aimed
        along theta + omega * dt: the heading the robot has when the wheel constraint is
        solved. Poses are sampled after every ``sample_every``-th step since the reset.
        """
        dt = self.params.dt
        space, robot = self.space._space, self.robot._body
        left, right = self._tracks[0]._body, self._tracks[1]._body
        get_angle, get_spin = _cp.cpBodyGetAngle, _cp.cpBodyGetAngularVelocity
        set_velocity, step = _cp.cpBodySetVelocity, _cp.cpSpaceStep
        cos, sin = math.cos, math.sin
        cell = self._step_in_piece
        every = self.sample_every
        sample_at = every - 1 - self.steps % every if every else -1  # index within this piece
        for i, (v_left, v_right) in enumerate(commands):
            cell[0] = i
            heading = get_angle(robot) + get_spin(robot) * dt
            c = cos(heading)
            s = sin(heading)
            set_velocity(left, (c * v_left, s * v_left))
            set_velocity(right, (c * v_right, s * v_right))
            step(space, dt)
            if i == sample_at:
                self._record_sample()
                sample_at += every
        self.steps += len(commands)

    def _advance_dc(self, commands: list) -> None:
        """The per-step loop with DC motors: each track gets the robot's exact DC response.

        The commanded rim speeds give the target speed v_t = (v_l + v_r) / 2 and spin
        w_t = (v_r - v_l) / b; over one step the robot's forward speed and spin relax towards
        them as exp(-dt / tau) (``WorldParams.dc_time_constants``), and the tracks are set to
        the wheel speeds of that new state, aimed along the heading it will have.
        """
        p = self.params
        dt, half_b, b = p.dt, p.wheel_track / 2, p.wheel_track
        tau_v, tau_w = p.dc_time_constants
        keep_v, keep_w = math.exp(-dt / tau_v), math.exp(-dt / tau_w)
        space, robot = self.space._space, self.robot._body
        left, right = self._tracks[0]._body, self._tracks[1]._body
        get_angle, get_spin = _cp.cpBodyGetAngle, _cp.cpBodyGetAngularVelocity
        get_velocity = _cp.cpBodyGetVelocity
        set_velocity, step = _cp.cpBodySetVelocity, _cp.cpSpaceStep
        cos, sin = math.cos, math.sin
        cell = self._step_in_piece
        every = self.sample_every
        sample_at = every - 1 - self.steps % every if every else -1
        for i, (v_left, v_right) in enumerate(commands):
            cell[0] = i
            angle, velocity = get_angle(robot), get_velocity(robot)
            c, s = cos(angle), sin(angle)
            v_t, w_t = (v_left + v_right) / 2, (v_right - v_left) / b
            v = v_t + (velocity.x * c + velocity.y * s - v_t) * keep_v
            w = w_t + (get_spin(robot) - w_t) * keep_w
            heading = angle + w * dt
            c, s = cos(heading), sin(heading)
            vl, vr = v - w * half_b, v + w * half_b
            set_velocity(left, (c * vl, s * vl))
            set_velocity(right, (c * vr, s * vr))
            step(space, dt)
            if i == sample_at:
                self._record_sample()
                sample_at += every
        self.steps += len(commands)

    def _record_sample(self) -> None:
        """Append [x, y, heading] of the robot and of each box (m, m, rad) to the samples."""
        get_position, get_angle = _cp.cpBodyGetPosition, _cp.cpBodyGetAngle
        row = []
        for body in self._sampled_bodies:
            p = get_position(body)
            row += (p.x, p.y, get_angle(body))
        self._samples.append(row)

    # ---------------------------------------------------------------- reading
    def robot_pose(self) -> tuple[float, float, float]:
        """(x, y, heading): m, m, rad (heading 0 = east, counter-clockwise positive)."""
        x, y = self.robot.position
        return (x, y, self.robot.angle)

    def box_positions(self) -> np.ndarray:
        """(n_boxes, 2) array of box centres, m."""
        return np.array([tuple(b.position) for b in self.boxes], dtype=float)

    def box_angles(self) -> np.ndarray:
        """(n_boxes,) array of box orientations, rad."""
        return np.array([b.angle for b in self.boxes], dtype=float)

    def sensors(self) -> np.ndarray:
        """The current sensor value s(t), int array (n_boxes,) of regions 1..9."""
        return np.array(self._region, dtype=np.int64)

    def pose_samples(self) -> np.ndarray:
        """(j, 3) array of robot poses (x, y, heading), sampled every ``sample_every`` steps
        since the reset (after steps sample_every, 2 sample_every, ...)."""
        return self._sample_array()[:, 0]

    def box_samples(self) -> np.ndarray:
        """(j, n_boxes, 3) array of box poses (x, y, angle), sampled with the robot poses."""
        return self._sample_array()[:, 1:]

    def _sample_array(self) -> np.ndarray:
        return np.array(self._samples, dtype=float).reshape(-1, 1 + self.params.n_boxes, 3)
