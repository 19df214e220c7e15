"""For notebook 08: the four sets, their table and the stored results (its live panel is
``panel.DownstreamPanel``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from ..actions import BaseActionSet, FragmentSet
from ...world import WorldParams
from .sensor_comparison import Comparison, results_table
from .downstream_run import DOWNSTREAM_SCALES, source_trial
from .sets import build_sets


def notebook_sets(quick: bool, root: "str | os.PathLike") -> tuple[list[FragmentSet], BaseActionSet]:
    """The four sets for notebook 08. Full scale: from the paper-scale source trials cached in
    ``root/runs/downstream`` (run there once, about 2 min, if missing); quick: from the quick
    source trials, in a temporary folder (nothing is left in the repository)."""
    import tempfile

    sc = DOWNSTREAM_SCALES["quick" if quick else "paper"]
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) if quick else Path(root) / "runs" / "downstream"
        a_result, aprime_result = (source_trial(name, sc, cache) for name in ("A", "A'"))
    return build_sets(a_result, aprime_result, sc.random_seed)


def sets_markdown(sets: Sequence[FragmentSet]) -> str:
    """A Markdown table of the sets: name, K, and each fragment's label and length (s)."""
    lines = ["| action set | K | actions (duration) |", "|---|---|---|"]
    for fs in sets:
        items = "; ".join(f"{label} ({len(a) * WorldParams.dt:.2f} s)" for label, a in zip(fs.labels, fs.fragments))
        lines.append(f"| {fs.name} | {len(fs)} | {items} |")
    return "\n".join(lines)


def stored_tables(cache: "str | os.PathLike", scale: str = "paper") -> str:
    """The results tables of the comparisons ``run_downstream`` stored in ``cache`` (Markdown),
    or a line saying which command makes them."""
    cache = Path(cache)
    found = [cache / f"comparison_{scale}_{v}" for v in ("sensor", "last_action")]
    found = [p for p in found if p.with_name(p.name + ".json").exists()]
    if not found:
        return (f"No stored comparison in `{cache}` yet: `python -m sandbox downstream --out figures` "
                f"(a few minutes on 2 cores) makes it.")
    return "\n\n".join(results_table(Comparison.load(p)) for p in found)
