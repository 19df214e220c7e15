"""The seven claims of the paper as pre-registered tests on per-trial values (docs/protocol.md §3).

CLAIM_TEXT          what each claim C1-C7 says (the paper's eq 22, Table 2, Figs 8, 10, 11, 13)
CLAIM_GROUPS        the five groups of trials the claims compare
contrast            kappa_c, a heat map's peak contrast at one angle (log units)
claim_descriptions  the seven claims as stored test descriptions (``verdicts.describe``)
evaluate_claims     their verdicts (``verdicts.evaluate``), "undecided" where not computable
lock_in             per-trial figures of lock-in (n(U_I), discards, the top lineage's share)

The margins DELTA_* and THETA_SHARE are the protocol's, fixed before the data were seen.
Which trials are run, and when, is the protocol's business (``studies/protocols.py``).
"""

from __future__ import annotations

import json
from types import MappingProxyType

import numpy as np

from .analysis import TrialSummary
from .motion import share_within
from .params import T_PRIME
from .verdicts import TestSpec, Verdict, describe, evaluate

__all__ = ["DELTA_RS", "DELTA_SD", "DELTA_KAPPA", "THETA_SHARE", "CENTRES", "CLAIM_GROUPS",
           "CLAIM_TEXT", "contrast", "cover_rates", "claim_descriptions",
           "sensitivity_descriptions", "evaluate_claims", "lock_in"]

DELTA_RS = 0.03  # cover-rate margin (22 of 729 bins)
DELTA_SD = float(np.log(1.25))  # std-ratio margin, log units
DELTA_KAPPA = 0.1  # heat-map contrast margin, log units
THETA_SHARE = 0.90  # C4b: share of Random's motion vectors with |theta| < pi/2 (also R1)
CENTRES = MappingProxyType({"forward": 0.0, "backward": np.pi, "left": np.pi / 2, "right": -np.pi / 2})
CLAIM_GROUPS = ("Random", "A'", "A", "A r_r=0.1", "A r_r=0.7")
CLAIM_TEXT = MappingProxyType({
    "C1": "A > A' > Random for the entire time (eq 22)",
    "C2": "A finds more than Random at the end (paper: +0.092 at 200 x 10^3 s)",
    "C3": "Table 2: std A' > std A > std Random",
    "C4": "A's heat map has four peaks (forward, backward, +-90 deg); Random lies within +-pi/2",
    "C5": "Fig 10: A's turn peaks appear from the second quarter on and then stay",
    "C6": "r_s rises as r_r falls from 0.7 to 0.3, flat from 0.3 to 0.1",
    "C7": "structure in the heat map only when t' = l_u = 50",
})


def contrast(counts: np.ndarray, centre: float) -> float:
    """kappa_c (docs/protocol.md): log of the mean count per column within 15 deg of ``centre``
    over the mean per column 20-50 deg from it on either side (+0.5 per column, so the log
    stays finite on tiny heat maps)."""
    per_col = np.asarray(counts, dtype=float).sum(axis=0)
    n = len(per_col)
    centres = -np.pi + (np.arange(n) + 0.5) * 2 * np.pi / n
    d = np.abs(np.angle(np.exp(1j * (centres - centre))))
    inner = per_col[d <= np.radians(15) + 1e-9].mean() + 0.5
    flank = per_col[(d >= np.radians(20) - 1e-9) & (d <= np.radians(50) + 1e-9)].mean() + 0.5
    return float(np.log(inner / flank))


def cover_rates(group: list[TrialSummary], times: np.ndarray) -> np.ndarray:
    """(trials, len(times)): r_s (eq 20) of each trial of ``group`` at ``times`` (s)."""
    return np.array([s.cover_rate_at(times) for s in group])


def _kappas(group: list[TrialSummary], t_prime: int = T_PRIME) -> dict[str, np.ndarray]:
    return {name: np.array([contrast(s.heatmaps[t_prime], c) for s in group])
            for name, c in CENTRES.items()}


def _turn(group: list[TrialSummary], quarter: int) -> np.ndarray:
    return np.array([(contrast(s.quarter_heatmaps[quarter], np.pi / 2)
                      + contrast(s.quarter_heatmaps[quarter], -np.pi / 2)) / 2 for s in group])


def _structure(group: list[TrialSummary], t_prime: int) -> np.ndarray:
    k = _kappas(group, t_prime)
    return np.mean([k[name] for name in CENTRES], axis=0)


