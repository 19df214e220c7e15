"""Protocol 2 of the transfer study (docs/transfer.md, "Protocol 2"; issue 29).

The replicated unit is the source seed. Per source seed s: A and A' trials at the paper's
size, three sets (A and A' by one rule, random f_rnd matched to A's fragment lengths), three
box tasks from starts that vary (``varied``), tabular SMDP Q-learning, learning seeds paired
across sets. The primary endpoint is one number per source seed and set: the mean AUC over
the box tasks (each task's AUC the mean over the learning seeds).

``Protocol2``        sizes, seeds, starts, the test (registered values: ``PROTOCOL2``).
``sets_for``         the three sets of one source seed (the fair rule).
``learning_jobs``    every learning run of the given source seeds.
``pooled_values``    {set: (n_sources,) pooled endpoint} from stored runs.
``decide``           the two comparisons, Holm over 2, through ``voice.say_transfer2``.
``run2`` / ``status2`` / ``plan2``  the command ``python -m sandbox transfer --protocol 2``.
"""

from __future__ import annotations

import json
import time
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...files import atomic_write_text, remove_stale_tmp
from ...limits import check_workers
from ...manifest import COMMITTED, REPOSITORY, STORE, may_write, resolved
from ...store import Store
from ...verdicts import TestSpec, greater_family
from ..actions import FragmentSet
from .learner import BudgetParams, TransferRun
from .outputs2 import OUTPUTS2, producer2, write_outputs2
from .records import LEARNING_RUNS, LearnJob
from .sets import K, f_rnd_set, kept_set, source_jobs
from .tasks import BOX_TASKS, TransferTask
from .varied import START_TAG, StartDistribution, VariedPoseTask, start_streams, varied_run

__all__ = ["sd_upper", "registered_size", "MIN_SOURCES", "Protocol2", "PROTOCOL2", "SMOKE2", "SETS2",
           "sets_for", "VariedJob", "learning_jobs", "compute2", "pooled_values", "decide", "plan2",
           "run2", "status2", "Plan2"]

SETS2 = ("A (most played)", "A' (most played)", "random f_rnd (A's lengths)")
COMPARISONS = (("A − random f_rnd", 0, 2), ("A − A′", 0, 1))  # (label, x set, y set)


@dataclass(frozen=True)
class Protocol2:
    """Protocol 2's fixed numbers. pilot_seeds / source_seeds: disjoint source seeds (A and A'
    trials of source_resets x source_steps each); learning_seeds: per set and task; tasks: the
    box tasks of the endpoint; pilot_learning_seeds: the pilot's (fewer: its sd of a source seed's
    value is then an upper bound for the study's); budget: training physics time and evaluation points; n_eval:
    fixed evaluation starts per point; starts: the start distribution; spec: the bootstrap
    (alpha one-sided, Holm over the two comparisons); margin: equivalence margin (AUC) or None."""

    name: str
    pilot_seeds: tuple[int, ...]
    source_seeds: tuple[int, ...]
    source_resets: int = 200
    source_steps: int = 50_000
    learning_seeds: tuple[int, ...] = (0, 1)
    pilot_learning_seeds: tuple[int, ...] = (0,)
    tasks: tuple[TransferTask, ...] = BOX_TASKS[:3]
    budget: BudgetParams = BudgetParams(eval_every_s=1_800.0)
    n_eval: int = 8
    starts: StartDistribution = field(default_factory=StartDistribution)
    spec: TestSpec = TestSpec(alpha=0.025)
    margin: float | None = None

    def __post_init__(self):
        if set(self.pilot_seeds) & set(self.source_seeds):
            raise ValueError("pilot_seeds and source_seeds must be disjoint")


# The registered protocol (docs/transfer.md, "Protocol 2"): pilot 7100-7109 (of which 6 ran),
# study 7200-7239 (N = 40: study2.registered_size of the pilot).
PROTOCOL2 = Protocol2("registered", tuple(range(7100, 7110)), tuple(range(7200, 7240)))
SMOKE2 = Protocol2("smoke", (2,), (15,), 4, 10_000, learning_seeds=(0, 1), pilot_learning_seeds=(0,),
                   tasks=BOX_TASKS[:1], budget=BudgetParams(budget_s=120.0, eval_every_s=60.0), n_eval=2,
                   spec=TestSpec(alpha=0.025, n_boot=1000))


