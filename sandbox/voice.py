"""The one voice: every verdict or comparison a student reads, with its reason in plain words.

``say`` is the only place where a comparison is decided in words. It speaks in two ways:

registered   ``say(claims=..., claim="C1")``: the pre-registered verdict of a claim (holds /
             fails / undecided) as ``claims.json`` stores it (``verdicts.py`` decided it), with
             one sentence built from the stored interval and the rule that decided it, e.g.
             "fails: A is not ahead of A′; their difference stays within ±0.03 with 90 %
             confidence at 10, 20, 30 and 40 × 10³ s (…)". ``setting`` / ``column`` read a cell of the claims map instead.
description  ``say(x=..., y=...)``: per-trial values (e.g. final r_s, eq 20) of two groups; a
             difference is stated only if its 95 % percentile-bootstrap interval excludes 0
             (``bootstrap.py``: B = 10,000, the protocol's seed), else "no difference at this
             size". ``diff=(d, lo, hi)`` states a difference already bootstrapped and stored;
             ``means=((m, lo, hi), (m, lo, hi))`` two means with their 95 % intervals, where
             only intervals that do not overlap count as a difference (conservative).

The paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161 (claims C1-C7: eq 22, Table 2, Figs 8, 10, 11, 13).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import numpy as np

from .bootstrap import bootstrap_diff, percentile_ci
from .intervals import normal_quantile, t_interval
from .style import VERDICT_SYMBOLS as _SYMBOLS
from .verdicts import TestSpec, branch_verdicts

__all__ = ["Statement", "say", "label", "NO_DIFFERENCE", "PLAIN_CLAIMS", "stage_of", "order_note", "num", "interval"]

NO_DIFFERENCE = "no difference at this size"
# What each claim (and part) asks, in plain words; the x and y of a part labelled without them.
PLAIN_CLAIMS = MappingProxyType({
    "C1": "A ahead of A′ and A′ ahead of Random at every checkpoint (eq 22)",
    "C2": "A ahead of Random at the end",
    "C3": "Table 2's order of the spreads: std A′ > std A > std Random",
    "C4": "A's heat map peaks at forward, backward and both 90° turns, and Random keeps within ±90°",
    "C4a": "A's heat map peaks at forward, backward and both 90° turns",
    "C4b": "at least 90 % of Random's motion vectors turn by less than 90°",
    "C5": "A's turn peaks appear in the second quarter and then stay",
    "C5a": "A's turn peaks grow from the first quarter to the second",
    "C5b": "A's turn peaks stay the same from the third quarter to the fourth",
    "C6": "r_s rises as r_r falls from 0.7 to 0.3 and is flat from 0.3 to 0.1",
    "C6a": "A at r_r = 0.3 ahead of A at r_r = 0.7 at every checkpoint",
    "C6b": "A at r_r = 0.1 level with A at r_r = 0.3 at the end",
    "C7": "more structure in A's heat map at t′ = 50 than at t′ = 20, 100 and 150",
})
_PAIR_NAMES = MappingProxyType({
    "C2": ("A", "Random"), "C5a": ("κ_turn in quarter 2", "κ_turn in quarter 1"),
    "C5b": ("κ_turn in quarter 4", "κ_turn in quarter 3"),
    "C6a": ("A at r_r = 0.3", "A at r_r = 0.7"), "C6b": ("A at r_r = 0.1", "A at r_r = 0.3"),
})
_MEAN_NAMES = MappingProxyType({"C4b": "Random's share of motion vectors within ±90°"})


# --------------------------------------------------------------------------- the statement

@dataclass(frozen=True)
class Statement:
    """One verdict or comparison in words.

    verdict: "holds" / "fails" / "undecided" (registered), or for a description "<x> higher",
             "<x> lower" or NO_DIFFERENCE. reason: one plain sentence built from the interval
             and the rule. effect, low, high: the number and interval the reason quotes (units
             of the statistic; nan if none), level their coverage. registered: a pre-registered
             verdict (True) or a description (False). source: where it was read.
    """

    subject: str
    verdict: str
    reason: str
    effect: float = math.nan
    low: float = math.nan
    high: float = math.nan
    level: float = math.nan
    registered: bool = False
    source: str = ""

    @property
    def text(self) -> str:
        """"<verdict>: <reason>", the line a student reads."""
        return f"{self.verdict}: {self.reason}"

    @property
    def differs(self) -> bool:
        """A description that states a difference (its interval excludes 0)."""
        return not self.registered and self.verdict.endswith((" higher", " lower"))

    @property
    def label(self) -> str:
        """The verdict with its symbol: "✓ holds", "✗ fails", "? undecided" (others as they are)."""
        return f"{_SYMBOLS[self.verdict]} {self.verdict}" if self.verdict in _SYMBOLS else self.verdict

    def markdown(self, with_subject: bool = True) -> str:
        head = f"{self.subject} " if with_subject else ""
        return f"{head}**{self.label}**: {self.reason}"

    def _repr_markdown_(self) -> str:
        return self.markdown()


def label(verdict: str) -> str:
    """A bare verdict word with its symbol ("fails" -> "✗ fails"), as every table shows it."""
    return Statement("", verdict, "").label


# --------------------------------------------------------------------------- numbers in words

def num(value, digits: int = 3, sign: bool = True) -> str:
    """A number as printed: a real minus sign, '+' for positive differences, 'n/a' for none."""
    if value is None or not math.isfinite(float(value)):
        return "n/a"
    text = f"{float(value):{'+' if sign else ''}.{digits}f}"
    if float(text) == 0:  # "−0.000" and "+0.000" read as a sign that is not there
        text = f"{0:.{digits}f}"
    return text.replace("-", "−")


def interval(low, high, digits: int = 3, sign: bool = True) -> str:
    return f"[{num(low, digits, sign)}, {num(high, digits, sign)}]"


def _pct(level: float) -> str:
    return f"{100 * level:.4g} %"


def _human(label: str) -> str:
    """A stored part label in print: "A - A' at 10e3 s" -> "A − A′ at 10 × 10³ s"."""
    label = re.sub(r"(\d+(?:\.\d+)?)e3 s", r"\1 × 10³ s", label)
    label = re.sub(r"kappa_(\w+) of A", r"A's \1 peak κ", label)
    label = re.sub(r"S\((\d+)\)", r"S(t′ = \1)", label)
    return re.sub(r"A'(?!s\b)", "A′", label).replace(" - ", " − ").replace("t' ", "t′ ")


def _split(label: str, cid: str) -> tuple[str, str, str]:
    """(x, y, where) of a part label "x - y at where"; from the claim's names if it has none."""
    m = re.match(r"^(.*?) - (.*?)(?: at (.*))?$", label)
    if m:
        return _human(m.group(1)), _human(m.group(2)), _human(m.group(3) or "")
    x, y = _PAIR_NAMES.get(cid, (_human(label), "0"))
    where = "" if label in ("difference", "mean") else _human(label) if cid in _PAIR_NAMES else ""
    return x, y, where


