"""Notebook 08's live paper-sensor panel: the discovered base action set reused by a Q-learner
(section 5, the transfer study's paper-sensor option), rerun and redrawn from the notebook.

The panel can open on a stored picture without learning anything (``autorun=False`` with
``opening``): the sets may then be given as a function that builds them on the first press
(the source trials take minutes when they are not cached), and every stage of a press says
what it is doing in ``progress``. The results table is shown as an HTML table
(``table_html``), never as raw Markdown.
"""

from __future__ import annotations

import html
import io
import time
from typing import Callable, Sequence

import ipywidgets

from ... import plots
from ..actions import FragmentSet
from ...widgets.snapshot import show_panel
from .learner import LearnerParams
from .sensor_comparison import Comparison, compare, results_table
from .sensor_task import TaskParams

__all__ = ["DownstreamPanel", "table_html"]


def table_html(markdown: str) -> str:
    """Markdown text with pipe tables (``results_table``) as HTML: each table a
    ``<table>`` (its ``|---|`` row dropped, the first row the header), other lines paragraphs."""
    out, rows = [], []

    def flush():
        if rows:
            head, *body = rows
            cells = lambda row, tag: "".join(f"<{tag} style='padding:2px 8px;text-align:left'>"  # noqa: E731
                                             f"{html.escape(c)}</{tag}>" for c in row)
            out.append("<table style='border-collapse:collapse'><thead><tr>" + cells(head, "th")
                       + "</tr></thead><tbody>" + "".join(f"<tr>{cells(r, 'td')}</tr>" for r in body)
                       + "</tbody></table>")
            rows.clear()

    for line in markdown.splitlines():
        text = line.strip()
        if text.startswith("|") and text.endswith("|"):
            cells = [c.strip() for c in text[1:-1].split("|")]
            if not all(set(c) <= set("-: ") and c for c in cells):  # the |---| row
                rows.append(cells)
            continue
        flush()
        if text:
            out.append(f"<p style='margin:4px 0'>{html.escape(text)}</p>")
    flush()
    return "".join(out)


class DownstreamPanel:
    """Notebook 08's live comparison (section 5's downstream learning, the paper-sensor option): pick
    the state reading, the episodes and the seeds, press "run"; ``compare`` reruns
    and its learning curves and table are redrawn (ipywidgets, PNG).

    Args:
        sets: the action sets, or a function of ``log`` (a callable taking one line of
            progress) that builds them, called on the first run.
        episodes, seeds, last_action: where the controls start.
        workers: worker processes of ``compare``.
        autorun: run once now.
        opening: (png bytes, HTML) shown until the first run (e.g. the committed figure).
    """

    def __init__(self, sets: "Sequence[FragmentSet] | Callable", *, episodes: int = 100,
                 seeds: int = 2, last_action: bool = True, workers: int | None = None,
                 autorun: bool = True, opening: tuple[bytes, str] | None = None):
        self._make_sets = sets if callable(sets) else None
        self.sets = None if callable(sets) else list(sets)
        self.workers = workers
        style = {"description_width": "12em"}
        self.state = ipywidgets.ToggleButtons(options=[("s(t)", False), ("s(t) + last action", True)],
                                              value=last_action, description="state", style=style)
        self.episodes = ipywidgets.IntSlider(value=episodes, min=min(5, episodes), max=max(400, episodes),
                                             step=5, description="training episodes", style=style)
        self.seeds = ipywidgets.IntSlider(value=seeds, min=1, max=max(5, seeds),
                                          description="seeds", style=style)
        self.button = ipywidgets.Button(description="run", button_style="primary")
        self.progress = ipywidgets.HTML()
        self.image = ipywidgets.Image(format="png")
        self.table = ipywidgets.HTML()
        if opening is not None:
            self.image.value, self.table.value = bytes(opening[0]), opening[1]
        self.button.on_click(lambda _: self.rerun())
        self.widget = ipywidgets.VBox([self.state, self.episodes, self.seeds, self.button,
                                       self.progress, self.image, self.table])
        self.comparison: Comparison | None = None
        if autorun:
            self.rerun()

    def _log(self, line: str) -> None:
        self.progress.value = f"<i>{html.escape(line)}</i>"

    def rerun(self) -> Comparison:
        started = time.perf_counter()
        self.button.disabled = True
        try:
            if self.sets is None:
                self.sets = list(self._make_sets(self._log))
            episodes, seeds = int(self.episodes.value), int(self.seeds.value)
            self._log(f"learning: {len(self.sets)} sets × {seeds} seed{'s' if seeds > 1 else ''} × "
                      f"{episodes} episodes of Q-learning…")
            learner = LearnerParams(episodes=episodes, eval_every=max(1, episodes // 4),
                                               eval_episodes=2)
            task = TaskParams(last_action=bool(self.state.value))
            self.comparison = compare(self.sets, task, learner, range(seeds), self.workers)
            self._log("drawing the learning curves…")
            fig = plots.learning_figure(self.comparison, block=max(1, episodes // 10))
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=70)
            self.image.value = buf.getvalue()
            self.table.value = table_html(results_table(self.comparison, last=max(1, episodes // 4)))
        finally:
            self.button.disabled = False
        self.progress.value = f"learned again in {time.perf_counter() - started:.0f} s"
        return self.comparison

    def _ipython_display_(self):
        """A static picture of the curves and the table (an exported page keeps it), then the
        live panel (``show_panel``)."""
        show_panel(self.widget, bytes(self.image.value), self.table.value)