def sets_for(a_summary, aprime_summary, source: int, k: int = K) -> dict[str, FragmentSet | None]:
    """The three sets of one source seed. A and A': the k most played fragments of the final
    U_I (ties: more credit v_i, then lower id; ``transfer.sets.kept_set``), the same rule for both.
    Random: one f_rnd fragment (eq 14) per member of A's set, of that member's length, from
    ``default_rng([29, 4, source])`` (A's set empty: k lengths uniform in [10, 50] from it).
    None: that trial kept no fragment (its values count as 0)."""
    a = kept_set(a_summary, k, SETS2[0]) if a_summary.fragments else None
    ap = kept_set(aprime_summary, k, SETS2[1]) if aprime_summary.fragments else None
    rng = np.random.default_rng([START_TAG, 4, int(source)])
    lengths = [len(f) for f in a.fragments] if a is not None else \
        [int(rng.integers(10, 51)) for _ in range(k)]
    return {SETS2[0]: a, SETS2[1]: ap, SETS2[2]: f_rnd_set(lengths, rng, name=SETS2[2])}


@dataclass(frozen=True)
class VariedJob(LearnJob):
    """A LearnJob of protocol 2: its identity adds the start distribution, the evaluation
    starts and the reset (so its key never meets a first-study run's)."""

    starts: StartDistribution = field(default_factory=StartDistribution)
    n_eval: int = 8

    def identity(self) -> dict:
        return {**super().identity(), "protocol": 2, "starts": self.starts.to_dict(),
                "n_eval": int(self.n_eval), "reset": "World.reset_in_place"}


def learning_jobs(p: Protocol2, sets: dict, learning_seeds) -> list[VariedJob]:
    """sets: {(set name, source): FragmentSet or None}; source by source (a seed's runs finish
    together, so an interrupted study has whole source seeds), then task, set, learning seed."""
    sources = sorted({s for _, s in sets})
    return [VariedJob("tabular", task, sets[(name, s)], seed, s, p.budget, starts=p.starts, n_eval=p.n_eval)
            for s in sources for task in p.tasks for name in SETS2 if sets[(name, s)] is not None
            for seed in learning_seeds]


def compute2(job: VariedJob) -> TransferRun:
    """One learning run (worker side): the learner's rng default_rng(seed); the training and
    evaluation starts from ``varied.start_streams(seed)`` (the same for every set)."""
    started = time.perf_counter()
    train, evaluation = start_streams(job.seed)
    env = VariedPoseTask(job.task, job.fragment_set, job.starts, train, [], job.grid)
    env.eval_starts = tuple(job.starts.draw(evaluation, env.params) for _ in range(job.n_eval))
    run = varied_run(env, job.budget, np.random.default_rng(job.seed))
    run.wall_s = time.perf_counter() - started
    return run


def _source_sets(p: Protocol2, trials: Store, seeds, read_only: bool = False) -> dict:
    jobs = source_jobs(seeds, p.source_resets, p.source_steps)
    sets = {}
    for ja, jap in zip(jobs["A"], jobs["A'"]):
        a, ap = trials.load(ja, read_only=read_only), trials.load(jap, read_only=read_only)
        if a is None or ap is None:
            continue
        for name, fs in sets_for(a, ap, ja.seed).items():
            sets[(name, ja.seed)] = fs
    return sets


def pooled_values(p: Protocol2, sets: dict, runs: Store, learning_seeds) -> dict:
    """{"sources": [...], set name: [pooled endpoint per source], "secondary": {...}} over the
    source seeds whose every run is stored: per task the mean AUC over the learning seeds, then
    the mean over the tasks. A set that is None (nothing kept) counts 0. "secondary" holds, per
    set, each task's AUC ("auc <task>") and the pooled final greedy score ("final"), per source."""
    out = {"sources": []} | {name: [] for name in SETS2}
    keys = [f"auc {t.name}" for t in p.tasks] + ["final"]
    secondary = {name: {k: [] for k in keys} for name in SETS2}
    for s in sorted({s for _, s in sets}):
        row, extra = {}, {}
        for name in SETS2:
            fs = sets[(name, s)]
            if fs is None:
                row[name], extra[name] = 0.0, {k: 0.0 for k in keys}
                continue
            per_task, finals = [], []
            for task in p.tasks:
                loaded = [runs.load(VariedJob("tabular", task, fs, seed, s, p.budget, starts=p.starts,
                                              n_eval=p.n_eval), read_only=True) for seed in learning_seeds]
                if any(r is None for r in loaded):
                    break
                per_task.append(float(np.mean([r.auc for r in loaded])))
                finals.append(float(np.mean([r.final for r in loaded])))
            if len(per_task) < len(p.tasks):
                break
            row[name] = float(np.mean(per_task))
            extra[name] = dict(zip(keys, per_task + [float(np.mean(finals))]))
        if len(row) == len(SETS2):
            out["sources"].append(s)
            for name in SETS2:
                out[name].append(row[name])
                for k in keys:
                    secondary[name][k].append(extra[name][k])
    out["secondary"] = secondary
    return out