def _joined(items: Sequence[str]) -> str:
    """"10 × 10³ s", "20 × 10³ s" -> "10 and 20 × 10³ s"; other lists joined with "and"."""
    items = list(dict.fromkeys(items))
    unit = " × 10³ s"
    if len(items) > 1 and all(i.endswith(unit) for i in items):
        return _joined([i.removesuffix(unit) for i in items]) + unit
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _p(value: float) -> str:
    return "p < 0.001" if value < 0.001 else f"p = {value:.3f}"


# --------------------------------------------------------------------------- registered verdicts

def stage_of(claims: Mapping, protocol: int | None = None) -> tuple[dict, str]:
    """The claims stage ``protocol`` (1, 2, 3) and its name, e.g. "protocol 2, 30 trials per
    configuration". None: protocol 2 if it ran, else 1 -- the stage the notebooks' texts
    describe; protocol 3, the confirmatory replication, is asked for by number (the README
    and docs/decisive-test.md do)."""
    stages = {1: claims.get("claims"), 2: (claims.get("protocol_2") or {}).get("claims"),
              3: (claims.get("protocol_3") or {}).get("claims")}
    if protocol not in (None, 1, 2, 3):
        raise ValueError(f"protocol must be 1, 2, 3 or None, got {protocol!r}")
    if protocol is not None and not stages[protocol]:
        raise ValueError(f"claims.json holds no protocol {protocol} stage")
    number = protocol or (2 if stages[2] else 1)
    stage = stages[number]
    return stage, f"protocol {number}, {stage.get('trials', '?')} trials per configuration"


