"""Command line of the base-action sandbox: python -m sandbox SUBCOMMAND [OPTIONS].

This module checks the parsed options and delegates (parser.py parses); each subcommand's
work is in its own module.

A mistake on the command line ends with exit code 2 and one line naming the parameter and
its allowed range, never a traceback.
"""

from __future__ import annotations

import sys
from types import MappingProxyType

from .experiment import DEFAULT_SETTING
from .parser import build_parser
from .files import DamagedFile, WriteError
from .workers import WORKER_TIMEOUT_S, ClusterError, Terminated, interrupt_safely
from .limits import MAX_GIF_FRAGMENTS, check_int, check_workers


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
    from .store import FolderBusy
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
    from .manifest import may_write
    from .sweep import format_cells, parse_grid, plan_sweep, run_sweep, trial_seeds
    may_write(args.out)  # the CLI's sweep records nothing in a MANIFEST folder
    plan = plan_sweep(parse_grid(args.grid), trial_seeds(args.trials, args.seed),
                      algorithm=args.algorithm, resets=args.resets, steps_per_reset=args.steps_per_reset,
                      workers=args.workers, out=args.out, setting_name=_setting(args))
    executor = _executor(args)

    def work():
        print(format_cells(run_sweep(plan, executor=executor)))
        print(f"tables written to {plan.out}/ (sweep.csv, sweep_cells.csv, sweep.json)")
    return work


def _gif(args):
    from .gifs import EmptyBaseActions, GifRequest, check_out, make_gif, make_gifs
    if args.max_fragments is not None:  # its range first, then whether it does anything
        check_int("max_fragments", args.max_fragments, 1, MAX_GIF_FRAGMENTS)
    if args.max_fragments is not None and not (args.base_actions or args.all):
        raise ValueError("--max-fragments would do nothing without --base-actions: leave it out")
    if args.all and args.algorithm is not None:
        raise ValueError("--algorithm would do nothing with --all (it records A, its base actions "
                         "and Random): leave it out")
    args.algorithm = "A" if args.algorithm is None else args.algorithm
    args.max_fragments = 8 if args.max_fragments is None else args.max_fragments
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
    from .studies.actions import base_action_set, check_out, format_table, load_trials, trial_files
    files = trial_files(args.source, args.seed, discard=args.discard)
    if args.discard is not None and not _from_store(files):
        raise ValueError("--discard would do nothing for a folder of 'sandbox run --out' (it holds one "
                         "run, of one reading): leave it out")
    check_out(args.out)
    results = load_trials(files)

    def work():
        action_set = base_action_set(results, files=files)
        action_set.save(args.out)
        print(format_table(action_set))
        print(f"base action set written to {args.out}")
    return work


def _from_store(files) -> bool:
    """Are the trials of ``actions --from`` a store's summaries (not ``run --out`` trials)?"""
    from .studies.actions.trials import _SUMMARY_FORMAT
    from .files import read_json
    meta = read_json(f"{files[0]}.json")
    return isinstance(meta, dict) and meta.get("format") == _SUMMARY_FORMAT


def _downstream(args):
    from .studies.transfer.downstream_run import plan_downstream, run_downstream
    from .studies.transfer.sets import EmptyActionSet
    plan = plan_downstream(args.scale, args.out, args.cache, seeds=args.seeds, replace=args.replace,
                           episodes=args.episodes, workers=args.workers)

    def work():
        try:
            run_downstream(plan)
        except EmptyActionSet as error:
            raise _Stopped(error) from None
    return work


