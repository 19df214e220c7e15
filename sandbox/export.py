"""The course pack: every notebook executed top to bottom and written as an HTML page that loads
nothing from outside, with an index page (``python -m sandbox export``; docs/course_pack.md).

Pages come from nbconvert's HTMLExporter (the ``lab`` template) with four changes:
- maths is converted to MathML when the page is written (latex2mathml), so a browser typesets it
  with no MathJax: ``$…$``, ``\\(…\\)`` inline, ``$$…$$``, ``\\[…\\]`` and ``\\begin{…}`` displayed,
  in Markdown cells and in the Markdown the cells print (verdict tables: ``final $r_s$``);
- no require.js, MathJax, Mermaid or widget-embed script (each loads from a CDN);
- the saved widget state and the widget views are left out: a live panel needs a kernel, and
  each panel sends a static picture of itself first (``sandbox.widgets``);
- pictures are in the notebook's outputs already (PNG, GIF, jshtml frames as data: URIs).

Each notebook is executed once and written twice: the student page (``<name>.html``, with no
answer cell at all) and the teacher page (``teacher/<name>.html``: each answer open, with its
level, reasoning and the misconceptions to expect, ``lessons.NOTES``), with the notebooks
themselves beside them (``notebooks/``: student copies without answer cells; ``teacher/
notebooks/``: with the notes, and nbgrader's cell metadata as an optional extra). Pages get
index / back / next links; ``docs/*.md`` become pages of the pack (``docs/``) and the notebooks'
``../docs/X.md`` links point at them; ``handout.html`` (one printable A4 page) and
``worksheet.html`` (a printable worksheet) are written beside the index. Nothing in the pack
names a folder of the exporting machine.

The scale: ``paper`` runs the notebooks as a class does (``SANDBOX_SCALE=paper``, figures read
from the committed ``figures/``); ``quick`` makes every heavy cell small (the tests).
"""

from __future__ import annotations

import asyncio
import contextlib
import copy
import html
import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import nbformat
from jinja2 import DictLoader, pass_context
from latex2mathml.converter import convert as _latex_to_mathml
from mistune import InlineParser
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError
from nbconvert import HTMLExporter
from nbconvert.filters.markdown_mistune import IPythonRenderer, MarkdownWithMath, MathInlineParser

from .files import atomic_write_text, make_folder, provenance
from .lessons.pack import (add_nav, clean, data_uri, handout_page, nav_bar, page, rewrite_doc_links,
                           student_copy, teacher_copy)
from .limits import check_choice
from .manifest import may_write
from .notebook import NOTEBOOK_SCALES, find_repo_root

__all__ = ["EXPORT_SCALES", "CELL_TIMEOUT_S", "ExportPlan", "PageResult", "plan_export",
           "run_export", "tex_to_mathml", "markdown_to_html", "CoursePageExporter",
           "describe_notebook", "UnconvertedMath", "student_copy", "teacher_copy", "TEACHER",
           "STUDENT_NOTEBOOKS", "rewrite_doc_links", "nav_bar", "handout_page", "worksheet_page",
           "doc_page"]

EXPORT_SCALES = tuple(NOTEBOOK_SCALES)  # export --scale: the notebooks' SANDBOX_SCALE, by the same names
CELL_TIMEOUT_S = 3600  # s a single cell may run before the notebook counts as failed
INDEX = "index.html"
TEACHER = "teacher"              # the teacher copies' folder inside the pack
STUDENT_NOTEBOOKS = "notebooks"  # the student notebooks' folder inside the pack
DOCS = "docs"                    # docs/*.md as pages
HANDOUT, WORKSHEET = "handout.html", "worksheet.html"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


class UnconvertedMath(ValueError):
    """A formula latex2mathml could not turn into MathML (an unknown command stays as text)."""


# --------------------------------------------------------------------------- maths

