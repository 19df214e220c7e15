"""Notebooks outside JupyterLab.

Part 1, ``jupyter nbconvert --to html``: a notebook executed at small scale and exported with
nbconvert's HTMLExporter keeps its pictures in a page that needs no kernel: every PNG figure,
the GIF (HTML ``<img>``, since the HTML template leaves ``image/gif`` outputs out), the jshtml
animation with its frames and its control icons (inline SVG, no Font Awesome from a CDN) and a
static picture of each slider panel (its widget stays blank offline). Its maths, require.js
and widget-embed script still load from CDNs (a test below shows the checker finds them).

The run is tests/test_notebooks.py's, the same run (``notebook_runs``, tests/conftest.py):
``SANDBOX_SCALE=quick``, ``SANDBOX_FIGURES`` at the session's quick reproduction, nbclient with
its defaults, which store the widget state in the notebook (as ``jupyter nbconvert --execute`` does); the page is exported
with that state and without it (JupyterLab saves none by default).

Part 2, the course pack (``python -m sandbox export``, sandbox/export.py): pages that load
nothing from outside, their maths as MathML, checked on the pages, on every formula of every
notebook, in a headless Chromium with the network blocked (skipped where none is installed),
and the command's failures and bad options.
"""

import base64
import copy
import json
import re
from pathlib import Path

import nbformat
import pytest
from bs4 import BeautifulSoup
from nbconvert import HTMLExporter

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
WIDGET = "application/vnd.jupyter.widget-view+json"
# 01: an animation, Figs 4a, 4b, 5 and a panel; 03: a GIF of the base actions, Figs 2a, 2b,
# 3 and a panel. Each runs in a few seconds at quick scale.
EXPORTED = ("01_world_and_sensor.ipynb", "03_fragments_extraction_discard.ipynb")


@pytest.fixture(scope="module")
def executed(notebook_runs):
    """{name: the notebook run top to bottom at quick scale, outputs kept}: the session's runs
    (tests/conftest.py), the ones tests/test_notebooks.py checks; none may have raised."""
    runs = {name: notebook_runs[name] for name in EXPORTED}
    for name, nb in runs.items():
        raised = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
        assert not raised, f"{name}: {[f'{o.ename}: {o.evalue}' for o in raised]}"
    return runs


def export(nb, widget_state: bool) -> BeautifulSoup:
    nb = copy.deepcopy(nb)
    if not widget_state:
        nb.metadata.pop("widgets", None)
    html, _ = HTMLExporter().from_notebook_node(nb)
    return BeautifulSoup(html, "html.parser")


