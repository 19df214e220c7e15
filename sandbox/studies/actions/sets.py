"""The base action set as a product: ``BaseAction`` (one group), ``BaseActionSet`` (the set,
saved to and loaded from JSON exactly: format ``sandbox.BaseActionSet/1``), ``FragmentSet``
(the one fragment-set type gym and downstream play), ``base_action_set`` (measure, group and
name the kept fragments of trials) and ``format_table``."""

from __future__ import annotations

import json
import numbers
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from ...experiment import TrialResult
from ...files import atomic_write_text
from ...world import WorldParams
from ...effects import ActionSetParams, Effect, empty_field, group_effects, measure_effects, name_effect

_FORMAT = "sandbox.BaseActionSet/1"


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
    """K named action fragments: action k of a learner (the transfer study's) or of gym's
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
