"""Table 1 of the paper (a frozen dataclass and t'), and the three algorithms of section 3.1.

``ExplorerParams()`` is Algorithm A as the committed runs use it: Table 1, A's discard reading
(chosen by docs/protocol.md) and eq 14 as the frozen setting reads it
(``experiment.DEFAULT_SETTING``); those readings are written in place in ``algorithm.py``.
``preset`` names Random, A and A'. Every other reading of the open points is reached by name
(``readings.py``, the alternatives). ``T_PRIME`` is Table 1's t' (eq 21, read by the
analysis and the figures). ``LEGACY`` keeps the keys of trials stored before a field existed
valid.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import MappingProxyType

from .limits import (DT, MAX_FOURIER_TERMS, MAX_FRAGMENT_STEPS, MAX_GRACE_PLAYS, check_bool,
                     check_choice, check_int, check_real)
from .readings import COEFFICIENTS, DISCARD_READINGS, TIME_BASES

__all__ = ["ExplorerParams", "T_PRIME", "LEGACY", "A_READING", "PRESETS", "preset"]

PRESETS = ("random", "A", "A'")
# Table 1's t' = 50, steps: the time offset of eq 21's motion vectors, q(t) = p(t) - p(t - t'),
# and of the angle between q(t) and q(t - t') (sec 3.2, Figs 6-12). Not the explorer's: the
# analysis of its trials (motion.py) and the figures read it.
T_PRIME = 50


@dataclass(frozen=True)
class ExplorerParams:
    """Parameters of Algorithm A / A' / Random. The defaults are Algorithm A as the committed
    runs use it: Table 1, A's discard reading (docs/protocol.md) and eq 14 as the frozen
    setting reads it (experiment.DEFAULT_SETTING). Other readings only by name.

    l_u: action fragment extraction length, steps (I_i = last l_u actions, sec 2.4).
    r_r: action generation random rate, probability of f_rnd in eq 17, in [0, 1].
    w: the discard criterion threshold w of sec 2.5, in [0, 1] (I_i leaves when w_i < w, w_i
        = v_i / u_i of eq 18; the stored key keeps the paper's name).
    l_min, l_max: shortest / longest random fragment f_rnd(l_g), steps, inclusive (eq 17).
    n_k: number of Fourier terms in eq 14.
    extract: False switches extraction off: Algorithm Random.
    discard: reading of the discard rule, a key of readings.DISCARDS: A's own "lifetime_rate"
        (written in algorithm.Explorer._judge) or an alternative ("never" = Algorithm A').
    grace_plays: judged plays before a fragment may be discarded ("after_plays" only).
    base_rate_k: u_i P(A), the discoveries I_i's plays would make by chance, before a
        fragment may be discarded (the rate readings).
    rate_window: episodes over which "window_rate" measures P(A).
    time_base, coefficients: eq 14's t and coefficient range (readings.TIME_BASES, COEFFICIENTS).
    step_s: s per step, eq 14's t with time_base "seconds" (the world's dt: limits.DT, 0.02 s).
    """

    l_u: int = 50
    r_r: float = 0.3
    w: float = 0.0
    l_min: int = 10
    l_max: int = 50
    n_k: int = 3
    extract: bool = True
    discard: str = "lifetime_rate"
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
        store("n_k", check_int("n_k", self.n_k, 0, MAX_FOURIER_TERMS))
        store("extract", check_bool("extract", self.extract))
        check_choice("discard", self.discard, DISCARD_READINGS)
        store("grace_plays", check_int("grace_plays", self.grace_plays, 1, MAX_GRACE_PLAYS))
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

    "A": the defaults; "A'": the same without discard; "random": r_r = 1, no extraction, no
    discard. Case does not matter ("a", "Random"). Example: ``preset("A", r_r=0.5)``.
    """
    canonical = {p.lower(): p for p in PRESETS}.get(name.lower()) if isinstance(name, str) else None
    if canonical is None:
        raise ValueError(f"algorithm must be one of {', '.join(PRESETS)}, got {name!r}")
    _check_fields(overrides)
    base = {"A": ExplorerParams(), "A'": ExplorerParams(discard="never"),
            "random": ExplorerParams(r_r=1.0, extract=False, discard="never")}[canonical]
    return dataclasses.replace(base, **overrides)