def order_note(claims: Mapping, cid: str, protocol: int | None = None) -> str:
    """'' unless both branches of the rule are met by claim ``cid`` (verdicts.branch_verdicts):
    then one sentence saying so, which order the reported verdict takes, and what the other
    order would say (docs/protocol.md, deviation 5 and addendum 3)."""
    stage, source = stage_of(claims, protocol)
    item = stage["verdicts"].get(cid)
    if not item or "description" not in item:
        return ""
    alpha = float(claims.get("bootstrap", {}).get("alpha", TestSpec().alpha))
    both = branch_verdicts(item["description"], item["verdict"], alpha)
    if not both["both_met"]:
        return ""
    number = int(source.split(",")[0].split()[-1])
    by = ""
    if item["description"]["kind"] == "combine":
        subs = zip(item["description"]["arguments"]["verdicts"], item["verdict"]["parts"])
        by = " by " + _joined([v["claim"] for d, v in subs if branch_verdicts(d, v, alpha)["both_met"]])
    why = ("the order protocol 3 registered before its runs" if number == 3 else
           f"the code's order, which protocol {number} never wrote down (docs/protocol.md, deviation 5)")
    return (f"Both branches of the rule are met{by} (the lead is shown, and an interval lies inside the "
            f"margin): this verdict takes \"holds\" first, {why}; taken \"fails\" first it reads "
            f"\"{both['fails_first']}\"")


def _margin(description: Mapping | None, rule: str) -> float | None:
    if description and "margin" in description.get("arguments", {}):
        return description["arguments"]["margin"]
    m = re.search(r"inside \+-([0-9.]+)", rule)
    return float(m.group(1)) if m else None


def _ratio(value) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{math.exp(value):.2f}"


def _bound(margin: float, log: bool) -> str:
    return f"1/{math.exp(margin):.2f} .. {math.exp(margin):.2f}" if log else f"±{margin:g}"


def _family_reason(cid: str, v: Mapping, kind: str, margin, alpha: float) -> tuple[str, tuple]:
    """The reason of a greater / greater_throughout / greater_family / sd_greater verdict: the
    rule's branch that decided, with the (1 - 2 alpha) interval: a one-sided test at alpha each way."""
    parts, log = list(v["parts"]), kind == "sd_greater"
    k, zero = len(parts), "1" if log else "0"
    holm = f", Holm over {k}" if k > 1 else ""
    conf, level = _pct(1 - 2 * alpha), 1 - 2 * alpha  # the two-sided match of a one-sided test at alpha

    def value(p) -> str:
        if log:
            return (f"{_human(p['label'])} = {_ratio(p['effect'])} ({conf} interval "
                    f"{_ratio(p['equiv_ci_low'])} .. {_ratio(p['equiv_ci_high'])})")
        x, y, where = _split(p["label"], cid)
        at = f" at {where}" if where else ""
        if y == "0":
            return f"{x}{at} = {num(p['effect'])}, {conf} interval {interval(p['equiv_ci_low'], p['equiv_ci_high'])}"
        return f"{x} − {y}{at} = {num(p['effect'])}, {conf} interval {interval(p['equiv_ci_low'], p['equiv_ci_high'])}"

    def span(p) -> tuple:
        return p["effect"], p["equiv_ci_low"], p["equiv_ci_high"], level

    weakest = max(parts, key=lambda p: (p["p_greater_holm"], p["p_greater"]))
    if v["verdict"] == "holds":
        many = f"all {k} comparisons lie above {zero}" if k > 1 else f"the difference lies above {zero}"
        return (f"{many} (one-sided test at {100 * alpha:g} %{holm}); {'the smallest is ' if k > 1 else ''}"
                f"{value(weakest)}, one-sided {_p(weakest['p_greater_holm'])}"), span(weakest)
    if v["verdict"] == "fails":
        behind = [p for p in parts if p["p_less_holm"] <= alpha]
        if behind:
            return (f"{value(behind[0])}: below {zero} (one-sided {_p(behind[0]['p_less_holm'])}"
                    f"{holm})"), span(behind[0])
        level = [p for p in parts if margin is not None and -margin < p["equiv_ci_low"]
                 and p["equiv_ci_high"] < margin]
        if not level:  # not reached by the stored rules; said plainly rather than guessed
            return f"the stored rule decided fails; its weakest comparison is {value(weakest)}", span(weakest)
        first = level[0]
        x, y, _ = _split(first["label"], cid)
        same = [q for q in level if _split(q["label"], cid)[:2] == (x, y)]
        wheres = [_split(q["label"], cid)[2] for q in same]
        at = f" at {_joined(wheres)}" if all(wheres) else ""
        if y == "0":
            ahead, what = f"{x} is not above flat", "it stays"
        elif log:
            ahead, what = f"{_human(first['label'])} is not above 1", "the ratio stays"
        else:
            ahead, what = f"{x} is not ahead of {y}", "their difference stays"
        return (f"{ahead}; {what} within {_bound(margin, log)}{' of 0' if y == '0' else ''} with "
                f"{conf} confidence{at} ({value(first)}), and the rule counts a difference that "
                f"small as none (the equivalence rule)"), span(first)
    limit = "" if margin is None else f", nor within {_bound(margin, log)}"
    return (f"{value(weakest)}: neither clearly above {zero}, nor clearly below{limit}; more "
            f"trials would tell"), span(weakest)


