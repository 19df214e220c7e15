"""Protocols: which trials to run, where to store them, what to print and draw.

``demo()`` is the one-minute first look of the README; ``plan_run`` / ``execute_run`` back
``python -m sandbox run``; ``reproduce()`` is section 3's protocol behind
``python -m sandbox reproduce``: every figure and table of the paper, resumable.
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from . import plots
from .params import A_READING, preset
from .analysis import TrialSummary, cover_rate_band, group
from .claims import claim_descriptions, evaluate_claims
from .experiment import (DEFAULT_SETTING, PRESET_LABELS, Config, TrialResult, record_episode,
                         run_trials, setting, validate_run_size)
from .files import (atomic_write_text, provenance,
                    read_json_or_aside, remove_stale_tmp, save_png)
from .limits import MAX_TRIALS, check_int, check_seed, check_workers
from .manifest import Destinations, Producer, configuration, may_write
from .manifest import read as manifest_read
from .manifest import record as manifest_record
from .motion import peak_mass
from .records import RUN_TRIALS, Job, Reader
from .scales import ScaleTable
from .world import WorldParams

if TYPE_CHECKING:
    from .store import Store

__all__ = ["RunPlan", "plan_run", "execute_run", "demo", "format_summary", "REPRODUCE_SCALES",
           "ReproduceScale", "paper_configs", "study_configs", "check_reproduce", "reproduce", "Reproduction",
           "StoredResults", "load_results"]


@dataclass(frozen=True)
class RunPlan:
    """A validated ``python -m sandbox run``: nothing is computed before it exists."""

    config: Config
    seeds: tuple[int, ...]
    resets: int
    steps_per_reset: int
    workers: int | None
    out: Path

    @property
    def folder(self) -> "Store":
        from .store import Store  # the writer only when a run writes: a panel reads this module
        return Store(self.out, RUN_TRIALS, option="--out")

    def job(self, seed: int) -> Job:
        return Job(self.config, seed, self.resets, self.steps_per_reset)

    def jobs(self) -> list[Job]:
        return [self.job(seed) for seed in self.seeds]


def _label(algorithm: str, overrides: dict) -> str:
    base = PRESET_LABELS[algorithm]
    extra = " ".join(f"{k}={v}" for k, v in sorted(overrides.items()))
    return f"{base} {extra}".strip()


def plan_run(algorithm: str, overrides: dict, *, resets: int, steps_per_reset: int, trials: int,
             seed: int, workers: int | None, out: Path,
             setting_name: str = DEFAULT_SETTING) -> RunPlan:
    """Validate everything; raise ValueError naming the parameter and its range."""
    chosen = setting(setting_name)
    params = preset(algorithm, **overrides)
    validate_run_size(resets, steps_per_reset)
    check_int("trials", trials, 1, MAX_TRIALS)
    check_seed(seed, trials)
    check_workers(workers)
    may_write(out)  # writable, and no MANIFEST folder: run records nothing there
    world = chosen.world()
    plan = RunPlan(Config(chosen.explorer(params, world), world, _label(algorithm, overrides)),
                   tuple(range(seed, seed + trials)), resets, steps_per_reset, workers, Path(out))
    plan.folder.check_one_run(plan.jobs())
    return plan


class _Progress:
    """Prints trials done, steps/s and time left to stderr as trials finish."""

    def __init__(self, total_trials: int, steps_per_trial: int):
        self.total, self.steps, self.done = total_trials, steps_per_trial, 0
        self.started = time.perf_counter()

    def __call__(self, result: TrialResult) -> None:
        self.done += 1
        elapsed = time.perf_counter() - self.started
        rate = self.done * self.steps / elapsed
        left = (self.total - self.done) * self.steps / rate
        print(f"  trials {self.done}/{self.total}  {rate:,.0f} steps/s  {left:.0f} s left",
              file=sys.stderr, flush=True)


def execute_run(plan: RunPlan, executor: Executor | None = None) -> list[TrialResult]:
    """Run the plan's trials not yet in ``plan.out``; store each the moment it finishes; print
    the summary of all of them. ``FolderBusy`` if another run is writing into ``plan.out``.

    ``executor`` (e.g. ``sandbox.sweep.connect(address)`` for a Dask cluster) wins over
    ``plan.workers``."""
    folder = plan.folder
    with folder.hold():
        folder.check_one_run(plan.jobs())  # again: another run may have written since the plan
        remove_stale_tmp(plan.out)  # left by a run killed mid-write
        stored = {j.seed: r for j in plan.jobs() if (r := folder.load(j)) is not None}
        missing = [s for s in plan.seeds if s not in stored]
        if stored:
            print(f"  {len(stored)} of {len(plan.seeds)} trials already in {plan.out}/, "
                  f"{len(missing)} to run", file=sys.stderr, flush=True)
        progress = _Progress(len(missing), plan.resets * plan.steps_per_reset)

        def store(result: TrialResult) -> None:
            folder.save(plan.job(result.seed), result)
            stored[result.seed] = result
            progress(result)

        if missing:
            run_trials([plan.config], missing, resets=plan.resets, steps_per_reset=plan.steps_per_reset,
                       workers=plan.workers, executor=executor, on_result=store)
    results = [stored[s] for s in plan.seeds]
    print(format_summary(results))
    print(f"results written to {plan.out}/")
    return results


def format_summary(results: list[TrialResult]) -> str:
    """Final cover rate per trial and mean +- std per config; the world figures for Random."""
    lines = []
    by_name: dict[str, list[TrialResult]] = {}
    for r in results:
        by_name.setdefault(r.config.name, []).append(r)
    for name, trials in by_name.items():
        rates = np.array([r.final_cover_rate for r in trials])
        hours = trials[0].total_steps * trials[0].dt
        lines.append(f"{name}: final cover rate after {hours:,.0f} s "
                     f"(eq 20, {trials[0].n_bins} bins), per trial: "
                     + ", ".join(f"{x:.4f}" for x in rates))
        lines.append(f"  mean {rates.mean():.4f} +- {rates.std(ddof=1) if len(rates) > 1 else 0.0:.4f} "
                     f"(std over {len(rates)} trials), n(U_I) at the end: "
                     + ", ".join(str(len(r.fragments)) for r in trials))
        if not trials[0].config.explorer.extract:
            w = [r.world_summary() for r in trials]
            mean = {k: np.mean([x[k] for x in w]) for k in w[0]}
            lines.append(
                f"  world (Random only): box travel {mean['box_travel_m_per_episode']:.2f} m per box "
                f"per episode; {100 * mean['share_episodes_any_box_near_wall']:.0f}% of episodes bring a box "
                f"within 1 m of a wall ({100 * mean['share_boxes_near_wall']:.0f}% of boxes); "
                f"{mean['discoveries_per_episode']:.2f} discoveries per episode; robot path "
                f"{mean['robot_path_m_per_episode']:.0f} m per episode")
    return "\n".join(lines)


def demo(workers: int | None = None) -> list[TrialResult]:
    """About a minute on two cores: Random, A and A', 3 seeds x 30 episodes of 1000 s each."""
    seeds, resets, steps = range(3), 30, 50_000
    print(f"Demo: Random, A and A', {len(seeds)} trials each of {resets} episodes x "
          f"{steps * WorldParams.dt:.0f} s (the paper: 10 trials of 200 episodes).", flush=True)
    s = setting(DEFAULT_SETTING)
    configs = [s.config("random"), s.config("A"), s.config("A'")]
    progress = _Progress(len(configs) * len(seeds), resets * steps)
    results = run_trials(configs, seeds, resets=resets, steps_per_reset=steps,
                         workers=workers, on_result=progress)
    print(format_summary(results))
    print("Next: README.md (what each number means, the choices behind them), "
          "`python -m sandbox run --help`, `python -m sandbox bench`.")
    return results


