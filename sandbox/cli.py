"""Command line of the base-action sandbox: python -m sandbox SUBCOMMAND [OPTIONS].

This module only parses; each subcommand's work is in its own module.

A mistake on the command line ends with exit code 2 and one line naming the parameter and
its allowed range, never a traceback.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from types import MappingProxyType

from .params import PRESETS

from .readings import DISCARD_READINGS
from .experiment import DEFAULT_SETTING, SETTINGS, setting
from .files import DamagedFile, WriteError
from .workers import WORKER_TIMEOUT_S, ClusterError, Terminated, interrupt_safely
from .limits import (MAX_EPISODES, MAX_FRAGMENT_STEPS, MAX_GIF_FRAGMENTS, MAX_GIF_SECONDS,
                     MAX_LEARNING_SEEDS, MAX_RESETS, MAX_SEED, MAX_STEPS_PER_RESET, MAX_TRIALS,
                     check_workers)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``sandbox run: error: ...``. A value such
    as ``-inf``, ``-nan`` or ``-1e3`` is read as a value (then refused by its range check),
    not as an unknown option."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _path(text: str) -> Path:
    """A path option's value; an empty one would silently mean the current folder."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return Path(text)


_SIZE = (f"episodes per trial, 1-{MAX_RESETS:,} (default 200, the paper's)",
         f"steps of 0.02 s per episode, 1-{MAX_STEPS_PER_RESET:,} (default 50,000, the paper's)")
_SEED = f"seed of the first trial, 0-{MAX_SEED:,}; trial k uses seed + k (default 0)"


def _replace_option(parser) -> None:
    parser.add_argument("--replace", action="store_true",
                        help="write over files in --out that this command made with another "
                             "configuration (setting, A's reading, sizes: MANIFEST.json), on purpose")


def _cluster_options(parser: _Parser) -> None:
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="run the trials on the Dask scheduler at ADDRESS, e.g. tcp://host:8786 "
                             "(wins over --workers; needs the dask extra)")
    parser.add_argument("--worker-timeout", type=float, default=WORKER_TIMEOUT_S, metavar="SECONDS",
                        help=f"with --scheduler: stop (exit 1) after this long with no Dask worker "
                             f"(default {WORKER_TIMEOUT_S:g})")


def _command(sub, name: str, help: str) -> _Parser:
    """A subcommand whose one-line ``help`` also heads its own ``--help``."""
    return sub.add_parser(name, help=help, description=help)


