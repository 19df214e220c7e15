"""The discovered base action set as a product: what each kept fragment I_i does, grouped and named.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, sections 4-5: the robot's
extracted fragments settle on four base actions, "go forward", "go backward", "turn 90
degrees right" and "turn 90 degrees left". The paper reads them off motion-vector heat maps
(Fig 8); this module reads them off the fragments themselves.

At the end of a trial, U_I holds the extracted action fragments I_i (actuator arrays (l, 2):
per step the left and right wheel command a_1, a_2 in [-1, 1]) with their use u_i, credit
v_i (sec 2.5, eq 18) and plays. Three steps turn them into a base action set:

1. measure (``measure_effect``): play each I_i from rest, from the start pose (field centre,
   facing east), in an empty field, and measure where the robot ends up in its start frame:
   forward and sideways displacement (m), heading change (rad), duration (s). "Empty" is the
   world's own physics with the boxes put as far out as ``WorldParams`` allows
   (``empty_field``); the robot is not affected by where the boxes are.
2. group (``group_effects``): fragments whose effects are alike form one base action
   (leader clustering in a normalised effect space, explained there).
3. name (``name_effect``): "forward 1.2 m", "turn left 88°", "arc left 0.6 m / 45°", ...

``base_action_set(results)`` does all three for one or more ``TrialResult``; the result
(``BaseActionSet``) saves to and loads from JSON exactly, actuator arrays included.
``FragmentSet`` is the one fragment-set type (named actuator arrays) that gym.py and
downstream/ play; ``BaseActionSet.fragment_set()`` and ``FragmentSet.of`` make one::

    python -m sandbox run --algorithm A --resets 20 --out runs/A
    python -m sandbox actions --from runs/A --out runs/A/actions.json
"""

from __future__ import annotations

import json
import math
import numbers
import os
import tempfile
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from .episodes import TOUCH_M, from_rest
from .experiment import TrialResult
from .files import DamagedFile, atomic_write_text, read_json, sha256_of
from .world import World, WorldParams

__all__ = ["ActionSetParams", "Effect", "BaseAction", "BaseActionSet", "FragmentSet", "empty_field",
           "measure_effect", "measure_effects", "group_effects", "name_effect",
           "base_action_set", "format_table", "trial_files", "load_trials", "check_out",
           "action_set_gif"]

_FORMAT = "sandbox.BaseActionSet/1"
_TRIAL_FORMAT = "sandbox.TrialResult/1"  # what TrialResult.save writes into its .json
_SUMMARY_FORMAT = "sandbox.TrialSummary/2"  # a stored summary that keeps its final U_I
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
            value = getattr(self, f.name)
            if not (isinstance(value, numbers.Real) and not isinstance(value, bool)
                    and math.isfinite(value) and value > 0):
                raise ValueError(f"{f.name} must be a finite number > 0, got {value!r}")
            object.__setattr__(self, f.name, float(value))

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


