"""Readings of what section 2 leaves open, as small named strategies (docs/decisions.md).

``algorithm.py`` runs the paper's algorithm with the chosen readings; everything it can be
switched to lives here, by name. A new reading is one class here and one entry in its table.

Discard rule, eqs 18-19 (``DISCARDS``): when a play of I_i is judged, and whether it leaves
U_I. The paper says "I_i with w_i < w is discarded" with w = 0, which read literally never
discards (w_i >= 0), so A would be A'. Each reading below is one answer.

Eq 14 (``TIME_BASES``, ``COEFFICIENTS``): what t is, and the range of b, c, d.

This module imports nothing from the sandbox: a reading sees only the numbers it is given.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Protocol

import numpy as np

__all__ = ["Judgement", "Discard", "DISCARDS", "DISCARD_READINGS", "SPANS", "TIME_AXES",
           "TIME_BASES", "COEFFICIENTS", "COEFFICIENT_LOW", "time_axis"]


# --------------------------------------------------------------------------- eqs 18-19
class Judgement(Protocol):
    """What a reading may look at when one play of I_i is judged (``Explorer`` gives it).

    w_i, u_i, judged: eq 18's w_i = v_i / u_i, the steps u_i played, the plays judged so far.
    p_a(span): eq 19's P(A), the share of played steps inside some discovery's window
    t - l_u + 1 .. t, over the steps of ``span`` (one of ``SPANS``).
    """

    w_i: float
    u_i: int
    judged: int

    def p_a(self, span: str) -> float: ...


# P(A) measured over: the whole trial; I_i's lifetime (the steps since it was extracted); the
# last ``rate_window`` episodes; the f_rnd steps of I_i's lifetime (P(A | f_rnd)).
SPANS = ("trial", "lifetime", "window", "noise")


class Discard:
    """A reading of the discard rule. ``drops`` says whether one judged play sends I_i out.

    when: "never" (nothing is judged: A'), "play" (right after each play) or "window" (once
    the play's credit window, l_u - 1 steps after its end, has closed).
    birth_credit: I_i starts with u_i = v_i = its length (its discovery counts for it).
    """

    when = "window"
    birth_credit = False

    def drops(self, j: Judgement, w: float, grace_plays: int, k: float) -> bool:
        raise NotImplementedError


class Never(Discard):
    """Nothing is ever discarded: Algorithm A' of section 3.1."""

    when = "never"

    def drops(self, j, w, grace_plays, k):
        return False


class Literal(Discard):
    """The text as written: judge right after each play, drop if w_i < w. With w = 0 this
    never drops (w_i >= 0), so it equals A'; kept to show that the literal reading is empty."""

    when = "play"

    def drops(self, j, w, grace_plays, k):
        return j.w_i < w


class BirthCredit(Discard):
    """I_i's own discovery counts for it: born with u_i = v_i = l_i, so w_i starts at 1 and
    falls as plays find nothing; judged once each play's window has closed, drop if w_i < w
    (needs w > 0 to ever drop)."""

    birth_credit = True

    def drops(self, j, w, grace_plays, k):
        return j.w_i < w


class AfterWindow(Discard):
    """Judge a play only once its credit window has closed (a play whose discovery comes a
    few steps after it is not judged too early), and drop if w_i <= w: a fragment that never
    contributed leaves after its first judged play."""

    def drops(self, j, w, grace_plays, k):
        return j.w_i <= w


class AfterPlays(Discard):
    """AfterWindow with patience: drop if w_i <= w from the ``grace_plays``-th judged play on
    (the first world's default)."""

    def drops(self, j, w, grace_plays, k):
        return j.judged >= grace_plays and j.w_i <= w


class Rate(Discard):
    """Eq 19 read as a comparison: w_i = P(A | I_i) is worth keeping only while it beats the
    base rate P(A) of finding something new at all. Drop if w_i < P(A), once there is evidence
    enough, u_i P(A) >= k (the discoveries expected from I_i's plays by chance). The readings
    of this family differ only in the steps P(A) is measured over (``span``)."""

    def __init__(self, span: str) -> None:
        self.span = span

    def drops(self, j, w, grace_plays, k):
        p_a = j.p_a(self.span)
        return j.u_i * p_a >= k and j.w_i < p_a


DISCARDS = MappingProxyType({
    "never": Never(),
    "literal": Literal(),
    "after_window": AfterWindow(),
    "after_plays": AfterPlays(),
    "birth_credit": BirthCredit(),
    # P(A) since the trial's first step (protocol 1's choice). It remembers the rich early
    # episodes, so a fragment born late is judged against a rate nothing late can reach.
    "base_rate": Rate("trial"),
    # P(A) over the steps played since I_i was extracted: w_i counts I_i's plays since its
    # birth, so the two rates cover the same span.
    "lifetime_rate": Rate("lifetime"),
    # P(A) over the last ``rate_window`` episodes: the rate now, the same for every fragment.
    "window_rate": Rate("window"),
    # P(A | f_rnd) over I_i's lifetime: does I_i beat the noise it displaces in eq 17, now?
    "noise_rate": Rate("noise"),
})
DISCARD_READINGS = tuple(DISCARDS)


# --------------------------------------------------------------------------- eq 14
def _periods(tau: np.ndarray, l: int, step_s: float) -> np.ndarray:  # noqa: E741
    return 2.0 * np.pi * tau / l


def _seconds(tau: np.ndarray, l: int, step_s: float) -> np.ndarray:  # noqa: E741
    return tau * step_s


def _steps(tau: np.ndarray, l: int, step_s: float) -> np.ndarray:  # noqa: E741
    return tau


# eq 14's t at step tau = 0 .. l-1 of a fragment of l steps: whole periods over the fragment
# (t = 2 pi tau / l), physical time (t = tau * step_s, s; the frozen setting) or the step count.
TIME_AXES = MappingProxyType({"periods": _periods, "seconds": _seconds, "steps": _steps})
TIME_BASES = tuple(TIME_AXES)
# eq 14's b, c, d ~ U(low, 1): "symmetric" U(-1, 1) (the frozen setting) or "positive" U(0, 1)
COEFFICIENT_LOW = MappingProxyType({"symmetric": -1.0, "positive": 0.0})
COEFFICIENTS = tuple(COEFFICIENT_LOW)


def time_axis(time_base: str, l: int, step_s: float) -> np.ndarray:  # noqa: E741
    """Eq 14's t at tau = 0 .. l-1 steps, by ``time_base`` (one of TIME_BASES)."""
    return TIME_AXES[time_base](np.arange(l, dtype=float), l, step_s)
