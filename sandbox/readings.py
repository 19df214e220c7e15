"""The alternatives: other readings of what section 2 leaves open, as small named strategies.

``algorithm.py`` writes Algorithm A's own reading of each open point in place: eq 14's
t = tau dt and U(-1, 1) in ``f_rnd``, the discard rule ``lifetime_rate`` in
``Explorer._judge``. This module holds only what A can be switched to, by name
(``ExplorerParams(discard=...)``, ``--discard``) or as an object (``run_trial(discard=...)``),
and the menus of names (A's own included, ``OWN_*``) that a config is checked against. A new
reading is one class here and one entry in its table (docs/readings.md).

Discard rule, eqs 18-19 (``DISCARDS``): when a play of I_i is judged, and whether it leaves
U_I. The paper says "I_i with w_i < w is discarded" with the threshold w = 0, which read
literally never discards (w_i >= 0), so A would be A'. Each reading below is another answer.

Eq 14 (``TIME_AXES``, ``ALTERNATIVE_LOW``): other meanings of t, another range of b, c, d.

This module imports nothing from the sandbox: a reading sees only the numbers it is given.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Protocol

import numpy as np

__all__ = ["OWN_DISCARD", "OWN_TIME_BASE", "OWN_COEFFICIENTS", "Judgement", "Discard",
           "DISCARDS", "DISCARD_READINGS", "SPANS", "TIME_AXES", "TIME_BASES", "COEFFICIENTS",
           "ALTERNATIVE_LOW"]

# The names of Algorithm A's own readings, whose code is in algorithm.py (the defaults of
# params.ExplorerParams; a test checks they agree).
OWN_DISCARD = "lifetime_rate"      # Explorer._judge: w_i < P(A) over I_i's lifetime
OWN_TIME_BASE = "seconds"          # f_rnd: eq 14's t = tau * dt, s
OWN_COEFFICIENTS = "symmetric"     # f_rnd: b, c, d ~ U(-1, 1)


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
    the play's credit window, l_u - 1 steps after its end, has closed; A's own timing).
    birth_credit: I_i starts with u_i = v_i = its length (its discovery counts for it).
    drops(j, threshold, grace_plays, k) is called with Table 1's threshold w, then
    ``grace_plays`` and ``base_rate_k`` of ExplorerParams, in that order.
    """

    when = "window"
    birth_credit = False

    def drops(self, j: Judgement, threshold: float, grace_plays: int, k: float) -> bool:
        raise NotImplementedError


class Own(Discard):
    """Algorithm A's own rule, ``lifetime_rate``: its code is in ``algorithm.Explorer._judge``,
    and this entry only names it (``DISCARDS[OWN_DISCARD]`` given as ``discard=`` is A)."""

    def drops(self, j, threshold, grace_plays, k):
        raise NotImplementedError("A's own discard rule is written in algorithm.Explorer._judge")


class Never(Discard):
    """Nothing is ever discarded: Algorithm A' of section 3.1."""

    when = "never"

    def drops(self, j, threshold, grace_plays, k):
        return False


class Literal(Discard):
    """The text as written: judge right after each play, drop if w_i < the threshold w. With
    w = 0 this never drops (w_i >= 0), so it equals A'; kept to show the literal reading."""

    when = "play"

    def drops(self, j, threshold, grace_plays, k):
        return j.w_i < threshold


class BirthCredit(Discard):
    """I_i's own discovery counts for it: born with u_i = v_i = l_i, so w_i starts at 1 and
    falls as plays find nothing; judged once each play's window has closed, drop if w_i < the
    threshold w (needs w > 0 to ever drop)."""

    birth_credit = True

    def drops(self, j, threshold, grace_plays, k):
        return j.w_i < threshold


class AfterWindow(Discard):
    """Judge a play only once its credit window has closed (a play whose discovery comes a
    few steps after it is not judged too early), and drop if w_i <= threshold w: one that never
    contributed leaves after its first judged play."""

    def drops(self, j, threshold, grace_plays, k):
        return j.w_i <= threshold


class AfterPlays(Discard):
    """AfterWindow with patience: drop if w_i <= the threshold w from the ``grace_plays``-th
    judged play on (the first world's default)."""

    def drops(self, j, threshold, grace_plays, k):
        return j.judged >= grace_plays and j.w_i <= threshold


class Rate(Discard):
    """Eq 19 read as a comparison: w_i = P(A | I_i) is worth keeping only while it beats the
    base rate P(A) of finding something new at all. Drop if w_i < P(A), once there is evidence
    enough, u_i P(A) >= k (the discoveries expected from I_i's plays by chance). The readings
    of this family differ only in the steps P(A) is measured over (``span``); A's own,
    over I_i's lifetime, is written in ``algorithm.Explorer._judge``."""

    def __init__(self, span: str) -> None:
        self.span = span

    def drops(self, j, threshold, grace_plays, k):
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
    # A's own: P(A) over the steps played since I_i was extracted (algorithm.Explorer._judge)
    OWN_DISCARD: Own(),
    # P(A) over the last ``rate_window`` episodes: the rate now, the same for every fragment.
    "window_rate": Rate("window"),
    # P(A | f_rnd) over I_i's lifetime: does I_i beat the noise it displaces in eq 17, now?
    "noise_rate": Rate("noise"),
})
DISCARD_READINGS = tuple(DISCARDS)


# --------------------------------------------------------------------------- eq 14
def _periods(tau: np.ndarray, l: int, step_s: float) -> np.ndarray:  # noqa: E741
    return 2.0 * np.pi * tau / l


def _steps(tau: np.ndarray, l: int, step_s: float) -> np.ndarray:  # noqa: E741
    return tau


# eq 14's t at step tau = 0 .. l-1 of a fragment of l steps, other than A's t = tau dt:
# whole periods over the fragment (t = 2 pi tau / l) or the step count.
TIME_AXES = MappingProxyType({"periods": _periods, "steps": _steps})
TIME_BASES = ("periods", OWN_TIME_BASE, "steps")
# eq 14's b, c, d ~ U(low, 1) other than A's U(-1, 1): "positive" U(0, 1)
ALTERNATIVE_LOW = MappingProxyType({"positive": 0.0})
COEFFICIENTS = (OWN_COEFFICIENTS, "positive")
