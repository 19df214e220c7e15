"""The four action sets of the comparison, all of one type, ``actions.FragmentSet``.

``discovered_set`` (A's base action set), ``kept_set`` (A', the most played fragments),
``hand_designed_set`` (forward, backward, turn left / right 90°, ``turn_command``),
``random_set`` (f_rnd, eq 14); ``build_sets`` makes all four from the source trials. How
each is built: docs/decisions.md, "Downstream learning".
"""

from __future__ import annotations

import math

import numpy as np

from ..actions import BaseActionSet, FragmentSet, base_action_set, measure_effect
from ...algorithm import f_rnd
from ...params import ExplorerParams
from ...experiment import TrialResult
from ...limits import check_int, check_real
from ...world import WorldParams

__all__ = ["EmptyActionSet", "turn_command", "hand_designed_set", "random_set",
           "discovered_set", "kept_set", "build_sets"]


class EmptyActionSet(ValueError):
    """A source trial kept no fragment in U_I, so there is no action set to learn with."""


# --------------------------------------------------------------------------- the action sets

def turn_command(params: WorldParams = WorldParams(), steps: int = 50,
                 degrees: float = 90.0) -> float:
    """The wheel command u for which (-u, u) held ``steps`` steps turns the robot ``degrees``
    to the left, from rest in an empty field (``actions.measure_effect``).

    Start from the no-slip kinematics, turn rate = 2 u v_max / track (rad/s), so
    u0 = (degrees in rad) * track / (2 v_max * steps * dt); then a few secant steps on the
    measured turn (the robot needs a moment to spin up, so u0 turns a little less).
    """
    target = math.radians(degrees)

    def turn(u: float) -> float:
        return measure_effect(np.tile([-u, u], (steps, 1)), params).turn_rad

    u0 = target * params.wheel_track / (2 * params.max_wheel_speed * steps * params.dt)
    u1 = u0 * 1.1
    f0, f1 = turn(u0) - target, turn(u1) - target
    for _ in range(8):
        if abs(f1) < math.radians(0.1) or f1 == f0:
            break
        u0, u1, f0 = u1, min(1.0, u1 - f1 * (u1 - u0) / (f1 - f0)), f1
        f1 = turn(u1) - target
    return float(u1)


def hand_designed_set(params: WorldParams = WorldParams(), steps: int = 50,
                      forward_u: float = 0.5) -> FragmentSet:
    """Forward, backward, turn left 90°, turn right 90°: constant wheel commands, ``steps``
    (l_u = 50) steps each. forward_u = 0.5 drives about 0.9 m in 1 s (the size of the
    discovered straight moves); the turn command comes from ``turn_command``."""
    check_real("forward_u", forward_u, 0.0, 1.0, open_low=True)
    u = turn_command(params, steps)
    commands = [(forward_u, forward_u), (-forward_u, -forward_u), (-u, u), (u, -u)]
    return FragmentSet("hand-designed", ("forward", "backward", "turn left 90°", "turn right 90°"),
                       tuple(np.tile(c, (steps, 1)) for c in commands))


def random_set(k: int, rng: np.random.Generator, explorer: ExplorerParams = ExplorerParams()) -> FragmentSet:
    """``k`` random Fourier fragments f_rnd (eq 14), lengths uniform in [l_min, l_max] of
    ``explorer`` (10-50 steps), n_k and the eq 14 setting of ``explorer``."""
    check_int("k", k, 1)
    lengths = [int(rng.integers(explorer.l_min, explorer.l_max + 1)) for _ in range(k)]
    frags = tuple(f_rnd(n, rng, n_k=explorer.n_k, time_base=explorer.time_base,
                        coefficients=explorer.coefficients, step_s=explorer.step_s) for n in lengths)
    return FragmentSet("random f_rnd", tuple(f"f_rnd {i + 1} ({n} steps)" for i, n in enumerate(lengths)),
                       frags)


def discovered_set(action_set: BaseActionSet, name: str = "A (discovered)") -> FragmentSet:
    """One fragment per base action: its representative (the group's most played member)."""
    if not len(action_set):
        raise EmptyActionSet("the base action set is empty: the trial kept no fragment in U_I")
    return action_set.fragment_set(name)


def kept_set(result: TrialResult, k: int, name: str = "A' (kept, most played)") -> FragmentSet:
    """The ``k`` most played fragments of a trial's final U_I (ties: more credit v_i, then id)."""
    check_int("k", k, 1)
    ranked = sorted(result.fragments, key=lambda f: (-int(f["plays"]), -int(f["v"]), int(f["id"])))[:k]
    if not ranked:
        raise EmptyActionSet("the trial kept no fragment in U_I")
    return FragmentSet(name, tuple(f"I_{f['id']} ({f['plays']} plays)" for f in ranked),
                       tuple(f["actions"] for f in ranked), tuple(int(f["id"]) for f in ranked))


def build_sets(a_result: TrialResult, aprime_result: TrialResult, random_seed: int = 0,
               params: WorldParams | None = None) -> tuple[list[FragmentSet], BaseActionSet]:
    """The four sets of the comparison (the ``sets`` docstring) and A's base action set.
    K = len(A's base action set) for the random and A' sets; the hand-designed set has 4.
    params: the world the sets are measured in (default: the A trial's own world)."""
    params = a_result.config.world if params is None else params
    a_set = base_action_set(a_result, params)
    discovered = discovered_set(a_set)
    k = len(discovered)
    sets = [discovered, kept_set(aprime_result, k), hand_designed_set(params),
            random_set(k, np.random.default_rng(random_seed), a_result.config.explorer)]
    return sets, a_set
