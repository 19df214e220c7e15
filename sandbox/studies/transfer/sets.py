"""The action sets: the transfer study's, K = 8 each (docs/transfer.md, section 1), and the four
of the paper-sensor comparison (``python -m sandbox downstream``), all ``actions.FragmentSet``.

``source_jobs``     the A and A' source trials (``store.Job``) of the given seeds.
``a_set``           A's base action set at the end of a trial (``actions.base_action_set``),
                    filled up to K with the next most played kept fragments.
``aprime_set``      A''s K most played kept fragments (``kept_set``).
``random_set_for``  K f_rnd fragments (eq 14) from ``default_rng([21, source_seed])``.
``hand_set``        forward, backward, turn ±90°, turn ±45°, arc left / right.
Each is an ``actions.FragmentSet``; an empty U_I gives ``None`` (nothing to transfer).
The paper-sensor comparison's: ``discovered_set`` (A's base action set), ``kept_set`` (A', the
most played fragments), ``hand_designed_set`` (forward, backward, turn left / right 90°,
``turn_command``), ``random_set`` (f_rnd, eq 14); ``build_sets`` makes all four from the source
trials; an empty U_I raises ``EmptyActionSet``. How each is built: docs/decisions.md,
"Downstream learning".
"""

from __future__ import annotations

import math

import numpy as np

from ..actions import BaseActionSet, FragmentSet, base_action_set, measure_effect
from ...algorithm import f_rnd
from ...params import ExplorerParams
from ...experiment import TrialResult, as_config
from ...limits import check_int, check_real
from ...records import Job
from ...world import WorldParams

__all__ = ["K", "SET_NAMES", "RANDOM_TAG", "source_jobs", "a_set", "aprime_set",
           "random_set_for", "hand_set", "EmptyActionSet", "turn_command", "hand_designed_set",
           "random_set", "f_rnd_set", "discovered_set", "kept_set", "build_sets"]

K = 8  # members per set
RANDOM_TAG = 21  # the random sets' generator: default_rng([RANDOM_TAG, source seed]) (issue 21)
SET_NAMES = ("A (discovered)", "A' (kept, most played)", "random f_rnd", "hand-designed")


def source_jobs(seeds, resets: int, steps_per_reset: int) -> dict[str, list[Job]]:
    """{"A": [...], "A'": [...]}: one trial per seed, the defaults' config of each algorithm."""
    return {name: [Job(as_config(name), int(s), resets, steps_per_reset) for s in seeds]
            for name in ("A", "A'")}


def a_set(summary, k: int = K, params: WorldParams | None = None) -> FragmentSet | None:
    """A's base action set of ``summary`` (a TrialSummary or TrialResult), K members: the k
    groups with most credit; with fewer groups, their representatives then the next most
    played kept fragments (ties: more credit v_i, then id) not yet in it. Fewer kept
    fragments than k: a smaller set. None if U_I is empty."""
    check_int("k", k, 1)
    if not summary.fragments:
        return None
    params = params if params is not None else WorldParams.from_dict(summary.world) \
        if isinstance(summary.world, dict) else summary.config.world
    groups = base_action_set(_as_result(summary), params)
    labels = [b.name for b in groups][:k]
    frags = [b.actions for b in groups][:k]
    ids = [b.members[0][1] for b in groups][:k]
    ranked = sorted(summary.fragments, key=lambda f: (-int(f["plays"]), -int(f["v"]), int(f["id"])))
    for f in ranked:
        if len(frags) >= k:
            break
        if int(f["id"]) not in ids:
            group = next(b.name for b in groups if any(m[1] == int(f["id"]) for m in b.members))
            labels.append(f"{group}, variant I_{f['id']}")
            frags.append(f["actions"])
            ids.append(int(f["id"]))
    return FragmentSet(SET_NAMES[0], tuple(labels), tuple(frags), tuple(ids))


class _Source:
    """A TrialSummary seen as the one trial ``base_action_set`` reads (its config and size)."""

    def __init__(self, summary):
        self.fragments = summary.fragments
        self.config = as_config("A")
        self.seed, self.resets, self.steps_per_reset = summary.seed, summary.resets, summary.steps_per_reset


def _as_result(summary):
    return summary if hasattr(summary, "config") else _Source(summary)


def aprime_set(summary, k: int = K) -> FragmentSet | None:
    """A''s ``k`` most played kept fragments; None if U_I is empty."""
    if not summary.fragments:
        return None
    return kept_set(summary, k, SET_NAMES[1])


def random_set_for(source_seed: int, k: int = K) -> FragmentSet:
    """``k`` random f_rnd fragments (eq 14, 10-50 steps) from ``default_rng([21, source_seed])``."""
    fs = random_set(k, np.random.default_rng([RANDOM_TAG, int(source_seed)]))
    return FragmentSet(SET_NAMES[2], fs.labels, fs.fragments)


def hand_set(params: WorldParams = WorldParams(), steps: int = 50) -> FragmentSet:
    """Forward and backward ((±0.5, ±0.5), ``steps`` steps), turn left / right 90° and 45°
    (``turn_command``: calibrated until ``measure_effect`` reads the angle), arc left
    ((0.25, 0.5)) and arc right ((0.5, 0.25)): 8 constant commands of ``steps`` steps each."""
    u90, u45 = turn_command(params, steps, 90.0), turn_command(params, steps, 45.0)
    commands = [(0.5, 0.5), (-0.5, -0.5), (-u90, u90), (u90, -u90), (-u45, u45), (u45, -u45),
                (0.25, 0.5), (0.5, 0.25)]
    labels = ("forward", "backward", "turn left 90°", "turn right 90°", "turn left 45°",
              "turn right 45°", "arc left", "arc right")
    return FragmentSet(SET_NAMES[3], labels, tuple(np.tile(c, (steps, 1)) for c in commands))


# --------------------------------------------------------------------------- the paper-sensor comparison's sets

class EmptyActionSet(ValueError):
    """A source trial kept no fragment in U_I, so there is no action set to learn with."""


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
    return f_rnd_set(lengths, rng, explorer)


def f_rnd_set(lengths, rng: np.random.Generator, explorer: ExplorerParams = ExplorerParams(),
              name: str = "random f_rnd") -> FragmentSet:
    """One random Fourier fragment f_rnd (eq 14) per entry of ``lengths`` (steps), in order,
    all from ``rng``, with n_k and the eq 14 setting of ``explorer``."""
    lengths = [int(n) for n in lengths]
    frags = tuple(f_rnd(n, rng, n_k=explorer.n_k, time_base=explorer.time_base,
                        coefficients=explorer.coefficients, step_s=explorer.step_s) for n in lengths)
    return FragmentSet(name, tuple(f"f_rnd {i + 1} ({n} steps)" for i, n in enumerate(lengths)), frags)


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