# ----------------------------------------------------------------------------------------
# The paper's protocol (section 3): python -m sandbox reproduce --scale {paper,quick}

@dataclass(frozen=True)
class ReproduceScale:
    """How big a reproduction is. ``paper`` is section 3's protocol."""

    name: str
    trials: int  # seeds per configuration (paper: 10)
    resets: int  # episodes per trial (paper: 200)
    steps_per_reset: int  # steps of 0.02 s per episode (paper: 50,000 = 1000 s)
    study_trials: int  # the discard-reading study (not in the paper): trials ...
    study_resets: int  # ... and episodes of steps_per_reset steps
    record_steps: int = 1500  # the recorded episode behind Figs 2 and 5 (30 s)
    record_learned: int = 10  # episodes of learning before that recording


REPRODUCE_SCALES = ScaleTable({
    "paper": ReproduceScale("paper", trials=10, resets=200, steps_per_reset=50_000, study_trials=10,
                            study_resets=20),
    "quick": ReproduceScale("quick", trials=3, resets=4, steps_per_reset=5_000, study_trials=2,
                            study_resets=2, record_steps=1000, record_learned=2),
}, about={"paper": "section 3's protocol (about 28 min on 2 cores)", "quick": "the same, small"})
# the trials live in OUT/data/trials
FOLDERS = Destinations("reproduce", full="paper", out="figures", quick_out="runs/quick-figures")
RANDOM_RATES = (0.1, 0.3, 0.5, 0.7)  # Fig 11-12; Random stands for r_r = 1.0