def _build_parser() -> _Parser:
    parser = _Parser(prog="sandbox", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    demo = _command(sub, "demo", help="about a minute: cover rate of Random, A and A'")
    demo.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")

    run = _command(sub, "run", help="run trials of one algorithm and save them")
    run.add_argument("--algorithm", required=True, choices=PRESETS)
    run.add_argument("--rr", type=float, help="r_r, random rate of eq 17, in [0, 1] (default 0.3)")
    run.add_argument("--lu", type=int, help=f"l_u, extraction length in steps, 1-{MAX_FRAGMENT_STEPS:,} (default 50)")
    run.add_argument("--w", type=float, help="w, discard threshold of eq 18, in [0, 1] (default 0)")
    run.add_argument("--lmin", type=int, help=f"l_min, shortest f_rnd fragment in steps, 1-{MAX_FRAGMENT_STEPS:,} (default 10)")
    run.add_argument("--lmax", type=int, help=f"l_max, longest f_rnd fragment in steps, l_min-{MAX_FRAGMENT_STEPS:,} (default 50)")
    run.add_argument("--discard", choices=DISCARD_READINGS, help="reading of the discard rule")
    run.add_argument("--resets", type=int, default=200, help=_SIZE[0])
    run.add_argument("--steps-per-reset", type=int, default=50_000,
                     help=_SIZE[1])
    run.add_argument("--trials", type=int, default=1, help=f"number of trials (seeds), 1-{MAX_TRIALS:,} (default 1)")
    run.add_argument("--seed", type=int, default=0, help=_SEED)
    run.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    _cluster_options(run)
    run.add_argument("--setting", default=None, metavar="NAME",
                     help="the world and eq 14 reading (default: the frozen one; see docs/protocol.md): "
                          + ", ".join(SETTINGS))
    run.add_argument("--out", required=True, type=_path, help="folder for the results")

    rep = _command(sub, "reproduce", help="every figure and table of the paper (resumable)")
    rep.add_argument("--scale", choices=("paper", "quick"), default="quick",
                     help="paper: section 3's protocol (about 28 min on 2 cores); quick: the same, small (default)")
    rep.add_argument("--out", type=_path, default=None,
                     help="folder for figures, Table 2, summary.json and data/ "
                          "(default: figures/ for paper, runs/quick-figures/ for quick)")
    rep.add_argument("--setting", default=None, metavar="NAME",
                     help="the world and eq 14 reading (default: the frozen one; see docs/protocol.md): "
                          + ", ".join(SETTINGS))
    rep.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    _replace_option(rep)
    _cluster_options(rep)

    swp = _command(sub, "sweep", help="one algorithm over a grid of its parameters, many seeds (resumable)")
    swp.add_argument("--algorithm", choices=PRESETS, default="A", help="the preset the grid modifies")
    swp.add_argument("--grid", action="append", required=True, metavar="NAME=V1,V2,...",
                     help="a parameter of the explorer and its values, e.g. r_r=0.1,0.3,0.5; "
                          "repeat for more parameters (every combination runs)")
    swp.add_argument("--resets", type=int, default=200, help=_SIZE[0])
    swp.add_argument("--steps-per-reset", type=int, default=50_000,
                     help=_SIZE[1])
    swp.add_argument("--trials", type=int, default=3,
                     help=f"trials (seeds) per grid cell, 1-{MAX_TRIALS:,} (default 3)")
    swp.add_argument("--seed", type=int, default=0, help=_SEED)
    swp.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    _cluster_options(swp)
    swp.add_argument("--setting", default=None, metavar="NAME",
                     help="the world and eq 14 reading (default: the frozen one; see docs/protocol.md): "
                          + ", ".join(SETTINGS))
    swp.add_argument("--out", required=True, type=_path,
                     help="folder for trials/ (resumable), sweep.csv, sweep_cells.csv and sweep.json")

    gif = _command(sub, "gif", help="a GIF of an explorer's behaviour after learning")
    gif.add_argument("--algorithm", choices=PRESETS, default="A")
    gif.add_argument("--seed", type=int, default=0, help=f"the trial's seed, 0-{MAX_SEED:,} (default 0)")
    gif.add_argument("--seconds", type=float, default=30.0,
                     help=f"s of the recorded episode, 0.02-{MAX_GIF_SECONDS:g} (default 30)")
    gif.add_argument("--learned-episodes", type=int, default=20,
                     help=f"episodes of learning before the recorded one, 0-{MAX_RESETS:,} (default 20)")
    gif.add_argument("--steps-per-reset", type=int, default=50_000,
                     help=f"steps of 0.02 s per learning episode, 1-{MAX_STEPS_PER_RESET:,} (default 50,000)")
    gif.add_argument("--every", type=int, default=5, help="steps per frame, 1-1,000 (default 5)")
    gif.add_argument("--fps", type=int, default=20, help="frames per second, 1-100 (default 20)")
    gif.add_argument("--dpi", type=float, default=100.0, help="resolution, 10-300 (default 100: 9 px text)")
    gif.add_argument("--base-actions", action="store_true",
                     help="play the fragments kept in U_I one after another instead")
    gif.add_argument("--max-fragments", type=int, default=8,
                     help=f"with --base-actions: at most this many, the most played, 1-{MAX_GIF_FRAGMENTS} (default 8)")
    gif.add_argument("--all", action="store_true",
                     help="write gif_A_learned, gif_A_base_actions and gif_random into the folder --out")
    gif.add_argument("--side-by-side", action="store_true",
                     help="the algorithm (A or A') beside Random: the same seed, episode and window, one GIF")
    gif.add_argument("--start", type=_gif_start, default=0.0, metavar="SECONDS|discovery",
                     help="where the window starts in the recorded episode, s, or 'discovery': 5 s before "
                          "its first discovery (default 0)")
    gif.add_argument("--title-card", action="store_true",
                     help="open the GIF with a card saying what it shows (the committed GIFs have one)")
    gif.add_argument("--learning", action="store_true",
                     help="the learning time-lapse: whole episodes of A beside Random (docs/gifs.md)")
    gif.add_argument("--episodes", type=int, default=4,
                     help="with --learning: whole episodes shown, after --learned-episodes, 1-10 (default 4)")
    gif.add_argument("--store", default="figures", type=_path,
                     help="with --learning: the folder of the stored trials of the closing card, "
                          "or 'none' (default figures)")
    gif.add_argument("--out", required=True, type=_path, help="the GIF file, *.gif (with --all: a folder)")
    gif.add_argument("--replace", action="store_true",
                     help="replace a GIF that a gif command with other options made (MANIFEST.json)")

    act = _command(sub, "actions", help="the base action set discovered by finished trials")
    act.add_argument("--from", dest="source", metavar="DIR", required=True, type=_path,
                     help="folder of trials written by 'sandbox run --out' (all its trials are "
                          "pooled), or a reproduction's store, e.g. figures/data/trials (its A trials)")
    act.add_argument("--seed", type=int, default=None, help="only the trial of this seed")
    act.add_argument("--discard", choices=DISCARD_READINGS, default=None,
                     help="in a store: the A trials of this discard reading (default: A's, "
                          "params.A_READING); trials of other readings are not pooled in")
    act.add_argument("--out", required=True, type=_path, help="the JSON file for the base action set")

    down = _command(sub, "downstream", help="the discovered set as the action set of a Q-learner "
                                             "(box 1 into region 2), against other sets")
    down.add_argument("--scale", choices=("paper", "quick"), default="paper",
                      help="paper: source trials of 200 x 1000 s (cached), 10 seeds; quick: a smoke test")
    down.add_argument("--seeds", type=int, default=None,
                      help=f"learning runs per action set, 1-{MAX_LEARNING_SEEDS:,} (default: paper 10, quick 2)")
    down.add_argument("--episodes", type=int, default=None,
                      help=f"training episodes per run, 1-{MAX_EPISODES:,} (default: paper 400, quick 20)")
    down.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    down.add_argument("--cache", type=_path, default=None,
                      help="folder for the source trials and the learning results "
                           "(default: runs/downstream/ for paper, runs/quick-downstream/cache/ for quick)")
    down.add_argument("--out", type=_path, default=None,
                      help="folder for downstream_learning.png and the GIFs "
                           "(default: figures/ for paper, runs/quick-downstream/ for quick)")
    _replace_option(down)

    tr = _command(sub, "transfer", help="does the discovered set transfer? the pre-registered study "
                                         "of docs/transfer.md (resumable)")
    tr.add_argument("--scale", choices=("paper", "quick"), default="paper",
                    help="paper: 5 tasks x 25 sets x 10 seeds (tabular; about 40 min on 2 free cores); "
                         "quick: a smoke test")
    tr.add_argument("--deep", action="store_true",
                    help="also the deep-learner subset (SB3 DQN, PPO on raw control; needs the deep extra)")
    tr.add_argument("--status", action="store_true",
                    help="only say how many learning runs of each task are stored, run nothing")
    _replace_option(tr)
    tr.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    tr.add_argument("--store", type=_path, default=None,
                    help="folder of the source trials and learning runs "
                         "(default: runs/transfer/ for paper, OUT/store for quick)")
    tr.add_argument("--out", type=_path, default=None,
                    help="folder for transfer_* (default: figures/ for paper, runs/quick-transfer/ for quick)")
    _cluster_options(tr)

    clm = _command(sub, "claims", help="the pre-registered protocol (docs/protocol.md): world "
                                        "calibrated on Random, discard reading, seven verdicts, "
                                        "claims map (resumable)")
    clm.add_argument("--scale", choices=("medium", "quick"), default="quick",
                     help="medium: the protocol's sizes (hours on 2 cores); quick: a smoke test")
    clm.add_argument("--until", choices=("calibrate", "select", "claims", "map"), default="map",
                     help="the last stage to run (default map: all)")
    clm.add_argument("--protocol", type=int, choices=(1, 2, 3), default=1,
                     help="1: the first protocol; 2: its addendum (A's reading chosen again, claims "
                          "on fresh seeds, a new map column), added to protocol 1's claims.json; "
                          "3: the confirmatory replication of protocol 2's claims (100 trials per "
                          "configuration on seeds 9000-9099, the rule's order fixed; --until is not used)")
    clm.add_argument("--out", type=_path, default=None,
                     help="folder for claims.json and the figures "
                          "(default: figures/ for medium, runs/quick-claims/ for quick)")
    clm.add_argument("--store", type=_path, default=None,
                     help="folder of the stages' trials (default: runs/fidelity/ for medium, "
                          "OUT/store for quick)")
    clm.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    _replace_option(clm)
    _cluster_options(clm)

    grid = _command(sub, "slider-grid", help="the stored r_r x l_u grid behind the notebooks' slider "
                                              "panel (docs/slider_grid.md; resumable)")
    grid.add_argument("--scale", choices=("paper", "quick"), default="paper",
                      help="paper: 46 cells x 10 seeds x 20 episodes (about 40 min on 2 cores); "
                           "quick: a smoke test (default paper)")
    grid.add_argument("--out", type=_path, default=None,
                      help="folder for slider_grid.npz/.json (default: figures/data/ for paper, "
                           "runs/quick-slider-grid/ for quick)")
    grid.add_argument("--store", type=_path, default=None,
                      help="folder of the grid's trials (default: runs/slider-grid/ for paper, OUT/store for quick)")
    grid.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    _replace_option(grid)
    _cluster_options(grid)

    exp = _command(sub, "export", help="every notebook run top to bottom, as HTML pages that "
                                       "open offline, with an index: a course pack (docs/course_pack.md)")
    exp.add_argument("--scale", choices=("paper", "quick"), default="paper",
                     help="paper: as in class, figures from the committed figures/ (default); "
                          "quick: every heavy cell small")
    exp.add_argument("--out", type=_path, default=None,
                     help="folder for the pages and index.html (default: runs/course-pack/ of the "
                          "repository; never inside figures/)")

    bench = _command(sub, "bench", help="speed benchmark")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--quick", action="store_true", help="a shorter, noisier run")
    return parser


# options a preset ignores: Random never extracts (r_r = 1, no U_I, nothing judged); A' never
# discards (its discard rule is "never"; another one would make it A)
_IGNORED = MappingProxyType({"random": ("rr", "lu", "w", "discard"), "A'": ("w", "discard")})


def _explorer_overrides(args) -> dict:
    names = {"rr": "r_r", "lu": "l_u", "w": "w", "lmin": "l_min", "lmax": "l_max", "discard": "discard"}
    ignored = [f"--{opt}" for opt in _IGNORED.get(args.algorithm, ()) if getattr(args, opt) is not None]
    if ignored:
        raise ValueError(f"{', '.join(ignored)} would do nothing for --algorithm {args.algorithm} "
                         f"({'it never extracts' if args.algorithm == 'random' else 'it never discards'}): "
                         f"leave {'them' if len(ignored) > 1 else 'it'} out")
    return {field: getattr(args, opt) for opt, field in names.items() if getattr(args, opt) is not None}


class _Stopped(Exception):
    """A run that cannot go on (U_I empty, a choice not frozen yet): one line, exit code 1."""


def _setting(args) -> str:
    """--setting as given (an empty name is refused by ``setting``), else the frozen one."""
    return DEFAULT_SETTING if args.setting is None else args.setting


def _demo(args):
    from .reproduce import demo
    check_workers(args.workers)
    return lambda: demo(workers=args.workers)


def _run(args):
    from .reproduce import execute_run, plan_run
    from .run_folder import FolderBusy
    plan = plan_run(args.algorithm, _explorer_overrides(args), resets=args.resets,
                    steps_per_reset=args.steps_per_reset, trials=args.trials, seed=args.seed,
                    workers=args.workers, out=args.out, setting_name=_setting(args))
    executor = _executor(args)

    def work():
        try:
            execute_run(plan, executor=executor)
        except FolderBusy as error:
            raise _Stopped(error) from None
    return work


def _reproduce(args):
    from .reproduce import check_reproduce, reproduce
    out = check_reproduce(args.scale, args.out, args.workers, _setting(args), args.replace)
    executor = _executor(args)
    return lambda: reproduce(args.scale, out, workers=args.workers, executor=executor,
                             setting_name=_setting(args), replace=args.replace)


def _sweep(args):
    from .manifest import refuse_guarded
    from .sweep import format_cells, parse_grid, plan_sweep, run_sweep, trial_seeds
    refuse_guarded(args.out)  # the CLI's sweep records nothing in a MANIFEST folder
    plan = plan_sweep(parse_grid(args.grid), trial_seeds(args.trials, args.seed),
                      algorithm=args.algorithm, resets=args.resets, steps_per_reset=args.steps_per_reset,
                      workers=args.workers, out=args.out, setting_name=_setting(args))
    executor = _executor(args)

    def work():
        print(format_cells(run_sweep(plan, executor=executor)))
        print(f"tables written to {plan.out}/ (sweep.csv, sweep_cells.csv, sweep.json)")
    return work


def _gif_start(text: str):
    """--start: a time in s, or the word 'discovery' (checked by GifRequest)."""
    if text.strip() == "discovery":
        return "discovery"
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a time in s or 'discovery', got {text!r}") from None


def _gif(args):
    from .gifs import EmptyBaseActions, GifRequest, check_out, make_gif, make_gifs
    if args.learning:
        return _learning_gif(args)
    request = GifRequest(args.algorithm, seed=args.seed, seconds=args.seconds,
                         learned_episodes=args.learned_episodes, steps_per_reset=args.steps_per_reset,
                         every=args.every, fps=args.fps, dpi=args.dpi, base_actions=args.base_actions,
                         max_fragments=args.max_fragments, side_by_side=args.side_by_side,
                         start=args.start, title_card=args.title_card)
    if args.all and args.side_by_side:
        raise ValueError("--side-by-side writes one GIF: use it without --all")
    check_out(args.out, folder=args.all, request=request, replace=args.replace)

    def work():
        try:
            paths = (make_gifs(args.out, request, args.replace) if args.all
                     else [make_gif(request, args.out, args.replace)])
        except EmptyBaseActions as error:
            raise _Stopped(error) from None
        print("\n".join(str(p) for p in paths))
    return work


def _learning_gif(args):
    from .gifs import LearningRequest, check_out, learning_gif
    if args.all or args.side_by_side or args.base_actions:
        raise ValueError("--learning writes one GIF: use it without --all, --side-by-side or --base-actions")
    store = None if str(args.store) == "none" else str(args.store)
    request = LearningRequest(args.algorithm, seed=args.seed, learned_episodes=args.learned_episodes,
                              episodes=args.episodes, steps_per_reset=args.steps_per_reset, store=store)
    check_out(args.out)

    def work():
        print(learning_gif(request, args.out, args.replace))
    return work


def _actions(args):
    from .actions import base_action_set, check_out, format_table, load_trials, trial_files
    files = trial_files(args.source, args.seed, discard=args.discard)
    check_out(args.out)
    results = load_trials(files)

    def work():
        action_set = base_action_set(results, files=files)
        action_set.save(args.out)
        print(format_table(action_set))
        print(f"base action set written to {args.out}")
    return work


def _downstream(args):
    from .downstream import EmptyActionSet, plan_downstream, run_downstream
    plan = plan_downstream(args.scale, args.out, args.cache, seeds=args.seeds, replace=args.replace,
                           episodes=args.episodes, workers=args.workers)

    def work():
        try:
            run_downstream(plan)
        except EmptyActionSet as error:
            raise _Stopped(error) from None
    return work


def _claims(args):
    from .fidelity import FrozenChoiceError, plan_claims, run_claims
    from .claims import CLAIM_TEXT
    from .protocol2 import plan_protocol2, run_protocol2
    from .protocol3 import plan_protocol3, run_protocol3
    if args.protocol == 3:
        plan = plan_protocol3(args.scale, args.out, args.store, args.workers, args.replace)
        run = run_protocol3
    else:
        plan = (plan_protocol2 if args.protocol == 2 else plan_claims)(args.scale, args.out, args.store,
                                                                      args.until, args.workers,
                                                                      args.replace)
        run = run_protocol2 if args.protocol == 2 else run_claims
    executor = _executor(args)

    def work():
        try:
            doc = run(plan, executor=executor)
        except FrozenChoiceError as error:
            raise _Stopped(error) from None
        stages = [doc.get("claims", {}), doc.get("protocol_2", {}).get("claims", {}),
                  doc.get("protocol_3", {}).get("claims", {})]
        verdicts = [stage.get("verdicts", {}) for stage in stages]
        if any(verdicts):
            print("     " + "".join(f"protocol {i + 1}".ljust(12) for i in range(3)))
        for cid in dict.fromkeys(c for v in verdicts for c in v):
            row = "".join(v.get(cid, {}).get("verdict", {}).get("verdict", "-").ljust(12) for v in verdicts)
            print(f"{cid}   {row}{CLAIM_TEXT.get(cid, '')}")
    return work


def _transfer(args):
    from .transfer import plan_transfer, run_transfer, stored_status
    plan = plan_transfer(args.scale, args.out, args.store, deep=args.deep, workers=args.workers,
                         replace=args.replace)
    if args.status:
        return lambda: print("\n".join(stored_status(plan)))
    executor = _executor(args)
    return lambda: run_transfer(plan, executor=executor)


def _slider_grid(args):
    from .slider_grid import check_grid, make_grid
    check_grid(args.scale, args.out, args.store, args.replace)
    executor = _executor(args)

    def work():
        grid = make_grid(args.scale, args.out, args.store, workers=args.workers, executor=executor,
                         replace=args.replace)
        print(grid.provenance_line())
    return work


def _export(args):
    from .export import plan_export, run_export
    plan = plan_export(args.scale, args.out)

    def work():
        failed = [r for r in run_export(plan) if r.failure]
        for r in failed:
            print(f"sandbox export: {r.failure}", file=sys.stderr)
        if failed:
            raise _Stopped(f"{len(failed)} of {len(plan.notebooks)} notebooks failed; the other "
                           f"pages and index.html are in {plan.out}")
    return work


def _bench(args):
    from .bench import main as bench_main
    return lambda: bench_main(as_json=args.json, quick=args.quick)


# subcommand -> what an interrupted run leaves (true for each: tests/test_bounds.py)
_RESUMES = "finished trials are saved (run the same command again to resume)"
_ON_INTERRUPT = MappingProxyType({
    "demo": "nothing was saved (the demo stores no results)", "run": _RESUMES,
    "reproduce": _RESUMES, "sweep": _RESUMES, "claims": _RESUMES, "slider-grid": _RESUMES,
    "gif": "no GIF was written", "actions": "nothing was written",
    "downstream": "finished source trials are cached (run the same command again to resume)",
    "bench": "nothing was written",
    "export": "the pages written so far are kept (the same command writes them all again)",
    "transfer": "finished trials and learning runs are saved (run the same command again to resume)",
})

# subcommand -> a function that checks every option (ValueError / ImportError: exit code 2,
# nothing created) and returns the work to do
_COMMANDS = MappingProxyType({
    "demo": _demo, "run": _run, "reproduce": _reproduce, "sweep": _sweep, "gif": _gif,
    "actions": _actions, "downstream": _downstream, "claims": _claims, "slider-grid": _slider_grid,
    "transfer": _transfer, "bench": _bench,
    "export": _export,
})


@interrupt_safely()  # Ctrl-C: never lost inside a pymunk callback, always one line
def main(argv: list[str] | None = None) -> int:
    args = _build_parser().parse_args(argv)
    try:
        try:
            work = _COMMANDS[args.command](args)
        except (ValueError, ImportError) as error:
            return _usage_error(args, str(error))
        work()
    except _Stopped as error:
        print(f"sandbox {args.command}: {error}", file=sys.stderr)
        return 1
    except ClusterError as error:  # the scheduler went away, or no worker for --worker-timeout s
        print(f"sandbox {args.command}: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM (Terminated)
        how, code = ("terminated", 143) if isinstance(stop, Terminated) else ("interrupted", 130)
        print(f"sandbox {args.command}: {how}; {_ON_INTERRUPT.get(args.command, 'stopped')}", file=sys.stderr)
        return code
    except (WriteError, DamagedFile) as error:  # a full disk, a file damaged outside a store
        print(f"sandbox {args.command}: error: {error}", file=sys.stderr)
        return 1
    return 0


def _executor(args):
    """The executor of ``--scheduler`` (sweep.executor_for), or None: local worker processes."""
    from .sweep import executor_for
    return executor_for(args.scheduler, args.worker_timeout)


def _usage_error(args, message: str) -> int:
    print(f"sandbox {args.command}: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
