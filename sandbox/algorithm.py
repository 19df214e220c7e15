"""The paper's algorithm: random motion, Algorithm A / A' / Random (section 2.3-2.5, Fig 3).

Source: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, eqs 14-19 and Table 1.

Read it top to bottom beside section 2: eq 14 ``f_rnd`` (sec 2.3, with A's t = tau dt and
U(-1, 1) written in place); the bins of D_m; then the explorer: eqs 15-16 ``play_episode``
(F'_p = g(1) + g(2) + ..., cut to the episode: F_p = F'_p[0 : l]), eq 17 ``next_piece``,
sec 2.4's undiscovered values and the extraction of I_i into U_I (``observe``, ``_discover``,
``_extract``), and sec 2.5's eqs 18-19: credit v_i, use u_i, w_i = v_i / u_i and A's discard
rule, w_i against P(A) over I_i's lifetime (``_credit``, ``_judge``, ``p_a``). The input checks
sit apart, at the end (the boundary), so that the steps read as the paper's.

Each reading of what the text leaves open (docs/readings.md) is written here as A runs it;
another reading, by name (``ExplorerParams``) or as an object (``discard=``), is one of the
alternatives of ``readings.py``. Eqs 1-13 and the two things the explorer hands out, a Piece
g(j) and an ExtractedFragment I_i: ``fragments.py``. Time is counted in steps.

The module speaks only sensor integers and actuator arrays: no physics, numpy and the standard
library only, with the bottom-layer modules ``limits`` (checks), ``params`` (Table 1),
``fragments`` and ``readings``. ``episodes.play`` joins it to the world::

    explorer.start_episode(world.reset())            # after every reset
    explorer.play_episode(world.run, 50_000)         # eqs 15-17 and sec 2.4-2.5, piece by piece
"""

from __future__ import annotations

from collections import deque
from typing import Callable

import numpy as np

from .fragments import ExtractedFragment, Piece
from .limits import DT, check_choice, check_int, check_real
from .params import ExplorerParams
from .readings import (ALTERNATIVE_LOW, COEFFICIENTS, DISCARDS, OWN_COEFFICIENTS, OWN_TIME_BASE,
                       TIME_AXES, TIME_BASES, Discard, Own)

__all__ = ["Explorer", "PieceHook", "bin_index", "f_rnd"]

_MAX_BINS = 100_000_000
# called after each piece: (piece, actions played (k, n), sensors (k, m), offsets in the piece
# of the undiscovered values, episode step at which the piece began)
PieceHook = Callable[[Piece, np.ndarray, np.ndarray, np.ndarray, int], None]


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


# --------------------------------------------------------------------------- eq 14
def _fourier_basis(l: int, n_k: int, time_base: str, step_s: float) -> np.ndarray:  # noqa: E741
    """Columns [1, cos(k t) for k = 1..n_k, sin(k t) for k = 1..n_k] at tau = 0 .. l-1."""
    tau = np.arange(l, dtype=float)
    if time_base == OWN_TIME_BASE:
        t = tau * step_s                         # A's t: physical time, s (t = tau dt)
    else:
        t = TIME_AXES[time_base](tau, l, step_s)
    kt = np.outer(t, np.arange(1, n_k + 1))
    return np.hstack([np.ones((l, 1)), np.cos(kt), np.sin(kt)])


def _coefficient_low(coefficients: str) -> float:
    """b, c, d ~ U(low, 1): A's U(-1, 1), else the alternative's low end."""
    return -1.0 if coefficients == OWN_COEFFICIENTS else ALTERNATIVE_LOW[coefficients]


def _fourier_signal(basis: np.ndarray, rng: np.random.Generator, n_actuators: int,
                    low: float) -> np.ndarray:
    """Eq 14 on a precomputed basis: b, c_1..c_nk, d_1..d_nk ~ U(low, 1), one column per a_j."""
    coeffs = rng.uniform(low, 1.0, size=(basis.shape[1], n_actuators))
    signal = basis @ coeffs                      # a_j = b + sum_k c_k cos(k t) + d_k sin(k t)
    return np.clip(signal, -1.0, 1.0, out=signal)  # the actuator range


