"""For notebook 08: the four sets, their table, the stored results, and a live ``Panel``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

from ..actions import BaseActionSet
from .comparison import Comparison, compare, learning_figure, results_table
from .learner import LearnerParams
from .run import DOWNSTREAM_SCALES, source_trial
from .sets import FragmentSet, build_sets
from .task import TaskParams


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
        items = "; ".join(f"{label} ({len(a) * 0.02:.2f} s)" for label, a in zip(fs.labels, fs.fragments))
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


class Panel:
    """A small live comparison for the classroom: pick the state reading, the episodes and
    the seeds, press "run"; the learning curves and the table are redrawn (ipywidgets, PNG)."""

    def __init__(self, sets: Sequence[FragmentSet], *, episodes: int = 100, seeds: int = 2,
                 last_action: bool = True, workers: int | None = None, autorun: bool = True):
        import ipywidgets  # only the notebook needs it

        self.sets, self.workers = list(sets), workers
        style = {"description_width": "12em"}
        self.state = ipywidgets.ToggleButtons(options=[("s(t)", False), ("s(t) + last action", True)],
                                              value=last_action, description="state", style=style)
        self.episodes = ipywidgets.IntSlider(value=episodes, min=min(5, episodes), max=max(400, episodes),
                                             step=5, description="training episodes", style=style)
        self.seeds = ipywidgets.IntSlider(value=seeds, min=1, max=max(5, seeds),
                                          description="seeds", style=style)
        self.button = ipywidgets.Button(description="run", button_style="primary")
        self.image = ipywidgets.Image(format="png")
        self.table = ipywidgets.HTML()
        self.button.on_click(lambda _: self.rerun())
        self.widget = ipywidgets.VBox([self.state, self.episodes, self.seeds, self.button,
                                       self.image, self.table])
        self.comparison: Comparison | None = None
        if autorun:
            self.rerun()

    def rerun(self) -> Comparison:
        import io

        episodes = int(self.episodes.value)
        learner = LearnerParams(episodes=episodes, eval_every=max(1, episodes // 4), eval_episodes=2)
        self.comparison = compare(self.sets, TaskParams(last_action=bool(self.state.value)), learner,
                                  range(int(self.seeds.value)), self.workers)
        fig = learning_figure(self.comparison, block=max(1, episodes // 10))
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=70)
        self.image.value = buf.getvalue()
        rows = results_table(self.comparison, last=max(1, episodes // 4)).splitlines()
        self.table.value = "<pre>" + "\n".join(rows) + "</pre>"
        return self.comparison

    def _ipython_display_(self):
        """A static picture of the curves and the table (an exported page keeps it), then the
        live panel (``widgets.show_panel``)."""
        from ..widgets import show_panel

        show_panel(self.widget, bytes(self.image.value), self.table.value)
