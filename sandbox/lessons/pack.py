"""The course pack's teaching material: student copies of a notebook (no answer cell at all),
teacher copies (each answer open with its note), the notebooks' links to docs/ as the pack's
pages, the pages' index / back / next links, and the one-page handout (``export`` writes them;
docs/course_pack.md, docs/teaching.md).

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161 (Figs 3, 7; claims C1-C7).
"""

from __future__ import annotations

import base64
import copy
import html
import io
import json
import re
from pathlib import Path

import nbformat

from ..files import atomic_write_text

__all__ = ["student_copy", "teacher_copy", "clean", "rewrite_doc_links", "nav_bar", "add_nav", "page",
           "data_uri", "handout_page", "HANDOUT_QUESTION"]


_ANSWER_CALL = re.compile(r'lessons\.answer\("([\d.]+)"')


def _tags(cell) -> list[str]:
    return list(cell.get("metadata", {}).get("tags", []))


def student_copy(nb):
    """A copy of ``nb`` with no answer in it: every cell tagged ``answer`` left out (its source
    and its outputs), the rest as it is."""
    nb = copy.deepcopy(nb)
    nb.cells = [c for c in nb.cells if "answer" not in _tags(c)]
    return nb


def teacher_copy(nb, nbgrader: bool = False):
    """A copy of ``nb`` for the teacher: each answer shown open (a collapsed ``<details>`` of
    ``lessons.Answer`` opened), followed by its teacher's note (level, reasoning, misconceptions
    to expect: ``lessons.notes_markdown``). ``nbgrader``: also nbgrader's cell metadata, the
    predictions as manually graded answers (1 point) and the answer cells as hidden tests, so
    nbgrader's ``generate_assignment`` would release the notebook without them (optional)."""
    from .notes import NOTES, notes_markdown

    nb = copy.deepcopy(nb)
    cells = []
    for cell in nb.cells:
        tags = _tags(cell)
        found = _ANSWER_CALL.search(cell.source) if "answer" in tags else None
        if found is not None:
            cell.metadata.pop("jupyter", None)  # the source shown
            for output in cell.get("outputs", []):
                data = output.get("data", {})
                if "text/html" in data:
                    data["text/html"] = re.sub(r"<details>", "<details open>", data["text/html"], count=1)
            if nbgrader:
                cell.metadata["nbgrader"] = {"grade": True, "solution": False, "locked": True, "points": 0,
                                             "grade_id": f"answer-{found.group(1)}", "schema_version": 3}
                cell.source = f"### BEGIN HIDDEN TESTS\n{cell.source}\n### END HIDDEN TESTS"
        elif nbgrader and "prediction" in tags:
            n = len([c for c in cells if "prediction" in _tags(c)]) + 1
            cell.metadata["nbgrader"] = {"grade": True, "solution": True, "locked": False, "points": 1,
                                         "grade_id": f"prediction-{n}", "schema_version": 3}
        cells.append(cell)
        if found is not None and found.group(1) in NOTES:
            note = nbformat.v4.new_markdown_cell(notes_markdown(found.group(1)))
            note.metadata["tags"] = ["teacher-note"]
            note.id = f"note-{found.group(1).replace('.', '-')}"
            cells.append(note)
    nb.cells = cells
    return nb


def clean(nb):
    """The notebook as the repository commits one: no outputs, no execution counts, no widget state."""
    nb = copy.deepcopy(nb)
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    return nb


_DOC_LINK = re.compile(r"\]\(\.\./docs/([A-Za-z0-9_.-]+)\.md(#[^)\s]*)?\)")


def rewrite_doc_links(nb, prefix: str):
    """A copy of ``nb`` whose Markdown links ``](../docs/X.md#a)`` point at the pack's page
    ``<prefix>X.html#a`` (the repository's docs/ is not in the pack; its pages are)."""
    nb = copy.deepcopy(nb)
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = _DOC_LINK.sub(lambda m: f"]({prefix}{m.group(1)}.html{m.group(2) or ''})", cell.source)
    return nb


_NAV_STYLE = ("<style>.sandbox-nav { font-family: system-ui, sans-serif; margin: 0.8em 1em; } "
              ".sandbox-nav a { margin-right: 1.2em; } @media print { .sandbox-nav { display: none; } }</style>")


def nav_bar(index: str, previous: tuple[str, str] | None, following: tuple[str, str] | None) -> str:
    """HTML: links to the index and to the previous and next pages ((href, title) or None)."""
    links = [f'<a href="{html.escape(index)}">↑ index</a>']
    if previous:
        links.append(f'<a href="{html.escape(previous[0])}" rel="prev">← {html.escape(previous[1])}</a>')
    if following:
        links.append(f'<a href="{html.escape(following[0])}" rel="next">{html.escape(following[1])} →</a>')
    return f'<nav class="sandbox-nav">{"".join(links)}</nav>'