def f_rnd(l: int, rng: np.random.Generator,  # noqa: E741 - the paper's symbol
          n_actuators: int = 2, n_k: int = 3, *, time_base: str = ExplorerParams.time_base,
          coefficients: str = ExplorerParams.coefficients, step_s: float = DT) -> np.ndarray:
    """Random action fragment f_rnd(l) of eq 14: (l, n_actuators) signals in [-1, 1].

    a_j(tau) = b_j + sum_{k=1..n_k} (c_kj cos(k t) + d_kj sin(k t)), tau = 0 .. l-1 steps,
    A's t = tau * step_s (s) and b, c, d ~ U(-1, 1), drawn afresh on every call (one
    ``rng.uniform`` call); the sum is clipped to the actuator range [-1, 1]. ``time_base``
    and ``coefficients`` name an alternative (readings.TIME_AXES, ALTERNATIVE_LOW).
    """
    _check_f_rnd(l, n_actuators, n_k, time_base, coefficients, step_s)
    return _fourier_signal(_fourier_basis(l, n_k, time_base, step_s), rng, n_actuators,
                           _coefficient_low(coefficients))


# --------------------------------------------------------------------------- D_m's bins
def _place_values(m: int, n_values: int) -> np.ndarray:
    """Weights n_values^(m-1) .. n_values^0 of s_1 .. s_m in the bin index."""
    return n_values ** np.arange(m - 1, -1, -1, dtype=np.int64)


def bin_index(sensors: np.ndarray, n_values: int):
    """Bin of D_m for sensor values in 1 .. n_values: (s_1-1) n_values^(m-1) + ... + (s_m-1).

    sensors: shape (m,) gives one integer; shape (k, m) gives an int array of shape (k,).
    """
    s = _check_sensor_values(sensors, n_values)
    return (s.astype(np.int64) - 1) @ _place_values(s.shape[-1], n_values)