def _frozen(actions) -> np.ndarray:
    a = np.array(actions, dtype=np.float64).reshape(-1, 2)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class BaseAction:
    """One base action: a group of kept fragments I_i with alike effects.

    name: human name of ``effect`` (``name_effect``), made unique within its set.
    actions: (l, 2) float64, read-only: the representative fragment's wheel commands a_1, a_2
        (left, right) in [-1, 1], one row per step of dt; the group's most played member.
    effect: the measured effect of ``actions``.
    count: number of fragments in the group.
    credit_share: Σ v_i of the group / Σ v_i of all fragments (v_i: credited steps, sec 2.5);
        0 for every group when no fragment earned credit.
    plays: Σ plays of the group's fragments (times an I_i was chosen, eq 17).
    u: Σ u_i, steps the group's fragments were played (eq 18's denominator).
    v: Σ v_i, steps of them credited with a discovery (eq 18's numerator).
    members: (source, id) of every fragment in the group, representative first; source
        indexes ``BaseActionSet.sources``, id is the fragment's id in that trial.
    Equality compares the actuator arrays bit for bit.
    """

    name: str
    actions: np.ndarray
    effect: Effect
    count: int
    credit_share: float
    plays: int
    u: int
    v: int
    members: tuple[tuple[int, int], ...]

    def __post_init__(self):
        object.__setattr__(self, "actions", _frozen(self.actions))
        object.__setattr__(self, "members", tuple((int(s), int(i)) for s, i in self.members))

    @property
    def steps(self) -> int:
        """l, the representative's length in steps."""
        return len(self.actions)

    def __eq__(self, other):
        if not isinstance(other, BaseAction):
            return NotImplemented
        return (self.actions.shape == other.actions.shape
                and self.actions.tobytes() == other.actions.tobytes()
                and all(getattr(self, f.name) == getattr(other, f.name)
                        for f in fields(self) if f.name != "actions"))

    __hash__ = None

    def to_dict(self) -> dict:
        return {"name": self.name, "actions": self.actions.tolist(), "effect": self.effect.to_dict(),
                "count": self.count, "credit_share": self.credit_share, "plays": self.plays,
                "u": self.u, "v": self.v, "members": [list(m) for m in self.members]}

    @classmethod
    def from_dict(cls, d: dict) -> "BaseAction":
        d = dict(d)
        d["effect"] = Effect.from_dict(d["effect"])
        d["members"] = tuple(tuple(m) for m in d["members"])
        return cls(**d)


@dataclass(frozen=True)
class BaseActionSet:
    """A discovered base action set and where it came from.

    base_actions: the groups, most credit (Σ v_i) first, then most plays.
    sources: one dict per trial used: "file" (or None), "name", "seed", "resets",
        "steps_per_reset", "n_fragments" (n(U_I) at its end), "config" (``Config.to_dict``)
        and "measured_in" (the ``WorldParams`` dict the effects were measured in).
    params: the grouping and naming rules used.
    """

    base_actions: tuple[BaseAction, ...]
    sources: tuple[dict, ...] = ()
    params: ActionSetParams = field(default_factory=ActionSetParams)

    def __post_init__(self):
        object.__setattr__(self, "base_actions", tuple(self.base_actions))
        # Through JSON once, so a loaded set compares equal (tuples become lists, etc.).
        object.__setattr__(self, "sources", tuple(json.loads(json.dumps(list(self.sources)))))

    def __len__(self) -> int:
        return len(self.base_actions)

    def __iter__(self) -> Iterator[BaseAction]:
        return iter(self.base_actions)

    @property
    def names(self) -> list[str]:
        return [b.name for b in self.base_actions]

    def get(self, name: str) -> BaseAction:
        """The base action called ``name``; KeyError if there is none."""
        for b in self.base_actions:
            if b.name == name:
                return b
        raise KeyError(f"no base action named {name!r}; names: {self.names}")

    def to_dict(self) -> dict:
        return {"format": _FORMAT, "params": self.params.to_dict(), "sources": list(self.sources),
                "base_actions": [b.to_dict() for b in self.base_actions]}

    @classmethod
    def from_dict(cls, d: dict) -> "BaseActionSet":
        if d.get("format") != _FORMAT:
            raise ValueError(f"not a base action set (format {d.get('format')!r}, expected {_FORMAT!r})")
        return cls(tuple(BaseAction.from_dict(b) for b in d["base_actions"]), tuple(d["sources"]),
                   ActionSetParams.from_dict(d["params"]))

    def save(self, path: "str | os.PathLike") -> Path:
        """Write the set as JSON, atomically. Python writes a float as its shortest repr and
        reads it back to the same bits, so ``load(save(s)) == s`` exactly."""
        text = json.dumps(self.to_dict(), indent=1, allow_nan=False)
        return atomic_write_text(path, text + "\n")

    @classmethod
    def load(cls, path: "str | os.PathLike") -> "BaseActionSet":
        return cls.from_dict(json.loads(Path(path).read_text()))

    def fragment_set(self, name: str = "base action set") -> "FragmentSet":
        """The set as a ``FragmentSet``: one fragment per base action, its representative (the
        group's most played member), labelled with its name; ``sources``: that member's id."""
        return FragmentSet(name, tuple(b.name for b in self), tuple(b.actions for b in self),
                           tuple(b.members[0][1] for b in self))