def _equivalent_reason(cid: str, v: Mapping) -> tuple[str, tuple]:
    p = v["parts"][0]
    m = p["margin"]
    x, y = _PAIR_NAMES.get(cid, ("x", "y"))
    told = f"{x} − {y} = {num(p['effect'])}"
    inner = f"{_pct(p['level'])} interval {interval(p['ci_low'], p['ci_high'])}"
    outer = f"{_pct(p['outer_level'])} interval {interval(p['outer_ci_low'], p['outer_ci_high'])}"
    span = (p["effect"], p["ci_low"], p["ci_high"], p["level"])
    if v["verdict"] == "holds":
        return f"{told} lies within ±{m:g} with {_pct(p['level'])} confidence ({inner})", span
    if v["verdict"] == "fails":
        return (f"{told} lies outside ±{m:g} with {_pct(p['outer_level'])} confidence ({outer})",
                (p["effect"], p["outer_ci_low"], p["outer_ci_high"], p["outer_level"]))
    return f"{told}, {inner}: neither inside ±{m:g} nor, {outer}, clearly outside it", span


def _at_least_reason(cid: str, v: Mapping) -> tuple[str, tuple]:
    p = v["parts"][0]
    t, lo, hi = p["threshold"], p["lower_bound"], p["upper_bound"]
    told = f"{_MEAN_NAMES.get(cid, 'the mean')} is {num(p['effect'], sign=False)}"
    one = _pct(p.get("one_sided_level", 0.95))
    span = (p["effect"], lo, hi, 2 * p.get("one_sided_level", 0.95) - 1)
    if v["verdict"] == "holds":
        return f"{told}, at least the {t:g} asked (one-sided {one} lower bound {num(lo, sign=False)})", span
    if v["verdict"] == "fails":
        return f"{told}, below the {t:g} asked (one-sided {one} upper bound {num(hi, sign=False)})", span
    return (f"{told} (one-sided {one} bounds {num(lo, sign=False)} .. {num(hi, sign=False)}): neither "
            f"clearly above nor clearly below {t:g}"), span


def _reason(cid: str, v: Mapping, description: Mapping | None, alpha: float) -> tuple[str, tuple]:
    """(sentence, (effect, low, high, level)) of one stored verdict dict."""
    kind = (description or {}).get("kind") or _kind_of(v)
    if v["statistic"].startswith("not computable"):
        return f"the test could not be computed at this size ({v['statistic']})", (math.nan,) * 4
    if kind == "combine":
        subs = (description or {}).get("arguments", {}).get("verdicts") or [None] * len(v["parts"])
        told = []
        for sub, d in zip(v["parts"], subs):
            if v["verdict"] == "holds" or sub["verdict"] == v["verdict"]:
                sentence, _ = _reason(sub["claim"], sub, d, alpha)
                told.append(f"{sub['claim']} {sub['verdict']}: {sentence}")
            else:
                told.append(f"{sub['claim']} {sub['verdict']}")
        return "; ".join(told), (v["effect"], v["ci_low"], v["ci_high"], v["level"])
    if kind == "equivalent":
        return _equivalent_reason(cid, v)
    if kind == "at_least":
        return _at_least_reason(cid, v)
    return _family_reason(cid, v, kind, _margin(description, v["rule"]), alpha)


def _kind_of(v: Mapping) -> str:
    test, rule = v.get("test", ""), v.get("rule", "")
    if test.startswith("combination"):
        return "combine"
    if test.startswith("two one-sided"):
        return "equivalent"
    if "lower bound of the mean" in rule:
        return "at_least"
    return "sd_greater" if "standard deviations" in test else "greater_family"


