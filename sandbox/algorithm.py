"""The paper's algorithm in one module: action fragments, random motion, Algorithm A / A' / Random.

Source: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, section 2 (eqs 1-19) and Table 1.

This module speaks only sensor integers and actuator arrays: it knows no physics and imports
nothing but numpy, the standard library and ``limits`` (the input checks and the paper's step
DT = 0.02 s). Time is counted in steps. ``experiment.py`` joins it to the world like this::

    explorer.start_episode(world.reset())          # after every reset
    while explorer.episode_step < 50_000:
        piece = explorer.next_piece()               # one g(j) of eq 17
        sensors = world.run(piece.actions[:steps_left])
        explorer.observe(sensors)                    # histogram, extraction, credit, discard

Map of the paper onto the code
------------------------------
eqs 1-13   ``ActionFragment``: ``F_A + F_B`` (eqs 10-12) and ``F[ts:te]`` (eq 13).
eq 14      ``f_rnd``: a random Fourier signal per actuator.
eqs 15-17  ``Explorer.next_piece``: a random fragment or an extracted one, piece by piece.
sec 2.4    ``Explorer.observe``: histogram D_m, undiscovered values, extraction of I_i into U_I.
eqs 18-19  ``Explorer.observe``: credit v_i, use u_i, discard criterion w_i = v_i / u_i.

Decisions the paper leaves open (step indexing, the eq 14 time base, the length of F_p, eq 17
with an empty U_I, the histogram, the extraction window, credit v_i and the readings of the
discard rule in ``ExplorerParams.discard``) are set out in docs/decisions.md, section
"The algorithm's open points"; which reading is A's default, and why, in docs/protocol.md.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .limits import DT, MAX_FRAGMENT_STEPS, check_bool, check_choice, check_int, check_real

__all__ = ["COEFFICIENTS", "DISCARD_READINGS", "TIME_BASES", "PRESETS", "ActionFragment",
           "Explorer", "ExplorerParams", "ExtractedFragment", "Piece", "bin_index", "f_rnd",
           "preset"]

DISCARD_READINGS = ("never", "literal", "after_window", "after_plays", "birth_credit", "base_rate",
                    "lifetime_rate", "window_rate", "noise_rate")
# readings that compare w_i with a rate of eq 19 once u_i * rate >= base_rate_k
_RATE_READINGS = ("base_rate", "lifetime_rate", "window_rate", "noise_rate")
TIME_BASES = ("periods", "seconds", "steps")  # eq 14: t = 2 pi tau / l, tau * step_s, tau
COEFFICIENTS = ("symmetric", "positive")  # eq 14: b, c, d ~ U(-1, 1) or U(0, 1)
PRESETS = ("random", "A", "A'")
_PRESET_ALIASES = MappingProxyType({"random": "random", "Random": "random", "A": "A", "a": "A",
                                    "A'": "A'", "a'": "A'", "A_prime": "A'", "Aprime": "A'"})
_MAX_BINS = 100_000_000


# --------------------------------------------------------------------------- parameters

@dataclass(frozen=True)
class ExplorerParams:
    """Parameters of Algorithm A / A' / Random; the defaults are Algorithm A as the committed
    runs use it: Table 1 of the paper, A's discard reading (docs/protocol.md) and eq 14 as the
    frozen setting reads it (experiment.DEFAULT_SETTING). Other readings only by name.

    l_u: action fragment extraction length, steps (I_i = last l_u actions, sec 2.4).
    r_r: action generation random rate, probability of f_rnd in eq 17, in [0, 1].
    w: discard criterion threshold of eq 18, in [0, 1].
    l_min, l_max: shortest / longest random fragment f_rnd(l_g), steps, inclusive (eq 17).
    n_k: number of Fourier terms in eq 14.
    extract: False switches extraction off: Algorithm Random.
    discard: reading of the discard rule, one of DISCARD_READINGS ("never" = Algorithm A').
    grace_plays: judged plays before a fragment may be discarded ("after_plays" only).
    base_rate_k: steps of credit, u_i P(A), before a fragment may be discarded (the rate readings).
    rate_window: episodes over which "window_rate" measures P(A).
    time_base: eq 14's t, one of TIME_BASES.
    coefficients: eq 14's coefficient range, one of COEFFICIENTS.
    step_s: s per step, eq 14's t with time_base "seconds" (the world's dt: limits.DT, 0.02 s).
    """

    l_u: int = 50
    r_r: float = 0.3
    w: float = 0.0
    l_min: int = 10
    l_max: int = 50
    n_k: int = 3
    extract: bool = True
    discard: str = "base_rate"
    grace_plays: int = 3
    base_rate_k: float = 3.0
    rate_window: int = 10
    time_base: str = "seconds"
    coefficients: str = "symmetric"
    step_s: float = DT

    def __post_init__(self) -> None:
        def store(name: str, value) -> None:  # plain Python numbers, so json.dumps works
            object.__setattr__(self, name, value)
        for name in ("l_u", "l_min", "l_max"):  # bounded: f_rnd precomputes a basis per length
            store(name, check_int(name, getattr(self, name), 1, MAX_FRAGMENT_STEPS))
        store("r_r", check_real("r_r", self.r_r, 0.0, 1.0))
        store("w", check_real("w", self.w, 0.0, 1.0))
        if self.l_min > self.l_max:
            raise ValueError(f"l_min must be <= l_max (got l_min={self.l_min}, l_max={self.l_max})")
        store("n_k", check_int("n_k", self.n_k, 0))
        store("extract", check_bool("extract", self.extract))
        check_choice("discard", self.discard, DISCARD_READINGS)
        store("grace_plays", check_int("grace_plays", self.grace_plays, 1))
        store("base_rate_k", check_real("base_rate_k", self.base_rate_k, 0, 1000.0, open_low=True))
        store("rate_window", check_int("rate_window", self.rate_window, 1, 10_000))
        check_choice("time_base", self.time_base, TIME_BASES)
        check_choice("coefficients", self.coefficients, COEFFICIENTS)
        store("step_s", check_real("step_s", self.step_s, 0.0, 1.0, open_low=True))

    def to_dict(self) -> dict:
        """Plain JSON-able dict of the fields (those still at their ``LEGACY`` value left out)."""
        d = dataclasses.asdict(self)
        return {k: v for k, v in d.items() if k not in LEGACY or LEGACY[k] != v}

    @classmethod
    def from_dict(cls, d: dict) -> ExplorerParams:
        """Inverse of ``to_dict``: a missing key takes its ``LEGACY`` value (what a stored trial
        written before the field existed implied), else its default; unknown keys are an error."""
        _check_fields(d)
        return cls(**{**LEGACY, **d})


def _check_fields(names) -> None:
    """ValueError naming every one of ``names`` that is not a field of ExplorerParams."""
    known = {f.name for f in dataclasses.fields(ExplorerParams)}
    unknown = sorted(set(names) - known)
    if unknown:
        raise ValueError(f"unknown ExplorerParams field(s) {unknown}; "
                         f"allowed: {', '.join(sorted(known))}")


# Fields added after the first stored trials, with the value those trials implied: ``to_dict``
# leaves a field out while it holds that value, so the keys of the stored trials stay valid.
LEGACY = MappingProxyType({"base_rate_k": 3.0, "rate_window": 10, "time_base": "periods",
                           "coefficients": "symmetric", "step_s": DT})


# Algorithm A's discard reading (docs/protocol.md, stage "select"): the defaults' own.
A_READING = MappingProxyType({"discard": ExplorerParams.discard,
                              "base_rate_k": ExplorerParams.base_rate_k})


def preset(name: str, **overrides) -> ExplorerParams:
    """Parameters of the paper's three algorithms (sec 3.1), with optional field overrides.

    "A": the defaults (Table 1, A's discard reading, the frozen setting's eq 14); "A'": the
    same without discard; "random": r_r = 1, no extraction, no discard. Aliases: "a", "a'", "Random", "A_prime",
    "Aprime". Example: ``preset("A", r_r=0.5)``.
    """
    canonical = _PRESET_ALIASES.get(name) if isinstance(name, str) else None
    if canonical is None:
        raise ValueError(f"algorithm must be one of {', '.join(PRESETS)}, got {name!r}")
    _check_fields(overrides)
    base = {"A": ExplorerParams(), "A'": ExplorerParams(discard="never"),
            "random": ExplorerParams(r_r=1.0, extract=False, discard="never")}[canonical]
    return dataclasses.replace(base, **overrides)


# --------------------------------------------------------------------------- eqs 1-13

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


# --------------------------------------------------------------------------- eq 14

def _fourier_basis(l: int, n_k: int, time_base: str,  # noqa: E741
                   step_s: float = DT) -> np.ndarray:
    """Columns [1, cos(k t) for k = 1..n_k, sin(k t) for k = 1..n_k] at tau = 0 .. l-1 steps,
    t = 2 pi tau / l ("periods"), tau * step_s ("seconds") or tau ("steps")."""
    tau = np.arange(l, dtype=float)
    t = {"periods": 2.0 * np.pi * tau / l, "seconds": tau * step_s, "steps": tau}[time_base]
    kt = np.outer(t, np.arange(1, n_k + 1))
    return np.hstack([np.ones((l, 1)), np.cos(kt), np.sin(kt)])


def _fourier_signal(basis: np.ndarray, rng: np.random.Generator, n_actuators: int,
                    low: float = -1.0) -> np.ndarray:
    """Eq 14 on a precomputed basis: rows of coeffs are b, c_1..c_nk, d_1..d_nk, U(low, 1)."""
    coeffs = rng.uniform(low, 1.0, size=(basis.shape[1], n_actuators))
    signal = basis @ coeffs
    return np.clip(signal, -1.0, 1.0, out=signal)


_COEFFICIENT_LOW = MappingProxyType({"symmetric": -1.0, "positive": 0.0})


def f_rnd(l: int, rng: np.random.Generator,  # noqa: E741 - the paper's symbol
          n_actuators: int = 2, n_k: int = 3, *, time_base: str = ExplorerParams.time_base,
          coefficients: str = "symmetric", step_s: float = DT) -> np.ndarray:
    """Random action fragment f_rnd(l) of eq 14: (l, n_actuators) signals in [-1, 1].

    a_j(tau) = b_j + sum_{k=1..n_k} (c_kj cos(k t) + d_kj sin(k t)), tau = 0 .. l-1 steps,
    t as ``time_base`` says (default, the frozen setting's: t = tau * step_s, seconds).
    b, c, d ~ U(-1, 1) ("symmetric") or U(0, 1) ("positive") are drawn afresh on every call
    (one ``rng.uniform`` call); the sum is clipped to the actuator range [-1, 1].
    """
    for name, value, low in (("l", l, 1), ("n_actuators", n_actuators, 1), ("n_k", n_k, 0)):
        check_int(name, value, low)
    check_choice("time_base", time_base, TIME_BASES)
    check_choice("coefficients", coefficients, COEFFICIENTS)
    check_real("step_s", step_s, 0.0, 1.0, open_low=True)
    return _fourier_signal(_fourier_basis(l, n_k, time_base, step_s), rng, n_actuators,
                           _COEFFICIENT_LOW[coefficients])


# --------------------------------------------------------------------------- histogram bins

def _place_values(m: int, n_values: int) -> np.ndarray:
    """Weights n_values^(m-1) .. n_values^0 of s_1 .. s_m in the bin index."""
    return n_values ** np.arange(m - 1, -1, -1, dtype=np.int64)


def bin_index(sensors: np.ndarray, n_values: int):
    """Bin of D_m for sensor values in 1 .. n_values: (s_1-1) n_values^(m-1) + ... + (s_m-1).

    sensors: shape (m,) gives one integer; shape (k, m) gives an int array of shape (k,).
    """
    s = np.asarray(sensors)
    if s.ndim not in (1, 2) or s.shape[-1] == 0:
        raise ValueError(f"sensors must have shape (m,) or (k, m) with m >= 1, got {s.shape}")
    if s.dtype.kind not in "iu":
        raise ValueError(f"sensor values must be integers, got dtype {s.dtype}")
    if s.size and (s.min() < 1 or s.max() > n_values):
        raise ValueError(f"sensor values must be integers in [1, {n_values}]")
    return (s.astype(np.int64) - 1) @ _place_values(s.shape[-1], n_values)


# --------------------------------------------------------------------------- eqs 15-19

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


@dataclass(frozen=True, eq=False)
class ExtractedFragment:
    """Snapshot of one extracted action fragment I_i (sec 2.4-2.5).

    id: unique, increasing in extraction order, never reused within a trial.
    actions: (l_i, n) actuator part of I_i, read-only; l_i <= l_u.
    born_step: total step index (over the trial) of the discovery that extracted it.
    u: u_i, steps of I_i played so far (eq 18).
    v: v_i, of those, steps credited to a discovery's window (eq 18).
    plays: number of plays (a prefix cut by a reset counts as a play).
    judged: plays whose credit window has closed and that were judged.
    discarded_step: total step at which it left U_I, -1 while it is in U_I.
    parent: id of the I_k whose copy was being played at the discovery step (the step that
        found the new value), -1 if that step came from f_rnd: the fragment's lineage.
    """

    id: int
    actions: np.ndarray
    born_step: int
    u: int
    v: int
    plays: int
    judged: int
    discarded_step: int
    parent: int = -1

    @property
    def w(self) -> float:
        """w_i = v_i / u_i (eqs 18-19), an estimate of P(discovery | I_i); nan if u_i = 0."""
        return self.v / self.u if self.u else math.nan


class _Record:
    """The explorer's working, mutable copy of an ExtractedFragment.

    mark: the explorer's rate counters at extraction (``Explorer._counters``), so the rate
    readings can measure P(A) over the fragment's own lifetime.
    """

    __slots__ = (*(f.name for f in dataclasses.fields(ExtractedFragment)), "mark")

    def __init__(self, id_: int, actions: np.ndarray, born_step: int, u: int, v: int,
                 parent: int) -> None:
        self.id, self.actions, self.born_step = id_, actions, born_step
        self.u, self.v, self.parent = u, v, parent
        self.plays = self.judged = 0
        self.discarded_step = -1
        self.mark = (0, 0, 0, 0)

    def snapshot(self) -> ExtractedFragment:
        return ExtractedFragment(*(getattr(self, name) for name in self.__slots__[:-1]))


class Explorer:
    """Algorithm A / A' / Random (sections 2.4-2.5, Fig 3). Hands out one piece at a time.

    n_sensors: m; n_values: values per sensor (1 .. n_values, 9 regions in the paper);
    n_actuators: n; max_episode_steps: steps between resets (50,000 in the paper).
    The only randomness is ``rng``, used by ``next_piece``.

    Protocol: ``start_episode(s0)`` after every reset, then repeatedly ``next_piece()`` and
    ``observe(sensors)`` with the sensor values after each step played of that piece.
    """

    def __init__(self, params: ExplorerParams, n_sensors: int, n_values: int,
                 rng: np.random.Generator, n_actuators: int = 2,
                 max_episode_steps: int = 50_000) -> None:
        if not isinstance(params, ExplorerParams):
            raise TypeError(f"params must be an ExplorerParams, got {type(params).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
        for name, value in (("n_sensors", n_sensors), ("n_values", n_values),
                            ("n_actuators", n_actuators), ("max_episode_steps", max_episode_steps)):
            check_int(name, value, 1)
        n_bins = n_values ** n_sensors
        if n_bins > _MAX_BINS:
            raise ValueError(f"n_values ** n_sensors must be <= {_MAX_BINS:,}, got {n_bins:,}")
        self._p = params
        self._rng = rng
        self.n_sensors, self.n_values, self.n_actuators = n_sensors, n_values, n_actuators
        self.max_episode_steps = max_episode_steps
        self._n_bins = n_bins

        # D_m: counts of closed episodes + the bins of the running one; seen[b] <=> n_b > 0.
        self._place = _place_values(n_sensors, n_values)
        self._offset = int(self._place.sum())         # subtracts 1 from every s_i
        self._counts = np.zeros(n_bins, dtype=np.int64)
        self._seen = np.zeros(n_bins, dtype=bool)
        self._n_d = 0

        # per-episode step buffers, reused across episodes
        self._ep_bins = np.zeros(max_episode_steps, dtype=np.int64)
        self._ep_actions = np.zeros((max_episode_steps, n_actuators))
        self._ep_source = np.full(max_episode_steps, -1, dtype=np.int64)
        self._ep_credited = np.zeros(max_episode_steps, dtype=bool)
        self._ep_step = 0
        self._total_steps = 0
        self._window_steps = 0  # steps inside some discovery's window: P(A) = this / total
        self._rnd_steps = 0  # steps played from f_rnd pieces ...
        self._rnd_window_steps = 0  # ... and those inside some discovery's window
        self._episode_marks: deque[tuple[int, int]] = deque(maxlen=params.rate_window)
        self._n_episodes = 0

        # eq 14 basis for every random length l_g, computed once
        self._basis = {length: _fourier_basis(length, params.n_k, params.time_base, params.step_s)
                       for length in range(params.l_min, params.l_max + 1)}
        self._coefficient_low = _COEFFICIENT_LOW[params.coefficients]

        self._records: list[_Record] = []      # every I_i ever extracted, index = id
        self._pool: list[_Record] = []         # U_I
        self._discarded: list[_Record] = []
        self._waiting: deque[tuple[int, _Record]] = deque()  # (window closes at, play)
        self._piece: Piece | None = None
        self._no_offsets = _frozen(np.zeros(0, dtype=np.intp))

    # ----------------------------------------------------------------- read-only state
    @property
    def params(self) -> ExplorerParams:
        return self._p

    @property
    def n_bins(self) -> int:
        """n_bin of eq 20: n_values ** n_sensors."""
        return self._n_bins

    @property
    def n_discovered(self) -> int:
        """n_d of eq 20: bins with n_b > 0 (the reset state's bin included)."""
        return self._n_d

    @property
    def cover_rate(self) -> float:
        """Sensor cover rate r_s = n_d / n_bin (eq 20)."""
        return self._n_d / self._n_bins

    @property
    def histogram(self) -> np.ndarray:
        """Copy of D_m: n_b of every bin, shape (n_bins,)."""
        return self._counts + np.bincount(self._ep_bins[:self._ep_step], minlength=self._n_bins)

    @property
    def fragments(self) -> list[ExtractedFragment]:
        """U_I now, as snapshots, in extraction order."""
        return [r.snapshot() for r in self._pool]

    @property
    def n_fragments(self) -> int:
        """n(U_I), cheaper than len(fragments)."""
        return len(self._pool)

    @property
    def all_fragments(self) -> list[ExtractedFragment]:
        """Every I_i extracted so far, kept or discarded, as snapshots, in extraction order."""
        return [r.snapshot() for r in self._records]

    @property
    def base_rate(self) -> float:
        """P(A) of eq 19 for the whole trial so far: share of the steps played that lie in
        some discovery's window t-l_u+1 .. t (0 before the first step)."""
        return self._window_steps / self._total_steps if self._total_steps else 0.0

    @property
    def discarded(self) -> list[ExtractedFragment]:
        """Fragments that have left U_I, as snapshots, in discard order."""
        return [r.snapshot() for r in self._discarded]

    @property
    def episode_step(self) -> int:
        """Steps played in the current episode."""
        return self._ep_step

    @property
    def total_steps(self) -> int:
        """Steps played in the whole trial."""
        return self._total_steps

    @property
    def n_episodes(self) -> int:
        """Number of start_episode calls so far."""
        return self._n_episodes

    # ----------------------------------------------------------------- episodes
    def start_episode(self, sensors0: np.ndarray) -> None:
        """Begin an episode after a reset; sensors0 (shape (m,)) is the value right after it.

        It is counted in D_m but is never a discovery. The last episode's plays are judged
        (their credit windows cannot reach into the new episode), and the step buffers restart.
        """
        s0 = np.asarray(sensors0)
        if s0.shape != (self.n_sensors,):
            raise ValueError(f"sensors0 must have shape ({self.n_sensors},), got {s0.shape}")
        b0 = int(bin_index(s0, self.n_values))

        self._piece = None
        while self._waiting:                       # the old episode is over: windows closed
            self._judge(self._waiting.popleft()[1])
        used = self._ep_step
        self._counts += np.bincount(self._ep_bins[:used], minlength=self._n_bins)
        self._ep_credited[:used] = False
        self._ep_step = 0
        self._n_episodes += 1
        self._episode_marks.append((self._total_steps, self._window_steps))
        self._counts[b0] += 1
        if not self._seen[b0]:
            self._seen[b0] = True
            self._n_d += 1

    # ----------------------------------------------------------------- eqs 15-17
    def next_piece(self) -> Piece:
        """Draw the next g(j) of eq 17 (a piece not observed is dropped, as by eq 16).

        With probability r_r, or always if U_I is empty or extraction is off: f_rnd(l_g) with
        l_g uniform in [l_min, l_max]. Otherwise an I_k chosen uniformly from U_I.
        """
        if self._n_episodes == 0:
            raise RuntimeError("call start_episode(sensors0) before next_piece()")
        p, rng = self._p, self._rng
        if p.extract and self._pool and rng.random() >= p.r_r:
            record = self._pool[rng.integers(len(self._pool))]
            piece = Piece(record.actions, record.id)
        else:
            l_g = int(rng.integers(p.l_min, p.l_max + 1))
            signal = _fourier_signal(self._basis[l_g], rng, self.n_actuators, self._coefficient_low)
            piece = Piece(_frozen(signal), -1)
        self._piece = piece
        return piece

    # ----------------------------------------------------------------- sec 2.4-2.5
    def observe(self, sensors: np.ndarray) -> np.ndarray:
        """Take the sensor values after the first k steps of the last piece; int array (k, m).

        Updates D_m, extracts I_i at each discovery, credits v_i, counts u_i and judges plays.
        Returns the offsets (0 .. k-1) in the piece that were discoveries (s(t) in a bin with
        n_b = 0 in D_m(t-1)); a bin new twice in the piece counts once, at its first step.
        """
        piece = self._piece
        if piece is None:
            raise RuntimeError("observe() needs a piece: call next_piece() first "
                               "(each piece is observed once)")
        s = np.asarray(sensors)
        if s.ndim != 2 or s.shape[1] != self.n_sensors or s.dtype.kind not in "iu":
            raise ValueError(f"sensors must be an int array of shape (k, {self.n_sensors}), "
                             f"got {s.dtype} {s.shape}")
        k = len(s)
        start, end = self._ep_step, self._ep_step + k
        if k > len(piece):
            raise ValueError(f"got {k} sensor rows for a piece of {len(piece)} steps")
        if end > self.max_episode_steps:
            raise ValueError(f"episode would reach {end} steps > max_episode_steps="
                             f"{self.max_episode_steps}; call start_episode() after a reset")
        if k and (s.min() < 1 or s.max() > self.n_values):
            raise ValueError(f"sensor values must be integers in [1, {self.n_values}]")
        self._piece = None
        if k == 0:
            return self._no_offsets

        # record the steps of this piece
        bins = s @ self._place - self._offset
        self._ep_bins[start:end] = bins
        self._ep_actions[start:end] = piece.actions[:k]
        self._ep_source[start:end] = piece.source
        step0 = self._total_steps
        self._ep_step, self._total_steps = end, step0 + k
        record = None
        if piece.source >= 0:                     # u_i: every played step of I_i
            record = self._records[piece.source]
            record.u += k
            record.plays += 1
        else:
            self._rnd_steps += k

        # the common case: nothing new
        found = self._no_offsets if self._seen[bins].all() else self._discover(bins, start, step0)

        if record is not None:                    # judge this play now, or when its window closes
            if self._p.discard == "literal":
                self._judge(record)
            elif self._p.discard != "never":
                self._waiting.append((end + self._p.l_u - 1, record))
        while self._waiting and self._waiting[0][0] <= end:
            self._judge(self._waiting.popleft()[1])
        return found

    def _discover(self, bins: np.ndarray, start: int, step0: int) -> np.ndarray:
        """Find the discoveries in a piece whose bins start at episode step ``start``."""
        found = []
        for offset in np.flatnonzero(~self._seen[bins]).tolist():
            b = bins[offset]
            if self._seen[b]:                      # new earlier in this same piece
                continue
            self._seen[b] = True
            self._n_d += 1
            found.append(offset)
            if self._p.extract:
                t = start + offset
                self._credit(t)
                self._extract(t, step0 + offset)
        return np.array(found, dtype=np.intp)

    def _credit(self, t: int) -> None:
        """v_i (eq 18): credit the uncredited I_i steps in the window t-l_u+1 .. t."""
        lo = max(0, t - self._p.l_u + 1)
        source = self._ep_source[lo:t + 1]
        credited = self._ep_credited[lo:t + 1]
        fresh = source[(source >= 0) & ~credited]
        self._window_steps += len(credited) - int(np.count_nonzero(credited))
        self._rnd_window_steps += int(np.count_nonzero((source < 0) & ~credited))
        credited[:] = True                         # each step is credited at most once
        if fresh.size:
            ids, counts = np.unique(fresh, return_counts=True)
            for i, c in zip(ids.tolist(), counts.tolist()):
                self._records[i].v += c

    def _extract(self, t: int, global_step: int) -> None:
        """I_i = F[t - l_u : t]: the l_u actions ending with step t, clipped to the episode."""
        lo = max(0, t - self._p.l_u + 1)
        actions = _frozen(self._ep_actions[lo:t + 1].copy())
        credit = len(actions) if self._p.discard == "birth_credit" else 0
        parent = int(self._ep_source[t])
        record = _Record(len(self._records), actions, global_step, u=credit, v=credit, parent=parent)
        record.mark = self._counters()
        self._records.append(record)
        self._pool.append(record)                  # usable from the next piece

    def _judge(self, record: _Record) -> None:
        """Apply the discard reading of eq 18 to one finished play of I_i."""
        if record.discarded_step >= 0:
            return
        record.judged += 1
        p = self._p
        w_i = record.v / record.u
        if p.discard in ("literal", "birth_credit"):
            drop = w_i < p.w
        elif p.discard == "after_window":
            drop = w_i <= p.w
        elif p.discard == "after_plays":
            drop = record.judged >= p.grace_plays and w_i <= p.w
        elif p.discard in _RATE_READINGS:
            base = self._rate_for(record)
            drop = record.u * base >= p.base_rate_k and w_i < base
        else:  # "never"
            drop = False
        if drop:
            self._pool.remove(record)
            record.discarded_step = self._total_steps
            self._discarded.append(record)

    def _counters(self) -> tuple[int, int, int, int]:
        """(steps played, of those in a discovery window, f_rnd steps, of those in a window)."""
        return self._total_steps, self._window_steps, self._rnd_steps, self._rnd_window_steps

    def _rate_for(self, record: _Record) -> float:
        """The P(A) of eq 19 that I_i's w_i is compared with, by the discard reading:

        base_rate: over every step of the trial so far.
        lifetime_rate: over the steps played since I_i was extracted.
        window_rate: over the steps of the last ``rate_window`` episodes (the running one in).
        noise_rate: P(A | f_rnd), over the f_rnd steps played since I_i was extracted.
        0 while the span holds no step (so nothing is judged).
        """
        reading = self._p.discard
        if reading == "base_rate":
            return self.base_rate
        now = self._counters()
        if reading == "window_rate":
            steps, window = self._episode_marks[0]
            d_steps, d_window = now[0] - steps, now[1] - window
        else:
            first = 2 if reading == "noise_rate" else 0
            d_steps = now[first] - record.mark[first]
            d_window = now[first + 1] - record.mark[first + 1]
        return d_window / d_steps if d_steps else 0.0
