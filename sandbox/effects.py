"""Step 1-3 of the base action set: measure what a fragment I_i does (``Effect``, in
``empty_field``), group alike effects (``group_effects``) and name them (``name_effect``), by
the rules of ``ActionSetParams``. The package docstring (``sandbox/studies/actions/__init__.py``) has
the whole story."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import Sequence

import numpy as np

from .episodes import TOUCH_M, FromRest, play_from_rest
from .limits import check_real
from .world import WorldParams

_EMPTY_MARGIN_M = 0.05  # m, gap left between the box ring and the field's edge in empty_field


@dataclass(frozen=True)
class ActionSetParams:
    """How effects are grouped and named. Validated on creation: every value > 0.

    Grouping (``group_effects``): one unit of distance in the normalised effect space is
        forward_scale_m: 0.25 m of forward displacement,
        sideways_scale_m: 0.25 m of sideways displacement,
        turn_scale_deg: 30° of heading change;
    a fragment joins a group when its effect is within distance 1 of the group's leader.

    Naming (``name_effect``), with d = the displacement (m) and |turn| (°):
        min_turn_deg: |turn| below this (15°) is "no turn": the move is straight or "stay";
        stay_m: d below this (0.1 m) with no turn is "stay";
        in_place_m: d below this (0.25 m) with a turn is a "turn" in place, else an "arc";
        side_note_m: a straight move drifting sideways by this (0.25 m) or more says so.
    """

    forward_scale_m: float = 0.25
    sideways_scale_m: float = 0.25
    turn_scale_deg: float = 30.0
    min_turn_deg: float = 15.0
    stay_m: float = 0.1
    in_place_m: float = 0.25
    side_note_m: float = 0.25

    def __post_init__(self):
        for f in fields(self):
            object.__setattr__(self, f.name, check_real(f.name, getattr(self, f.name), 0.0, open_low=True))

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ActionSetParams":
        return cls(**d)


@dataclass(frozen=True)
class Effect:
    """What one fragment does to the robot, played from rest in an empty field.

    Measured in the robot's start frame (x forward along the start heading, y to its left):
    forward_m: forward displacement of the robot's centre, m (negative = backward).
    sideways_m: sideways displacement, m, left positive.
    turn_rad: heading change, rad, counter-clockwise (left) positive, unwrapped: two full
        turns are 4π, not 0.
    duration_s: l · dt, s, the fragment's length in time.
    steps: l, the fragment's length in physics steps.
    obstructed: a box moved more than 1 cm while the fragment played, or the robot came
        within reach of a wall (its centre closer to one than half its diagonal + 1 cm): it
        travelled far enough to meet the field's edge, so the effect is not a free move.
    The pose is taken at the end of the last step; the robot may still be moving then (the
    next piece takes over from there).
    """

    forward_m: float
    sideways_m: float
    turn_rad: float
    duration_s: float
    steps: int
    obstructed: bool = False

    @property
    def turn_deg(self) -> float:
        """Heading change in degrees, counter-clockwise positive."""
        return math.degrees(self.turn_rad)

    @property
    def distance_m(self) -> float:
        """Straight-line displacement of the robot's centre, m."""
        return math.hypot(self.forward_m, self.sideways_m)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "Effect":
        return cls(**d)


# ---------------------------------------------------------------------- 1. measure
def empty_field(params: WorldParams = WorldParams()) -> WorldParams:
    """``params`` with the boxes as far from the centre as the field allows (5 cm from its
    edge), so the centre of the field is empty. Only ``box_start_radius`` changes: the robot's
    physics is untouched. With the default world the ring is 4.60 m out, so a fragment moving
    the robot's centre less than about 3.9 m from the start never reaches a box."""
    half_box = params.box_size * math.sqrt(0.5)
    return replace(params, box_start_radius=params.field_size / 2 - half_box - _EMPTY_MARGIN_M)


def measure_effects(fragments: Sequence, params: WorldParams = WorldParams()) -> list[Effect]:
    """``measure_effect`` for many fragments, with one World (reset before each)."""
    arrays = [np.asarray(a, dtype=float) for a in fragments]
    for a in arrays:
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"actions must have shape (l, 2), got {a.shape}")
    return [effect_of(played, params) for played in play_from_rest(arrays, empty_field(params))]