def _registered(claims: Mapping, cid: str, protocol: int | None, sensitivity: bool) -> Statement:
    stage, source = stage_of(claims, protocol)
    table = stage["sensitivity"]["verdicts"] if sensitivity else stage["verdicts"]
    if cid not in table:
        raise ValueError(f"claim must be one of {sorted(table)}, got {cid!r}")
    item = table[cid]
    alpha = float(claims.get("bootstrap", {}).get("alpha", TestSpec().alpha))
    sentence, (effect, low, high, level) = _reason(cid, item["verdict"], item.get("description"), alpha)
    if sensitivity:
        source += "; not pre-registered: " + stage["sensitivity"]["note"]
    else:
        note = order_note(claims, cid, protocol)
        sentence += f". {note}" if note else ""
    return Statement(cid, item["verdict"]["verdict"], sentence, effect, low, high, level,
                     registered=True, source=source)


def _map_cell(claims: Mapping, cid: str, setting: str, column: str) -> Statement:
    maps = [claims.get("map") or {}, (claims.get("protocol_2") or {}).get("map") or {}]
    for m in maps:
        for cell in m.get("cells", []):
            if (cell["setting"], cell["column"]) == (setting, column) and cid in cell["verdicts"]:
                verdict, effect = cell["verdicts"][cid], (cell.get("effects") or {}).get(cid)
                reason = (f"the registered rule on this cell's {m.get('trials', '?')} trials; its "
                          f"effect is {num(effect)} (the map keeps no interval: the decisive "
                          f"verdict beside it has one)")
                return Statement(cid, verdict, reason, effect if effect is not None else math.nan,
                                 registered=True, source=f"claims map, {setting} / {column}")
    return Statement(cid, "not run", "this cell of the claims map was not run", registered=True,
                     source=f"claims map, {setting} / {column}")


# --------------------------------------------------------------------------- descriptions

def _stated(names: Sequence[str], what: str, d: float, lo: float, hi: float, level: float,
            n: str, unit: str = "") -> Statement:
    x, y = names
    subject = f"{what}: {x} − {y}"
    told = f"{x} − {y} = {num(d)}{unit}, {_pct(level)} interval {interval(lo, hi)}{n}"
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return Statement(subject, NO_DIFFERENCE, f"{x} − {y} = {num(d)}{unit}{n}: one number, "
                         "no interval, so no difference can be told from luck", d, lo, hi, level)
    if lo > 0:
        return Statement(subject, f"{x} higher", f"{told}, which excludes 0", d, lo, hi, level)
    if hi < 0:
        return Statement(subject, f"{x} lower", f"{told}, which excludes 0", d, lo, hi, level)
    return Statement(subject, NO_DIFFERENCE, f"{told}, which includes 0", d, lo, hi, level)


def _trials(x, y, names, what, paired: bool, level: float) -> Statement:
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        return Statement(f"{what}: {names[0]} − {names[1]}", NO_DIFFERENCE, "some trials have no "
                         "value (e.g. an empty heat map), so no interval and no difference is stated")
    d = float(x.mean() - y.mean())
    n = (f" ({len(x)} paired trials)" if paired else f" ({len(x)} and {len(y)} trials)"
         if len(x) != len(y) else f" ({len(x)} trials each)")
    if min(len(x), len(y)) < 2:
        return _stated(names, what, d, math.nan, math.nan, level, n)
    spec = TestSpec()
    rng = np.random.default_rng(spec.seed)
    lo, hi = percentile_ci(bootstrap_diff(x, y, np.mean, paired=paired, n_boot=spec.n_boot, rng=rng), level)
    return _stated(names, what, d, float(lo), float(hi), level, n)


def _means(means, names, what, level: float) -> Statement:
    (mx, lx, hx), (my, ly, hy) = [tuple(float(v) for v in m) for m in means]
    x, y = names
    told = (f"{x} {num(mx, sign=False)} {interval(lx, hx, sign=False)}, {y} "
            f"{num(my, sign=False)} {interval(ly, hy, sign=False)} ({_pct(level)} intervals of the means)")
    subject, d = f"{what}: {x} − {y}", mx - my
    if lx > hy:
        return Statement(subject, f"{x} higher", f"{told}: the intervals do not overlap", d, level=level)
    if hx < ly:
        return Statement(subject, f"{x} lower", f"{told}: the intervals do not overlap", d, level=level)
    return Statement(subject, NO_DIFFERENCE, f"{told}: the intervals overlap", d, level=level)


