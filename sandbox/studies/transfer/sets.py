"""The action sets of the transfer study, K = 8 each (docs/transfer.md, section 1).

``source_jobs``     the A and A' source trials (``store.Job``) of the given seeds.
``a_set``           A's base action set at the end of a trial (``actions.base_action_set``),
                    filled up to K with the next most played kept fragments.
``aprime_set``      A''s K most played kept fragments (``downstream.kept_set``).
``random_set_for``  K f_rnd fragments (eq 14) from ``default_rng([21, source_seed])``.
``hand_set``        forward, backward, turn ±90°, turn ±45°, arc left / right.
Each is an ``actions.FragmentSet``; an empty U_I gives ``None`` (nothing to transfer).
"""

from __future__ import annotations

import numpy as np

from ..actions import FragmentSet, base_action_set
from ..downstream import kept_set, random_set, turn_command
from ...experiment import as_config
from ...limits import check_int
from ...records import Job
from ...world import WorldParams

__all__ = ["K", "SET_NAMES", "RANDOM_TAG", "source_jobs", "a_set", "aprime_set",
           "random_set_for", "hand_set"]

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
    (``downstream.turn_command``: calibrated until ``measure_effect`` reads the angle), arc left
    ((0.25, 0.5)) and arc right ((0.5, 0.25)): 8 constant commands of ``steps`` steps each."""
    u90, u45 = turn_command(params, steps, 90.0), turn_command(params, steps, 45.0)
    commands = [(0.5, 0.5), (-0.5, -0.5), (-u90, u90), (u90, -u90), (-u45, u45), (u45, -u45),
                (0.25, 0.5), (0.5, 0.25)]
    labels = ("forward", "backward", "turn left 90°", "turn right 90°", "turn left 45°",
              "turn right 45°", "arc left", "arc right")
    return FragmentSet(SET_NAMES[3], labels, tuple(np.tile(c, (steps, 1)) for c in commands))
