"""The command line's options: every subcommand of ``python -m sandbox`` with its arguments,
their help and their ranges (argparse only; ``cli.py`` checks the values and delegates).

An error in the options is one line, ``sandbox run: error: ...``, with exit code 2.

``--scale``: the names and their words come from the command's ``scales.ScaleTable``
(``scale_table``; every command's: ``SCALED``), read only when ``--help`` asks; a name not in
it is refused by the table's one lookup (``ScaleTable.pick``) when the command is planned.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from types import MappingProxyType

from .params import PRESETS
from .readings import DISCARD_READINGS
from .experiment import SETTINGS
from .files import check_path
from .workers import WORKER_TIMEOUT_S
from .limits import (MAX_EPISODES, MAX_FRAGMENT_STEPS, MAX_GIF_FRAGMENTS, MAX_GIF_SECONDS,
                     MAX_LEARNING_SEEDS, MAX_RESETS, MAX_SEED, MAX_STEPS_PER_RESET, MAX_TRIALS,
                     check_choice)
from .scales import ScaleTable

__all__ = ["build_parser", "Parser", "SCALED", "scale_table", "scale_tables"]

# every command line with --scale, as `python -m sandbox scales` and docs/scales.md name it
SCALED = ("reproduce", "claims", "claims --protocol 2", "claims --protocol 3", "slider-grid",
          "downstream", "transfer", "export")


def scale_table(command: str) -> ScaleTable:
    """The scale table that ``command`` (one of ``SCALED``) reads, imported only when asked (the
    export's is the notebooks' ``SANDBOX_SCALE``)."""
    check_choice("command", command, SCALED)
    if command == "reproduce":
        from .reproduce import REPRODUCE_SCALES as table
    elif command == "claims":
        from .studies.protocols import FIDELITY_SCALES as table
    elif command == "claims --protocol 2":
        from .studies.protocols import PROTOCOL2_SCALES as table
    elif command == "claims --protocol 3":
        from .studies.protocol3 import PROTOCOL3_SCALES as table
    elif command == "slider-grid":
        from .studies.slider_grid_maker import GRID_SCALES as table
    elif command == "downstream":
        from .studies.transfer.downstream_run import DOWNSTREAM_SCALES as table
    elif command == "transfer":
        from .studies.transfer.study import SCALES as table
    else:
        from .notebook import NOTEBOOK_SCALES as table
    return table


def scale_tables() -> "MappingProxyType[str, ScaleTable]":
    """Every command's scale table, in ``SCALED``'s order (this imports every study)."""
    return MappingProxyType({command: scale_table(command) for command in SCALED})

DESCRIPTION = "Command line of the base-action sandbox: python -m sandbox SUBCOMMAND [OPTIONS]."


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``sandbox run: error: ...``. A value such
    as ``-inf``, ``-nan`` or ``-1e3`` is read as a value (then refused by its range check),
    not as an unknown option."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Help)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


class _Help(argparse.HelpFormatter):
    """Help whose ``--scale`` lists its command's scale table (``_scale_option``)."""

    def _get_help_string(self, action):
        command = getattr(action, "scale_table", None)
        if command is None:
            return super()._get_help_string(action)
        listing = scale_table(command).listing().replace("%", "%%")
        return f"{listing} (default %(default)s; every size: python -m sandbox scales)"


def _scale_option(parser, command: str, default: str) -> None:
    """``--scale NAME`` of ``command`` (one of ``SCALED``): its help lists the command's table."""
    parser.add_argument("--scale", default=default, metavar="NAME", help="its sizes").scale_table = command


def _path(text: str) -> Path:
    """A path option's value; an empty one would silently mean the current folder."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    try:
        return check_path(text, "the path")
    except ValueError as error:  # a name the system cannot hold (over 255 bytes, a NUL)
        raise argparse.ArgumentTypeError(str(error)) from None


_SIZE = (f"episodes per trial, 1-{MAX_RESETS:,} (default 200, the paper's)",
         f"steps of 0.02 s per episode, 1-{MAX_STEPS_PER_RESET:,} (default 50,000, the paper's)")
_SEED = f"seed of the first trial, 0-{MAX_SEED:,}; trial k uses seed + k (default 0)"


def _gif_start(text: str):
    """--start: a time in s, or the word 'discovery' (checked by GifRequest)."""
    if text.strip() == "discovery":
        return "discovery"
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a time in s or 'discovery', got {text!r}") from None


def _replace_option(parser) -> None:
    parser.add_argument("--replace", action="store_true",
                        help="write over files in --out that this command made with another "
                             "configuration (setting, A's reading, sizes: MANIFEST.json), on purpose")


def _cluster_options(parser: _Parser) -> None:
    parser.add_argument("--scheduler", metavar="ADDRESS", default=None,
                        help="run the trials on the Dask scheduler at ADDRESS, e.g. tcp://host:8786 "
                             "(wins over --workers; needs the dask extra)")
    parser.add_argument("--worker-timeout", type=float, default=None, metavar="SECONDS",
                        help=f"with --scheduler: stop (exit 1) after this long with no Dask worker "
                             f"(default {WORKER_TIMEOUT_S:g})")


def _command(sub, name: str, help: str) -> _Parser:
    """A subcommand whose one-line ``help`` also heads its own ``--help``."""
    return sub.add_parser(name, help=help, description=help)


def build_parser() -> _Parser:
    parser = _Parser(prog="sandbox", description=DESCRIPTION)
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
    _scale_option(rep, "reproduce", "quick")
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
    gif.add_argument("--algorithm", choices=PRESETS, default=None, help="the explorer (default A)")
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
    gif.add_argument("--max-fragments", type=int, default=None,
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
    _scale_option(down, "downstream", "paper")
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
    tr.add_argument("--protocol", type=int, choices=(1, 2), default=1,
                    help="1: the first study (docs/transfer.md, sections 1-7); 2: protocol 2 (the source "
                         "seed as the unit, starts that vary; docs/transfer.md, \"Protocol 2\"; resumable)")
    tr.add_argument("--pilot", action="store_true",
                    help="with --protocol 2: the pilot's source seeds (never the study's) into STORE/pilot/")
    _scale_option(tr, "transfer", "paper")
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
                    help="folder for transfer_* (default: figures/ for paper, runs/quick-transfer/ for quick; "
                         "--protocol 2: transfer2_* once all its source seeds are done, default figures/)")
    _cluster_options(tr)

    clm = _command(sub, "claims", help="the pre-registered protocol (docs/protocol.md): world "
                                        "calibrated on Random, discard reading, seven verdicts, "
                                        "claims map (resumable)")
    _scale_option(clm, "claims", "quick")
    clm.add_argument("--until", choices=("calibrate", "select", "claims", "map"), default=None,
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
    _scale_option(grid, "slider-grid", "paper")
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
    _scale_option(exp, "export", "paper")
    exp.add_argument("--out", type=_path, default=None,
                     help="folder for the pages and index.html (default: runs/course-pack/ of the "
                          "repository; never inside figures/)")

    scl = _command(sub, "scales", help="every command's scales and their sizes, one line each "
                                       "(docs/scales.md)")
    scl.add_argument("--markdown", action="store_true", help="print docs/scales.md instead")

    bench = _command(sub, "bench", help="speed benchmark")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--quick", action="store_true", help="a shorter, noisier run")
    return parser



Parser = _Parser