def say(*, claims: Mapping | None = None, claim: str | None = None, protocol: int | None = None,
        sensitivity: bool = False, setting: str | None = None, column: str | None = None,
        x=None, y=None, paired: bool = False, diff=None, means=None, n: str = "",
        names: Sequence[str] = ("x", "y"), what: str = "r_s", level: float = 0.95) -> Statement:
    """The one voice (module docstring): a registered verdict (``claims`` + ``claim``; with
    ``setting`` and ``column``, a cell of the claims map) or a description (``x`` and ``y``
    per-trial values; ``diff`` a stored (d, lo, hi); ``means`` two (mean, lo, hi)). ``names``
    are the two groups' names, ``what`` the statistic (e.g. "final r_s"), ``n`` the size in
    words for ``diff``."""
    if claims is not None:
        if claim is None:
            raise ValueError("claim must name a claim (C1-C7) when claims is given")
        if setting is not None or column is not None:
            return _map_cell(claims, claim, setting, column)
        return _registered(claims, claim, protocol, sensitivity)
    if x is not None and y is not None:
        return _trials(x, y, names, what, paired, level)
    if diff is not None:
        d, lo, hi = (float("nan") if v is None else float(v) for v in diff)
        return _stated(names, what, d, lo, hi, level, f" ({n})" if n else "")
    if means is not None:
        return _means(means, names, what, level)
    raise ValueError("say needs claims and claim, or x and y, or diff, or means")


# --------------------------------------------------------------------------- few trials

FEW_MIN_N = 3  # trials per group below which ``say_few`` answers "cannot tell" (docs/teaching.md)
CANNOT_TELL = "cannot tell"