def tex_to_mathml(tex: str, display: bool = False) -> str:
    """MathML for one LaTeX formula (``display``: a block, else inline). UnconvertedMath if the
    converter raised, or left a command it does not know (``\\foo`` as text)."""
    try:
        mathml = _latex_to_mathml(tex.strip(), display="block" if display else "inline")
    except Exception as error:  # latex2mathml raises several types on malformed input
        raise UnconvertedMath(f"cannot convert ${tex}$ to MathML ({error})") from None
    if "\\" in re.sub(r"<[^>]*>", "", mathml):
        raise UnconvertedMath(f"cannot convert ${tex}$ to MathML (an unknown command)")
    return mathml


def _dotall(pattern: str) -> str:
    return f"(?s:{pattern})"


class _InlineParser(MathInlineParser):
    """nbconvert's maths parser, plus ``\\(…\\)`` and ``\\[…\\]`` with one backslash, as
    JupyterLab reads them (nbconvert's own rules want ``\\\\(`` and read ``\\(`` as an escaped
    parenthesis)."""

    SPECIFICATION = {
        **MathInlineParser.SPECIFICATION,
        "block_math_bracket": _dotall(r"(?<!\\)\\\[(?P<math_block_bracket>.+?)(?<!\\)\\\]"),
        "inline_math_paren": _dotall(r"(?<!\\)\\\((?P<math_inline_paren>.+?)(?<!\\)\\\)"),
    }
    DEFAULT_RULES = ("block_math_tex", "block_math_latex", "block_math_bracket", "inline_math_tex",
                     "inline_math_latex", "inline_math_paren", "latex_environment",
                     *InlineParser.DEFAULT_RULES)

    def parse_block_math_bracket(self, m, state) -> int:
        state.append_token({"type": "block_math", "raw": m.group("math_block_bracket")})
        return m.end()

    def parse_inline_math_paren(self, m, state) -> int:
        state.append_token({"type": "inline_math", "raw": m.group("math_inline_paren")})
        return m.end()


class _MathMLRenderer(IPythonRenderer):
    """nbconvert's Markdown renderer with every formula written as MathML; a formula that
    cannot be converted stays as its TeX in ``<code>`` and is noted in ``unconverted``."""

    def __init__(self, *args, unconverted: list, **kwargs):
        super().__init__(*args, **kwargs)
        self.unconverted = unconverted

    def _math(self, tex: str, display: bool) -> str:
        try:
            return tex_to_mathml(tex, display)
        except UnconvertedMath as error:
            self.unconverted.append(str(error))
            return f'<code class="sandbox-raw-math">{html.escape(tex)}</code>'

    def block_math(self, body: str) -> str:
        return self._math(body, True)

    def inline_math(self, body: str) -> str:
        return self._math(body, False)

    def latex_environment(self, name: str, body: str) -> str:
        return self._math(f"\\begin{{{name}}}{body}\\end{{{name}}}", True)


def markdown_to_html(source: str, unconverted: list | None = None, **renderer) -> str:
    """HTML of a Markdown text with its maths as MathML (nbconvert's parser, ``_InlineParser``'s
    rules). ``unconverted`` collects one line per formula left as TeX."""
    renderer = _MathMLRenderer(escape=False, unconverted=[] if unconverted is None else unconverted,
                               **renderer)
    return MarkdownWithMath(renderer=renderer, inline=_InlineParser(hard_wrap=False)).render(source)


# --------------------------------------------------------------------------- one page

# The lab template without the scripts it loads from CDNs.
_TEMPLATE = "sandbox_course_page.html.j2"
_TEMPLATE_TEXT = """{%- extends 'lab/index.html.j2' -%}
{%- block html_head_js_requirejs -%}{%- endblock html_head_js_requirejs -%}
{% block jupyter_widgets %}{% endblock jupyter_widgets %}
{%- block html_head_js_mathjax -%}{%- endblock html_head_js_mathjax -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_css -%}<style>math { font-size: 1.1em; } math[display="block"] { margin: 0.6em 0; }</style>{%- endblock html_head_css -%}
"""


