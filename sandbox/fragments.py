"""Action fragments (section 2.2, eqs 1-13) and the two kinds the explorer hands out.

``ActionFragment``: the paper's full notation F = [s | a], F_A + F_B (eqs 10-12) and F[ts:te]
(eq 13), for reading beside section 2.2, for the notebooks and for tests. The algorithm
(``algorithm.py``) keeps only the actuator part: a ``Piece`` g(j) of eq 17 handed to the world,
and an ``ExtractedFragment`` I_i of U_I with its credit (sec 2.4-2.5); ``kept_record`` is
I_i as a trial's results keep the final U_I.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ActionFragment", "Piece", "ExtractedFragment", "kept_record"]


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array

@dataclass(frozen=True, eq=False)
class ActionFragment:
    """Action fragment F = [s_1 .. s_m | a_1 .. a_n]^T of length l (eqs 1-3).

    sensors: int array (l, m), row t is s(t) = (s_1(t) .. s_m(t)).
    actions: float array (l, n), row t is (a_1(t) .. a_n(t)).
    The arrays are copied and made read-only, so a fragment never changes.
    """

    sensors: np.ndarray
    actions: np.ndarray

    def __post_init__(self) -> None:
        s = np.array(self.sensors, dtype=np.int64)
        a = np.array(self.actions, dtype=np.float64)
        if s.ndim != 2 or a.ndim != 2:
            raise ValueError(f"sensors and actions must be 2-D (l, m) and (l, n), "
                             f"got shapes {s.shape} and {a.shape}")
        if len(s) != len(a):
            raise ValueError(f"sensors and actions must have the same length l, "
                             f"got {len(s)} and {len(a)}")
        object.__setattr__(self, "sensors", _frozen(s))
        object.__setattr__(self, "actions", _frozen(a))

    @classmethod
    def empty(cls, m: int, n: int) -> ActionFragment:
        """The fragment of length 0 with m sensors and n actuators (neutral for +)."""
        return cls(np.zeros((0, m), dtype=np.int64), np.zeros((0, n)))

    @property
    def l(self) -> int:  # noqa: E743 - the paper's symbol
        """Data length l, steps."""
        return len(self.actions)

    @property
    def m(self) -> int:
        """Number of sensors."""
        return self.sensors.shape[1]

    @property
    def n(self) -> int:
        """Number of actuators."""
        return self.actions.shape[1]

    def __len__(self) -> int:
        return self.l

    def __add__(self, other: ActionFragment) -> ActionFragment:
        """F_C = F_A + F_B (eq 10): F_B follows F_A in time (eqs 11-12)."""
        if not isinstance(other, ActionFragment):
            return NotImplemented
        if (self.m, self.n) != (other.m, other.n):
            raise ValueError(f"cannot join fragments with (m, n) = {(self.m, self.n)} "
                             f"and {(other.m, other.n)}: sensors and actuators must match")
        return ActionFragment(np.concatenate([self.sensors, other.sensors]),
                              np.concatenate([self.actions, other.actions]))

    def __getitem__(self, span: slice) -> ActionFragment:
        """Sub action fragment F[ts:te] (eq 13), Python slice semantics (te excluded)."""
        if not isinstance(span, slice):
            raise TypeError("index a fragment with a slice F[ts:te] (eq 13)")
        return ActionFragment(self.sensors[span], self.actions[span])

    def __eq__(self, other) -> bool:
        if not isinstance(other, ActionFragment):
            return NotImplemented
        return (np.array_equal(self.sensors, other.sensors)
                and np.array_equal(self.actions, other.actions)
                and (self.m, self.n) == (other.m, other.n))

    __hash__ = None


@dataclass(frozen=True, eq=False)
class Piece:
    """One g(j) of eq 17, handed to the world.

    actions: (l, n_actuators) float64 actuator signals, read-only.
    source: -1 for a random fragment f_rnd(l_g), else the id of the ExtractedFragment played.
    """

    actions: np.ndarray
    source: int

    def __len__(self) -> int:
        return len(self.actions)


@dataclass(eq=False)
class ExtractedFragment:
    """One extracted action fragment I_i (sec 2.4-2.5). The explorer updates it as it plays;
    read it, do not change it.

    id: unique, increasing in extraction order, never reused within a trial.
    actions: (l_i, n) actuator part of I_i, read-only; l_i <= l_u.
    born_step: total step index (over the trial) of the discovery that extracted it.
    u, v: u_i, steps of I_i played so far, and v_i, those credited to a discovery (eq 18).
    plays: number of plays (a prefix cut by a reset counts as a play).
    judged: plays whose credit window has closed and that were judged.
    discarded_step: total step at which it left U_I, -1 while it is in U_I.
    parent: id of the I_k whose copy was being played at the discovery step, -1 if that step
        came from f_rnd: the fragment's lineage.
    mark: the explorer's counters at extraction (``Explorer._counters``), for P(A) since then.
    """

    id: int
    actions: np.ndarray
    born_step: int
    u: int
    v: int
    plays: int = 0
    judged: int = 0
    discarded_step: int = -1
    parent: int = -1
    mark: tuple = (0, 0, 0, 0)

    @property
    def w_i(self) -> float:
        """w_i = v_i / u_i (eqs 18-19), an estimate of P(discovery | I_i); nan if u_i = 0."""
        return self.v / self.u if self.u else math.nan


def kept_record(fragment: ExtractedFragment) -> dict:
    """I_i as the results keep the final U_I (``TrialResult.fragments``, ``EpisodeRecord.fragments``,
    ``TrialSummary.fragments``): {"id", "actions", "u", "v", "plays", "born_step"}, Python ints
    and a copy of the actuator part."""
    return {"id": int(fragment.id), "actions": np.array(fragment.actions), "u": int(fragment.u),
            "v": int(fragment.v), "plays": int(fragment.plays), "born_step": int(fragment.born_step)}