@dataclass(frozen=True, eq=False)
class FragmentSet:
    """K named action fragments: action k of a learner (downstream/) or of gym's
    ``FragmentActions`` plays ``fragments[k]`` whole. Validated on creation.

    name: the set's label in tables and plots.
    labels: one name per fragment ("forward 0.9 m", ...).
    fragments: K read-only float arrays (l_k, 2): wheel commands a_1 (left), a_2 (right) in
        [-1, 1], one row per step of dt.
    sources: per fragment, the id of the extracted fragment I_i it is (-1 if none).
    """

    name: str
    labels: tuple[str, ...]
    fragments: tuple[np.ndarray, ...]
    sources: tuple[int, ...] = ()

    def __post_init__(self):
        frags = []
        for k, a in enumerate(self.fragments):
            a = np.array(a, dtype=np.float64)
            if a.ndim != 2 or a.shape[1] != 2 or len(a) == 0:
                raise ValueError(f"fragment {k} must have shape (l, 2) with l >= 1, got {a.shape}")
            if not np.abs(a).max() <= 1.0:
                raise ValueError(f"fragment {k}: wheel commands must be finite and in [-1, 1]")
            a.flags.writeable = False
            frags.append(a)
        if not frags:
            raise ValueError(f"the set {self.name!r} holds no fragment")
        if len(self.labels) != len(frags):
            raise ValueError(f"labels must have {len(frags)} entries, got {len(self.labels)}")
        sources = tuple(int(s) for s in self.sources) or (-1,) * len(frags)
        if len(sources) != len(frags):
            raise ValueError(f"sources must have {len(frags)} entries, got {len(sources)}")
        object.__setattr__(self, "fragments", tuple(frags))
        object.__setattr__(self, "labels", tuple(str(s) for s in self.labels))
        object.__setattr__(self, "sources", sources)

    def __len__(self) -> int:
        return len(self.fragments)

    @property
    def lengths(self) -> np.ndarray:
        """l_k of every fragment, steps."""
        return np.array([len(a) for a in self.fragments], dtype=np.int64)

    @classmethod
    def of(cls, source, name: str = "fragments") -> "FragmentSet":
        """The one conversion to a FragmentSet. A FragmentSet is returned as is, a
        BaseActionSet through ``fragment_set``; otherwise the fragments are taken from
        ``source.fragments`` (a TrialResult's final U_I) or ``source.actions`` if it has one,
        else from ``source`` itself: (l, 2) arrays, objects with ``.actions`` (ActionFragment,
        ExtractedFragment, BaseAction) or dicts with "actions" (their "id" is the source).
        A single (l, 2) array is a TypeError: pass a list of fragments."""
        if isinstance(source, FragmentSet):
            return source
        if isinstance(source, BaseActionSet):
            return source.fragment_set()
        for attr in ("fragments", "actions"):
            items = getattr(source, attr, None)
            if items is not None and not callable(items):
                source = items
                break
        if isinstance(source, np.ndarray) and source.ndim == 2:
            raise TypeError("pass a list of fragments, not a single (l, 2) array")
        arrays, ids = [], []
        for item in source:
            ident = item.get("id", -1) if isinstance(item, dict) else getattr(item, "id", -1)
            item = item["actions"] if isinstance(item, dict) else item
            arrays.append(getattr(item, "actions", item))
            ids.append(int(ident) if isinstance(ident, numbers.Integral) else -1)
        return cls(name, tuple(f"fragment {k}" for k in range(len(arrays))), tuple(arrays),
                   tuple(ids))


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
    world = World(empty_field(params), sample_every=1)
    reach = math.hypot(params.robot_length, params.robot_width) / 2 + TOUCH_M  # m
    effects = []
    for a in arrays:
        played = from_rest(world, a)
        (x0, y0, heading0), (x, y, heading) = played.path[0], played.path[-1]
        # The displacement in the start frame: rotate the world-frame one by -heading0.
        dx, dy = x - x0, y - y0
        c, s = math.cos(heading0), math.sin(heading0)
        near_wall = min(played.path[:, :2].min(), params.field_size - played.path[:, :2].max()) < reach
        effects.append(Effect(
            forward_m=c * dx + s * dy, sideways_m=-s * dx + c * dy,
            turn_rad=heading - heading0,  # Chipmunk never wraps a body's angle: unwrapped
            duration_s=len(a) * params.dt, steps=len(a),
            obstructed=bool(played.touched_a_box or near_wall)))
    return effects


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