def outputs(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


def data_uri(src: str, mime: str) -> bytes:
    prefix = f"data:{mime};base64,"
    assert src.startswith(prefix), src[:40]
    return base64.b64decode(src[len(prefix):])


def images(soup, mime: str) -> list[bytes]:
    return [data_uri(img["src"], mime) for img in soup.find_all("img")
            if img.get("src", "").startswith(f"data:{mime};base64,")]


@pytest.fixture(scope="module", params=[True, False], ids=["widget-state", "no-widget-state"])
def pages(request, executed):
    return {name: export(nb, request.param) for name, nb in executed.items()}


def test_the_gif_is_in_the_page(pages):
    gifs = images(pages["03_fragments_extraction_discard.ipynb"], "image/gif")
    assert len(gifs) == 1, "notebook 03 showed no GIF of the base actions (U_I empty?)"
    assert gifs[0].startswith(b"GIF89a")


def test_the_animation_plays_from_the_page_alone(executed, pages):
    soup = pages["01_world_and_sensor.ipynb"]
    [player] = soup.find_all("div", class_="animation")
    output = str(player.find_parent("div", class_="jp-OutputArea-output"))
    assert "new Animation(" in output
    # the frames: every one embedded (quick scale: 200 steps, a frame every 20)
    assert output.count("data:image/png;base64,") == 10
    # the nine controls, each with an inline icon; nothing fetched from elsewhere
    buttons = player.find_all("button")
    assert len(buttons) == 9 and all(b.find("svg") is not None for b in buttons)
    assert not player.find_all("i")
    code = re.sub(r'data:image/png;base64,[^"]*', "", output).lower()  # the frames aside
    for remote in ("font-awesome", "fontawesome", "cdn", "http:", "https:", "<link", "url("):
        assert remote not in code
    assert all(tag["src"].startswith("data:") for tag in player.find_all(src=True))
    assert "font-awesome" not in str(soup).lower()


@pytest.mark.parametrize("name", EXPORTED)
def test_every_figure_is_in_the_page_the_panel_s_too(name, executed, pages):
    """Every PNG the notebook showed, and a picture of each live panel (whose widget is blank
    offline) with its status line."""
    page = pages[name]
    shown = set(images(page, "image/png"))
    figures = [base64.b64decode(o["data"]["image/png"]) for o in outputs(executed[name])
               if "image/png" in o.get("data", {})]
    assert len(figures) >= 4
    for png in figures:
        assert png.startswith(b"\x89PNG")
        assert png in shown
    panels = [o for o in outputs(executed[name]) if WIDGET in o.get("data", {})]
    snapshots = page.find_all("div", class_="sandbox-panel-snapshot")
    assert len(panels) == len(snapshots) == 1
    [img] = snapshots[0].find_all("img")
    png = data_uri(img["src"], "image/png")
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    assert "final r" in snapshots[0].get_text()  # the panel's status line under its figure


def test_the_downstream_panel_also_sends_a_picture_first(monkeypatch):
    import IPython.display
    import ipywidgets

    from sandbox.studies.transfer.sensor_panel import DownstreamPanel

    panel = DownstreamPanel([], autorun=False)
    panel.image.value = b"\x89PNG\r\n\x1a\n fake"
    panel.table.value = "<pre>| set | return |</pre>"
    calls = []
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: calls.append((obj, kw)))
    panel._ipython_display_()
    (picture, kw), (live, _) = calls
    assert kw == {"raw": True} and base64.b64decode(picture["image/png"]) == panel.image.value
    assert "sandbox-panel-snapshot" in picture["text/html"]
    assert "<pre>| set | return |</pre>" in picture["text/html"]
    assert isinstance(live, ipywidgets.VBox) and live.children[1] is panel.widget


# --------------------------------------------------------------------------- part 2: the course pack

from sandbox.cli import main  # noqa: E402
from sandbox.export import (CoursePageExporter, describe_notebook, markdown_to_html,  # noqa: E402
                            plan_export, run_export, tex_to_mathml, UnconvertedMath)

# 02: eq 14 displayed (a sum, \left( \right)), inline maths, an animation; 04: eq 20 (a fraction)
# and the Markdown table a cell prints ("final $r_s$ of A").
PACKED = ("02_random_motion.ipynb", "04_cover_rate.ipynb")
# what a page may load: an attribute of these tags that fetches something
LOADS = {"script": ("src",), "link": ("href",), "img": ("src", "srcset"), "iframe": ("src",),
         "frame": ("src",), "source": ("src", "srcset"), "audio": ("src",), "video": ("src", "poster"),
         "track": ("src",), "embed": ("src",), "object": ("data",), "input": ("src",),
         "image": ("href", "xlink:href"), "use": ("href", "xlink:href")}
CSS_URL = re.compile(r"url\(\s*['\"]?([^'\")]*)", re.IGNORECASE)
# in scripts: an address other than an XML namespace (SVG, MathML, XLink are names, not loads)
SCRIPT_URL = re.compile(r"(?:https?:)?//(?!www\.w3\.org/)[A-Za-z0-9.-]+\.[A-Za-z]{2,}", re.IGNORECASE)
FORMULA = re.compile(r"\$\$.+?\$\$|(?<![$\\])\$[^$\n]+?\$|\\\(.+?\\\)|\\\[.+?\\\]", re.DOTALL)


def external_loads(soup: BeautifulSoup) -> list[str]:
    """Everything the page would fetch: a loading attribute that is not a data: URI (or an
    in-page #fragment), a stylesheet @import or url() elsewhere, an address inside a script."""
    found = []
    for tag, attributes in LOADS.items():
        for element in soup.find_all(tag):
            for name in attributes:
                value = (element.get(name) or "").strip()
                if value and not value.startswith(("data:", "#")):
                    found.append(f"<{tag} {name}={value[:60]}>")
    styles = [s.get_text() for s in soup.find_all("style")] + [e["style"] for e in soup.find_all(style=True)]
    for css in styles:
        found += [f"@import in a style" for _ in re.finditer(r"@import", css, re.IGNORECASE)]
        found += [f"url({u[:60]})" for u in CSS_URL.findall(css) if not u.strip().startswith(("data:", "#"))]
    for script in soup.find_all("script"):
        found += [f"<script> {u}" for u in SCRIPT_URL.findall(script.get_text())]
    return found