@dataclass(frozen=True)
class Choices:
    """The setting (world + eq 14) and A's discard reading a reproduction runs on."""

    setting: str = DEFAULT_SETTING
    a_reading: tuple = tuple(sorted(A_READING.items()))  # (field, value) pairs, e.g. discard

    @classmethod
    def from_summary(cls, summary: dict) -> "Choices":
        """What a summary.json was made with (before these were recorded: the first world)."""
        return cls(summary.get("setting", "original"),
                   tuple(sorted(summary.get("a_reading", {"discard": "after_plays"}).items())))


def paper_configs(choices: Choices = Choices()) -> list[Config]:
    """Fig 7-13: A, A' and Random (Table 1), and A with r_r = 0.1, 0.5, 0.7."""
    s, a = setting(choices.setting), dict(choices.a_reading)
    configs = [s.config("A", **a), s.config("A'"), s.config("random")]  # named by PRESET_LABELS
    configs += [s.config("A", name=f"A r_r={r}", r_r=r, **a) for r in RANDOM_RATES if r != 0.3]
    return configs


def study_configs(choices: Choices = Choices()) -> list[Config]:
    """Every reading of the discard rule (eq 18 with w = 0), plus Random for scale."""
    s = setting(choices.setting)
    configs = [s.config("A", name=f"discard={d}", discard=d)
               for d in ("never", "literal", "after_window", "after_plays")]
    configs.append(s.config("A", name="discard=birth_credit w=0.1", discard="birth_credit", w=0.1))
    configs.append(s.config("random"))
    return configs


# protocol 1's reading of A (docs/protocol.md): the life of U_I is drawn under it too
PROTOCOL1_READING = (("base_rate_k", 3.0), ("discard", "base_rate"))


def earlier_a_config(choices: Choices = Choices()) -> Config | None:
    """A at the paper's parameters under protocol 1's reading, if that is not A's reading now
    (named "A", as the trials made when it was: they are reused)."""
    if choices.a_reading == PROTOCOL1_READING:
        return None
    return setting(choices.setting).config("A", name="A", **dict(PROTOCOL1_READING))


def _jobs(scale: ReproduceScale, choices: Choices) -> tuple[list[Job], list[Job], list[Job]]:
    """(the paper's configurations, the discard study, A under protocol 1's reading)."""
    main = [Job(c, seed, scale.resets, scale.steps_per_reset)
            for c in paper_configs(choices) for seed in range(scale.trials)]
    study = [Job(c, seed, scale.study_resets, scale.steps_per_reset)
             for c in study_configs(choices) for seed in range(scale.study_trials)]
    earlier = earlier_a_config(choices)
    before = [] if earlier is None else [Job(earlier, seed, scale.resets, scale.steps_per_reset)
                                         for seed in range(scale.trials)]
    return main, study, before


@dataclass
class Reproduction:
    """What ``reproduce`` did: the summary.json content and which trials it computed."""

    summary: dict
    computed: list[str]  # keys of the trials computed by this call (the rest came from the store)
    out: Path


def producer(scale: str, setting_name: str = DEFAULT_SETTING) -> Producer:
    """The maker of a reproduction: its scale, and its setting when it is not the frozen one."""
    base = FOLDERS.producer(scale, configuration(setting_name, scale, REPRODUCE_SCALES[scale]))
    if setting_name == DEFAULT_SETTING:
        return base
    return replace(base, command=f"{base.command} --setting {setting_name}")