# ---------------------------------------------------------------------- the set
def _source(result: TrialResult, file, measured_in: WorldParams) -> dict:
    return {"file": None if file is None else str(file), "name": result.config.name,
            "seed": int(result.seed), "resets": int(result.resets),
            "steps_per_reset": int(result.steps_per_reset), "n_fragments": len(result.fragments),
            "config": result.config.to_dict(), "measured_in": empty_field(measured_in).to_dict()}


def base_action_set(results: "Sequence[TrialResult] | TrialResult", params: WorldParams | None = None, *,
                    rules: ActionSetParams = ActionSetParams(), files: Sequence | None = None) -> BaseActionSet:
    """The base action set of the final U_I of one or more trials.

    Every kept fragment of every trial is measured (``measure_effect``, in
    ``empty_field(params)``, or in each trial's own world when ``params`` is None), the
    fragments are ordered most played first (ties: more credit v_i, then trial, then id),
    grouped (``group_effects``) and named (``name_effect``; a repeated name gets " (2)", ...).
    A group's representative is its leader, i.e. its most played fragment, and the group's
    effect is the representative's own, so ``measure_effect(b.actions) == b.effect``.

    Args:
        results: a TrialResult or a list of them (fragments are pooled).
        params: the world to measure in; default each trial's ``config.world``.
        rules: grouping and naming rules.
        files: the file each result was loaded from, recorded in ``sources`` (optional).
    """
    if not isinstance(results, (list, tuple)):
        results = [results]
    results = list(results)
    if not results:
        raise ValueError("results must hold at least one TrialResult")
    if files is not None and len(files) != len(results):
        raise ValueError(f"files must have {len(results)} entries, got {len(files)}")
    sources, pool = [], []  # pool: (source index, fragment dict, effect)
    for k, result in enumerate(results):
        world = params if params is not None else result.config.world
        sources.append(_source(result, None if files is None else files[k], world))
        effects = measure_effects([f["actions"] for f in result.fragments], world)
        pool += [(k, f, e) for f, e in zip(result.fragments, effects)]
    pool.sort(key=lambda x: (-int(x[1]["plays"]), -int(x[1]["v"]), x[0], int(x[1]["id"])))

    total_v = sum(int(f["v"]) for _, f, _ in pool)
    groups = []
    for members in group_effects([e for _, _, e in pool], rules):
        _, leader, effect = pool[members[0]]
        frags = [pool[i][1] for i in members]
        v = sum(int(f["v"]) for f in frags)
        groups.append(dict(
            actions=leader["actions"], effect=effect, count=len(members),
            credit_share=v / total_v if total_v else 0.0, plays=sum(int(f["plays"]) for f in frags),
            u=sum(int(f["u"]) for f in frags), v=v,
            members=tuple((pool[i][0], int(pool[i][1]["id"])) for i in members)))
    # Leaders come most played first; the set lists most credit first (stable: then plays).
    groups.sort(key=lambda g: (-g["v"], -g["plays"]))
    seen: dict[str, int] = {}
    actions = []
    for g in groups:
        name = name_effect(g["effect"], rules)
        seen[name] = seen.get(name, 0) + 1
        actions.append(BaseAction(name=name if seen[name] == 1 else f"{name} ({seen[name]})", **g))
    return BaseActionSet(tuple(actions), tuple(sources), rules)