def secondary_sentences(values: dict) -> list[str]:
    """P2.7's secondary analyses in the one voice (``voice.say``, paired description, 95 %
    percentile bootstrap): per task and for the pooled final score, A − random f_rnd and A − A′,
    each sentence led by what it compares ("auc box1-north: A − A′ — ...")."""
    from ...voice import say
    out = []
    sec = values["secondary"]
    for key in sec[SETS2[0]]:
        for label, i, j in COMPARISONS:
            x, y = sec[SETS2[i]][key], sec[SETS2[j]][key]
            if len(x) >= 2:
                st = say(x=x, y=y, paired=True, names=tuple(s.strip() for s in label.split("−")), what=key)
                # the unit here is the source seed, not a trial
                out.append(f"{st.subject} — {st.text}".replace(" paired trials)", " source seeds, paired)"))
    return out


def decide(values: dict, spec: TestSpec = TestSpec(alpha=0.025), margin: float | None = None) -> dict:
    """The registered decision: A − random f_rnd and A − A′ on the pooled endpoint, paired over
    source seeds, one-sided centred bootstrap (``verdicts.greater_family``), Holm over 2. Each
    comparison: holds if its Holm-adjusted p_greater <= alpha; fails if its Holm-adjusted
    p_less <= alpha (or, with a margin, its (1 - alpha) interval lies inside ±margin: two
    one-sided tests at alpha / 2 each, Bonferroni over the 2 comparisons);
    else undecided. Words from ``voice.say_transfer2``."""
    from ...voice import say_transfer2
    pairs = [(label, np.asarray(values[SETS2[i]]), np.asarray(values[SETS2[j]]), True)
             for label, i, j in COMPARISONS]
    family = greater_family("protocol 2: A's set ahead", pairs, margin=None,
                            statistic="mean AUC over the box tasks", spec=spec)
    parts = []
    for part in family.parts:
        # equivalence: the (1 - alpha) = 97.5 % interval, i.e. two one-sided tests at alpha / 2 (Bonferroni over 2)
        inside = margin is not None and -margin < part["ci_low"] and part["ci_high"] < margin
        verdict = ("holds" if part["p_greater_holm"] <= spec.alpha else
                   "fails" if part["p_less_holm"] <= spec.alpha or inside else "undecided")
        parts.append({**part, "level": 1 - spec.alpha, "verdict": verdict})
    doc = {"format": "sandbox.transfer.protocol2/1", "n_sources": len(values["sources"]),
           "sources": list(values["sources"]), "values": {k: list(values[k]) for k in SETS2},
           "spec": {"alpha": spec.alpha, "n_boot": spec.n_boot, "seed": spec.seed}, "margin": margin,
           "test": family.test, "comparisons": parts}
    doc["sentences"] = [say_transfer2(part, doc["n_sources"]).text for part in parts]
    if "secondary" in values:
        doc["secondary"] = values["secondary"]
        doc["secondary_sentences"] = secondary_sentences(values)
    return doc


def sources_needed(sd: float, delta: float = 0.1, alpha: float = 0.025, k: int = 2,
                   power: float = 0.8) -> int:
    """Source seeds for ``power`` to find a paired mean difference ``delta`` (AUC) of per-seed
    sd ``sd`` one-sided at alpha / k (Holm's first step, i.e. Bonferroni: conservative): the
    normal size ((z_(1 - alpha/k) + z_power) sd / delta)^2 plus Guenther's t correction
    z_(1 - alpha/k)^2 / 2, rounded up."""
    from ...intervals import normal_quantile
    za, zb = normal_quantile(1 - alpha / k), normal_quantile(power)
    return int(np.ceil(((za + zb) * sd / delta) ** 2 + za ** 2 / 2))