def visible_text(soup: BeautifulSoup) -> str:
    """The page's text a reader sees as prose: scripts, styles, code and MathML left out."""
    soup = copy.copy(soup)
    for element in soup(["script", "style", "pre", "code", "math"]):
        element.decompose()
    return soup.get_text(" ")


@pytest.fixture(scope="module")
def pack(quick_reproduction, notebook_runs, tmp_path_factory):
    """(plan, results, {name: page}) of ``run_export`` on PACKED at quick scale. Each notebook's
    run is the session's (tests/conftest.py runs it as ``export.execute`` would: the same scale,
    figures and folder, checked here); what the export does with it is the export's own.
    ``export.execute`` itself, on real kernels, is checked below (a failing notebook) and in
    tests/test_interrupts.py (a stopped export, unreadable notebooks)."""
    from sandbox import export

    out = tmp_path_factory.mktemp("course-pack")
    plan = plan_export("quick", out, names=PACKED, figures=quick_reproduction.out)
    asked = []

    def shared_run(path, asked_plan):
        assert asked_plan is plan and path.parent.resolve() == NOTEBOOKS
        assert notebook_runs.env["SANDBOX_SCALE"] == plan.scale  # export.execute's SANDBOX_SCALE
        assert Path(notebook_runs.env["SANDBOX_FIGURES"]).resolve() == plan.figures
        asked.append(path.name)
        nb = notebook_runs[path.name]
        raised = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
        return nb, (f"{path.name}: {raised[0].ename}" if raised else None)

    mp = pytest.MonkeyPatch()
    mp.setattr(export, "execute", shared_run)
    try:
        lines = []
        results = run_export(plan, report=lines.append)
    finally:
        mp.undo()
    assert asked == list(PACKED)
    pages = {p.name: BeautifulSoup(p.read_text(encoding="utf-8"), "html.parser") for p in sorted(out.glob("*.html"))}
    return plan, results, pages, lines


def test_the_pack_has_a_page_per_notebook_and_an_index(pack):
    plan, results, pages, lines = pack
    assert [r.failure for r in results] == [None, None]
    assert sorted(pages) == ["02_random_motion.html", "04_cover_rate.html", "handout.html", "index.html",
                             "worksheet.html"]
    index = pages["index.html"]
    links = [a["href"] for a in index.find("ol").find_all("a")]
    assert links == ["02_random_motion.html", "04_cover_rate.html"]
    text = " ".join(index.get_text().split())
    assert "How many different sensor values has the robot produced so far?" in text  # 04's first sentence
    assert "A random number per step makes a robot jitter on the spot." in text       # 02's
    # where it wrote (absolute) and one line per notebook with its time
    assert lines[0] == f"exporting 2 notebooks at scale quick into {plan.out}" and plan.out.is_absolute()
    assert [ln.split()[0] for ln in lines[1:3]] == list(PACKED)
    assert all(re.search(r"\d+\.\d s$", ln) for ln in lines[1:3])
    assert lines[-1].startswith(f"wrote 2 pages and index.html to {plan.out} in ")


def test_the_pages_load_nothing_from_outside(pack):
    _, _, pages, _ = pack
    for name, soup in pages.items():
        assert external_loads(soup) == [], name
    assert pages["02_random_motion.html"].find("div", class_="animation") is not None
    for name, soup in pages.items():  # no dead widget: neither its script nor its "VBox(children=…)"
        assert not soup.find_all("script", type=re.compile("widget")), name
        assert "Box(children=" not in soup.get_text(), name
    assert pages["04_cover_rate.html"].find("div", class_="sandbox-panel-snapshot") is not None