def say_few(x, y, *, paired: bool = False, names: Sequence[str] = ("x", "y"), what: str = "r_s",
            level: float = 0.95, min_n: int = FEW_MIN_N) -> Statement:
    """A description for few trials, honest at small n: the ``level`` t interval of the
    difference of means (``t_interval``; Welch unpaired), a difference stated only where it
    excludes 0; below ``min_n`` trials (seeds) in a group the verdict is "<n> seeds cannot tell"
    ("one seed cannot tell" for one). A percentile bootstrap of 2 or 3 trials is too narrow (it cannot see how
    far a trial may scatter); the t interval widens with t's quantile instead (12.7 × the
    standard error at 1 degree of freedom, 4.30 at 2, 2.78 at 4)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    n = min(len(x), len(y))
    sx, sy = names
    subject = f"{what}: {sx} − {sy}"
    size = f" ({n} paired trials)" if paired else f" ({len(x)} and {len(y)} trials)" if len(x) != len(y) \
        else f" ({n} trial{'s' if n != 1 else ''} each)"
    d = float(x.mean() - y.mean()) if n else math.nan
    if n < min_n:
        why = ("a single number has no spread, so an effect cannot be told from luck"
               if n == 1 else f"{n} trials are below the minimum of {min_n} this rule asks before it "
               "states a difference")
        verdict = "one seed cannot tell" if n == 1 else f"{n} seeds {CANNOT_TELL}"
        return Statement(subject, verdict, f"{sx} − {sy} = {num(d)}{size}: {why}", d, level=level)
    diff, lo, hi, df = t_interval(x, y, paired, level)
    told = f"{sx} − {sy} = {num(diff)}, {_pct(level)} t interval {interval(lo, hi)}{size}"
    if lo > 0:
        return Statement(subject, f"{sx} higher", f"{told}, which excludes 0", diff, lo, hi, level)
    if hi < 0:
        return Statement(subject, f"{sx} lower", f"{told}, which excludes 0", diff, lo, hi, level)
    return Statement(subject, NO_DIFFERENCE, f"{told}, which includes 0", diff, lo, hi, level)


def say_between(means, names: Sequence[str] = ("x", "y"), what: str = "r_s", n: str = "",
                level: float = 0.95) -> Statement:
    """Two independent means, each with its ``level`` interval ((m, lo, hi), (m, lo, hi)),
    compared by the interval of their DIFFERENCE, not by whether the two intervals overlap
    (two intervals can overlap while the difference is clear): each interval's half-width
    gives its standard error (normal approximation), the difference's interval is
    d ± z · sqrt(se_x² + se_y²)."""
    (mx, lx, hx), (my, ly, hy) = [tuple(float(v) for v in m) for m in means]
    z = normal_quantile((1 + level) / 2)
    se = math.hypot((hx - lx) / (2 * z), (hy - ly) / (2 * z))
    d = mx - my
    return _stated(names, what, d, d - z * se, d + z * se, level, f" ({n})" if n else "")


# --------------------------------------------------------------------------- one number, no interval

def cannot_tell(d: float, *, names: Sequence[str] = ("x", "y"), what: str = "r_s", one: str = "one run",
                stored: Statement | None = None, stored_as: str = "the stored trials") -> Statement:
    """A difference x − y from one seed or one short run: a single number with no interval,
    so the verdict is "<one> cannot tell", never "no difference". With ``stored`` (a ``say``
    description of the same comparison on stored trials) the reason quotes it, and says so
    when this one number points the other way from a stored difference."""
    x, y = names
    reason = (f"{x} − {y} = {num(d)} from {one}: a single number with no interval, so it cannot "
              f"tell a difference from luck")
    if stored is not None:
        against = stored.differs and math.isfinite(d) and (d > 0) != (stored.effect > 0)
        turn = "; it points the other way from " if against else "; "
        reason += f"{turn}{stored_as}, which say {stored.text}"
    return Statement(f"{what}: {x} − {y}", f"{one} cannot tell", reason, d)


# --------------------------------------------------------------------------- transfer study

def say_transfer2(part: Mapping, n_sources: int) -> Statement:
    """One registered comparison of the transfer study's protocol 2 (docs/transfer.md):
    ``part`` one of ``studies.transfer.study2.decide``'s (label "A − X", effect, ci_low /
    ci_high at ``level`` = 1 − alpha, Holm-adjusted one-sided p-values, verdict); the effect
    is the mean over source seeds of the pooled AUC difference (mean AUC over the box tasks)."""
    label_, verdict, level = str(part["label"]), str(part["verdict"]), float(part["level"])
    x, y = (s.strip() for s in label_.split("−", 1))
    lo, hi, d = float(part["ci_low"]), float(part["ci_high"]), float(part["effect"])
    told = (f"{x} − {y} = {num(d)} AUC, {_pct(level)} interval {interval(lo, hi)} over {n_sources} "
            f"source seeds (Holm-adjusted one-sided {_p(part['p_greater_holm'])} for ahead, "
            f"{_p(part['p_less_holm'])} for behind)")
    head = {"holds": f"{x}'s set transfers better than {y}'s",
            "fails": f"{x}'s set transfers worse than {y}'s (it is behind)"}.get(
        verdict, f"this size cannot tell whether {x}'s set transfers better than {y}'s")
    return Statement(f"transfer (protocol 2): {label_}", verdict, f"{head}: {told}", d, lo, hi, level,
                     registered=True, source="docs/transfer.md, Protocol 2")


def say_transfer2_status(done: int, total: int) -> str:
    """Protocol 2 before its verdict: how far it got, and that interim numbers decide nothing."""
    if done >= total:
        return f"protocol 2: all {total} source seeds done; the verdict is in verdict.json"
    return (f"protocol 2 running: {done} of {total} source seeds done; no verdict until all "
            f"{total} are (interim numbers decide nothing)")


def say_transfer(row: Mapping, label_: str, learner: str = "tabular", metric: str = "auc") -> Statement:
    """One registered comparison of the first transfer study (docs/transfer.md, section 6):
    ``row`` a row of ``figures/transfer_verdicts.json`` (effect, 95 % ci_low / ci_high,
    verdict) with its family's ``margin`` and ``holm_over``."""
    verdict, d, lo, hi = str(row["verdict"]), float(row["effect"]), float(row["ci_low"]), float(row["ci_high"])
    meaning = {"holds": "A's set is ahead", "undecided": "the interval cannot tell",
               "fails": f"A's set is not ahead (behind, or within ±{float(row['margin']):g})"}[verdict]
    reason = f"A − other = {num(d)}, 95 % interval {interval(lo, hi)}, Holm over {int(row['holm_over'])}: {meaning}"
    return Statement(f"{label_} ({learner}, {metric})", verdict, reason, d, lo, hi, 0.95,
                     registered=True, source="figures/transfer_verdicts.json")
