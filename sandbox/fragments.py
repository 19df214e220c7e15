"""Action fragments, eqs 1-13 of the paper (section 2.2): F = [s | a], F_A + F_B, F[ts:te].

The algorithm itself (``algorithm.py``) keeps only the actuator part of a fragment, as a
numpy array; this class is the paper's full notation, for reading beside section 2.2, for the
notebooks and for tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ActionFragment"]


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