class CoursePageExporter(HTMLExporter):
    """HTMLExporter whose pages load nothing from outside (module docstring). ``unconverted``
    lists the formulas of the last page that stayed TeX."""

    def __init__(self, **kwargs):
        super().__init__(extra_loaders=[DictLoader({_TEMPLATE: _TEMPLATE_TEXT})],
                         template_file=_TEMPLATE, **kwargs)
        self.unconverted: list[str] = []

    @pass_context  # a Jinja filter that reads the cell (its attachments) and the path
    def markdown2html(self, context, source):
        cell = context.get("cell", {})
        path = context.get("resources", {}).get("metadata", {}).get("path", "")
        return markdown_to_html(source, self.unconverted, attachments=cell.get("attachments", {}),
                                embed_images=self.embed_images, path=path,
                                anchor_link_text=self.anchor_link_text,
                                exclude_anchor_links=self.exclude_anchor_links, **self.lexer_options)

    def page(self, nb, name: str) -> str:
        """The HTML page of an executed notebook ``nb`` (not modified), titled ``name``."""
        nb = copy.deepcopy(nb)
        nb.metadata.pop("widgets", None)
        for cell in nb.cells:  # a widget view, dead offline, would show as "VBox(children=…)"
            if cell.cell_type == "code":
                cell.outputs = [o for o in cell.outputs if WIDGET_VIEW not in o.get("data", {})]
        self.unconverted = []
        text, _ = self.from_notebook_node(nb, resources={"metadata": {"name": name}})
        return text


# --------------------------------------------------------------------------- the pack

@dataclass(frozen=True)
class ExportPlan:
    """What ``run_export`` does, every input checked.

    root: the repository; notebooks: the .ipynb files, in order; out: the pack's folder;
    scale: "paper" or "quick" (EXPORT_SCALES); figures: the folder the notebooks read
    (SANDBOX_FIGURES); cell_timeout_s: s one cell may run.
    """

    root: Path
    notebooks: tuple[Path, ...]
    out: Path
    scale: str
    figures: Path
    cell_timeout_s: float = CELL_TIMEOUT_S


@dataclass(frozen=True)
class PageResult:
    """One notebook of the pack: its page (None if it failed), seconds to execute and write,
    the failure's one line, the formulas left as TeX, its title and description."""

    notebook: Path
    page: Path | None
    seconds: float
    failure: str | None = None
    unconverted: tuple[str, ...] = ()
    title: str = ""
    description: str = ""


def plan_export(scale: str = "paper", out: "str | Path | None" = None,
                root: "str | Path | None" = None, names: Sequence[str] | None = None,
                figures: "str | Path | None" = None) -> ExportPlan:
    """Check the options (ValueError naming the option; nothing is created). ``out`` defaults to
    ``<repo>/runs/course-pack`` and may not lie inside ``figures/``; ``names`` picks notebooks."""
    NOTEBOOK_SCALES.pick(scale)  # the one lookup: "--scale must be one of paper, quick, ..."
    root = find_repo_root(root)
    found = sorted((root / "notebooks").glob("*.ipynb"))
    if names is not None:
        missing = sorted(set(names) - {p.name for p in found})
        if missing:
            raise ValueError(f"no notebook named {', '.join(missing)} in {root / 'notebooks'}")
        found = [p for p in found if p.name in set(names)]
    if not found:
        raise ValueError(f"no notebook (*.ipynb) in {root / 'notebooks'}")
    out = (root / "runs" / "course-pack") if out is None else Path(out).expanduser()
    out = (Path.cwd() / out) if not out.is_absolute() else out
    committed = (root / "figures").resolve()
    if out.resolve() == committed or committed in out.resolve().parents:
        raise ValueError(f"--out must not lie inside {committed} (figures/ holds only what its "
                         f"documented commands make), got {str(out)!r}")
    may_write(out)  # writable, and not in the package's figures/ or a folder a MANIFEST.json guards (resolved)
    figures = root / "figures" if figures is None else Path(figures)
    return ExportPlan(root=root, notebooks=tuple(found), out=out.resolve(), scale=scale,
                      figures=figures.resolve())