def check_reproduce(scale: str, out: "str | Path | None", workers: int | None,
                    setting_name: str = DEFAULT_SETTING, replace: bool = False) -> Path:
    """Validate the arguments of ``reproduce``; return the output folder (ValueError if bad).

    A setting other than the frozen one writes, by default, to a folder of its own
    (runs/figures-<setting>, runs/quick-figures-<setting>), and never over files that a
    reproduction of another setting made (MANIFEST.json)."""
    REPRODUCE_SCALES.pick(scale)
    check_workers(workers)
    setting(setting_name)  # ValueError naming the settings
    maker = producer(scale, setting_name)
    if out is None and setting_name != DEFAULT_SETTING:
        out = Path(f"{FOLDERS.quick_out if scale != FOLDERS.full else 'runs/figures'}-{setting_name}")
    out = FOLDERS.out_for(scale, out)
    if out.is_dir():  # another setting's reproduction: never replaced, not even with --replace
        for name, made in sorted(manifest_read(out).items()):
            if made.kind == maker.kind and _setting_of(made.command) != setting_name and (out / name).exists():
                raise ValueError(f"--out {str(out)!r} holds {name}, made by `{made.command}` (setting "
                                 f"{_setting_of(made.command)}); this run (setting {setting_name}) would "
                                 f"replace it: choose another --out")
    return FOLDERS.resolve(scale, out, producer=maker, replace=replace)[0]


def _setting_of(command: str) -> str:
    """The setting a recorded reproduce command ran on (the frozen one unless it names another)."""
    words = command.split()
    return words[words.index("--setting") + 1] if "--setting" in words[:-1] else DEFAULT_SETTING


def reproduce(scale: str = "quick", out: "str | Path | None" = None, *, workers: int | None = None,
              executor: Executor | None = None,
              on_trial: Callable[[Job, TrialSummary], None] | None = None,
              setting_name: str = DEFAULT_SETTING, replace: bool = False) -> Reproduction:
    """Run (or resume) the paper's protocol and write every figure, Table 2 and summary.json.

    Trials already in ``out/data/trials`` for exactly the same job are reused; every new
    trial is stored the moment it finishes. ``on_trial`` is called after each store.
    ``replace``: write over files of ``out`` that another configuration made (MANIFEST.json).
    """
    out = check_reproduce(scale, out, workers, setting_name, replace)
    choices = Choices(setting_name)
    sc = REPRODUCE_SCALES[scale]
    started = time.perf_counter()
    from .store import Store  # the writer only when a run writes: a panel reads this module
    store = Store(out / "data" / "trials", documented=FOLDERS.documented(scale, out, None))
    main_jobs, study_jobs, earlier_jobs = _jobs(sc, choices)
    jobs = list({j.key: j for j in main_jobs + study_jobs + earlier_jobs}.values())
    print(f"reproduce --scale {scale}: {len(jobs)} trials", file=sys.stderr, flush=True)
    computed = store.run_missing(jobs, workers=workers, executor=executor, on_trial=on_trial)
    results = _stored(sc, store, choices)
    record = record_episode(main_jobs[0].config, seed=0, steps=sc.record_steps, learned_resets=sc.record_learned,
                            steps_per_reset=sc.steps_per_reset)
    written = _write_figures(out, results, record)
    summary = _summary(results)
    summary.update({"setting": choices.setting, "a_reading": dict(choices.a_reading)})
    summary.update(_world_calibration(out / "claims.json"))
    summary.update(provenance(started))
    _keep_compute_time(summary, out / "summary.json", computed)
    written.append(atomic_write_text(out / "summary.json", json.dumps(summary, indent=1)))
    manifest_record(out, producer(scale, setting_name), written)
    print(f"figures, Table 2 and summary.json written to {out}/")
    return Reproduction(summary, computed, out)


@dataclass
class StoredResults:
    """The stored summaries of a reproduction, grouped as the figures use them."""

    scale: ReproduceScale
    choices: Choices
    main: dict[str, list[TrialSummary]]  # "A", "A'", "Random", "A r_r=0.1", ...
    study: dict[str, list[TrialSummary]]  # "discard=never", ..., "Random"
    earlier_a: list[TrialSummary]  # A under protocol 1's reading (empty if it is A's reading)

    def by_rr(self) -> dict[float, list[TrialSummary]]:
        """Figs 11-12: A for each r_r, Random standing for r_r = 1.0."""
        return _by_rr(self.main)