def equivalence_sources(sd: float, margin: float = 0.1, alpha: float = 0.025, k: int = 2,
                        power: float = 0.8) -> int:
    """Source seeds for ``power`` to show |difference| < margin by two one-sided tests at
    alpha / k when the true difference is 0: ((z_(1 - alpha/k) + z_(1 - (1 - power)/2)) sd /
    margin)^2 + the same t correction."""
    from ...intervals import normal_quantile
    za, zb = normal_quantile(1 - alpha / k), normal_quantile(1 - (1 - power) / 2)
    return int(np.ceil(((za + zb) * sd / margin) ** 2 + za ** 2 / 2))


# chi-square 20 % quantiles, df 1..9 (standard tables): the pilot sd's 80 % upper bound
_CHI2_20 = (0.0642, 0.446, 1.005, 1.649, 2.343, 3.070, 3.822, 4.594, 5.380)
MIN_SOURCES = 40  # the study's minimum, whatever the pilot says


def sd_upper(sd: float, n: int) -> float:
    """The one-sided 80 % upper confidence bound of an sd estimated from n values (Browne
    1995's rule for sizing from a small pilot): sd sqrt((n - 1) / chi2_0.20(n - 1))."""
    if not 2 <= n <= len(_CHI2_20) + 1:
        raise ValueError(f"n must be in 2..{len(_CHI2_20) + 1} pilot values, got {n!r}")
    return float(sd * np.sqrt((n - 1) / _CHI2_20[n - 2]))


def registered_size(sds, n: int) -> int:
    """N: the largest ``sources_needed`` over the comparisons' pilot sds taken at their 80 %
    upper bound (``sd_upper``), and at least MIN_SOURCES."""
    return max([MIN_SOURCES] + [sources_needed(sd_upper(sd, n)) for sd in sds])


def pilot_summary(values: dict) -> dict:
    """The pilot's sd (ddof 1) of each comparison's per-source-seed difference, and the sizes."""
    out = {"n_sources": len(values["sources"]), "sources": list(values["sources"]), "comparisons": []}
    for label, i, j in COMPARISONS:
        d = np.asarray(values[SETS2[i]]) - np.asarray(values[SETS2[j]])
        sd = float(d.std(ddof=1)) if len(d) > 1 else None  # None: JSON has no nan
        upper = sd_upper(sd, len(d)) if sd is not None else None
        out["comparisons"].append({"label": label, "mean": float(d.mean()) if len(d) else None,
                                   "sd": sd, "sd_upper80": upper,
                                   "n_for_power": sources_needed(upper) if upper is not None else None,
                                   "n_for_equivalence": equivalence_sources(upper) if upper is not None else None})
    if all(c["sd"] is not None for c in out["comparisons"]):
        out["registered_size"] = registered_size([c["sd"] for c in out["comparisons"]], len(values["sources"]))
    return out


# --------------------------------------------------------------------------- the command

@dataclass(frozen=True)
class Plan2:
    """out: where the verdict's files go once every source seed is done (``outputs2``; None:
    nowhere, the pilot's case)."""

    protocol: Protocol2
    store: Path
    workers: int | None
    pilot: bool
    out: Path | None = None

    @property
    def seeds(self) -> tuple[int, ...]:
        return self.protocol.pilot_seeds if self.pilot else self.protocol.source_seeds

    @property
    def learning_seeds(self) -> tuple[int, ...]:
        return self.protocol.pilot_learning_seeds if self.pilot else self.protocol.learning_seeds

    @property
    def folder(self) -> Path:
        return self.store / ("pilot" if self.pilot else "study")