def describe_notebook(nb) -> tuple[str, str]:
    """(title, one-line description): the first heading of the first Markdown cell and the
    first sentence after it (Markdown, as written)."""
    cells = [c for c in nb.cells if c.cell_type == "markdown"]
    lines = cells[0].source.splitlines() if cells else []
    title = next((ln.lstrip("#").strip() for ln in lines if ln.startswith("#")), "")
    body = " ".join(ln.strip() for ln in lines if ln.strip() and not ln.startswith("#"))
    sentence = re.split(r"(?<=[.?!])\s+(?=[A-Za-z*$_(])", body, maxsplit=1)[0] if body else ""
    return title, sentence


def _failure(name: str, nb, index: int | None, error: Exception, timeout_s: float) -> str:
    """One line: the notebook, its failing cell (1-based, of all cells), its first line, why."""
    if index is None:
        return f"{name}: the kernel did not start ({type(error).__name__}: {error})"
    cell = nb.cells[index]
    first = next((ln for ln in cell.source.splitlines() if ln.strip()), "")
    why = next((f"{o.ename}: {o.evalue}" for o in cell.get("outputs", [])
                if o.get("output_type") == "error"), None)
    if why is None:
        why = (f"still running after {timeout_s:g} s" if isinstance(error, CellTimeoutError)
               else f"{type(error).__name__}: {str(error).strip().splitlines()[-1] if str(error).strip() else ''}")
    why = " ".join(why.split())
    return f"{name}: cell {index + 1} of {len(nb.cells)} failed ({why}) [{first.strip()[:80]}]"


def execute(path: Path, plan: ExportPlan) -> tuple[object, str | None]:
    """Run ``path`` top to bottom on a fresh kernel in notebooks/, at the plan's scale: (the
    notebook with its outputs, None) or (what ran, the failure's one line)."""
    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as error:  # noqa: BLE001  not JSON, binary, a folder, not a notebook
        why = " ".join(str(error).split())[:160] or type(error).__name__
        return nbformat.v4.new_notebook(), f"{path.name}: not a readable notebook ({why}); skipped"
    started: list[int] = []
    env = {**os.environ, "SANDBOX_SCALE": plan.scale,
           "SANDBOX_FIGURES": str(plan.figures)}
    client = NotebookClient(nb, timeout=plan.cell_timeout_s, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}},
                            on_cell_execute=lambda cell, cell_index: started.append(cell_index))
    with _stop_on_signal(client, started) as stopped:
        try:
            # the kernel's own stderr only warns that it talks over TCP on this machine; every
            # cell's output and error comes through the client
            client.execute(env=env, cwd=str(path.parent), stderr=subprocess.DEVNULL)
        except BaseException as error:  # noqa: BLE001  a cell's error, a timeout, a dead kernel
            if stopped or isinstance(error, KeyboardInterrupt):
                raise _stop(stopped) from None
            return nb, _failure(path.name, nb, started[-1] if started else None, error,
                                plan.cell_timeout_s)
    if stopped:
        raise _stop(stopped)
    return nb, None


def _stop(stopped: list[int]) -> KeyboardInterrupt:
    """The interrupt to raise for the signals ``stopped`` recorded (SIGTERM wins)."""
    from .workers import Terminated
    return Terminated() if signal.SIGTERM in stopped else KeyboardInterrupt()


class _SignalFreeLoop(asyncio.SelectorEventLoop):
    """An event loop that takes no signal handlers: nbclient then leaves Ctrl-C and SIGTERM to
    the export (its own handler shut the kernel down and turned them into a failed cell)."""

    def add_signal_handler(self, sig, callback, *args):
        raise RuntimeError("the export handles signals itself")