def add_nav(page: Path, bar: str) -> None:
    text = page.read_text(encoding="utf-8")
    text = re.sub(r'<nav class="sandbox-nav">.*?</nav>', "", text, flags=re.DOTALL)  # written once
    if _NAV_STYLE not in text:
        text = text.replace("</head>", _NAV_STYLE + "</head>", 1)
    text = re.sub(r"(<body[^>]*>)", lambda m: m.group(1) + bar, text, count=1)
    text = text.replace("</body>", bar + "</body>", 1)
    atomic_write_text(page, text)


def page(title: str, body: str, style: str = "") -> str:
    return "\n".join(["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
                      f"<title>{html.escape(title)}</title>",
                      "<style>body { font-family: system-ui, sans-serif; max-width: 52em; margin: 2em auto; "
                      "padding: 0 1em; line-height: 1.45; } table { border-collapse: collapse; } "
                      "td, th { border: 1px solid; padding: 0.2em 0.5em; vertical-align: top; } "
                      f"pre {{ border: 1px dotted; padding: 0.6em; overflow-x: auto; }}{style}</style>",
                      "</head>", "<body>", body, "</body>", "</html>", ""])


def data_uri(path: Path) -> str | None:
    kind = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml"}.get(path.suffix.lower())
    if kind is None or not path.is_file():
        return None
    return f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


HANDOUT_QUESTION = ("Can a robot find its own base actions — the small set of motions a learner then "
                    "chooses from — without a task and without a reward? The paper's idea: an action "
                    "that changes the world shows itself by a sensor value never seen before. Keep the "
                    "wheel commands that came just before each new value, replay and recombine them, "
                    "and throw away those that stop paying off.")


def _last_frame(gif: Path) -> str | None:
    """The last frame of a GIF as a PNG data: URI (docs/teaching.md: the rule for the still)."""
    if not gif.is_file():
        return None
    from PIL import Image

    with Image.open(gif) as image:
        image.seek(getattr(image, "n_frames", 1) - 1)
        buffer = io.BytesIO()
        image.convert("RGB").save(buffer, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def handout_page(figures: Path, root: Path) -> str:
    """One printable A4 page: the question, Fig 3's loop, Fig 7, the last frame of the learning
    GIF (``gif_A_vs_random.gif``) and the verdict table of the current protocol (``voice``)."""
    from . import voice

    figures = Path(figures)
    pictures = []
    for name, caption in (("fig03_flowchart.png", "Fig 3: the loop — play a piece, look for a new s(t), "
                           "extract the 1 s before it, replay, judge, discard."),
                          ("fig07_cover_rate.png", "Fig 7: the share of the 729 sensor values found over "
                           "200 episodes, A, A′ and Random, 10 trials each."),
                          (None, "A (left) beside Random (right), same seed: the last frame of "
                           "gif_A_vs_random.gif. One minute of one seed; Fig 7 says which finds more.")):
        uri = data_uri(figures / name) if name else _last_frame(figures / "gif_A_vs_random.gif")
        if uri:
            pictures.append(f'<figure><img src="{uri}" alt=""><figcaption>{html.escape(caption)}</figcaption></figure>')
    claims_path = figures / "claims.json"
    table = ""
    if claims_path.is_file():
        claims = json.loads(claims_path.read_text())
        stage, source = voice.stage_of(claims)
        notes = {cid: voice.order_note(claims, cid) for cid in stage["verdicts"]}
        rows = "".join(f"<tr><td>{cid}</td><td>{html.escape(voice.PLAIN_CLAIMS[cid])}</td><td>"
                       f"{html.escape(voice.say(claims=claims, claim=cid).label)}{'*' if notes[cid] else ''}</td></tr>"
                       for cid in stage["verdicts"])
        starred = [f"{cid}: {note}." for cid, note in notes.items() if note]
        table = (f"<h2>The paper's seven claims, tested ({html.escape(source)})</h2><table><tr><th></th>"
                 f"<th>the paper says</th><th>verdict</th></tr>{rows}</table>"
                 + "".join(f'<p class="small">* {html.escape(line)}</p>' for line in starred))
    body = (f"<h1>Discovering base actions from undiscovered sensor values</h1>"
            f"<p><b>The question.</b> {html.escape(HANDOUT_QUESTION)}</p>"
            f'<div class="pictures">{"".join(pictures)}</div>{table}'
            "<p class=\"small\">Paper: Applied Sciences 2019, 9(1), 161. Verdicts: pre-registered "
            f"rules on {stage['trials'] if table else 30} fresh trials per configuration (notebook 09).</p>")
    style = (" @page { size: A4; margin: 10mm; } body { max-width: 190mm; margin: 0 auto; font-size: 9.5pt; "
             "line-height: 1.3; } h1 { font-size: 14pt; margin: 0 0 0.3em; } h2 { font-size: 11pt; margin: 0.4em 0 0.2em; } "
             ".pictures { display: grid; grid-template-columns: 1fr 1fr 1fr; gap: 3mm; } "
             "figure { margin: 0; } img { width: 100%; max-height: 62mm; object-fit: contain; } "
             "figcaption { font-size: 8pt; } table { font-size: 8.5pt; width: 100%; } .small { font-size: 8pt; }")
    return page("Handout — base-action sandbox", body, style)