# --------------------------------------------------------------------------- the explorer
class Explorer:
    """Algorithm A / A' / Random (sections 2.4-2.5, Fig 3). Hands out one piece at a time.

    n_sensors: m; n_values: values per sensor (1 .. n_values, 9 regions in the paper);
    n_actuators: n; max_episode_steps: steps between resets (50,000 in the paper).
    discard: a ``readings.Discard`` object in place of ``params.discard`` (a student's own).
    The only randomness is ``rng``, used by ``next_piece``.

    Protocol: ``start_episode(s0)`` after every reset, then ``play_episode(run, steps)``, or
    by hand ``next_piece()`` and ``observe(sensors)`` with the sensor values after each step
    played of that piece. Read-only state: ``fragments`` (U_I), ``all_fragments``,
    ``discarded``, ``n_discovered`` (n_d), ``n_bins``, ``cover_rate`` (eq 20), ``histogram``
    (D_m), ``episode_step``, ``total_steps``, ``n_episodes``, ``params``.
    """

    def __init__(self, params: ExplorerParams, n_sensors: int, n_values: int,
                 rng: np.random.Generator, n_actuators: int = 2,
                 max_episode_steps: int = 50_000, discard: "Discard | None" = None) -> None:
        _check_explorer(params, n_sensors, n_values, rng, n_actuators, max_episode_steps, discard)
        self.params, self._rng = params, rng
        self.n_sensors, self.n_values, self.n_actuators = n_sensors, n_values, n_actuators
        self.max_episode_steps, self.n_bins = max_episode_steps, n_values ** n_sensors
        # the discard rule: A's own (None, written in _judge), or an alternative reading
        reading = DISCARDS[params.discard] if discard is None else discard
        self._reading = None if isinstance(reading, Own) else reading
        # A judges a play once its credit window has closed, and I_i is born with u_i = v_i = 0
        self._when = "window" if self._reading is None else self._reading.when
        self._birth_credit = False if self._reading is None else self._reading.birth_credit

        # D_m: counts of closed episodes + the bins of the running one; seen[b] <=> n_b > 0
        self._place = _place_values(n_sensors, n_values)
        self._offset = int(self._place.sum())         # subtracts 1 from every s_i
        self._counts = np.zeros(self.n_bins, dtype=np.int64)
        self._seen = np.zeros(self.n_bins, dtype=bool)
        self.n_discovered = 0                          # n_d of eq 20

        # F, the running episode's steps: bin, actions, source (-1: f_rnd), credited yet
        self._ep_bins = np.zeros(max_episode_steps, dtype=np.int64)
        self._ep_actions = np.zeros((max_episode_steps, n_actuators))
        self._ep_source = np.full(max_episode_steps, -1, dtype=np.int64)
        self._ep_credited = np.zeros(max_episode_steps, dtype=bool)
        self.episode_step = self.total_steps = self.n_episodes = 0
        # eq 19's counts: steps inside some discovery's window (P(A) = that / steps played),
        # the same for f_rnd's steps alone, and both at the start of recent episodes
        self._window_steps = self._rnd_steps = self._rnd_window_steps = 0
        self._episode_marks: deque[tuple[int, int]] = deque(maxlen=params.rate_window)

        # eq 14's basis for every random length l_g, computed once
        self._basis = {length: _fourier_basis(length, params.n_k, params.time_base, params.step_s)
                       for length in range(params.l_min, params.l_max + 1)}
        self._low = _coefficient_low(params.coefficients)

        self.all_fragments: list[ExtractedFragment] = []   # every I_i ever extracted, index = id
        self.fragments: list[ExtractedFragment] = []       # U_I
        self.discarded: list[ExtractedFragment] = []       # in discard order
        self._waiting: deque[tuple[int, ExtractedFragment]] = deque()  # (window closes at, play)
        self._piece: Piece | None = None
        self._no_offsets = _frozen(np.zeros(0, dtype=np.intp))

    @property
    def n_fragments(self) -> int:
        """n(U_I)."""
        return len(self.fragments)

    @property
    def cover_rate(self) -> float:
        """Sensor cover rate r_s = n_d / n_bin (eq 20)."""
        return self.n_discovered / self.n_bins

    @property
    def histogram(self) -> np.ndarray:
        """Copy of D_m: n_b of every bin, shape (n_bins,)."""
        return self._counts + np.bincount(self._ep_bins[:self.episode_step], minlength=self.n_bins)

    # ----------------------------------------------------------------- episodes
    def start_episode(self, sensors0: np.ndarray) -> None:
        """Begin an episode after a reset; sensors0 (shape (m,)) is the value right after it.

        It is counted in D_m but is never a discovery. The last episode's plays are judged
        (their credit windows cannot reach into the new episode), and the step buffers restart.
        """
        b0 = int(bin_index(_check_start(sensors0, self.n_sensors), self.n_values))
        self._piece = None
        while self._waiting:                       # the old episode is over: windows closed
            self._judge(self._waiting.popleft()[1])
        used = self.episode_step
        self._counts += np.bincount(self._ep_bins[:used], minlength=self.n_bins)
        self._ep_credited[:used] = False
        self.episode_step = 0
        self.n_episodes += 1
        self._episode_marks.append((self.total_steps, self._window_steps))
        self._counts[b0] += 1
        if not self._seen[b0]:
            self._seen[b0] = True
            self.n_discovered += 1

    # ----------------------------------------------------------------- eqs 15-16
    def play_episode(self, run: Callable[[np.ndarray], np.ndarray], l: int,  # noqa: E741
                     on_piece: PieceHook | None = None) -> None:
        """Eqs 15-16 from the world's current state to episode step ``l``: F'_p = g(1) + g(2)
        + ..., each g(j) drawn (eq 17) when the last one ends, and F_p = F'_p[0 : l]: the
        reset cuts the last piece. ``run`` plays actions (k, n) and returns the sensor values
        (k, m) after each step (``World.run``); ``on_piece`` sees each piece after it."""
        while self.episode_step < l:
            piece = self.next_piece()                           # g(j), eq 17
            start = self.episode_step
            actions = piece.actions[:l - start]                 # eq 16: F'_p[0 : l]
            sensors = run(actions)
            found = self.observe(sensors)                       # sec 2.4-2.5
            if on_piece is not None:
                on_piece(piece, actions, sensors, found, start)

    # ----------------------------------------------------------------- eq 17
    def next_piece(self) -> Piece:
        """Draw the next g(j) of eq 17 (``play_episode`` strings them into F_p).

        With probability r_r, or always if U_I is empty or extraction is off: f_rnd(l_g) with
        l_g uniform in [l_min, l_max]. Otherwise an I_k chosen uniformly from U_I, so each
        with probability (1 - r_r) / n(U_I).
        """
        _check_started(self)
        p, rng = self.params, self._rng
        if p.extract and self.fragments and rng.random() >= p.r_r:          # eq 17, I_k
            fragment = self.fragments[rng.integers(len(self.fragments))]
            piece = Piece(fragment.actions, fragment.id)
        else:                                                                # eq 17, f_rnd(l_g)
            l_g = int(rng.integers(p.l_min, p.l_max + 1))
            piece = Piece(_frozen(_fourier_signal(self._basis[l_g], rng, self.n_actuators,
                                                  self._low)), -1)
        self._piece = piece
        return piece

    # ----------------------------------------------------------------- sec 2.4-2.5
    def observe(self, sensors: np.ndarray) -> np.ndarray:
        """Take the sensor values after the first k steps of the last piece; int array (k, m).

        Updates D_m, extracts I_i at each discovery, credits v_i, counts u_i and judges plays.
        Returns the offsets (0 .. k-1) in the piece that were discoveries (s(t) in a bin with
        n_b = 0 in D_m(t-1)); a bin new twice in the piece counts once, at its first step.
        """
        piece, s = self._piece, _check_observed(self, sensors)
        self._piece = None
        k = len(s)
        if k == 0:
            return self._no_offsets

        # F records every step: its bin in D_m, its actions and where they came from
        start, end = self.episode_step, self.episode_step + k
        bins = s @ self._place - self._offset
        self._ep_bins[start:end] = bins
        self._ep_actions[start:end] = piece.actions[:k]
        self._ep_source[start:end] = piece.source
        step0 = self.total_steps
        self.episode_step, self.total_steps = end, step0 + k
        fragment = None
        if piece.source >= 0:                     # u_i: every played step of I_i (eq 18)
            fragment = self.all_fragments[piece.source]
            fragment.u += k
            fragment.plays += 1
        else:
            self._rnd_steps += k

        # the common case: nothing new
        found = self._no_offsets if self._seen[bins].all() else self._discover(bins, start, step0)

        if fragment is not None:                  # judge this play now, or when its window closes
            if self._when == "play":
                self._judge(fragment)
            elif self._when == "window":
                self._waiting.append((end + self.params.l_u - 1, fragment))
        while self._waiting and self._waiting[0][0] <= end:
            self._judge(self._waiting.popleft()[1])
        return found

    def _discover(self, bins: np.ndarray, start: int, step0: int) -> np.ndarray:
        """The undiscovered values of a piece whose bins start at episode step ``start``:
        each is credited (eq 18's v_i) and extracts a new I_i (sec 2.4)."""
        found = []
        for offset in np.flatnonzero(~self._seen[bins]).tolist():
            b = bins[offset]
            if self._seen[b]:                      # new earlier in this same piece
                continue
            self._seen[b] = True
            self.n_discovered += 1
            found.append(offset)
            if self.params.extract:
                t = start + offset
                self._credit(t)
                self._extract(t, step0 + offset)
        return np.array(found, dtype=np.intp)

    def _extract(self, t: int, global_step: int) -> None:
        """I_i = F[t - l_u : t]: the l_u actions ending with step t, clipped to the episode."""
        lo = max(0, t - self.params.l_u + 1)
        actions = _frozen(self._ep_actions[lo:t + 1].copy())
        credit = len(actions) if self._birth_credit else 0
        fragment = ExtractedFragment(len(self.all_fragments), actions, global_step, u=credit,
                                     v=credit, parent=int(self._ep_source[t]), mark=self._counters())
        self.all_fragments.append(fragment)
        self.fragments.append(fragment)            # usable from the next piece

    # ----------------------------------------------------------------- eqs 18-19
    def _credit(self, t: int) -> None:
        """v_i (eq 18): credit the uncredited I_i steps in the window t-l_u+1 .. t."""
        lo = max(0, t - self.params.l_u + 1)
        source = self._ep_source[lo:t + 1]
        credited = self._ep_credited[lo:t + 1]
        fresh = source[(source >= 0) & ~credited]
        self._window_steps += len(credited) - int(np.count_nonzero(credited))
        self._rnd_window_steps += int(np.count_nonzero((source < 0) & ~credited))
        credited[:] = True                         # each step is credited at most once
        if fresh.size:
            ids, counts = np.unique(fresh, return_counts=True)
            for i, c in zip(ids.tolist(), counts.tolist()):
                self.all_fragments[i].v += c

    def _judge(self, fragment: ExtractedFragment) -> None:
        """Judge one finished play of I_i: w_i = v_i / u_i (eq 18) against the discard rule.

        A's rule (``lifetime_rate``): the text's "w_i < w" with w = 0 never drops (w_i >= 0),
        so eq 19's w_i = P(A | I_i) is compared with P(A) over the steps of I_i's own lifetime
        (the steps since its extraction, the span its w_i counts): I_i leaves U_I when
        w_i < P(A), once u_i P(A) >= k (k = ``base_rate_k``: the discoveries I_i's plays would
        make by chance). An alternative reading (readings.DISCARDS) decides in its place."""
        if fragment.discarded_step >= 0:
            return
        fragment.judged += 1
        p = self.params
        w_i = fragment.v / fragment.u                                          # eq 18
        if self._reading is None:                                              # A's own rule
            p_a = self.p_a("lifetime", fragment)                               # eq 19's P(A)
            drops = fragment.u * p_a >= p.base_rate_k and w_i < p_a
        else:
            drops = self._reading.drops(_Judged(w_i, fragment, self), p.w, p.grace_plays,
                                        p.base_rate_k)
        if drops:
            self.fragments.remove(fragment)
            fragment.discarded_step = self.total_steps
            self.discarded.append(fragment)

    def _counters(self) -> tuple[int, int, int, int]:
        """(steps played, of those in a discovery window, f_rnd steps, of those in a window)."""
        return self.total_steps, self._window_steps, self._rnd_steps, self._rnd_window_steps

    def p_a(self, span: str = "trial", fragment: ExtractedFragment | None = None) -> float:
        """P(A) of eq 19: the share of played steps that lie in some discovery's window
        t - l_u + 1 .. t, over the steps of ``span`` (readings.SPANS): the whole trial, the
        fragment's lifetime (A's), the last ``rate_window`` episodes, or the f_rnd steps of
        the fragment's lifetime. 0 while the span holds no step."""
        now = self._counters()
        if span == "trial":
            since = (0, 0)
        elif span == "window":
            since = self._episode_marks[0]
        else:
            first = 2 if span == "noise" else 0
            now, since = now[first:first + 2], fragment.mark[first:first + 2]
        steps = now[0] - since[0]
        return (now[1] - since[1]) / steps if steps else 0.0