@contextlib.contextmanager
def _stop_on_signal(client, started: list[int]):
    """While a notebook runs, Ctrl-C and SIGTERM are recorded (the yielded list): they interrupt
    the kernel's running cell, or stop before the next cell, so the notebook ends as a normal
    error and nbclient shuts its kernel down. The caller then raises them (``_stop``): a page
    written before stays and the command ends with 130 / 143. Main thread only."""
    stopped: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield stopped
        return

    def on_signal(signum, frame):
        stopped.append(signum)
        process = getattr(getattr(getattr(client, "km", None), "provisioner", None), "process", None)
        if process is not None and process.poll() is None:
            # the first signal ends the running cell with KeyboardInterrupt; a second one
            # arriving while the kernel answers it could break that answer (the export then
            # waited for it forever), so any later signal ends the kernel instead: nbclient
            # sees a dead kernel and the export stops all the same
            with contextlib.suppress(OSError):
                os.kill(process.pid, signal.SIGINT if len(stopped) == 1 else signal.SIGKILL)

    def before_cell(cell, cell_index):
        if stopped:
            raise RuntimeError("stopped by a signal")  # a normal error: the kernel is shut down
        started.append(cell_index)

    client.on_cell_execute = before_cell
    loop = _SignalFreeLoop()
    asyncio.set_event_loop(loop)
    # nbclient runs on jupyter_core's loop of this context (jupyter_core.utils.ensure_event_loop,
    # imported by nbclient: not a dependency of ours)
    cached = getattr(sys.modules.get("jupyter_core.utils"), "_loop", None)
    token = cached.set(loop) if cached is not None else None
    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stopped
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if token is not None:
            cached.reset(token)
        asyncio.set_event_loop(None)
        loop.close()


def _index(results: Sequence[PageResult], plan: ExportPlan, stamp: dict, teacher: bool = False) -> str:
    """The index page: one line per notebook (its title linked, its first sentence, its time);
    ``teacher``: the teacher copies' index (in ``teacher/``). No folder of this machine is named."""
    rows = []
    for r in results:
        desc = re.sub(r"^<p>|</p>\s*$", "", markdown_to_html(r.description).strip())
        if r.page is None:
            rows.append(f"<li><strong>{html.escape(r.notebook.name)}</strong>: not exported, "
                        f"<em>{html.escape(r.failure or '')}</em></li>")
        else:
            rows.append(f'<li><a href="{html.escape(r.page.name)}">{html.escape(r.title or r.notebook.stem)}'
                        f'</a><br>{desc} <small>({r.notebook.name}, {r.seconds:.1f} s)</small></li>')
    how = ("at the paper's scale: every figure from the stored trials" if plan.scale == "paper"
           else "at quick scale: every heavy cell small")
    return "\n".join([
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1.0">',
        "<title>Base-action sandbox: course pack</title>",
        "<style>body { font-family: system-ui, sans-serif; max-width: 52em; margin: 2em auto; "
        "padding: 0 1em; line-height: 1.45; } li { margin: 0.7em 0; }</style>", "</head>", "<body>",
        f"<h1>Base-action sandbox: course pack{' — teacher copies' if teacher else ''}</h1>",
        "<p>The notebooks of the sandbox reproducing <em>Algorithm for Base Action Set Generation "
        "Focusing on Undiscovered Sensor Values</em> (Applied Sciences 2019, 9(1), 161), each run "
        f"top to bottom {how} (<code>{html.escape(_shown_folder(plan.figures, plan.root))}</code>). Every page opens "
        "in a browser with no network and no Jupyter: its sliders are pictures, its animations "
        "play.</p>", _index_extras(teacher), "<ol>", *rows, "</ol>",
        f"<p><small>Made by <code>python -m sandbox export --scale {plan.scale}</code> on "
        f"{stamp['date']}, commit {stamp['commit'][:12]}, in {stamp['wall_time_s']:g} s.</small></p>",
        "</body>", "</html>", ""])