def test_the_checker_finds_what_a_plain_nbconvert_page_loads(executed):
    """nbconvert's own page (part 1) fetches require.js and MathJax from CDNs, and the widget
    manager when the widget state is saved: the checker sees each; the course page, none."""
    name = "03_fragments_extraction_discard.ipynb"
    plain = " ".join(external_loads(export(executed[name], widget_state=True)))
    assert "require" in plain and "mathjax" in plain.lower() and "unpkg.com" in plain
    ours = BeautifulSoup(CoursePageExporter().page(executed[name], "03"), "html.parser")
    assert external_loads(ours) == []
    bad = BeautifulSoup("<style>@import url(http://x.org/a.css); p { background: url(b.png) }</style>"
                        "<link rel=stylesheet href=https://x.org/s.css><img src=//x.org/a.png>"
                        "<iframe src=page.html></iframe><script>fetch('https://x.org/f')</script>", "html.parser")
    assert len(external_loads(bad)) == 7


def test_the_maths_became_mathml(pack, executed):
    _, _, pages, _ = pack
    cover = pages["04_cover_rate.html"]
    cells = [td for td in cover.find_all(["td", "th"]) if re.fullmatch(r"final\s*rs\s*of A.*", " ".join(td.get_text().split()))]
    assert cells and all(td.find("math") is not None for td in cells)  # "final $r_s$ of A: mean ± std"
    [eq20] = [m for m in cover.find_all("math", display="block") if m.find("mfrac")]
    assert [m.get_text() for m in eq20.find("mfrac").find_all("mrow", recursive=False)] == ["nd", "nbin"]
    eq14 = pages["02_random_motion.html"].find_all("math", display="block")
    assert len(eq14) == 1 and eq14[0].find("munderover") is not None
    ours = BeautifulSoup(CoursePageExporter().page(executed["03_fragments_extraction_discard.ipynb"], "03"),
                         "html.parser")
    for soup in (*pages.values(), ours):
        text = visible_text(soup)
        assert "$" not in text and "\\(" not in text and "\\[" not in text, re.findall(r".{20}[$\\].{20}", text)
        assert not soup.find_all("code", class_="sandbox-raw-math")


def test_every_formula_of_every_notebook_converts():
    """Each Markdown cell of every notebook: one <math> per formula (counted here by its own
    pattern), none left as TeX, no $ or \\( in the prose around them."""
    total = 0
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.cell_type != "markdown":
                continue
            left = []
            soup = BeautifulSoup(markdown_to_html(cell.source, left), "html.parser")
            code_spans = "".join(re.findall(r"`[^`]*`", cell.source))
            expected = len(FORMULA.findall(cell.source)) - len(FORMULA.findall(code_spans))
            assert left == [] and len(soup.find_all("math")) == expected, (path.name, cell.source[:80])
            assert "$" not in visible_text(soup), (path.name, cell.source[:80])
            total += expected
    assert total >= 20  # today: the eqs of 02-05 and section 2's symbols in 03


def test_every_delimiter_and_what_is_no_formula():
    left = []
    soup = BeautifulSoup(markdown_to_html(
        "a $x_1$ b \\(y^2\\) c `$code$` d \\$5 and \\$6\n\n$$\\frac{a}{b}$$\n\n\\[z\\]\n\n"
        "\\begin{equation}e = 1\\end{equation}\n\n| r | final $r_s$ |\n|---|---|\n| 1 | 2 |", left),
        "html.parser")
    maths = soup.find_all("math")
    assert [m["display"] for m in maths] == ["inline", "inline", "block", "block", "block", "inline"]
    assert maths[0].find("msub") is not None and maths[1].find("msup") is not None
    assert soup.find("code").get_text() == "$code$" and "$5 and $6" in soup.get_text()
    assert soup.find_all("th")[1].find("math") is not None and left == []


def test_a_formula_that_cannot_be_converted_is_named_and_kept_as_tex():
    with pytest.raises(UnconvertedMath, match=r"\\unknowncommand"):
        tex_to_mathml("\\unknowncommand x")
    left = []
    soup = BeautifulSoup(markdown_to_html("see $\\unknowncommand x$ here", left), "html.parser")
    assert len(left) == 1 and "\\unknowncommand" in left[0]
    assert soup.find("code", class_="sandbox-raw-math").get_text() == "\\unknowncommand x"