class _Judged:
    """One play of I_i as an alternative discard reading sees it (readings.Judgement)."""

    __slots__ = ("w_i", "u_i", "judged", "_explorer", "_fragment")

    def __init__(self, w_i: float, fragment: ExtractedFragment, explorer: Explorer) -> None:
        self.w_i, self.u_i, self.judged = w_i, fragment.u, fragment.judged
        self._explorer, self._fragment = explorer, fragment

    def p_a(self, span: str) -> float:
        return self._explorer.p_a(span, self._fragment)


# --------------------------------------------------------------------------- the boundary
# Every input check of the module: a bad value is refused here, in one line naming it.
def _check_f_rnd(l, n_actuators, n_k, time_base, coefficients, step_s) -> None:  # noqa: E741
    for name, value, low in (("l", l, 1), ("n_actuators", n_actuators, 1), ("n_k", n_k, 0)):
        check_int(name, value, low)
    check_choice("time_base", time_base, TIME_BASES)
    check_choice("coefficients", coefficients, COEFFICIENTS)
    check_real("step_s", step_s, 0.0, 1.0, open_low=True)


def _check_sensor_values(sensors, n_values: int) -> np.ndarray:
    """``sensors`` as an int array (m,) or (k, m) of values in 1 .. n_values."""
    s = np.asarray(sensors)
    if s.ndim not in (1, 2) or s.shape[-1] == 0:
        raise ValueError(f"sensors must have shape (m,) or (k, m) with m >= 1, got {s.shape}")
    if s.dtype.kind not in "iu":
        raise ValueError(f"sensor values must be integers, got dtype {s.dtype}")
    if s.size and (s.min() < 1 or s.max() > n_values):
        raise ValueError(f"sensor values must be integers in [1, {n_values}]")
    return s


