"""Notebook 08's live downstream panel: the discovered base action set reused by a Q-learner
(section 5, ``sandbox.downstream``), rerun and redrawn from the notebook."""

from __future__ import annotations

import io
from typing import Sequence

import ipywidgets

from .. import downstream, plots
from ..actions import FragmentSet
from .snapshot import show_panel

__all__ = ["DownstreamPanel"]


class DownstreamPanel:
    """Notebook 08's live comparison (section 5's downstream learning, ``downstream``): pick
    the state reading, the episodes and the seeds, press "run"; ``downstream.compare`` reruns
    and its learning curves and table are redrawn (ipywidgets, PNG)."""

    def __init__(self, sets: Sequence[FragmentSet], *, episodes: int = 100,
                 seeds: int = 2, last_action: bool = True, workers: int | None = None,
                 autorun: bool = True):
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
        self.comparison: downstream.Comparison | None = None
        if autorun:
            self.rerun()

    def rerun(self) -> downstream.Comparison:
        episodes = int(self.episodes.value)
        learner = downstream.LearnerParams(episodes=episodes, eval_every=max(1, episodes // 4),
                                           eval_episodes=2)
        task = downstream.TaskParams(last_action=bool(self.state.value))
        self.comparison = downstream.compare(self.sets, task, learner, range(int(self.seeds.value)),
                                             self.workers)
        fig = plots.learning_figure(self.comparison, block=max(1, episodes // 10))
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=70)
        self.image.value = buf.getvalue()
        rows = downstream.results_table(self.comparison, last=max(1, episodes // 4)).splitlines()
        self.table.value = "<pre>" + "\n".join(rows) + "</pre>"
        return self.comparison

    def _ipython_display_(self):
        """A static picture of the curves and the table (an exported page keeps it), then the
        live panel (``show_panel``)."""
        show_panel(self.widget, bytes(self.image.value), self.table.value)