def test_the_first_heading_and_sentence_describe_a_notebook():
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
        "# 07 — The time interval\n\nThe heat maps so far used t′ = 50 steps, the same as l_u.\n"
        "The paper redraws Fig 8a.")])
    assert describe_notebook(nb) == ("07 — The time interval",
                                     "The heat maps so far used t′ = 50 steps, the same as l_u.")


def _repo(tmp_path, cells: dict[str, list[str]]):
    """A repository of its own: pyproject.toml, figures/ and notebooks/NAME of code cells."""
    (tmp_path / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    (tmp_path / "figures").mkdir()
    (tmp_path / "notebooks").mkdir()
    for name, sources in cells.items():
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(f"# {name}\n\nIt is {name}.")]
                                     + [nbformat.v4.new_code_cell(s) for s in sources])
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nbformat.write(nb, tmp_path / "notebooks" / name)
    return tmp_path


def test_a_notebook_that_fails_is_named_with_its_cell_and_the_others_are_kept(tmp_path, capsys, monkeypatch):
    root = _repo(tmp_path, {"a_fine.ipynb": ["import os\nprint(os.environ['SANDBOX_SCALE'])"],
                            "b_broken.ipynb": ["x = 1", "1 / 0  # breaks", "y = 2"]})
    out = root / "runs" / "course-pack"
    out.mkdir(parents=True)
    (out / "b_broken.html").write_text("an old page")  # from an earlier export: must not stay
    (out / "teacher").mkdir()
    (out / "teacher" / "b_broken.html").write_text("an old teacher page")
    monkeypatch.chdir(root)
    assert main(["export", "--scale", "quick"]) == 1
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert err[0] == ("sandbox export: b_broken.ipynb: cell 3 of 4 failed (ZeroDivisionError: "
                      "division by zero) [1 / 0  # breaks]")
    assert err[1] == f"sandbox export: 1 of 2 notebooks failed; the other pages and index.html are in {out}"
    assert sorted(p.name for p in out.iterdir()) == ["a_fine.html", "docs", "handout.html", "index.html",
                                                     "notebooks", "teacher", "worksheet.html"]
    assert sorted(p.name for p in (out / "teacher").iterdir()) == ["a_fine.html", "index.html", "notebooks"]
    page = BeautifulSoup((out / "a_fine.html").read_text(encoding="utf-8"), "html.parser")
    assert "quick" in [" ".join(pre.get_text().split()) for pre in page.find_all("pre")]  # the kernel's scale
    assert "b_broken.ipynb: cell 3 of 4 failed" in (out / "index.html").read_text(encoding="utf-8")
    assert f"into {out}" in captured.out


@pytest.mark.parametrize("args, must_name", [
    (["--scale", "full"], "--scale"),
    (["--out", "figures/pack"], "--out"),
    (["--out", "figures"], "--out"),
    (["--out", "blocked/pack"], "--out"),
    (["--out", ""], "--out"),
])
def test_bad_options_are_one_line_exit_2_and_create_nothing(tmp_path, capsys, monkeypatch, args, must_name):
    root = _repo(tmp_path, {"a.ipynb": ["x = 1"]})
    (root / "blocked").write_text("a file in the way")
    monkeypatch.chdir(root)
    before = sorted(p.relative_to(root) for p in root.rglob("*"))
    with pytest.raises(SystemExit) as stop:  # argparse's own refusals exit; the others return 2
        raise SystemExit(main(["export", *args]))
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and must_name in err and "Traceback" not in err
    assert sorted(p.relative_to(root) for p in root.rglob("*")) == before


BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
# Headless, the network closed (every host name unresolvable, every connection sent to a port
# nothing listens on), no background traffic of its own (docs/course_pack.md).
OFFLINE_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9")
# Appended to a copy of a page: once it has loaded, where the browser laid out its maths.
PROBE = """<script>
window.addEventListener("load", () => {
  const box = e => e.getBoundingClientRect();
  const maths = [...document.querySelectorAll("math")];
  const result = {maths: maths.length,
    laid_out: maths.filter(m => box(m).width > 0 && box(m).height > 0).length,
    fractions: [...document.querySelectorAll("mfrac")].map(f => [box(f.children[0]).bottom, box(f.children[1]).top]),
    subscripts: [...document.querySelectorAll("msub")].map(s => [box(s.children[0]).top, box(s.children[1]).top])};
  const pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify(result);
  document.body.appendChild(pre);
});
</script>"""