def run_export(plan: ExportPlan, report: Callable[[str], None] = print) -> list[PageResult]:
    """Execute and write every notebook of ``plan`` (one ``report`` line each, with its time),
    then the index. A notebook that fails gets no page (an older one is removed) and a line
    naming its cell; the others are written all the same."""
    begun = time.perf_counter()
    make_folder(plan.out)  # one line naming the folder if it cannot be made (/proc, no inodes)
    exporter, results = CoursePageExporter(), []
    report(f"exporting {len(plan.notebooks)} notebooks at scale {plan.scale} into {plan.out}")
    for path in plan.notebooks:
        t0 = time.perf_counter()
        nb, failure = execute(path, plan)
        title, description = describe_notebook(nb)
        target = plan.out / f"{path.stem}.html"
        if failure is None:
            _write_versions(exporter, nb, path, title or path.stem, plan)
        else:
            _remove_versions(path, plan)  # no page of an older run beside the index
        result = PageResult(path, None if failure else target, time.perf_counter() - t0, failure,
                            tuple(exporter.unconverted) if failure is None else (), title,
                            description)
        results.append(result)
        report(f"  {path.name:45s} {result.seconds:7.1f} s" + ("  FAILED" if failure else ""))
        for line in result.unconverted:
            report(f"  {path.name}: {line} (left as TeX)")
    _finish_pack(results, plan)
    atomic_write_text(plan.out / INDEX, _index(results, plan, provenance(begun)))
    atomic_write_text(plan.out / TEACHER / INDEX, _index(results, plan, provenance(begun), teacher=True))
    report(f"wrote {sum(r.page is not None for r in results)} pages and {INDEX} to {plan.out} "
           f"in {time.perf_counter() - begun:.1f} s")
    return results


# --------------------------------------------------------------------------- student and teacher copies (lessons.pack)

def _write_versions(exporter: CoursePageExporter, nb, path: Path, title: str, plan: ExportPlan) -> None:
    """The student page and notebook, the teacher page and notebook of one executed notebook."""
    source = nbformat.read(path, as_version=4)
    student = student_copy(nb)
    atomic_write_text(plan.out / f"{path.stem}.html",
                      exporter.page(rewrite_doc_links(student, f"{DOCS}/"), title))
    teacher = teacher_copy(nb)
    text = exporter.page(rewrite_doc_links(teacher, f"../{DOCS}/"), f"{title} (teacher)")
    (plan.out / TEACHER).mkdir(parents=True, exist_ok=True)
    atomic_write_text(plan.out / TEACHER / f"{path.stem}.html", text)
    for folder, version in ((plan.out / STUDENT_NOTEBOOKS, student_copy(source)),
                            (plan.out / TEACHER / STUDENT_NOTEBOOKS, teacher_copy(source, nbgrader=True))):
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write_text(folder / path.name, nbformat.writes(clean(version)))


def _remove_versions(path: Path, plan: ExportPlan) -> None:
    for old in (plan.out / f"{path.stem}.html", plan.out / TEACHER / f"{path.stem}.html",
                plan.out / STUDENT_NOTEBOOKS / path.name, plan.out / TEACHER / STUDENT_NOTEBOOKS / path.name):
        old.unlink(missing_ok=True)


def _shown_folder(folder: Path, root: Path) -> str:
    """A folder as the pack may name it: relative to the repository, else its name alone."""
    folder = Path(folder).resolve()
    try:
        return folder.relative_to(Path(root).resolve()).as_posix()
    except ValueError:
        return folder.name


def _index_extras(teacher: bool) -> str:
    if teacher:
        return ('<p>Teacher copies: every answer open, with its level, reasoning and the '
                'misconceptions to expect. <a href="../docs/teaching.html">The lesson plan and the '
                'statistics primer</a> · <a href="../index.html">the student pack</a> (hand out that '
                'folder without <code>teacher/</code>) · <a href="notebooks/">teacher notebooks</a> '
                '(with nbgrader metadata).</p>')
    return (f'<p><a href="{HANDOUT}">One-page handout</a> · <a href="{WORKSHEET}">worksheet</a> · '
            f'<a href="{STUDENT_NOTEBOOKS}/">the notebooks to work in</a> (your predictions stay in '
            f'these copies) · <a href="{DOCS}/teaching.html">for teachers</a>.</p>')