def format_table(action_set: BaseActionSet) -> str:
    """The table ``python -m sandbox actions`` prints: one row per base action."""
    n_frag = sum(b.count for b in action_set)
    trials = ", ".join(f"{s['name'] or '?'} seed {s['seed']}" for s in action_set.sources)
    lines = [f"base action set: {len(action_set)} base action(s) from {n_frag} kept fragment(s) "
             f"(final U_I) of {len(action_set.sources)} trial(s): {trials}"]
    if not len(action_set):
        lines.append("  no base actions: U_I is empty (Random extracts nothing; A may have "
                     "discarded everything)")
        return "\n".join(lines)
    width = max(28, *(len(b.name) for b in action_set))
    lines.append(f"  {'#':>2}  {'name':<{width}} {'count':>5} {'credit':>7} {'plays':>6} {'l':>4}"
                 f" {'forward':>8} {'sideways':>8} {'turn':>7} {'time':>6}")
    lines.append(f"  {'':>2}  {'':<{width}} {'':>5} {'Σv_i %':>7} {'':>6} {'step':>4}"
                 f" {'m':>8} {'m':>8} {'°':>7} {'s':>6}")
    for k, b in enumerate(action_set, 1):
        e = b.effect
        lines.append(f"  {k:>2}  {b.name:<{width}} {b.count:>5} {100 * b.credit_share:>6.1f}% {b.plays:>6}"
                     f" {b.steps:>4} {e.forward_m:>8.2f} {e.sideways_m:>8.2f} {e.turn_deg:>7.1f}"
                     f" {e.duration_s:>6.2f}" + ("  *" if e.obstructed else ""))
    lines.append("  effect of the representative (most played member), played from rest in an empty "
                 "field; sideways and turn: left positive")
    if any(b.effect.obstructed for b in action_set):
        lines.append("  * met a box or a wall at the field's edge: not a free move")
    return "\n".join(lines)