def plan2(store=None, out=None, *, workers: int | None = None, pilot: bool = False,
          smoke: bool = False, status: bool = False) -> Plan2:
    """Validate before anything runs (ValueError naming the option). The study's files
    (``outputs2.OUTPUTS2``) go into ``out``, by default the committed figures/, which takes
    them only from the registered study with its default store; the pilot writes none."""
    check_workers(workers, "--workers")
    default_store = REPOSITORY / "runs" / "transfer2"
    store = Path(store) if store is not None else default_store
    if pilot and out is not None:
        raise ValueError("--out would do nothing with --pilot (the pilot decides nothing and writes "
                         "no verdict files): leave it out")
    if not status:
        for part in ("trials", "runs"):
            may_write(store / ("pilot" if pilot else "study") / part, option="--store", producer=STORE)
    target = None
    if not pilot and not status:
        target = Path(out) if out is not None else COMMITTED
        documented = (not smoke and resolved(target) == resolved(COMMITTED)
                      and resolved(store, "--store") == resolved(default_store))
        may_write(target, producer=producer2(len(PROTOCOL2.source_seeds)), names=OUTPUTS2,
                  documented=documented, replace=True,
                  hint="`python -m sandbox transfer --protocol 2`, with its default --store")
    return Plan2(SMOKE2 if smoke else PROTOCOL2, store, workers, bool(pilot), target)


def run2(plan: Plan2, executor: Executor | None = None, log=print) -> dict:
    """Source seed by source seed: its A and A' trials, then its learning runs (on ``executor``,
    e.g. a Dask cluster's, else ``plan.workers`` local processes); after each seed the verdict
    file ``<store>/<pilot|study>/verdict.json`` is rewritten from every finished seed. Stop it
    at any time: the same command resumes."""
    p, folder = plan.protocol, plan.folder
    trials, runs = Store(folder / "trials"), Store(folder / "runs", LEARNING_RUNS)
    for part in (folder / "trials", folder / "runs"):
        remove_stale_tmp(part)
    doc = {}
    for s in plan.seeds:
        started = time.perf_counter()
        jobs = source_jobs([s], p.source_resets, p.source_steps)
        trials.run_missing(jobs["A"] + jobs["A'"], workers=plan.workers, executor=executor)
        sets = _source_sets(p, trials, [s])
        runs.run_missing(learning_jobs(p, sets, plan.learning_seeds), compute2, workers=plan.workers,
                         executor=executor, label=f"source {s}")
        doc = write_verdict(plan)
        log(f"source seed {s}: {time.perf_counter() - started:,.0f} s; {doc['n_sources']} of "
            f"{len(plan.seeds)} source seeds done")
    if not plan.seeds:
        doc = write_verdict(plan)
    if plan.out is not None and "comparisons" in doc:
        for path in write_outputs2(plan.out, doc, [(i, j) for _, i, j in COMPARISONS], log):
            log(f"wrote {path}")
    return doc


def write_verdict(plan: Plan2) -> dict:
    p, folder = plan.protocol, plan.folder
    sets = _source_sets(p, Store(folder / "trials"), plan.seeds, read_only=True)
    values = pooled_values(p, sets, Store(folder / "runs", LEARNING_RUNS), plan.learning_seeds)
    doc = status_doc(plan, values)
    if plan.pilot:
        doc["pilot"] = pilot_summary(values)
    atomic_write_text(folder / "verdict.json", json.dumps(doc, indent=1))
    return doc


def status_doc(plan: Plan2, values: dict) -> dict:
    """The verdict once every registered source seed is done; before that the interim numbers
    are kept out of the verdict ("running: n of N source seeds")."""
    n, total = len(values["sources"]), len(plan.seeds)
    doc = {"format": "sandbox.transfer.protocol2/1", "state": "done" if n == total else "running",
           "n_sources": n, "of": total, "sources": list(values["sources"]),
           "values": {k: list(values[k]) for k in SETS2}}
    if n == total and n >= 2 and not plan.pilot:
        doc = {**decide(values, plan.protocol.spec, plan.protocol.margin), "state": "done", "of": total}
    return doc


def status2(plan: Plan2) -> list[str]:
    p, folder = plan.protocol, plan.folder
    trials = Store(folder / "trials")
    jobs = source_jobs(plan.seeds, p.source_resets, p.source_steps)
    stored = sum(trials.load(j, read_only=True) is not None for js in jobs.values() for j in js)
    sets = _source_sets(p, trials, plan.seeds, read_only=True)
    values = pooled_values(p, sets, Store(folder / "runs", LEARNING_RUNS), plan.learning_seeds)
    from ...voice import say_transfer2_status
    return [f"source trials: {stored} of {2 * len(plan.seeds)} stored in {folder / 'trials'}",
            say_transfer2_status(len(values["sources"]), len(plan.seeds))]