def load_results(out: "str | Path" = "figures", scale: str | None = None) -> StoredResults:
    """Read back what ``reproduce`` stored in ``out/data`` (in seconds, nothing is rerun).

    The scale is read from ``out/summary.json`` unless given. A trial missing from the store
    is an error naming the folder: run ``python -m sandbox reproduce`` first.
    """
    out = Path(out)
    summary_path = out / "summary.json"
    if not summary_path.exists():
        raise FileNotFoundError(f"{summary_path} not found: run `python -m sandbox reproduce` first")
    summary = json.loads(summary_path.read_text())
    scale = scale or summary["scale"]
    return _stored(REPRODUCE_SCALES.pick(scale, "scale"), Reader(out / "data" / "trials"), Choices.from_summary(summary))


def _stored(sc: ReproduceScale, store: Reader, choices: Choices) -> StoredResults:
    """Every trial of the scale's protocol from the store, grouped by config name."""
    main_jobs, study_jobs, earlier_jobs = _jobs(sc, choices)
    hint = f"run `python -m sandbox reproduce --scale {sc.name}`"

    def grouped(jobs: list[Job]) -> dict[str, list[TrialSummary]]:
        return group(store.load_all(jobs, hint))

    return StoredResults(sc, choices, grouped(main_jobs), grouped(study_jobs),
                         store.load_all(earlier_jobs, hint) if earlier_jobs else [])


def _by_rr(groups: dict[str, list]) -> dict[float, list]:
    """Fig 11-12: A for each r_r, Random standing for r_r = 1.0."""
    by_rr = {0.3: groups["A"]}
    by_rr.update({r: groups[f"A r_r={r}"] for r in RANDOM_RATES if r != 0.3})
    by_rr[1.0] = groups["Random"]
    return dict(sorted(by_rr.items()))


def _write_figures(out: Path, results: StoredResults, record) -> list[Path]:
    """Every figure and Table 2 into ``out``; returns the paths written."""
    remove_stale_tmp(out)  # the .<name>.*.tmp of a run killed while drawing
    groups = results.main
    first_three = {k: groups[k] for k in ("A", "A'", "Random")}
    params = groups["A"][0].world_params
    figures = {
        "fig01_random_motion": lambda: plots.fig01_random_motion(seed=0),
        "fig02a_extraction": lambda: plots.fig02a_extraction(record),
        "fig02b_generation": lambda: plots.fig02b_generation(record),
        "fig03_flowchart": plots.fig03_flowchart,
        "fig04a_environment": lambda: plots.fig04a_environment(params),
        "fig04b_regions": lambda: plots.fig04b_regions(params),
        "fig05_frame": lambda: plots.fig05_frame(record, len(record.actions) - 1),
        "fig06_motion_vectors": lambda: plots.fig06_motion_vectors(groups["A"][0]),
        "fig07_cover_rate": lambda: plots.fig07_cover_rate(first_three),
        "fig08_heatmaps": lambda: plots.fig08_heatmaps(first_three),
        "fig09_heatmaps_per_trial": lambda: plots.fig09_heatmaps_per_trial(first_three),
        "fig10_quarters": lambda: plots.fig10_quarters(groups["A"]),
        "fig11_cover_rate_rr": lambda: plots.fig11_cover_rate_rr(results.by_rr()),
        "fig12_heatmaps_rr": lambda: plots.fig12_heatmaps_rr(results.by_rr()),
        "fig13_heatmaps_tprime": lambda: plots.fig13_heatmaps_tprime(groups["A"]),
        "study_discard_readings": lambda: plots.fig_discard_readings(results.study),
        "study_ui_life": lambda: plots.fig_ui_life(ui_life_groups(results)),
    }
    written = [save_png(make(), out / f"{name}.png") for name, make in figures.items()]
    csv, markdown = plots.table2(first_three)
    return written + [atomic_write_text(out / "table2_std.csv", csv),
                      atomic_write_text(out / "table2_std.md", markdown)]


def ui_life_groups(results: StoredResults) -> dict[str, list[TrialSummary]]:
    """The columns of the U_I life figure: A under its reading (and protocol 1's), and A'."""
    reading = dict(results.choices.a_reading)["discard"]
    columns = {f"A ({reading})": results.main["A"]}
    if results.earlier_a:
        columns["A (base_rate, protocol 1)"] = results.earlier_a
    columns["A'"] = results.main["A'"]
    return columns


def _stats(values) -> dict:
    v = np.asarray(values, dtype=float)
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
            "min": float(v.min()), "max": float(v.max())}