def test_a_browser_with_no_network_typesets_the_maths(pack, tmp_path):
    """Chromium, offline, lays every <math> out with a size, stacks each fraction's numerator
    above its denominator and sets each subscript below its base: raw TeX, or MathML shown as
    text, has none of these."""
    import json
    import shutil
    import subprocess

    browser = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
    if browser is None:
        pytest.skip("no Chromium installed (apt-get install chromium)")
    plan, _, pages, _ = pack
    for name in ("02_random_motion.html", "04_cover_rate.html"):
        probed = tmp_path / name
        probed.write_text((plan.out / name).read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"),
                          encoding="utf-8")
        dom = subprocess.run([browser, *OFFLINE_FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                              "--virtual-time-budget=10000", "--dump-dom", probed.as_uri()],
                             capture_output=True, encoding="utf-8", timeout=120).stdout
        [found] = re.findall(r'<pre id="probe">(.*?)</pre>', dom)
        result = json.loads(found.replace("&quot;", '"'))
        assert result["maths"] == len(pages[name].find_all("math")) > 0
        assert result["laid_out"] == result["maths"]
        assert all(num_bottom <= den_top + 0.5 for num_bottom, den_top in result["fractions"])
        assert all(sub_top > base_top for base_top, sub_top in result["subscripts"])
    assert len(result["fractions"]) >= 1 and len(result["subscripts"]) >= 1  # 04: eq 20, r_s


# --------------------------------------------------------------------------- part 3: student and teacher copies

def _words(text: str) -> str:
    return " ".join(text.split())


@pytest.fixture(scope="module")
def pack_answers(quick_reproduction):
    """Every answer of PACKED's tasks, computed as the exported notebooks computed them."""
    from sandbox import lessons
    from sandbox.notebook import notebook_scale

    scale = notebook_scale({"SANDBOX_SCALE": "quick", "SANDBOX_FIGURES": str(quick_reproduction.out)})
    return {t: lessons.answer(t, scale) for t in lessons.TASKS if t[:2] in {n[:2] for n in PACKED}}


def test_a_student_copy_holds_no_answer_text(pack, pack_answers):
    """Every line of every answer of 02 and 04 is absent from the student page, the student
    notebook and the worksheet, and present in the teacher page (so the check can fail); the
    teacher page adds each task's note with its misconceptions."""
    from sandbox import lessons

    plan, _, pages, _ = pack
    lines = lessons.answer_strings(pack_answers.values())
    assert len(lines) >= 10
    worksheet = _words(pages["worksheet.html"].get_text(" "))
    for name in PACKED:
        stem = name.removesuffix(".ipynb")
        student = _words(pages[f"{stem}.html"].get_text(" "))
        notebook = (plan.out / "notebooks" / name).read_text(encoding="utf-8")
        teacher = _words(BeautifulSoup((plan.out / "teacher" / f"{stem}.html").read_text(encoding="utf-8"),
                                       "html.parser").get_text(" "))
        mine = [line for t, a in pack_answers.items() if t.startswith(stem[:2]) for line in a.lines]
        for line in mine:
            assert _words(line) not in student, (name, line)
            assert _words(line) not in worksheet, line
            assert json.dumps(line)[1:-1] not in notebook and line not in notebook, line
            assert _words(line) in teacher, (name, line)
        assert "Answer to task" not in student and "lessons.answer(" not in notebook
        assert "Misconceptions to expect" in teacher and "Misconceptions" not in student
        nb = nbformat.reads(notebook, as_version=4)
        assert all(c.outputs == [] for c in nb.cells if c.cell_type == "code")
        assert not [c for c in nb.cells if "answer" in c.get("metadata", {}).get("tags", [])]


def test_the_teacher_notebook_carries_nbgrader_metadata(pack):
    plan, _, _, _ = pack
    nb = nbformat.read(plan.out / "teacher" / "notebooks" / "04_cover_rate.ipynb", as_version=4)
    graded = [c.metadata["nbgrader"] for c in nb.cells if "nbgrader" in c.metadata]
    predictions = [g for g in graded if g["solution"]]
    hidden = [c for c in nb.cells if "nbgrader" in c.metadata and not c.metadata["nbgrader"]["solution"]]
    assert len(predictions) == len(hidden) == 4 and all(g["points"] == 1 for g in predictions)
    assert all(c.source.startswith("### BEGIN HIDDEN TESTS\n") and "lessons.answer(" in c.source for c in hidden)
    assert len({g["grade_id"] for g in graded}) == len(graded)


