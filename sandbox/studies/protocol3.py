"""Protocol 3 (docs/protocol.md, addendum 3): a confirmatory replication of protocol 2's claims.

One stage, resumable (trials live in a ``store.Store``): protocol 2's five configurations
(Random, A', A, A r_r = 0.1, A r_r = 0.7; the frozen world, ``lifetime_rate``) on fresh
seeds, with more trials, added to claims.json as ``protocol_3`` beside protocols 1 and 2.
Nothing else changes: readings, world, checkpoints (episodes 10, 20, ..., 50) and metrics
stay as in protocol 2. What protocol 3 adds is the order of the rule's branches, fixed
before any of its trials ran: a "greater" claim whose "holds" and "fails" conditions are both
met takes "holds" (``verdicts.ORDERS``; the argument is in docs/protocol.md).

``power`` is the calculation that set the size: resample protocol 2's stored per-trial
values n per group (trials kept whole across checkpoints), judge C1 and C6 by the
registered rule, count how often each branch is met.
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..claims import evaluate_claims
from ..files import atomic_write_text, provenance, read_json, remove_stale_tmp
from .protocols import FIDELITY_SCALES, FrozenChoiceError, claims_stage, draw_claims_figures
from .protocols import maker as claims_maker
from ..limits import check_workers
from ..manifest import Destinations, Producer
from ..manifest import record as manifest_record
from ..params import A_READING
from ..scales import ScaleTable
from ..store import Store
from ..verdicts import ORDERS, TestSpec, branch_verdicts, evaluate

__all__ = ["Protocol3Scale", "PROTOCOL3_SCALES", "CLAIM3_SEED0", "REGISTERED_ORDER", "power",
           "verdicts_in_both_orders", "Protocol3Plan", "plan_protocol3", "run_protocol3"]


@dataclass(frozen=True)
class Protocol3Scale:
    """Trials per configuration and episodes of protocol 3's one stage (50,000 steps = one
    1000 s episode; checkpoints at the ends of episodes R/5, 2R/5, ..., R)."""

    name: str
    steps_per_reset: int
    claim_trials: int
    claim_resets: int


PROTOCOL3_SCALES = ScaleTable({
    "medium": Protocol3Scale("medium", 50_000, 100, 50),
    "quick": Protocol3Scale("quick", 2_000, 3, 5),
}, about={"medium": "the replication's sizes (100 trials per configuration)", "quick": "a smoke test"})
CLAIM3_SEED0 = 9000  # seeds 9000-9099: used by no earlier run (docs/protocol.md, addendum 3)
REGISTERED_ORDER = "holds_first"
SETTING, READING = "seconds-symmetric-speed", "lifetime_rate"


# --------------------------------------------------------------------------- the power calculation
def _resampled(description: dict, n: int, rng: np.random.Generator) -> dict:
    """A copy of a stored C1 or C6 description with every group replaced by n trials drawn
    with replacement from its stored trials (one draw per group, shared by its checkpoints)."""
    doc = json.loads(json.dumps(description))
    args = doc["arguments"]
    if doc["kind"] == "greater_family":  # C1: pairs (label, x, y, paired) of whole groups
        draws: dict[int, np.ndarray] = {}
        for pair in args["pairs"]:
            for side in (1, 2):
                group = pair[0].split(" at ")[0].split(" - ")[side - 1]  # "A - A' at 10e3 s"
                draws.setdefault(group, rng.integers(0, len(pair[side]), n))
                pair[side] = np.asarray(pair[side])[draws[group]].tolist()
        return doc
    if doc["kind"] == "combine":  # C6: C6a (n x 5) and C6b (final values of A and A r_r=0.1)
        c6a, c6b = args["verdicts"]
        a_draw = rng.integers(0, len(c6a["arguments"]["x"]), n)
        x = np.asarray(c6a["arguments"]["x"])
        c6a["arguments"]["x"] = x[a_draw].tolist()
        c6a["arguments"]["y"] = np.asarray(c6a["arguments"]["y"])[
            rng.integers(0, len(c6a["arguments"]["y"]), n)].tolist()
        c6b["arguments"]["y"] = x[a_draw, -1].tolist()  # A's final r_s, the same trials
        c6b["arguments"]["x"] = np.asarray(c6b["arguments"]["x"])[
            rng.integers(0, len(c6b["arguments"]["x"]), n)].tolist()
        return doc
    raise ValueError(f"power: only C1 (greater_family) and C6 (combine) are resampled, got {doc['kind']!r}")


def power(description: dict, n: int, *, simulations: int = 200, n_boot: int = 2000,
          seed: int = 20261223) -> dict:
    """Share of ``simulations`` replications with n trials per group in which the claim
    comes out "holds" under each order of the branches (``verdicts.ORDERS``), and in which
    both branches are met. description: a stored claim description (claims.json) of C1 or C6.
    The bootstrap uses ``n_boot`` resamples (the protocol's 10,000 would only sharpen each
    p-value; the share moves by less than its own simulation error)."""
    rng = np.random.default_rng(seed)
    counts = {order: 0 for order in ORDERS} | {"both_met": 0}
    for i in range(simulations):
        doc = _resampled(description, n, rng)
        verdict = evaluate(doc["kind"], doc["arguments"], TestSpec(n_boot=n_boot, seed=seed + i))
        states = branch_verdicts(doc, verdict.to_dict())
        for order in ORDERS:
            counts[order] += states[order] == "holds"
        counts["both_met"] += states["both_met"]
    return {"n": n, "simulations": simulations, "n_boot": n_boot, "seed": seed,
            **{f"holds_{order}": counts[order] / simulations for order in ORDERS},
            "both_met": counts["both_met"] / simulations}


def power_table(claims_doc: dict, sizes=(30, 80, 100, 120), simulations: int = 300) -> list[dict]:
    """``power`` of C1 and C6 at each n, from protocol 2's stored values in ``claims_doc``
    (the defaults are the calculation docs/protocol.md, addendum 3, reports)."""
    stored = claims_doc["protocol_2"]["claims"]["verdicts"]
    return [{"claim": cid, **power(stored[cid]["description"], n, simulations=simulations)}
            for cid in ("C1", "C6") for n in sizes]


# --------------------------------------------------------------------------- both orders
def verdicts_in_both_orders(claims: dict) -> dict:
    """{claim id: {"holds_first", "fails_first", "both_met"}} for a stored claims stage
    (protocol 1, 2 or 3): each verdict recomputed from its stored parts under each order."""
    return {cid: branch_verdicts(entry["description"], entry["verdict"])
            for cid, entry in claims["verdicts"].items()}


# --------------------------------------------------------------------------- the command
FOLDERS = Destinations("claims", full="medium", out="figures", quick_out="runs/quick-claims",
                       store="runs/fidelity3")


@dataclass(frozen=True)
class Protocol3Plan:
    """A validated ``python -m sandbox claims --protocol 3``."""

    scale: Protocol3Scale
    out: Path  # holds claims.json with protocols 1 and 2; protocol 3 is added to it
    store: Path
    workers: int | None


def maker(scale: Protocol3Scale) -> Producer:
    """The maker MANIFEST records: protocol 1's configuration at the same scale name (protocol
    3 adds to its claims.json), its own command."""
    first = claims_maker(FIDELITY_SCALES[scale.name])
    return Producer.of_scale("claims", f"python -m sandbox claims --protocol 3 --scale {scale.name}",
                             scale.name, first.config)


def plan_protocol3(scale: str, out, store, workers: int | None = None,
                   replace: bool = False) -> Protocol3Plan:
    """Validate; claims.json with protocol 2 must be in ``out`` (both stay on record)."""
    sizes = PROTOCOL3_SCALES.pick(scale)
    check_workers(workers)
    out, store = FOLDERS.resolve(scale, out, store, maker(sizes), replace)
    path = out / "claims.json"
    if not path.exists() or "protocol_2" not in read_json(path):
        raise ValueError(f"--out {str(out)!r} holds no claims.json with protocol 2: protocol 3 "
                         f"replicates it (run `python -m sandbox claims --protocol 2 --scale {scale}` "
                         f"there first)")
    return Protocol3Plan(sizes, out, store, workers)


def run_protocol3(plan: Protocol3Plan, executor: Executor | None = None) -> dict:
    """Run (or resume) protocol 3's trials; claims.json is written again with protocols 1 and
    2 as they were and ``protocol_3`` beside them."""
    if dict(A_READING)["discard"] != READING:
        raise FrozenChoiceError(f"protocol 3 replicates A with {READING!r}, but A's default is "
                                f"{dict(A_READING)['discard']!r}")
    started = time.perf_counter()
    remove_stale_tmp(plan.out)
    path = plan.out / "claims.json"
    store = Store(plan.store / "trials")
    p3 = {"protocol": "docs/protocol.md, addendum 'Protocol 3'", "scale": plan.scale.name,
          "order": REGISTERED_ORDER}
    p3["claims"] = claims_stage(plan.scale, store, SETTING, READING, workers=plan.workers,
                                executor=executor, seed0=CLAIM3_SEED0)
    doc = read_json(path)  # read after the trials: protocols 1 and 2 stay exactly as stored
    p3["orders"] = {"protocol_1": verdicts_in_both_orders(doc["claims"]),
                    "protocol_2": verdicts_in_both_orders(doc["protocol_2"]["claims"]),
                    "protocol_3": verdicts_in_both_orders(p3["claims"])}
    p3.update(provenance(started))
    doc["protocol_3"] = p3
    written = [atomic_write_text(path, json.dumps(doc, indent=1, allow_nan=False))]
    manifest_record(plan.out, maker(plan.scale), written + draw_claims_figures(plan.out, doc))
    print(f"protocol 3: written to {path}", file=sys.stderr, flush=True)
    return doc


if __name__ == "__main__":  # the power calculation of docs/protocol.md, addendum 3
    stored = read_json(Path(__file__).resolve().parent.parent / "figures" / "claims.json")
    for row in power_table(stored):
        print(json.dumps(row))