# ---------------------------------------------------------------------- files
def trial_files(folder: "str | os.PathLike", seed: int | None = None,
                name: str | None = None) -> list[Path]:
    """The trials in ``folder``: every ``*.json`` in it that ``TrialResult.save`` wrote
    (``python -m sandbox run --out``) or that a trial store holds as a summary with its final
    U_I (``figures/data/trials``), with its ``.npz`` beside it, sorted by name; only those of
    ``seed`` and of the config ``name`` if given (a store holds every configuration: there
    ``name`` defaults to "A"). Returns the paths without suffix. Raises ValueError naming
    ``--from`` (or ``--seed``) when there is none, and naming the file when a trial is
    damaged: a .json beside an .npz that is not JSON, or a trial's .json without its .npz."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"--from must be a folder of trial results, got {str(folder)!r} (no such folder)")
    found, seeds = [], set()
    for path in sorted(folder.glob("*.json")):
        stem = path.with_name(path.name[: -len(".json")])
        has_npz = stem.with_name(stem.name + ".npz").is_file()
        try:
            meta = read_json(path)
        except DamagedFile as damage:
            if has_npz:  # a trial's own .json: never skip it silently
                raise ValueError(f"--from holds a damaged trial: {damage}") from None
            continue  # some other file
        except OSError:
            continue
        kind = meta.get("format") if isinstance(meta, dict) else None
        if kind not in (_TRIAL_FORMAT, _SUMMARY_FORMAT):
            continue
        if not has_npz:
            raise ValueError(f"--from holds a damaged trial: {str(path)!r} has no "
                             f"{stem.name + '.npz'!r} beside it")
        wanted = name if name is not None or kind == _TRIAL_FORMAT else "A"
        if wanted is not None and meta.get("name") != wanted and \
                meta.get("config", {}).get("name") != wanted:
            continue
        seeds.add(meta.get("seed"))
        if seed is None or meta.get("seed") == seed:
            found.append(stem)
    if not seeds:
        raise ValueError(f"--from must hold trial results (<name>_seed<k>.json + .npz from "
                         f"'python -m sandbox run --out'), found none in {str(folder)!r}")
    if not found:
        raise ValueError(f"--seed {seed} matches no trial in {str(folder)!r} "
                         f"(seeds there: {', '.join(str(s) for s in sorted(seeds))})")
    return found


def load_trials(files: Sequence) -> list:
    """Load each path of ``trial_files`` (a TrialResult, or a TrialSummary from a store, checked
    against the sha256 in its job record); a broken trial, or trials of different worlds or
    sizes (resets x steps_per_reset) pooled together, is a ValueError naming ``--from``."""
    from .analysis import TrialSummary
    results = []
    for stem in files:
        try:
            meta = read_json(f"{stem}.json")
            load = TrialSummary.load if meta.get("format") == _SUMMARY_FORMAT else TrialResult.load
            _check_store_record(Path(stem))
            results.append(load(stem))
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
            raise ValueError(f"--from holds a trial that cannot be read: {str(stem)!r}.json/.npz "
                             f"({type(error).__name__}: {error})") from None
    worlds = {json.dumps(r.config.world.to_dict(), sort_keys=True) for r in results}
    if len(worlds) > 1:
        raise ValueError(f"--from pools trials of {len(worlds)} different worlds: pick one "
                         f"setting's trials (--seed, or a folder of one run)")
    sizes = {}  # (resets, steps_per_reset) -> the first file of that size
    for stem, r in zip(files, results):
        sizes.setdefault((int(r.resets), int(r.steps_per_reset)), stem)
    if len(sizes) > 1:
        shown = "; ".join(f"{a} x {b} in {str(stem)!r}" for (a, b), stem in sizes.items())
        raise ValueError(f"--from pools trials of {len(sizes)} different sizes (resets x "
                         f"steps_per_reset: {shown}): pick trials of one size (--seed, or a "
                         f"folder of one run)")
    return results


def _check_store_record(stem: Path) -> None:
    """A trial store entry (``<key>.job.json`` beside it) must match the sha256 its record
    holds for its .npz and .json (sandbox/store.py); DamagedFile naming the file if not."""
    record = stem.with_name(stem.name + ".job.json")
    if not record.exists():
        return
    checksums = read_json(record).get("sha256") or {}
    for kind, expected in checksums.items():
        path = stem.with_name(f"{stem.name}.{kind}")
        if sha256_of(path) != expected:
            raise DamagedFile(path, "its sha256 differs from the one in the store's job record")


def check_out(path: "str | os.PathLike", option: str = "--out") -> Path:
    """Make sure a file can be written at ``path`` (creating its folder); ValueError otherwise."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{option} must be a file path, got the folder {str(path)!r}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path.parent):
            pass
    except OSError as error:
        raise ValueError(f"{option} must be a writable file path, got {str(path)!r} "
                         f"({error.strerror})") from None
    return path


def action_set_gif(action_set: BaseActionSet, path, *, max_actions: int | None = None,
                   every: int = 1, fps: int = 20, dpi: float = 70.0) -> Path:
    """A GIF playing each base action's representative from the start pose, labelled with
    its name, in the first source's measuring world: played here (``episodes.from_rest``),
    drawn by ``render.fragment_gif``."""
    from .render import fragment_gif  # matplotlib only when a GIF is asked for

    chosen = list(action_set)[:max_actions]
    if not chosen:
        raise ValueError("the base action set is empty: nothing to play")
    world = (WorldParams.from_dict(action_set.sources[0]["measured_in"]) if action_set.sources
             else empty_field())
    labels = [f"base action {k}/{len(chosen)}: {b.name} "
              f"({100 * b.credit_share:.0f}% of credit, {b.plays} plays)" for k, b in enumerate(chosen, 1)]
    fragments = [np.asarray(b.actions, dtype=float).reshape(-1, 2) for b in chosen]
    player = World(world, sample_every=1)
    played = [from_rest(player, a) for a in fragments]  # each from a fresh reset
    return fragment_gif(played, fragments, path, params=world, labels=labels,
                        every=every, fps=fps, dpi=dpi)