def effect_of(played: FromRest, params: WorldParams = WorldParams()) -> Effect:
    """The ``Effect`` of one replay (``episodes.from_rest``): from its start pose
    ``played.path[0]`` to its end pose ``played.path[-1]``, in the start frame; l = the
    replay's steps (its path is one pose longer). ``params``: the world it was played in."""
    (x0, y0, heading0), (x, y, heading) = played.path[0], played.path[-1]
    # The displacement in the start frame: rotate the world-frame one by -heading0.
    dx, dy = x - x0, y - y0
    c, s = math.cos(heading0), math.sin(heading0)
    reach = math.hypot(params.robot_length, params.robot_width) / 2 + TOUCH_M  # m
    near_wall = min(played.path[:, :2].min(), params.field_size - played.path[:, :2].max()) < reach
    steps = len(played.path) - 1
    return Effect(forward_m=c * dx + s * dy, sideways_m=-s * dx + c * dy,
                  turn_rad=heading - heading0,  # Chipmunk never wraps a body's angle: unwrapped
                  duration_s=steps * params.dt, steps=steps,
                  obstructed=bool(played.touched_a_box or near_wall))


def measure_effect(actions, params: WorldParams = WorldParams()) -> Effect:
    """Play one fragment from rest and measure its effect (see ``Effect``).

    Args:
        actions: (l, 2) wheel commands a_1 (left), a_2 (right) in [-1, 1].
        params: the world; it is played in ``empty_field(params)``, from the reset pose
            (field centre, facing east, at rest).
    """
    return measure_effects([actions], params)[0]


# ---------------------------------------------------------------------- 2. group
def _point(effect: Effect, rules: ActionSetParams) -> np.ndarray:
    """The effect in the normalised space: one unit = one scale of ``rules``."""
    return np.array([effect.forward_m / rules.forward_scale_m,
                     effect.sideways_m / rules.sideways_scale_m,
                     effect.turn_deg / rules.turn_scale_deg])


def group_effects(effects: Sequence[Effect], rules: ActionSetParams = ActionSetParams()) -> list[list[int]]:
    """Group alike effects; return the groups as lists of indices into ``effects``.

    Leader clustering, one pass in the given order (so: deterministic):
    each effect is a point (forward / 0.25 m, sideways / 0.25 m, turn / 30°) with the scales
    of ``rules``; it joins the group whose leader is nearest, if that leader is within
    distance 1 (Euclidean); otherwise it leads a new group. A leader is the first effect of
    its group, so callers pass the effects most important first (``base_action_set``: most
    played first) and the leader is then the group's most important member. Every member
    lies within distance 1 of its leader, so a group is at most 0.5 m or 60° wide.

    Why this and not a grid of cells: two nearly equal effects on either side of a cell
    boundary would land in different cells; around a leader they cannot. Why not k-means:
    the number of base actions is what we want to find, not something to choose. Duration
    is left out on purpose: the same move made faster is the same base action.

    Groups come in the order their leaders appear; members in input order.
    """
    leaders: list[np.ndarray] = []
    groups: list[list[int]] = []
    for i, effect in enumerate(effects):
        p = _point(effect, rules)
        best, best_distance = None, math.inf  # the nearest leader (the first one on a tie)
        for g, leader in enumerate(leaders):
            distance = float(np.linalg.norm(p - leader))
            if distance < best_distance:
                best, best_distance = g, distance
        if best_distance > 1.0:
            leaders.append(p)
            groups.append([i])
        else:
            groups[best].append(i)
    return groups


# ---------------------------------------------------------------------- 3. name
def name_effect(effect: Effect, rules: ActionSetParams = ActionSetParams()) -> str:
    """A human name for an effect. With d = displacement (m), turn in degrees (left +):

    |turn| < 15° and d < 0.1 m          "stay"
    |turn| < 15°                        "forward 1.2 m" / "backward 0.8 m" (the forward part;
                                        ", 0.3 m left" added when it drifts >= 0.25 m sideways)
    |turn| >= 15° and d < 0.25 m        "turn left 88°" / "turn right 95°" (in place)
    otherwise                           "arc left 0.6 m / 45°" (d, then the turn; left/right
                                        is the turn's sense), "backward arc right ..." when
                                        the robot ends up behind its start
    Thresholds are the naming fields of ``rules``. Angles are unwrapped: "turn left 400°".
    """
    d, turn = effect.distance_m, effect.turn_deg
    side = "left" if turn > 0 else "right"
    if abs(turn) < rules.min_turn_deg:
        if d < rules.stay_m:
            return "stay"
        name = f"{'forward' if effect.forward_m >= 0 else 'backward'} {abs(effect.forward_m):.1f} m"
        if abs(effect.sideways_m) >= rules.side_note_m:
            name += f", {abs(effect.sideways_m):.1f} m {'left' if effect.sideways_m > 0 else 'right'}"
        return name
    if d < rules.in_place_m:
        return f"turn {side} {abs(turn):.0f}°"
    arc = "arc" if effect.forward_m >= 0 else "backward arc"
    return f"{arc} {side} {d:.1f} m / {abs(turn):.0f}°"
