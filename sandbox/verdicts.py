"""Pre-registered decision rules: per-trial numbers in, "holds" / "fails" / "undecided" out.

Each claim is decided by one of the rules below, fixed before the data were looked at: the
bootstrap over trials (``bootstrap.py``), a family-wise error rate ``alpha``
per claim (``TestSpec``, default 0.05, B = 10,000, fixed seed); the p-values: docs/decisions.md.

Kinds of claim (a = alpha; "CI" = percentile bootstrap confidence interval):
``greater``             mean(x) > mean(y), one comparison.
``greater_throughout``  the same at each of K checkpoints (columns), Holm over K.
``greater_family``      any list of (label, x, y, paired) comparisons, Holm over all.
``sd_greater``          sd(x) > sd(y) for each pair: effect log(sd_x / sd_y), Holm over pairs.
    For these four: holds if every Holm-adjusted one-sided p-value (H0: difference <= 0) is
    <= a; otherwise fails if any Holm-adjusted opposite p-value (H0: difference >= 0) is <= a
    or some comparison's (1 - 2a) CI lies strictly inside (-margin, margin) (equivalence to
    zero shown; margin None disables this); otherwise undecided.
``equivalent``          mean(x) - mean(y) is within +-margin: holds if the (1 - 2a) CI lies
    strictly inside (-margin, margin) (TOST at level a); fails if the (1 - a) CI lies entirely
    outside it; otherwise undecided.
``at_least``            mean(x) >= threshold: holds if the a-quantile of the bootstrap means is
    >= threshold; fails if their (1 - a)-quantile is < threshold; otherwise undecided.
``combine``             sub-claims: holds if all hold, fails if any fails, else undecided.

Reproducibility
---------------
Every public rule makes one ``np.random.default_rng(spec.seed)`` and passes it down, so the
same inputs give bit-identical verdicts. ``describe(kind, arguments)`` stores a rule's inputs
as JSON (per-trial values as lists; floats round-trip exactly) and ``evaluate(kind,
arguments, spec)`` recomputes the verdict from them: ``evaluate(...).to_dict()`` equals the
stored ``Verdict.to_dict()``.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Callable, Sequence

import numpy as np

from .bootstrap import (Stat, as_trials, bootstrap_diff, bootstrap_pvalues, bootstrap_stat,
                        check_paired, holm, percentile_ci)
from .limits import check_int, is_int, is_real

__all__ = ["TestSpec", "Verdict", "VERDICTS", "KINDS", "greater", "greater_throughout",
           "greater_family", "sd_greater", "equivalent", "at_least", "combine", "describe",
           "evaluate", "ORDERS", "branch_verdicts"]

VERDICTS = ("holds", "fails", "undecided")


# --------------------------------------------------------------------------- parameters

@dataclass(frozen=True)
class TestSpec:
    """The protocol's fixed numbers, validated on creation.

    alpha:  family-wise error rate of each claim, in (0, 0.5).
    n_boot: bootstrap resamples B, an integer >= 100.
    seed:   seed of the bootstrap generator ``np.random.default_rng(seed)``, an integer >= 0.
    """

    __test__ = False  # not a pytest test class, despite its name

    alpha: float = 0.05
    n_boot: int = 10_000
    seed: int = 20261216

    def __post_init__(self):
        if not (is_real(self.alpha) and 0 < self.alpha < 0.5):
            raise ValueError(f"alpha must be a number in (0, 0.5), got {self.alpha!r}")
        check_int("n_boot", self.n_boot, 100)
        check_int("seed", self.seed, 0)


# --------------------------------------------------------------------------- the result

def _plain(value):
    """``value`` as JSON-able Python (lists, dicts, str, int, float, bool, None); non-finite
    floats (nan, +-inf) become None."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if is_int(value):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, dict):
        return {str(key): _plain(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(item) for item in value]
    raise ValueError(f"cannot store a {type(value).__name__} as JSON")


_FLOAT_FIELDS = ("effect", "ci_low", "ci_high", "level")


@dataclass(frozen=True)
class Verdict:
    """The decision on one claim, with what was measured and how.

    effect, ci_low, ci_high are in the units of ``statistic`` (log units for ``sd_greater``);
    for a family of comparisons they belong to the weakest one (largest Holm-adjusted
    p_greater). ``level`` is the coverage of [ci_low, ci_high]. ``n`` is trials per group.
    ``parts`` holds one JSON-able dict per comparison (or per sub-claim for ``combine``).
    """

    claim: str
    verdict: str
    statistic: str
    test: str
    rule: str
    effect: float
    ci_low: float
    ci_high: float
    level: float
    n: tuple[int, ...]
    parts: tuple[dict, ...] = ()

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS}, got {self.verdict!r}")
        for name in _FLOAT_FIELDS:
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "n", tuple(int(k) for k in self.n))
        object.__setattr__(self, "parts", tuple(_plain(dict(p)) for p in self.parts))

    def to_dict(self) -> dict:
        """JSON-able dict of every field (tuples as lists, nan as None)."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, data: dict) -> Verdict:
        """Inverse of ``to_dict``: ``Verdict.from_dict(d).to_dict() == d``."""
        values = {f.name: data[f.name] for f in fields(cls)}
        for name in _FLOAT_FIELDS:
            values[name] = math.nan if values[name] is None else values[name]
        values["n"] = tuple(values["n"])
        values["parts"] = tuple(values["parts"])
        return cls(**values)


# --------------------------------------------------------------------------- shared checks

def _text(name: str, value) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name} must be a non-empty string, got {value!r}")
    return value


def _margin(value, *, required: bool = False) -> float | None:
    """None (equivalence branch off; not allowed if ``required``) or a number > 0."""
    if value is None and not required:
        return None
    if not (is_real(value) and value > 0):
        allowed = "a number > 0" if required else "None or a number > 0"
        raise ValueError(f"margin must be {allowed}, got {value!r}")
    return float(value)


def _paired_flag(name: str, value) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def _pct(level: float) -> str:
    return f"{100 * level:.4g}"


def _inside(low: float, high: float, margin: float) -> bool:
    return -margin < low and high < margin


def _setup(spec: TestSpec) -> np.random.Generator:
    if not isinstance(spec, TestSpec):
        raise ValueError(f"spec must be a TestSpec, got {type(spec).__name__}")
    return np.random.default_rng(spec.seed)


# --------------------------------------------------------------------------- "x greater than y"

def _log_sd(values: np.ndarray, axis: int) -> np.ndarray:
    """log of the sample standard deviation (ddof = 1); -inf for a constant resample."""
    with np.errstate(divide="ignore"):
        return np.log(np.std(values, axis=axis, ddof=1))


def _comparison_parts(labels: Sequence[str], x: np.ndarray, y: np.ndarray, paired: bool,
                      stat: Stat, spec: TestSpec, rng: np.random.Generator) -> list[dict]:
    """Effect, (1 - a) CI, raw one-sided p-values and (1 - 2a) equivalence CI of
    stat(x) - stat(y): one dict per column (label)."""
    replicates = bootstrap_diff(x, y, stat, paired=paired, n_boot=spec.n_boot, rng=rng)
    replicates = replicates.reshape(spec.n_boot, -1)
    if np.isnan(replicates).any():
        raise ValueError(f"bootstrap replicates of {labels[0]!r} are undefined (nan): "
                         "too few distinct trial values")
    effect = np.atleast_1d(np.asarray(stat(x, axis=0) - stat(y, axis=0), dtype=float))
    p_greater, p_less = bootstrap_pvalues(effect, replicates)
    low, high = percentile_ci(replicates, 1 - spec.alpha)
    eq_low, eq_high = percentile_ci(replicates, 1 - 2 * spec.alpha)
    return [{"label": labels[k], "effect": float(effect[k]),
             "ci_low": float(low[k]), "ci_high": float(high[k]),
             "p_greater": float(p_greater[k]), "p_less": float(p_less[k]),
             "equiv_ci_low": float(eq_low[k]), "equiv_ci_high": float(eq_high[k]),
             "n": [len(x), len(y)], "paired": paired} for k in range(len(effect))]


def _family_rule(k: int, alpha: float, margin: float | None, log_units: bool) -> str:
    a = f"{alpha:g}"
    if k == 1:
        rule = (f"holds if the one-sided bootstrap p-value (H0: difference <= 0) is <= {a}; "
                f"fails if the opposite one (H0: difference >= 0) is <= {a}")
    else:
        rule = (f"holds if all {k} Holm-adjusted one-sided bootstrap p-values "
                f"(H0: difference <= 0) are <= {a}; fails if any opposite one "
                f"(H0: difference >= 0) is <= {a}")
    if margin is not None:
        rule += f" or {'the' if k == 1 else 'a'} {_pct(1 - 2 * alpha)} % CI lies inside +-{margin:.4g}"
        if log_units:
            rule += f" (sd ratio within 1/{math.exp(margin):.4g} .. {math.exp(margin):.4g})"
    return rule + "; else undecided"


def _greater_verdict(claim: str, statistic: str, comparisons: list, *, margin, spec: TestSpec,
                     stat: Stat, measured: str, how: str) -> Verdict:
    """The family rule over ``comparisons`` = [(labels, x, y, paired), ...] (validated arrays;
    one label per column). Bootstraps them in order with one generator."""
    claim, statistic = _text("claim", claim), _text("statistic", statistic)
    margin = _margin(margin)
    rng = _setup(spec)
    parts = [part for labels, x, y, paired in comparisons
             for part in _comparison_parts(labels, x, y, paired, stat, spec, rng)]
    a, k = spec.alpha, len(parts)
    p_greater = holm([p["p_greater"] for p in parts])
    p_less = holm([p["p_less"] for p in parts])
    ordered = []
    for part, greater_holm, less_holm in zip(parts, p_greater, p_less):
        keys = ["label", "effect", "ci_low", "ci_high", "p_greater", "p_less"]
        ordered.append({**{key: part[key] for key in keys},
                        "p_greater_holm": float(greater_holm), "p_less_holm": float(less_holm),
                        **{key: part[key] for key in part if key not in keys}})
    equivalent_shown = margin is not None and any(
        _inside(p["equiv_ci_low"], p["equiv_ci_high"], margin) for p in ordered)
    if (p_greater <= a).all():
        verdict = "holds"
    elif (p_less <= a).any() or equivalent_shown:
        verdict = "fails"
    else:
        verdict = "undecided"
    # the weakest comparison: largest Holm-adjusted p_greater, then largest raw one, then first
    weakest = ordered[max(range(k), key=lambda i: (p_greater[i], ordered[i]["p_greater"], -i))]
    pairing = {frozenset([True]): "paired", frozenset([False]): "unpaired"}.get(
        frozenset(p["paired"] for p in ordered), "paired where stated")
    holm_words = "single comparison" if k == 1 else f"Holm over {k} comparisons"
    test = (f"one-sided centred bootstrap of the {measured} ({pairing}{how}, "
            f"B = {spec.n_boot}, seed {spec.seed}), {holm_words}")
    return Verdict(claim, verdict, statistic, test,
                   _family_rule(k, a, margin, log_units=stat is _log_sd),
                   weakest["effect"], weakest["ci_low"], weakest["ci_high"], 1 - a,
                   tuple(weakest["n"]), tuple(ordered))


def _labels(labels, k: int, default: Callable[[int], str]) -> list[str]:
    if labels is None:
        return [default(i) for i in range(k)]
    labels = [labels] if isinstance(labels, str) else list(labels)
    if len(labels) != k or not all(isinstance(label, str) for label in labels):
        raise ValueError(f"labels must be {k} string(s), got {labels!r}")
    return labels


def greater(claim: str, x, y, *, margin: float | None, statistic: str,
            spec: TestSpec = TestSpec(), paired: bool = False, labels=None) -> Verdict:
    """Claim "mean(x) > mean(y)" (x, y: per-trial values, 1-D), one one-sided comparison.

    margin (units of x; None: off): the claim fails if the (1 - 2a) CI of the difference lies
    inside (-margin, margin). labels: optional name of the comparison (a string or [string]).
    """
    x, y = as_trials("x", x), as_trials("y", y)
    paired = _paired_flag("paired", paired)
    if paired:
        check_paired(x, y)
    labels = _labels(labels, 1, lambda i: "difference")
    return _greater_verdict(claim, statistic, [(labels, x, y, paired)], margin=margin,
                            spec=spec, stat=np.mean, measured="difference of means", how="")


def greater_throughout(claim: str, x, y, *, margin: float | None, statistic: str,
                       spec: TestSpec = TestSpec(), paired: bool = False,
                       labels=None) -> Verdict:
    """Claim "mean(x) > mean(y) at every checkpoint": x (n_x, K), y (n_y, K), column k is
    checkpoint k. K one-sided comparisons of means, Holm over K; a trial's K columns are
    resampled together. labels: names of the K checkpoints (default "column 0", ...)."""
    x, y = as_trials("x", x, ndim=2), as_trials("y", y, ndim=2)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"x and y must have the same number of checkpoints (columns), "
                         f"got {x.shape[1]} and {y.shape[1]}")
    paired = _paired_flag("paired", paired)
    if paired:
        check_paired(x, y)
    k = x.shape[1]
    labels = _labels(labels, k, lambda i: f"column {i}")
    return _greater_verdict(claim, statistic, [(labels, x, y, paired)], margin=margin,
                            spec=spec, stat=np.mean, measured="difference of means",
                            how=f", trials resampled jointly over {k} checkpoints")


def _pairs(pairs, width: int) -> list:
    """Validate a list of (label, x, y[, paired]) tuples; arrays named by position and label."""
    if isinstance(pairs, (str, bytes)) or not isinstance(pairs, Sequence) or not pairs:
        raise ValueError("pairs must be a non-empty list of tuples")
    checked = []
    shape = "(label, x, y, paired)" if width == 4 else "(label, x, y)"
    for i, item in enumerate(pairs):
        if isinstance(item, (str, bytes)) or not isinstance(item, Sequence) or len(item) != width:
            raise ValueError(f"pairs[{i}] must be a tuple {shape}, got {item!r}")
        label = _text(f"pairs[{i}] label", item[0])
        x = as_trials(f"pairs[{i}] ({label}) x", item[1])
        y = as_trials(f"pairs[{i}] ({label}) y", item[2])
        paired = _paired_flag(f"pairs[{i}] ({label}) paired", item[3]) if width == 4 else False
        if paired:
            check_paired(x, y, f"pairs[{i}] ({label}) x and y")
        checked.append(([label], x, y, paired))
    return checked


def greater_family(claim: str, pairs, *, margin: float | None, statistic: str,
                   spec: TestSpec = TestSpec()) -> Verdict:
    """Claim "mean(x_k) > mean(y_k) for every k": pairs = [(label, x, y, paired), ...], each x,
    y 1-D per-trial values; Holm over all of them (e.g. "A > A' and A' > Random at each of 5
    checkpoints" = 10 pairs, built by the caller)."""
    return _greater_verdict(claim, statistic, _pairs(pairs, 4), margin=margin, spec=spec,
                            stat=np.mean, measured="difference of means", how="")


def sd_greater(claim: str, pairs, *, margin: float | None, statistic: str,
               spec: TestSpec = TestSpec()) -> Verdict:
    """Claim "sd(x_k) > sd(y_k) for every k": pairs = [(label, x, y), ...]. Effect
    log(sd(x, ddof=1) / sd(y, ddof=1)) (natural log), unpaired bootstrap, Holm over the pairs;
    margin in log units (e.g. log(1.25)). Every group must have a non-zero spread."""
    checked = _pairs(pairs, 3)
    for i, (labels, x, y, _) in enumerate(checked):
        for name, values in (("x", x), ("y", y)):
            if np.std(values, ddof=1) == 0:
                raise ValueError(f"pairs[{i}] ({labels[0]}) {name} has zero standard deviation")
    return _greater_verdict(claim, statistic, checked, margin=margin, spec=spec, stat=_log_sd,
                            measured="log ratio of standard deviations (ddof 1)", how="")


# --------------------------------------------------------------------------- other kinds

def equivalent(claim: str, x, y, *, margin: float, statistic: str,
               spec: TestSpec = TestSpec(), paired: bool = False) -> Verdict:
    """Claim "mean(x) - mean(y) lies within +-margin" (the "flat" / "almost the same" claim).

    holds if the (1 - 2a) percentile CI lies strictly inside (-margin, margin) (TOST at level
    a); fails if the (1 - a) CI lies entirely outside it; else undecided. ci_low / ci_high are
    the (1 - 2a) CI; parts[0] also holds the (1 - a) one.
    """
    claim, statistic = _text("claim", claim), _text("statistic", statistic)
    x, y = as_trials("x", x), as_trials("y", y)
    margin = _margin(margin, required=True)
    paired = _paired_flag("paired", paired)
    if paired:
        check_paired(x, y)
    rng = _setup(spec)
    a = spec.alpha
    replicates = bootstrap_diff(x, y, np.mean, paired=paired, n_boot=spec.n_boot, rng=rng)
    effect = float(np.mean(x, axis=0) - np.mean(y, axis=0))
    low, high = (float(v) for v in percentile_ci(replicates, 1 - 2 * a))
    outer_low, outer_high = (float(v) for v in percentile_ci(replicates, 1 - a))
    if _inside(low, high, margin):
        verdict = "holds"
    elif outer_low > margin or outer_high < -margin:
        verdict = "fails"
    else:
        verdict = "undecided"
    test = (f"two one-sided tests via percentile bootstrap CIs of the difference of means "
            f"({'paired' if paired else 'unpaired'}, B = {spec.n_boot}, seed {spec.seed})")
    rule = (f"holds if the {_pct(1 - 2 * a)} % CI of the difference lies inside "
            f"+-{margin:.4g}; fails if the {_pct(1 - a)} % CI lies entirely outside it; "
            f"else undecided")
    part = {"label": "difference", "effect": effect, "ci_low": low, "ci_high": high,
            "level": 1 - 2 * a, "outer_ci_low": outer_low, "outer_ci_high": outer_high,
            "outer_level": 1 - a, "margin": margin, "n": [len(x), len(y)], "paired": paired}
    return Verdict(claim, verdict, statistic, test, rule, effect, low, high, 1 - 2 * a,
                   (len(x), len(y)), (part,))


def at_least(claim: str, x, threshold: float, *, statistic: str,
             spec: TestSpec = TestSpec()) -> Verdict:
    """Claim "mean(x) >= threshold" (one sample, units of x; the mean is bootstrapped).

    holds if the one-sided (1 - a) lower bound (a-quantile of the bootstrap means) is >=
    threshold; fails if the one-sided (1 - a) upper bound ((1 - a)-quantile) is < threshold;
    else undecided. ci_low / ci_high are these two bounds, so level = 1 - 2a.
    """
    claim, statistic = _text("claim", claim), _text("statistic", statistic)
    x = as_trials("x", x)
    if not is_real(threshold):
        raise ValueError(f"threshold must be a finite number, got {threshold!r}")
    threshold = float(threshold)
    rng = _setup(spec)
    a = spec.alpha
    means = bootstrap_stat(x, np.mean, n_boot=spec.n_boot, rng=rng)
    lower, upper = (float(v) for v in np.quantile(means, [a, 1 - a], method="linear"))
    effect = float(np.mean(x))
    if lower >= threshold:
        verdict = "holds"
    elif upper < threshold:
        verdict = "fails"
    else:
        verdict = "undecided"
    test = f"one-sided percentile bootstrap bounds of the mean (B = {spec.n_boot}, seed {spec.seed})"
    rule = (f"holds if the one-sided {_pct(1 - a)} % lower bound of the mean is >= "
            f"{threshold:.4g}; fails if the one-sided {_pct(1 - a)} % upper bound is < "
            f"{threshold:.4g}; else undecided")
    part = {"label": "mean", "effect": effect, "threshold": threshold, "lower_bound": lower,
            "upper_bound": upper, "one_sided_level": 1 - a, "n": [len(x)]}
    return Verdict(claim, verdict, statistic, test, rule, effect, lower, upper, 1 - 2 * a,
                   (len(x),), (part,))


def combine(claim: str, statistic: str, verdicts: Sequence[Verdict]) -> Verdict:
    """A claim made of sub-claims: holds if all hold, fails if any fails, else undecided.
    parts = the sub-verdicts' to_dict(); effect, CI, level and n are the first sub-verdict's."""
    claim, statistic = _text("claim", claim), _text("statistic", statistic)
    verdicts = list(verdicts)
    if not verdicts or not all(isinstance(v, Verdict) for v in verdicts):
        raise ValueError("verdicts must be a non-empty list of Verdict")
    states = [v.verdict for v in verdicts]
    if all(state == "holds" for state in states):
        verdict = "holds"
    elif "fails" in states:
        verdict = "fails"
    else:
        verdict = "undecided"
    first = verdicts[0]
    test = f"combination of {len(verdicts)} sub-claims ({', '.join(v.claim for v in verdicts)})"
    rule = f"holds if all {len(verdicts)} sub-claims hold; fails if any fails; else undecided"
    return Verdict(claim, verdict, statistic, test, rule, first.effect, first.ci_low,
                   first.ci_high, first.level, first.n, tuple(v.to_dict() for v in verdicts))


# --------------------------------------------------------------------------- storage

KINDS = MappingProxyType({"greater": greater, "greater_throughout": greater_throughout,
         "greater_family": greater_family, "sd_greater": sd_greater,
         "equivalent": equivalent, "at_least": at_least, "combine": combine})


def _kind(kind) -> Callable[..., Verdict]:
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {sorted(KINDS)}, got {kind!r}")
    return KINDS[kind]


def describe(kind: str, arguments: dict) -> dict:
    """JSON-able {"kind": kind, "arguments": ...} of a rule's keyword arguments (spec
    excluded), arrays as lists. For "combine", arguments["verdicts"] is a list of such
    descriptions."""
    _kind(kind)
    return {"kind": kind, "arguments": _plain(dict(arguments))}


def evaluate(kind: str, arguments: dict, spec: TestSpec = TestSpec()) -> Verdict:
    """Recompute a verdict from a stored description: ``KINDS[kind](**arguments, spec=spec)``.

    For "combine", arguments["verdicts"] are descriptions {"kind", "arguments"}, each
    evaluated with the same spec. Same inputs and spec give an identical ``to_dict()``.
    """
    rule = _kind(kind)
    arguments = dict(arguments)
    if kind == "combine":
        subclaims = arguments.get("verdicts")
        if not isinstance(subclaims, list):
            raise ValueError("arguments['verdicts'] of 'combine' must be a list of descriptions")
        arguments["verdicts"] = [evaluate(d["kind"], d["arguments"], spec) for d in subclaims]
    else:
        if "spec" in arguments:
            raise ValueError("arguments must not contain 'spec': pass spec separately")
        arguments["spec"] = spec
    try:
        inspect.signature(rule).bind(**arguments)
    except TypeError as error:
        raise ValueError(f"arguments of {kind!r}: {error}") from None
    return rule(**arguments)


# --------------------------------------------------------------------------- the order of the branches

ORDERS = ("holds_first", "fails_first")
_FAMILIES = ("greater", "greater_throughout", "greater_family", "sd_greater")


def branch_verdicts(description: dict, verdict: dict, alpha: float = 0.05) -> dict:
    """A stored verdict recomputed under each order of its branches, from its stored parts.

    A "greater" family can meet both conditions at once: every Holm-adjusted p <= alpha
    ("holds") and a (1 - 2 alpha) CI inside +-margin ("fails": equivalence shown). The code
    checks "holds" first; protocols 1 and 2 never said which wins (docs/protocol.md,
    deviation 5; protocol 3 registers "holds_first"). Returns {"holds_first": verdict,
    "fails_first": verdict, "both_met": bool}; a combination takes its sub-claims' verdicts
    in the same order, and is "both_met" if any sub-claim is. The other kinds cannot meet
    both conditions (their "holds" and "fails" regions are disjoint) and keep their verdict.
    """
    kind = description["kind"]
    if kind == "combine":
        subs = [branch_verdicts(d, v, alpha)
                for d, v in zip(description["arguments"]["verdicts"], verdict["parts"])]

        def combined(states: list[str]) -> str:
            return ("holds" if all(s == "holds" for s in states)
                    else "fails" if "fails" in states else "undecided")
        return {**{order: combined([s[order] for s in subs]) for order in ORDERS},
                "both_met": any(s["both_met"] for s in subs)}
    parts = verdict.get("parts") or ()
    if kind not in _FAMILIES or not parts or "p_greater_holm" not in parts[0]:
        return {**{order: verdict["verdict"] for order in ORDERS}, "both_met": False}
    margin = description["arguments"].get("margin")
    holds = all(p["p_greater_holm"] <= alpha for p in parts)
    fails = any(p["p_less_holm"] <= alpha for p in parts) or (margin is not None and any(
        _inside(p["equiv_ci_low"], p["equiv_ci_high"], margin) for p in parts))
    return {"holds_first": "holds" if holds else "fails" if fails else "undecided",
            "fails_first": "fails" if fails else "holds" if holds else "undecided",
            "both_met": holds and fails}