# --------------------------------------------------------------------------- navigation, docs, handout

def _finish_pack(results: Sequence[PageResult], plan: ExportPlan) -> None:
    """Back / next links between the pages written (both copies), the docs as pages, the
    handout and the worksheet."""
    done = [r for r in results if r.page is not None]
    for folder in (plan.out, plan.out / TEACHER):
        for k, r in enumerate(done):
            page = folder / r.page.name
            if not page.exists():
                continue
            previous = (done[k - 1].page.name, done[k - 1].title) if k > 0 else None
            following = (done[k + 1].page.name, done[k + 1].title) if k + 1 < len(done) else None
            add_nav(page, nav_bar(INDEX, previous, following))
    docs = sorted((plan.root / "docs").glob("*.md"))
    (plan.out / DOCS).mkdir(parents=True, exist_ok=True)
    for doc in docs:
        atomic_write_text(plan.out / DOCS / f"{doc.stem}.html", doc_page(doc, plan.root, {d.stem for d in docs}))
    atomic_write_text(plan.out / HANDOUT, handout_page(plan.figures, plan.root))
    atomic_write_text(plan.out / WORKSHEET, worksheet_page([r.notebook for r in done]))  # pages written only


def doc_page(doc: Path, root: Path, pages: set[str]) -> str:
    """A page of the pack from ``docs/<name>.md``: links to other docs pages point at their
    pages, pictures of the repository are embedded, and a link to any other file of the
    repository (which the pack does not hold) is left as its text."""
    text = doc.read_text(encoding="utf-8")

    def image(m):
        uri = data_uri((doc.parent / m.group(2)).resolve())
        return f"![{m.group(1)}]({uri})" if uri else f"*{m.group(1)}* (`{m.group(2)}`)"

    def link(m):
        label, target = m.group(1), m.group(2)
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            return m.group(0)
        name, _, anchor = target.partition("#")
        stem = Path(name).stem
        if name.endswith(".md") and (doc.parent / name).resolve().parent == doc.parent.resolve() and stem in pages:
            return f"[{label}]({stem}.html{'#' + anchor if anchor else ''})"
        return f"{label} (`{name}`)"

    text = re.sub(r"!\[([^\]]*)\]\(([^)\s]+)\)", image, text)
    text = re.sub(r"(?<!!)\[([^\]]+)\]\(([^)\s]+)\)", link, text)
    body = markdown_to_html(text)
    return page(f"{doc.stem} — base-action sandbox", '<p><a href="../index.html">↑ index</a></p>' + body)


def worksheet_page(notebooks: Sequence[Path]) -> str:
    """A printable worksheet: every task of every notebook (its question as written, no answer)
    with room for the prediction, what the try step showed, and the check."""
    sections = []
    for path in notebooks:
        nb = nbformat.read(path, as_version=4)
        tasks = [c for c in nb.cells if "task" in c.get("metadata", {}).get("tags", [])]
        if not tasks:
            continue
        title, _ = describe_notebook(nb)
        items = "".join(f'<div class="task">{markdown_to_html(c.source)}'
                        '<p class="box">My prediction:</p><p class="box">What I saw when I tried it:</p>'
                        '<p class="box">Check — right or wrong, and why:</p></div>' for c in tasks)
        sections.append(f"<h2>{html.escape(title or path.stem)}</h2>{items}")
    body = ("<h1>Worksheet: predict, try, check</h1><p>Name: ____________________ Date: __________</p>"
            "<p>Write each prediction <em>before</em> you run the evidence. Keep this sheet: a "
            "notebook's prediction cells are lost when the notebooks are restored.</p>" + "".join(sections))
    style = (" @page { size: A4; margin: 14mm; } .task { break-inside: avoid; margin-bottom: 1em; } "
             ".box { border: 1px solid; min-height: 3.2em; padding: 0.3em; margin: 0.3em 0; }")
    return page("Worksheet — base-action sandbox", body, style)