def _check_explorer(params, n_sensors, n_values, rng, n_actuators, max_episode_steps,
                    discard) -> None:
    if not isinstance(params, ExplorerParams):
        raise TypeError(f"params must be an ExplorerParams, got {type(params).__name__}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    for name, value in (("n_sensors", n_sensors), ("n_values", n_values),
                        ("n_actuators", n_actuators), ("max_episode_steps", max_episode_steps)):
        check_int(name, value, 1)
    if n_values ** n_sensors > _MAX_BINS:
        raise ValueError(f"n_values ** n_sensors must be <= {_MAX_BINS:,}, "
                         f"got {n_values ** n_sensors:,}")
    if discard is not None and not isinstance(discard, Discard):
        raise TypeError(f"discard must be a readings.Discard (or None: params.discard), "
                        f"got {type(discard).__name__}")


def _check_start(sensors0, n_sensors: int) -> np.ndarray:
    s0 = np.asarray(sensors0)
    if s0.shape != (n_sensors,):
        raise ValueError(f"sensors0 must have shape ({n_sensors},), got {s0.shape}")
    return s0


def _check_started(explorer: Explorer) -> None:
    if explorer.n_episodes == 0:
        raise RuntimeError("call start_episode(sensors0) before next_piece()")


def _check_observed(explorer: Explorer, sensors) -> np.ndarray:
    """``sensors`` as the int array (k, m) of the last piece's first k steps, k <= its length."""
    piece = explorer._piece
    if piece is None:
        raise RuntimeError("observe() needs a piece: call next_piece() first "
                           "(each piece is observed once)")
    s = np.asarray(sensors)
    if s.ndim != 2 or s.shape[1] != explorer.n_sensors or s.dtype.kind not in "iu":
        raise ValueError(f"sensors must be an int array of shape (k, {explorer.n_sensors}), "
                         f"got {s.dtype} {s.shape}")
    k, end = len(s), explorer.episode_step + len(s)
    if k > len(piece):
        raise ValueError(f"got {k} sensor rows for a piece of {len(piece)} steps")
    if end > explorer.max_episode_steps:
        raise ValueError(f"episode would reach {end} steps > max_episode_steps="
                         f"{explorer.max_episode_steps}; call start_episode() after a reset")
    if k and (s.min() < 1 or s.max() > explorer.n_values):
        raise ValueError(f"sensor values must be integers in [1, {explorer.n_values}]")
    return s