def _summary(results: StoredResults) -> dict:
    """The figures the README's Results table quotes, from the stored summaries only."""
    sc, groups, study_groups = results.scale, results.main, results.study
    first = groups["A"][0]
    n_bins = first.n_bins
    end = sc.resets * sc.steps_per_reset * first.dt
    times = np.arange(1, sc.resets + 1) * sc.steps_per_reset * first.dt  # end of every episode
    means = {k: cover_rate_band(groups[k], times)[0] for k in ("A", "A'", "Random")}
    order = (means["A"] > means["A'"]) & (means["A'"] > means["Random"])
    gap = float(means["A"][-1] - means["Random"][-1])
    return {
        "claims_at_this_scale": _claims_description(results),
        "scale": sc.name, "trials": sc.trials, "resets": sc.resets, "steps_per_reset": sc.steps_per_reset,
        "dt_s": first.dt, "duration_s": end, "n_bins": n_bins,
        "configs": {name: {"final_cover_rate": _stats([s.final_cover_rate for s in g]),
                           "final_n_fragments": [s.n_fragments for s in g],
                           "explorer": g[0].explorer}
                    for name, g in groups.items()},
        "gap_A_minus_Random_final": gap, "gap_A_minus_Random_bins": gap * n_bins,
        "order_A_gt_Aprime_gt_Random": {"holds_at_every_time": bool(order.all()),
                                        "share_of_times": float(order.mean()),
                                        "times_checked": len(times)},
        "heatmap_peak_mass_t50": {name: peak_mass(sum(s.heatmaps[50] for s in groups[name]))
                                  for name in ("A", "A'", "Random")},
        "discard_study": {"trials": sc.study_trials, "resets": sc.study_resets,
                          "readings": {name: {"final_cover_rate": _stats([s.final_cover_rate for s in g]),
                                              "final_n_fragments": [s.n_fragments for s in g]}
                                       for name, g in study_groups.items()}},
    }


def _keep_compute_time(summary: dict, old_path: Path, computed: list) -> None:
    """A call that computed no trial only redrew: keep the stored computing time (s) and
    record the redraw's beside it."""
    old = read_json_or_aside(old_path, then="summary.json is written again") if not computed else None
    if not isinstance(old, dict):
        return
    if old.get("scale") == summary["scale"] and "wall_time_s" in old:
        summary["redraw_wall_time_s"] = summary["wall_time_s"]
        summary["wall_time_s"] = old["wall_time_s"]


def _claims_description(results: StoredResults) -> dict:
    """The protocol's seven tests (claims.claim_descriptions) on this reproduction's trials,
    as description: the decisive verdicts come from ``python -m sandbox claims``. The
    checkpoints are the ends of episodes R/5, 2R/5, ..., R."""
    sc, g = results.scale, results.main
    episodes = sorted({max(1, round(k * sc.resets / 5)) for k in range(1, 6)})
    times = np.array(episodes) * sc.steps_per_reset * g["A"][0].dt
    groups = {name: g[name] for name in ("Random", "A'", "A", "A r_r=0.1", "A r_r=0.7")}
    verdicts = evaluate_claims(claim_descriptions(groups, times))
    return {"note": "description only: the protocol's tests on these trials (docs/protocol.md)",
            "checkpoints_s": times.tolist(),
            "verdicts": {cid: {k: v.to_dict()[k] for k in ("verdict", "effect", "ci_low", "ci_high", "n")}
                         for cid, v in verdicts.items()}}


def _world_calibration(claims_path: Path) -> dict:
    """Every world tried on Random and the one frozen (``python -m sandbox claims``), if run."""
    claims = read_json_or_aside(claims_path, then="the summary goes on without the world calibration; "
                                                  "`python -m sandbox claims` makes claims.json again")
    calibration = claims.get("calibration") if isinstance(claims, dict) else None
    if not calibration:
        return {}
    keep = ("setting", "time_base", "coefficients", "motor", "solver_iterations",
            "theta_share_within_90deg", "share_episodes_box_near_wall", "box_travel_m_per_episode",
            "discoveries_per_episode", "R1", "R2", "R3", "passes")
    return {"world_calibration": {
        "source": claims_path.name, "criteria": calibration["criteria"], "choice": calibration["choice"],
        "rows": [{k: r[k] for k in keep} for r in calibration["rows"] + calibration.get("probes", [])]}}