def claim_descriptions(groups: dict[str, list[TrialSummary]], checkpoints: np.ndarray) -> dict:
    """The seven claims as stored descriptions {"kind", "arguments"} (verdicts.describe) of the
    protocol's tests on the per-trial values of ``groups`` (keys: CLAIM_GROUPS)."""
    labels = [f"{t / 1e3:g}e3 s" for t in checkpoints]
    r = {name: cover_rates(g, checkpoints) for name, g in groups.items()}
    final = {name: v[:, -1] for name, v in r.items()}
    pairs = [(f"A - A' at {lab}", r["A"][:, k], r["A'"][:, k], False) for k, lab in enumerate(labels)]
    pairs += [(f"A' - Random at {lab}", r["A'"][:, k], r["Random"][:, k], False)
              for k, lab in enumerate(labels)]
    kappa = _kappas(groups["A"])
    zeros = np.zeros(len(groups["A"]))
    share = np.array([share_within(s.heatmaps[50]) for s in groups["Random"]])
    q = {k: _turn(groups["A"], k) for k in range(4)}
    structure = {t: _structure(groups["A"], t) for t in (20, 50, 100, 150)}

    def d(kind, **arguments):
        return describe(kind, arguments)

    return {
        "C1": d("greater_family", claim="C1", pairs=pairs, margin=DELTA_RS,
                statistic="r_s of A minus A' and of A' minus Random at each checkpoint"),
        "C2": d("greater", claim="C2", x=final["A"], y=final["Random"], margin=DELTA_RS,
                statistic="final r_s of A minus Random"),
        "C3": d("sd_greater", claim="C3", margin=DELTA_SD,
                pairs=[("std A' / std A", final["A'"], final["A"]),
                       ("std A / std Random", final["A"], final["Random"])],
                statistic="log ratio of the standard deviations of the final r_s"),
        "C4": d("combine", claim="C4", statistic="A's four peaks and Random's band", verdicts=[
            d("greater_family", claim="C4a", margin=DELTA_KAPPA,
              pairs=[(f"kappa_{name} of A", kappa[name], zeros, True) for name in CENTRES],
              statistic="heat-map contrast kappa_c of A at t' = 50 (log units)"),
            d("at_least", claim="C4b", x=share, threshold=THETA_SHARE,
              statistic="share of Random's motion vectors with |theta| < pi/2 at t' = 50")]),
        "C5": d("combine", claim="C5", statistic="turn contrast of A per time quarter", verdicts=[
            d("greater", claim="C5a", x=q[1], y=q[0], paired=True, margin=DELTA_KAPPA,
              statistic="kappa_turn of A in the 2nd quarter minus the 1st"),
            d("equivalent", claim="C5b", x=q[3], y=q[2], paired=True, margin=DELTA_KAPPA,
              statistic="kappa_turn of A in the 4th quarter minus the 3rd")]),
        "C6": d("combine", claim="C6", statistic="r_s against r_r", verdicts=[
            d("greater_throughout", claim="C6a", x=r["A"], y=r["A r_r=0.7"], margin=DELTA_RS,
              labels=labels, statistic="r_s of A (r_r = 0.3) minus A (r_r = 0.7) at each checkpoint"),
            d("equivalent", claim="C6b", x=final["A r_r=0.1"], y=final["A"], margin=DELTA_RS,
              statistic="final r_s of A (r_r = 0.1) minus A (r_r = 0.3)")]),
        "C7": d("greater_family", claim="C7", margin=DELTA_KAPPA,
                pairs=[(f"S(50) - S({t})", structure[50], structure[t], True) for t in (20, 100, 150)],
                statistic="structure index S(t') = mean of the four kappa_c, t' = 50 against the others"),
    }


def sensitivity_descriptions(descriptions: dict) -> dict:
    """Not pre-registered (docs/protocol.md, deviation 3): the "throughout" families C1 and
    C6a judged without the equivalence branch, so that a small absolute difference at an
    early checkpoint (when every cover rate is still small) cannot fail them by itself."""
    c1 = json.loads(json.dumps(descriptions["C1"]))
    c1["arguments"]["margin"] = None
    c6a = json.loads(json.dumps(descriptions["C6"]["arguments"]["verdicts"][0]))
    c6a["arguments"]["margin"] = None
    return {"C1": c1, "C6a": c6a}


def evaluate_claims(descriptions: dict) -> dict:
    """{claim id: Verdict} of stored descriptions, with the protocol's TestSpec. A test that
    cannot be computed (e.g. too few distinct values for a bootstrap of a standard
    deviation: small runs only) is "undecided", and its statistic says why."""
    out = {}
    for cid, dsc in descriptions.items():
        try:
            with np.errstate(invalid="ignore", divide="ignore"):  # a nan replicate is an error below
                out[cid] = evaluate(dsc["kind"], dsc["arguments"], TestSpec())
        except ValueError as error:
            out[cid] = Verdict(claim=cid, verdict="undecided", statistic=f"not computable: {error}",
                               test=dsc["kind"], rule="a test that cannot be computed decides nothing",
                               effect=float("nan"), ci_low=float("nan"), ci_high=float("nan"),
                               level=0.95, n=())
    return out


def lock_in(group: list[TrialSummary]) -> dict:
    """Per trial: n(U_I) at the end, fragments discarded, the most played lineage's share of
    plays (lock-in), and n(U_I) at the five checkpoints."""
    return {"seeds": [s.seed for s in group], "final_n_fragments": [s.n_fragments for s in group],
            "n_discarded": [s.n_discarded for s in group],
            "top_lineage_share": [s.top_lineage_share() for s in group],
            "final_cover_rate": [s.final_cover_rate for s in group]}