def _claims(args):
    from .studies.protocols import FrozenChoiceError, plan_claims, plan_protocol2, run_claims, run_protocol2
    from .claims import CLAIM_TEXT
    from .studies.protocol3 import plan_protocol3, run_protocol3
    if args.protocol == 3:
        if args.until is not None:
            raise ValueError("--until would do nothing with --protocol 3 (one stage): leave it out")
        plan = plan_protocol3(args.scale, args.out, args.store, args.workers, args.replace)
        run = run_protocol3
    else:
        plan = (plan_protocol2 if args.protocol == 2 else plan_claims)(args.scale, args.out, args.store,
                                                                      args.until or "map", args.workers,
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
    from .studies.transfer import plan_transfer, run_transfer, stored_status
    if args.protocol == 2:
        return _transfer2(args)
    if args.pilot:
        raise ValueError("--pilot belongs to --protocol 2: leave it out or add --protocol 2")
    if args.status:
        given = [name for name, on in (("--scheduler", args.scheduler is not None),
                                       ("--worker-timeout", args.worker_timeout is not None),
                                       ("--replace", args.replace), ("--workers", args.workers is not None))
                 if on]
        if given:
            raise ValueError(f"{', '.join(given)} would do nothing with --status (it runs nothing): "
                             f"leave {'them' if len(given) > 1 else 'it'} out")
    plan = plan_transfer(args.scale, args.out, args.store, deep=args.deep, workers=args.workers,
                         replace=args.replace, status=args.status)
    if args.status:
        return lambda: print("\n".join(stored_status(plan)))
    executor = _executor(args)
    return lambda: run_transfer(plan, executor=executor)


def _transfer2(args):
    from .studies.transfer.study2 import plan2, run2, status2
    given = [name for name, on in (("--scale", args.scale != "paper"), ("--deep", args.deep),
                                   ("--replace", args.replace)) if on]
    if args.status:
        given += [name for name, on in (("--out", args.out is not None), ("--workers", args.workers is not None),
                                        ("--scheduler", args.scheduler is not None),
                                        ("--worker-timeout", args.worker_timeout is not None)) if on]
    if given:
        raise ValueError(f"{', '.join(given)} would do nothing with --protocol 2"
                         f"{' --status' if args.status else ''}: leave {'them' if len(given) > 1 else 'it'} out")
    plan = plan2(args.store, args.out, workers=args.workers, pilot=args.pilot, status=args.status)
    if args.status:
        return lambda: print("\n".join(status2(plan)))
    executor = _executor(args)
    return lambda: run2(plan, executor=executor)


def _slider_grid(args):
    from .studies.slider_grid_maker import check_grid, make_grid
    check_workers(args.workers, "--workers")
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


def _scales(args):
    from .parser import scale_tables
    from .scales import lines, markdown
    tables = scale_tables()
    return lambda: print(markdown(tables) if args.markdown else "\n".join(lines(tables)))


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
    "bench": "nothing was written", "scales": "nothing was written",
    "export": "the pages written so far are kept (the same command writes them all again)",
    "transfer": "finished trials and learning runs are saved (run the same command again to resume)",
})

# subcommand -> a function that checks every option (ValueError / ImportError: exit code 2,
# nothing created) and returns the work to do
_COMMANDS = MappingProxyType({
    "demo": _demo, "run": _run, "reproduce": _reproduce, "sweep": _sweep, "gif": _gif,
    "actions": _actions, "downstream": _downstream, "claims": _claims, "slider-grid": _slider_grid,
    "transfer": _transfer, "bench": _bench, "scales": _scales,
    "export": _export,
})


@interrupt_safely()  # Ctrl-C: never lost inside a pymunk callback, always one line
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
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
    """The executor of ``--scheduler`` (sweep.executor_for), or None: local worker processes.
    ValueError if --worker-timeout is given without --scheduler (it would do nothing) or is
    not a finite number > 0."""
    from .limits import check_real
    from .sweep import executor_for
    if args.worker_timeout is not None and args.scheduler is None:
        raise ValueError("--worker-timeout would do nothing without --scheduler: leave it out")
    timeout = WORKER_TIMEOUT_S if args.worker_timeout is None else check_real(
        "--worker-timeout", args.worker_timeout, 0.0, open_low=True)
    return executor_for(args.scheduler, timeout)


def _usage_error(args, message: str) -> int:
    print(f"sandbox {args.command}: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