def test_pages_link_back_and_next(pack):
    """Each page of each copy: an index link, the previous and next pages in the pack's order."""
    plan, _, pages, _ = pack
    for folder in (plan.out, plan.out / "teacher"):
        soups = {n: BeautifulSoup((folder / f"{n.removesuffix('.ipynb')}.html").read_text(encoding="utf-8"),
                                  "html.parser") for n in PACKED}
        first, second = (soups[n] for n in PACKED)
        for soup in (first, second):
            navs = soup.find_all("nav", class_="sandbox-nav")
            assert len(navs) == 2  # top and bottom
            assert navs[0].find("a")["href"] == "index.html"
        assert first.find("a", rel="next")["href"] == "04_cover_rate.html" and first.find("a", rel="prev") is None
        assert second.find("a", rel="prev")["href"] == "02_random_motion.html" and second.find("a", rel="next") is None
        assert (folder / "index.html").exists()


def test_the_pack_names_no_folder_of_the_exporting_machine(pack, quick_reproduction):
    plan, _, _, _ = pack
    machine = {str(plan.root), str(plan.out), str(quick_reproduction.out), str(Path.home())}
    for path in plan.out.rglob("*"):
        if path.suffix in (".html", ".ipynb"):
            text = path.read_text(encoding="utf-8")
            for folder in machine:
                assert folder not in text, (path.relative_to(plan.out), folder)


def test_doc_links_point_at_pages_of_the_pack(pack, tmp_path):
    """``../docs/X.md`` in a notebook becomes the pack's ``docs/X.html``; every docs page of the
    pack exists and its links to other files of the pack resolve."""
    from sandbox.export import rewrite_doc_links

    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(
        "see [docs/transfer.md](../docs/transfer.md), [a part](../docs/actions.md#groups) and [x](other.md)")])
    assert rewrite_doc_links(nb, "docs/").cells[0].source == (
        "see [docs/transfer.md](docs/transfer.html), [a part](docs/actions.html#groups) and [x](other.md)")
    assert rewrite_doc_links(nb, "../docs/").cells[0].source.count("](../docs/") == 2
    plan, _, _, _ = pack
    docs = sorted((plan.root / "docs").glob("*.md"))
    assert sorted(p.stem for p in (plan.out / "docs").glob("*.html")) == [d.stem for d in docs]
    for page in (plan.out / "docs").glob("*.html"):
        soup = BeautifulSoup(page.read_text(encoding="utf-8"), "html.parser")
        assert external_loads(soup) == [], page.name
        for a in soup.find_all("a", href=True):
            href = a["href"].split("#")[0]
            if href and not re.match(r"[a-z]+:", href):
                assert (page.parent / href).exists(), (page.name, a["href"])


def test_the_handout_fits_its_parts_and_the_still_is_the_last_frame(pack, quick_reproduction):
    """The question, Fig 3, Fig 7, the learning GIF's last frame (docs/teaching.md's rule) and
    the seven verdicts, on a page set for A4."""
    import io

    from PIL import Image

    plan, _, pages, _ = pack
    soup = pages["handout.html"]
    images = [img["src"] for img in soup.find_all("img")]
    figures = quick_reproduction.out
    for name in ("fig03_flowchart.png", "fig07_cover_rate.png"):
        if (figures / name).exists():
            assert data_uri(images.pop(0), "image/png") == (figures / name).read_bytes()
    gif = figures / "gif_A_vs_random.gif"
    if gif.exists():
        with Image.open(gif) as g:
            g.seek(g.n_frames - 1)
            last = g.convert("RGB")
        shown = Image.open(io.BytesIO(data_uri(images.pop(0), "image/png")))
        assert shown.size == last.size and shown.tobytes() == last.tobytes()
    rows = soup.find("table").find_all("tr")[1:]
    assert [r.find("td").get_text() for r in rows] == [f"C{k}" for k in range(1, 8)]
    assert "size: A4" in soup.find("style").get_text() and "The question." in soup.get_text()
