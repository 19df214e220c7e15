"""The rules of the house (the floors of ``sandbox/__init__.py``; docs/decisions.md, "The
code's layout"), checked on the source with ``ast``.

- Floors: no module of ``sandbox/`` imports a module of a higher floor; ``world`` and the
  algorithm's rooms (``algorithm``, ``params``, ``readings``, ``fragments``) never import each
  other. Every import counts: at the top, inside a function (deferred) and under ``if
  TYPE_CHECKING:``.
- No import cycle, between modules (a package's ``__init__`` runs before its modules) or
  between rooms; a deferred import goes down a floor, never along its own.
- ``algorithm.py`` never imports pymunk, matplotlib or ``world.py``: it is imported, and
  ``tests/test_algorithm.py`` is run, in a fresh process where both libraries cannot be imported.
- Sizes: no module over 550 lines (``algorithm.py``: 480, the whole of section 2 with its input checks, to read), no function over 70 lines (argument
  parsers aside), no module docstring over 30 lines.
- The time step 0.02 s is written only in ``limits.py`` (``DT``, read by world and algorithm).

- Only ``episodes`` and ``experiment`` build both a World and an Explorer; plots and render
  never step a world; no colour is written outside the palette (``style.py``,
  ``render/palette.py``): no hex string, no colour name or grey level given to a colour argument.

An exception goes into the allowlist of its rule, with its reason (one today: a deferred import
that keeps matplotlib out). Each test fails on a breach not listed, and also on a listed breach
that is gone.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import textwrap
from collections import Counter
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "sandbox"

# --------------------------------------------------------------------------- floors

# sandbox/__init__.py, bottom up. A subpackage (sandbox/plots/, sandbox/render/, sandbox/studies/transfer/)
# is on the floor of its name; its modules may import each other.
FLOORS = (
    ("world", "algorithm", "files"),
    ("experiment", "episodes"),
    ("analysis", "store", "render", "effects"),
    ("style", "plots"),
    ("reproduce", "sweep", "gifs", "widgets", "notebook"),
    # the studies shelf (sandbox/studies/): above the whole paper's wing, below the front doors
    ("studies", "studies.actions", "studies.tasks", "studies.env", "studies.protocols",
     "studies.slider_grid_maker"),
    ("studies.gym", "studies.protocol3"),
    ("studies.transfer",),
    ("bench",),
    ("cli", "parser"),
)
# Modules the floors above do not name, placed by what they are and what they import.
PLACED = {
    "__init__": 0,        # the package itself: importing any module runs it first (imports nothing)
    "limits": 0,          # input bounds, their checks and the time step DT; standard library only
    "params": 0,          # Table 1 and the presets (ExplorerParams): limits and readings only
    "readings": 0,        # the open points' alternatives as named strategies: numpy only
    "fragments": 0,       # eqs 1-13 and the fragment types the explorer hands out: numpy only
    "manifest": 0,        # MANIFEST.json guard, default folders by scale; imports files and scales only
    "scales": 0,          # the one scale table type, its lookup, listing and to_dict: limits only
    "workers": 0,         # local worker processes; standard library only
    "locks": 0,           # lock files of a results folder: files only
    "verdicts": 2,        # the claims' decision rules (tests, verdicts): numpy only, with analysis
    "bootstrap": 2,       # bootstrap intervals, p-values and Holm under verdicts: numpy only
    "intervals": 2,       # t intervals for few trials and the normal quantile: numpy only
    "motion": 2,          # eq 21 and the heat-map grid, under analysis: numpy only
    "claims": 2,          # the seven claims as tests: reads analysis, motion and verdicts
    "records": 2,         # the one record format of the stores and its read-only reader: no lock, no worker
    "voice": 3,           # the one voice of every verdict in words: verdicts, bootstrap and style's symbols
    "claims_tables": 4,   # the claims' Markdown tables for notebook 09: reads voice, with notebook
    "lessons": 4,         # the answers of the notebooks' student tasks: with notebook, reads voice
    "slider_grid": 3,     # the stored r_r x l_u grid, read (the panels' half): voice, files, experiment; no sweep
    "export": 8,          # the course pack: runs the notebooks (reads notebook's repo root); under cli
    "__main__": 9,        # ``python -m sandbox``: with cli
}
# The paper's wing: every floor below the studies shelf.
WING_TOP = 4
FLOOR_OF = {name: level for level, names in enumerate(FLOORS) for name in names} | PLACED

# Same-floor imports that are forbidden anyway (the house: "world.py never imports algorithm.py;
# algorithm.py never imports ... world.py").
# The algorithm's own rooms (params, readings, fragments) keep to the same rule.
ALGORITHM_ROOMS = ("algorithm", "params", "readings", "fragments")
FORBIDDEN = {pair for name in ALGORITHM_ROOMS for pair in (("world", name), (name, "world"))}

# (importer, imported) -> reason. Imports that go up a floor today.
UPWARD_ALLOWED: dict[tuple[str, str], str] = {}


def modules(package: Path = PACKAGE) -> list[Path]:
    """Every module of the package, subpackages included."""
    return sorted(p for p in package.rglob("*.py") if "__pycache__" not in p.parts)


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def room(path: Path, package: Path = PACKAGE) -> str:
    """The floor-map name of a module: ``sandbox/plots/cover.py`` -> ``plots``; on the studies
    shelf one level deeper: ``sandbox/studies/transfer/env.py`` -> ``studies.transfer``."""
    parts = path.relative_to(package).with_suffix("").parts
    if parts[0] == "studies" and len(parts) > 1 and parts[1] != "__init__":
        return f"studies.{parts[1]}"
    return parts[0]


def module_name(path: Path, package: Path = PACKAGE) -> str:
    """The dotted name of a module: ``sandbox/plots/cover.py`` -> ``sandbox.plots.cover``,
    ``sandbox/plots/__init__.py`` -> ``sandbox.plots``."""
    parts = ("sandbox",) + path.relative_to(package).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


class Import(NamedTuple):
    line: int
    target: str  # the sandbox module it loads, dotted: "sandbox.plots.cover", "sandbox"
    deferred: bool  # inside a function, or under ``if TYPE_CHECKING:``: not run on import


def _type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def import_sites(path: Path, package: Path = PACKAGE) -> list[Import]:
    """Every import of a sandbox module in ``path``, at any depth: ``from .x import``, ``from
    ..x import``, ``from . import x``, ``import sandbox.x``, ``from sandbox.x import``; one
    per name when a name imported is itself a module (``from .plots import cover``)."""
    known = {module_name(p, package) for p in modules(package)}
    rooms = {room(p, package) for p in modules(package)} | set(FLOOR_OF)
    parts = ("sandbox",) + path.relative_to(package).with_suffix("").parts
    parent = parts[:-1]  # the package a relative import starts from
    found = []

    def targets(node) -> list[str]:
        if isinstance(node, ast.Import):
            return [a.name for a in node.names]
        base = (list(parent[:len(parent) - (node.level - 1)]) if node.level
                else (node.module or "").split("."))
        if node.level and node.module:
            base += node.module.split(".")
        base = ".".join(base)
        return [f"{base}.{a.name}" if f"{base}.{a.name}" in known
                or (base == "sandbox" and a.name in rooms) else base for a in node.names]

    def visit(node, deferred: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                found.extend(Import(child.lineno, t, deferred) for t in targets(child)
                             if t.split(".")[0] == "sandbox")
            if isinstance(child, ast.If) and _type_checking(child.test):
                for inner in child.body:
                    visit(ast.Module(body=[inner], type_ignores=[]), True)
                for inner in child.orelse:
                    visit(ast.Module(body=[inner], type_ignores=[]), deferred)
                continue
            visit(child, deferred or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef,
                                                        ast.Lambda)))

    visit(_parse(path), False)
    return sorted(found)


def _parse(path: Path) -> ast.Module:
    return ast.parse(path.read_text(), filename=str(path))


def room_of(target: str) -> str:
    """The room of a dotted sandbox module: ``sandbox.plots.cover`` -> ``plots``; ``sandbox``
    itself is the room ``__init__``."""
    parts = target.split(".")
    if len(parts) > 2 and parts[1] == "studies":
        return f"studies.{parts[2]}"
    return parts[1] if len(parts) > 1 else "__init__"


def sandbox_imports(path: Path, package: Path = PACKAGE) -> list[tuple[int, str]]:
    """(line, room) of every import of a sandbox module in ``path``, at any depth (inside
    functions and under ``if TYPE_CHECKING:`` too)."""
    return sorted((i.line, room_of(i.target)) for i in import_sites(path, package))


def test_every_module_is_on_a_floor():
    unplaced = sorted({rel(p) for p in modules() if room(p) not in FLOOR_OF})
    assert not unplaced, (f"{unplaced}: on no floor. Place each module in FLOORS (a room of "
                          f"sandbox/__init__.py) or in PLACED in tests/test_house_rules.py, with a comment "
                          f"saying why it belongs on that floor")


def test_the_import_resolver_sees_relative_absolute_and_nested_imports(tmp_path):
    """The resolver itself, on a package made for it: without it the floor test could pass on
    anything."""
    package = tmp_path / "sandbox"
    (package / "plots").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text(
        "import os\nfrom . import plots\nfrom .world import W\nimport sandbox.files\n"
        "from sandbox import __version__\nfrom sandbox.experiment import run\n"
        "def f():\n    from .widgets import panel\n")
    (package / "plots" / "__init__.py").write_text("from .cover import fig\n")
    (package / "plots" / "cover.py").write_text(
        "from ..analysis import q\nfrom .common import c\nfrom .. import render\n"
        "from numpy import array\n")
    assert sandbox_imports(package / "a.py", package) == [
        (2, "plots"), (3, "world"), (4, "files"), (5, "__init__"), (6, "experiment"),
        (8, "widgets")]
    assert sandbox_imports(package / "plots" / "__init__.py", package) == [(1, "plots")]
    assert sandbox_imports(package / "plots" / "cover.py", package) == [
        (1, "analysis"), (2, "plots"), (3, "render")]
    assert room(package / "plots" / "cover.py", package) == "plots"


def test_nothing_imports_upward():
    seen, breaches, unknown = set(), [], []
    for path in modules():
        here = room(path)
        if here not in FLOOR_OF:
            continue  # test_every_module_is_on_a_floor names it
        for line, there in sandbox_imports(path):
            if there not in FLOOR_OF:
                unknown.append(f"{rel(path)}:{line} imports sandbox.{there}, which is on no floor")
                continue
            if FLOOR_OF[there] > FLOOR_OF[here] or (here, there) in FORBIDDEN:
                seen.add((here, there))
                if (here, there) not in UPWARD_ALLOWED:
                    breaches.append(f"{rel(path)}:{line}: {here} (floor {FLOOR_OF[here]}) imports "
                                    f"{there} (floor {FLOOR_OF[there]})")
    assert not unknown, "\n".join(unknown)
    assert not breaches, "imports upward (the floors of sandbox/__init__.py):\n" + "\n".join(breaches)
    gone = sorted(set(UPWARD_ALLOWED) - seen)
    assert not gone, f"no longer imported upward, delete from UPWARD_ALLOWED: {gone}"


def test_the_paper_wing_imports_nothing_of_the_studies_shelf():
    """The paper's wing (every floor up to ``WING_TOP``: world, algorithm, trial loop, eqs
    20-21, plots, render, panels, notebook helpers) reads without the studies shelf: no
    import of ``sandbox.studies``, deferred ones included."""
    found = [f"{rel(path)}:{site.line} imports {site.target}"
             for path in modules() if FLOOR_OF.get(room(path), WING_TOP + 1) <= WING_TOP
             for site in import_sites(path) if room_of(site.target).startswith("studies")]
    assert not found, "the paper's wing imports the studies shelf:\n" + "\n".join(found)
    wing = [room(p) for p in modules() if FLOOR_OF.get(room(p), WING_TOP + 1) <= WING_TOP]
    assert {"world", "algorithm", "episodes", "analysis", "plots", "widgets"} <= set(wing)


def test_the_package_init_imports_no_floor():
    """``import sandbox.algorithm`` runs ``sandbox/__init__.py`` first: it must pull in nothing
    (not even the bottom floor: ``world`` would bring pymunk to every user of the algorithm)."""
    assert sandbox_imports(PACKAGE / "__init__.py") == []


# --------------------------------------------------------------------------- cycles

# An import that does not run when its module loads (inside a function, or under ``if
# TYPE_CHECKING:``) is a dependency all the same: it counts in every rule below. A deferred
# import may keep a heavy library out of a light command (the CLI's parser, the benchmark's
# panels), so it goes down a floor; a deferred import on its own floor is how a cycle hides
# (issue 17: episodes <-> experiment and downstream.comparison <-> plots.learning).
# (importer room, imported room) -> reason.
DEFERRED_SAME_FLOOR_ALLOWED: dict[tuple[str, str], str] = {}


def import_graph(package: Path = PACKAGE) -> dict[str, dict[str, Import]]:
    """importer -> {imported module: the first import site}, dotted module names. Importing
    ``sandbox.a.b`` runs the package ``sandbox.a`` first, so an import of a module reaches its
    packages too, except those that hold the importer (they are loading already)."""
    graph: dict[str, dict[str, Import]] = {}
    known = {module_name(p, package): p for p in modules(package)}
    for name, path in known.items():
        edges = graph.setdefault(name, {})
        holders = {".".join(name.split(".")[:i]) for i in range(1, name.count(".") + 2)}
        for site in import_sites(path, package):
            target = site.target
            while target not in known and "." in target:  # "from .x import f" where x is a module
                target = target.rpartition(".")[0]
            parts = target.split(".")
            for reached in (".".join(parts[:i]) for i in range(1, len(parts) + 1)):
                if reached in known and reached not in holders and reached != name:
                    edges.setdefault(reached, site._replace(target=reached))
    return graph


def cycles(graph: dict[str, dict]) -> list[list[str]]:
    """The strongly connected parts of ``graph`` with more than one node (Tarjan), each as
    one cycle through all of its nodes' first member: [a, b, ..., a]."""
    index, low, stack, on_stack, parts = {}, {}, [], set(), []

    def connect(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while not part or part[-1] != v:
                part.append(stack.pop())
                on_stack.discard(part[-1])
            if len(part) > 1:
                parts.append(set(part))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    found = []
    for part in parts:
        start = min(part)
        paths, seen = {start: [start]}, {start}
        queue = [start]
        while queue:  # the shortest way from start back to start, inside the part
            v = queue.pop(0)
            for w in sorted(graph.get(v, ())):
                if w == start:
                    found.append(paths[v] + [start])
                    queue = []
                    break
                if w in part and w not in seen:
                    seen.add(w)
                    paths[w] = paths[v] + [w]
                    queue.append(w)
    return sorted(found)


def _describe(cycle: list[str], graph: dict[str, dict[str, Import]], package: Path) -> str:
    steps = []
    for a, b in zip(cycle, cycle[1:]):
        site = graph[a][b]
        where = rel(_path_of(a, package)) if package == PACKAGE else a
        steps.append(f"{a} -> {b} ({where}:{site.line}{', deferred' if site.deferred else ''})")
    return "; ".join(steps)


def _path_of(name: str, package: Path) -> Path:
    parts = name.split(".")[1:]
    path = package.joinpath(*parts)
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def room_graph(graph: dict[str, dict[str, Import]]) -> dict[str, dict[str, Import]]:
    """The same imports between rooms (a room's own modules left out)."""
    rooms: dict[str, dict[str, Import]] = {}
    for a, edges in graph.items():
        for b, site in edges.items():
            if room_of(a) != room_of(b):
                rooms.setdefault(room_of(a), {}).setdefault(room_of(b), site._replace(target=a))
    return rooms


def test_no_import_cycles():
    """No module imports, through any chain, a module that imports it: deferred imports and
    ``TYPE_CHECKING`` imports included."""
    graph = import_graph()
    found = [_describe(c, graph, PACKAGE) for c in cycles(graph)]
    assert not found, "import cycles (break each: move the shared piece down a room):\n" + \
        "\n".join(found)


def test_no_cycles_between_rooms():
    """Rooms of one floor may import each other one way only: two rooms that need each other
    are one room, or share a piece that belongs a floor down."""
    rooms = room_graph(import_graph())
    found = []
    for cycle in cycles(rooms):
        found.append("; ".join(f"{a} -> {b} (sandbox module {rooms[a][b].target}, line "
                               f"{rooms[a][b].line}{', deferred' if rooms[a][b].deferred else ''})"
                               for a, b in zip(cycle, cycle[1:])))
    assert not found, "rooms that import each other:\n" + "\n".join(found)


def test_deferred_imports_go_down_a_floor():
    """A deferred import of a room on the module's own floor (or above) is refused, unless the
    module imports that room at the top as well (then it hides nothing)."""
    seen, found = set(), []
    for path in modules():
        here = room(path)
        sites = import_sites(path)
        at_top = {room_of(s.target) for s in sites if not s.deferred}
        for site in sites:
            there = room_of(site.target)
            if not site.deferred or here == there or there not in FLOOR_OF or here not in FLOOR_OF \
                    or there in at_top:
                continue
            if FLOOR_OF[there] >= FLOOR_OF[here]:
                seen.add((here, there))
                if (here, there) not in DEFERRED_SAME_FLOOR_ALLOWED:
                    found.append(f"{rel(path)}:{site.line}: {here} imports {there} (floor "
                                 f"{FLOOR_OF[there]}) inside a function or under TYPE_CHECKING")
    assert not found, ("a deferred import on its own floor hides a dependency (and often a "
                       "cycle): import it at the top, or move what it needs down:\n" + "\n".join(found))
    gone = sorted(set(DEFERRED_SAME_FLOOR_ALLOWED) - seen)
    assert not gone, f"no longer imported, delete from DEFERRED_SAME_FLOOR_ALLOWED: {gone}"


def test_the_cycle_finder_sees_deferred_type_checking_and_package_cycles(tmp_path):
    """The finder on a package made for it: a cycle closed by an import inside a function, one
    closed under ``TYPE_CHECKING``, one through a package's ``__init__``, and a chain that is
    no cycle."""
    package = tmp_path / "sandbox"
    (package / "plots").mkdir(parents=True)
    files = {
        "__init__.py": "",
        "experiment.py": "from .episodes import play\n",
        "episodes.py": "def record():\n    from .experiment import Record\n",
        "comparison.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                         "    from .learning import figure\n",
        "learning.py": "from . import comparison\n",
        "plots/__init__.py": "from .cover import fig\n",
        "plots/cover.py": "from .common import c\nfrom ..gym import env\n",
        "plots/common.py": "",
        "gym.py": "from sandbox.plots.common import c\n",
        "world.py": "", "algorithm.py": "import sandbox.world\n",
    }
    for name, text in files.items():
        (package / name).write_text(text)
    graph = import_graph(package)
    assert graph["sandbox.episodes"]["sandbox.experiment"].deferred
    assert graph["sandbox.comparison"]["sandbox.learning"].deferred
    assert not graph["sandbox.learning"]["sandbox.comparison"].deferred
    assert "sandbox.plots" in graph["sandbox.gym"]  # its __init__ runs first
    assert "sandbox.plots" not in graph["sandbox.plots.cover"]  # loading already
    assert cycles(graph) == [
        ["sandbox.comparison", "sandbox.learning", "sandbox.comparison"],
        ["sandbox.episodes", "sandbox.experiment", "sandbox.episodes"],
        ["sandbox.gym", "sandbox.plots", "sandbox.plots.cover", "sandbox.gym"]]
    assert cycles(room_graph(graph)) == [["comparison", "learning", "comparison"],
                                         ["episodes", "experiment", "episodes"],
                                         ["gym", "plots", "gym"]]


# --------------------------------------------------------------------------- algorithm alone

BLOCKED = ("pymunk", "matplotlib")

_ALONE = textwrap.dedent('''
    import sys

    class Block:
        """A meta-path finder: pymunk and matplotlib cannot be imported in this process."""
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in {blocked!r}:
                raise ImportError(f"house rule: algorithm.py must not need {{name}}")
            return None

    sys.meta_path.insert(0, Block())
    for name in {blocked!r}:
        try:
            __import__(name)
        except ImportError:
            pass
        else:
            raise SystemExit(f"the hook does not block {{name}}")

    import sandbox.algorithm
    import pytest
    code = pytest.main(["-q", "-p", "no:cacheprovider", {test!r}])
    leaked = sorted(m for m in sys.modules
                    if m.split(".")[0] in {blocked!r} or m == "sandbox.world")
    print("LEAKED", leaked)
    raise SystemExit(int(code) if not leaked else 99)
''')


def _run_alone(test_file: Path) -> subprocess.CompletedProcess:
    script = _ALONE.format(blocked=BLOCKED, test=str(test_file))
    return subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def test_the_algorithm_imports_and_is_tested_without_pymunk_or_matplotlib():
    done = _run_alone(ROOT / "tests" / "test_algorithm.py")
    report = done.stdout[-3000:] + done.stderr[-3000:]
    assert done.returncode == 0, f"exit {done.returncode}:\n{report}"
    assert "LEAKED []" in done.stdout, report
    assert " passed" in done.stdout, report


def test_the_algorithm_alone_check_can_fail(tmp_path):
    """The same process, on a test file that needs matplotlib: the run must fail."""
    needs = tmp_path / "test_needs_matplotlib.py"
    needs.write_text("import matplotlib\n\ndef test_nothing():\n    pass\n")
    assert _run_alone(needs).returncode != 0


def test_the_algorithm_tests_import_only_numpy_pytest_and_the_algorithm():
    imported = set()
    for node in ast.walk(ast.parse((ROOT / "tests" / "test_algorithm.py").read_text())):
        if isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            imported.add("." * node.level + (node.module or ""))
    # the algorithm and the bottom-floor rooms it reads: Table 1, the readings, the fragment types
    allowed = set(sys.stdlib_module_names) | {"numpy", "pytest"} | {f"sandbox.{name}" for name
                                                                    in ALGORITHM_ROOMS}
    assert imported <= allowed, f"tests/test_algorithm.py imports {sorted(imported - allowed)}"


# --------------------------------------------------------------------------- sizes

MODULE_LINES, ALGORITHM_LINES, FUNCTION_LINES, DOCSTRING_LINES = 550, 480, 70, 30  # algorithm.py: eqs 14-19, A's readings in place, its checks
# argument parsers are one add_argument per option: long by nature, flat to read
PARSERS = {"parser.build_parser"}

# Allowlists, "what" -> reason: each test fails on a breach not listed here, and on an entry
# whose breach is gone. All empty since the redesign (issue 11); a new entry needs a reason.
LONG_MODULES: dict[str, str] = {
    "sandbox/studies/protocols.py": "protocols 1 and 2 as one table of stages (issue 27): the "
    "registered rules of calibration, two selections, claims and map, read in one place",
}
# "room.qualname" (the room, not the file: a function keeps its key when its room is split)
LONG_FUNCTIONS: dict[str, str] = {}
LONG_DOCSTRINGS: dict[str, str] = {}


@lru_cache(maxsize=None)
def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(), filename=str(path))


def functions(path: Path):
    """(qualname, lines) of every function and method, nested ones included."""
    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield prefix + child.name, child.end_lineno - child.lineno + 1
                yield from walk(child, f"{prefix}{child.name}.")
            elif isinstance(child, ast.ClassDef):
                yield from walk(child, f"{prefix}{child.name}.")
            else:
                yield from walk(child, prefix)
    yield from walk(_tree(path), "")


def docstring_lines(path: Path) -> int:
    body = _tree(path).body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
            and isinstance(body[0].value.value, str):
        return body[0].end_lineno - body[0].lineno + 1
    return 0


def size_breaches() -> tuple[dict, dict, dict]:
    long_modules, long_functions, long_docstrings = {}, {}, {}
    for path in modules():
        limit = ALGORITHM_LINES if rel(path) == "sandbox/algorithm.py" else MODULE_LINES
        lines = len(path.read_text().splitlines())
        if lines > limit:
            long_modules[rel(path)] = f"{lines} lines (limit {limit})"
        for qualname, lines in functions(path):
            key = f"{room(path)}.{qualname}"
            if lines > FUNCTION_LINES and key not in PARSERS:
                long_functions[key] = f"{lines} lines (limit {FUNCTION_LINES})"
        lines = docstring_lines(path)
        if lines > DOCSTRING_LINES:
            long_docstrings[rel(path)] = f"{lines}-line docstring (limit {DOCSTRING_LINES})"
    return long_modules, long_functions, long_docstrings


def _compare(found: dict, allowed: dict, what: str, name: str) -> list[str]:
    problems = [f"new {what}: {k}: {v} (shorten or split it)" for k, v in found.items()
                if k not in allowed]
    problems += [f"{k}: no longer a {what}, delete it from {name}" for k in allowed
                 if k not in found]
    return problems


def test_sizes_within_the_limits_or_allowlisted():
    long_modules, long_functions, long_docstrings = size_breaches()
    problems = (_compare(long_modules, LONG_MODULES, "long module", "LONG_MODULES")
                + _compare(long_functions, LONG_FUNCTIONS, "long function", "LONG_FUNCTIONS")
                + _compare(long_docstrings, LONG_DOCSTRINGS, "long module docstring",
                           "LONG_DOCSTRINGS"))
    assert not problems, "\n".join(problems)


def test_the_size_measures(tmp_path):
    """The measures the size test relies on, on a file made for it."""
    body = "\n".join(f"        x{i} = {i}" for i in range(FUNCTION_LINES))  # def + 70 = 71 lines
    path = tmp_path / "m.py"
    path.write_text('"""One\nTwo\n"""\n\nclass C:\n    def f(self):\n' + body + "\n")
    assert dict(functions(path)) == {"C.f": FUNCTION_LINES + 1}  # > FUNCTION_LINES: a breach
    assert docstring_lines(path) == 3
    assert _compare({"a": "x"}, {"b": "y"}, "long module", "L") == [
        "new long module: a: x (shorten or split it)", "b: no longer a long module, delete it from L"]


# --------------------------------------------------------------------------- the time step

DT = 0.02
# Calls whose 0.02 is a layout fraction of an axes or figure, not a time step.
LAYOUT_CALLS = {"text", "colorbar", "annotate", "add_axes", "subplots_adjust", "legend",
                "set_position", "inset_axes", "margins"}
# "room::where" -> (how many, reason); "where" is the enclosing function or class (<module> at
# top level). Not file:line: lines move with every edit and files with every split of a room,
# the room and the enclosing name do not. The failure message gives file:line.
DT_ALLOWED: dict[str, tuple[int, str]] = {}


def dt_literals(path: Path) -> list[tuple[str, int]]:
    """(where, line) of every float literal 0.02 in ``path`` outside layout calls."""
    found = []

    def walk(node, where, call):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda,
                             ast.GeneratorExp, ast.ListComp, ast.SetComp, ast.DictComp)):
            name = {ast.Lambda: "<lambda>", ast.GeneratorExp: "<genexpr>", ast.ListComp: "<listcomp>",
                    ast.SetComp: "<setcomp>", ast.DictComp: "<dictcomp>"}.get(type(node))
            name = name or node.name
            where = name if where == "<module>" else f"{where}.{name}"
        if isinstance(node, ast.Call):
            func = node.func
            call = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
        if isinstance(node, ast.JoinedStr):
            call = None  # a number shown in a text is never layout
        if isinstance(node, ast.Constant) and type(node.value) is float and node.value == DT \
                and call not in LAYOUT_CALLS:
            found.append((where, node.lineno))
        for child in ast.iter_child_nodes(node):
            walk(child, where, call)

    walk(_tree(path), "<module>", None)
    return found


def test_the_time_step_is_written_only_in_the_world():
    counts, lines = Counter(), {}
    for path in modules():
        if rel(path) == "sandbox/limits.py":
            continue
        for where, line in dt_literals(path):
            key = f"{room(path)}::{where}"
            counts[key] += 1
            lines.setdefault(key, []).append(f"{rel(path)}:{line}")
    problems = [f"{k} ({', '.join(lines[k])}): {n} literal 0.02, allowed {DT_ALLOWED.get(k, (0,))[0]}: "
                f"read the world's dt instead" for k, n in counts.items()
                if n > DT_ALLOWED.get(k, (0,))[0]]
    problems += [f"{k}: {DT_ALLOWED[k][0]} allowed, {counts[k]} left: lower or delete its entry "
                 f"in DT_ALLOWED" for k in DT_ALLOWED if counts[k] < DT_ALLOWED[k][0]]
    assert not problems, "\n".join(problems)
    assert dt_literals(PACKAGE / "limits.py"), "limits.py no longer writes DT = 0.02: update this test"


def test_the_time_step_finder(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def f(dt=0.02):\n    ax.text(0.02, 0.9, f'{n * 0.02} s')\n"
                    "    fig.colorbar(im, pad=0.02)\n    return 2e-2\n")
    assert dt_literals(path) == [("f", 1), ("f", 2), ("f", 4)]


def test_no_module_holds_mutable_state():
    """The house: no module-level mutable state. A module-level dict, list or set literal (or
    comprehension, or dict()/list()/set() call) other than ``__all__`` is refused: tables of
    constants are tuples or ``types.MappingProxyType``."""
    mutable = (ast.Dict, ast.List, ast.Set, ast.DictComp, ast.ListComp, ast.SetComp)
    found = []
    for path in modules():
        for node in _tree(path).body:
            if not isinstance(node, (ast.Assign, ast.AnnAssign)) or node.value is None:
                continue
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names = [t.id for t in targets if isinstance(t, ast.Name)]
            value = node.value
            is_call = isinstance(value, ast.Call) and isinstance(value.func, ast.Name) \
                and value.func.id in ("dict", "list", "set")
            if (isinstance(value, mutable) or is_call) and names != ["__all__"]:
                found.append(f"{rel(path)}:{node.lineno} {', '.join(names)}")
    assert not found, f"module-level mutable state (use a tuple or MappingProxyType): {found}"


# --------------------------------------------------------------------------- who runs physics

# Rooms that build both a World and an Explorer (the loop of section 2 on the world of 3.1).
JOINERS = {"episodes", "experiment"}
JOINERS_ALLOWED = {"bench": "times the bare loop without episodes.play, to show what it costs"}
# Calls that step the world or learn: drawing rooms take results and draw.
PLAYING = {"World", "Explorer", "run_trial", "run_trials", "record_episode", "play", "learn",
           "from_rest", "play_from_rest", "play_until", "play_fragments", "record_fragments"}
DRAWING_ROOMS = {"plots", "render"}


def called_names(path: Path) -> set[str]:
    """Names called in ``path`` (``World(...)``, ``episodes.play(...)`` -> World, play)."""
    names = set()
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Call):
            f = node.func
            names.add(f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None))
    return names - {None}


def test_only_the_loop_rooms_join_world_and_algorithm():
    joiners = {room(p) for p in modules() if {"World", "Explorer"} <= called_names(p)}
    assert joiners - JOINERS == set(JOINERS_ALLOWED), (
        f"rooms that build both a World and an Explorer: {sorted(joiners)}; only "
        f"{sorted(JOINERS)} join them (play through sandbox.episodes instead)")


def test_drawing_rooms_never_run_physics():
    """A drawing room may ask ``episodes`` for a reset state or Fig 1's first pieces (nothing is
    stepped); it never steps a world or learns."""
    found = [f"{rel(p)} calls {sorted(called_names(p) & PLAYING)}" for p in modules()
             if room(p) in DRAWING_ROOMS and called_names(p) & PLAYING]
    assert not found, "plots and render take results and draw; they never play:\n" + "\n".join(found)


def test_the_physics_finder(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("import x\ndef f():\n    w = World(p)\n    x.episodes.play(e, w)\n    g(1)\n")
    assert called_names(path) == {"World", "play", "g"}


# --------------------------------------------------------------------------- one colour each

# The palette: every colour a figure, panel or GIF draws is defined here once, by its role.
PALETTE_FILES = ("style.py", "render/palette.py")
HEX = re.compile(r"#(?:[0-9A-Fa-f]{8}|[0-9A-Fa-f]{6}|[0-9A-Fa-f]{3,4})\b")
# keywords that take a colour: matplotlib's, and the house's own (``colour=``)
COLOUR_KEYWORDS = {"color", "colour", "colors", "colours", "c", "facecolor", "edgecolor", "fc",
                   "ec", "mfc", "mec", "markerfacecolor", "markeredgecolor", "labelcolor",
                   "hatchcolor", "background"}
NOT_A_COLOUR = {"none"}  # no fill, no edge
# "room::literal" -> reason. Empty: no module outside the palette writes a colour.
COLOURS_ALLOWED: dict[str, str] = {}


def _strings(node):
    """The string constants a colour argument can take: the value itself, either branch of
    ``x if c else y``, the items of a tuple or list, a ``.get(key, default)``'s default."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        yield node
    elif isinstance(node, ast.IfExp):
        yield from _strings(node.body)
        yield from _strings(node.orelse)
    elif isinstance(node, (ast.Tuple, ast.List)):
        for item in node.elts:
            yield from _strings(item)
    elif isinstance(node, ast.BoolOp):
        for item in node.values:
            yield from _strings(item)
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
            and node.func.attr == "get":
        for item in node.args[1:]:
            yield from _strings(item)


def literal_colours(path: Path) -> list[tuple[int, str]]:
    """(line, colour) of every colour written as a literal in ``path``: a hex colour in any
    string ('#abc', '#aabbcc', '#aabbccdd'; an HTML style too), and a colour matplotlib reads
    ("white", "0.3", "k", "C0", "tab:blue") given to a colour keyword (``color=``,
    ``facecolor=``, ``mec=``, ... also in ``dict(...)`` and ``{"color": ...}``), to a
    ``set_*color`` call, or assigned to a name that says COLOUR."""
    from matplotlib.colors import is_color_like

    found = set()
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            found.update((node.lineno, m) for m in HEX.findall(node.value))
        values = []
        if isinstance(node, ast.keyword) and node.arg in COLOUR_KEYWORDS:
            values = [node.value]
        elif isinstance(node, ast.Dict):
            values = [v for k, v in zip(node.keys, node.values) if isinstance(k, ast.Constant)
                      and k.value in COLOUR_KEYWORDS]
        elif isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if re.fullmatch(r"set_\w*colou?r", name):
                values = list(node.args)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)) and node.value is not None:
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and re.search("COLOU?R", t.id, re.I) for t in targets):
                values = [n for n in ast.walk(node.value) if isinstance(n, ast.Constant)]
        for value in values:
            for const in _strings(value):
                text = const.value
                if text.lower() not in NOT_A_COLOUR and not HEX.search(text) and is_color_like(text):
                    found.add((const.lineno, text))
    return sorted(found)


def test_colours_are_written_only_in_the_palette():
    """No module outside ``style.py`` and ``render/palette.py`` writes a colour: it reads the
    palette's name for it (one definition per colour, named by what it shows)."""
    palette = {PACKAGE / f for f in PALETTE_FILES}
    seen, found = set(), []
    for path in modules():
        if path in palette:
            continue
        for line, colour in literal_colours(path):
            key = f"{room(path)}::{colour}"
            seen.add(key)
            if key not in COLOURS_ALLOWED:
                found.append(f"{rel(path)}:{line} {colour!r}")
    assert not found, ("colours written outside the palette (name each in sandbox/style.py, or "
                       "render/palette.py for render/, and read it from there):\n" + "\n".join(found))
    gone = sorted(set(COLOURS_ALLOWED) - seen)
    assert not gone, f"no longer written, delete from COLOURS_ALLOWED: {gone}"


def test_the_colour_finder(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(textwrap.dedent('''\
        A = "#abc"
        def f(ax, x, C):
            ax.plot(x, color="0.3", label="g")
            ax.text(0, 0, "t", bbox=dict(facecolor="white", edgecolor="none"))
            ax.set_facecolor("k")
            html = f"<b style='color:#8a4b00'>{x}</b> #1 and #12 are no colours"
            ax.plot(x, "o", mfc="none", color=C, c=C.get("a", "C0"))
            fmt = "g"  # a format, not a colour
            ax.plot(x, color="white" if x else "black", **{"edgecolor": "tab:blue"})
        LINE_COLOUR = "#AABBCC"
        SCALE = "viridis"
        '''))
    assert literal_colours(path) == [(1, "#abc"), (3, "0.3"), (4, "white"), (5, "k"),
                                     (6, "#8a4b00"), (7, "C0"), (9, "black"), (9, "tab:blue"),
                                     (9, "white"), (10, "#AABBCC")]


# --------------------------------------------------------------------------- panels read only

PANEL_FORBIDDEN = ("sandbox.store", "sandbox.sweep", "sandbox.locks")  # the store's writer and the sweeps
PANEL_FORBIDDEN_PACKAGES = ("dask", "distributed")


def _top_imports(path: Path) -> set[str]:
    """Top-level names of the packages ``path`` imports when it is imported (not in functions)."""
    found = set()

    def visit(node, deferred: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if not deferred and isinstance(child, ast.Import):
                found.update(a.name.split(".")[0] for a in child.names)
            elif not deferred and isinstance(child, ast.ImportFrom) and not child.level and child.module:
                found.add(child.module.split(".")[0])
            visit(child, deferred or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    visit(_parse(path), False)
    return found


def test_the_panels_import_no_store_writer_sweep_or_dask():
    """Importing any module of sandbox/widgets/ runs no module of the store's writer (store,
    locks), no sweep and no Dask, however deep (imports inside functions are not run)."""
    graph = import_graph()
    paths = {module_name(p): p for p in modules()}
    found = []
    for start in sorted(n for n in graph if n == "sandbox.widgets" or n.startswith("sandbox.widgets.")):
        seen, todo, via = {start}, [start], {start: None}
        while todo:
            here = todo.pop()
            for there, site in graph[here].items():
                if not site.deferred and there not in seen:
                    seen.add(there)
                    via[there] = here
                    todo.append(there)
        bad = [m for m in seen if m in PANEL_FORBIDDEN]
        bad += [f"{m} (imports {pkg})" for m in seen for pkg in PANEL_FORBIDDEN_PACKAGES
                if pkg in _top_imports(paths[m])]
        for name in sorted(bad):
            chain, at = [], name.split(" ")[0]
            while at is not None:
                chain.append(at)
                at = via[at]
            found.append(f"{start} reaches {name}: {' <- '.join(chain)}")
    assert not found, ("a panel imports the machine that writes results (read them through "
                       "sandbox/records.py, the store's reader):\n" + "\n".join(found))


# --------------------------------------------------------------------------- the layer list


def test_the_layer_list_names_every_module_and_package():
    """``sandbox/__init__.py``'s docstring lists the layers: each line indented four spaces
    names modules (``world, algorithm``) and packages (``render/``), separated by commas or
    semicolons, before any description (two spaces or more); the lines after "studies shelf"
    name what is in ``sandbox/studies/``, the others what is in ``sandbox/``. Every module and
    package of both folders is named once, and nothing else is."""
    def listed(doc: str) -> dict[str, list[str]]:
        found, where = {"sandbox": [], "studies": []}, "sandbox"
        for line in doc.splitlines():
            if not line.startswith(" "):
                if line.strip():  # a heading: "The paper's wing:", "The studies shelf ...", ...
                    where = "studies" if "studies shelf" in line else "sandbox"
                continue
            if line.startswith("    ") and not line.startswith("     "):
                names = re.split(r"\s{2,}", line.strip())[0]
                found[where] += [n.strip() for n in re.split(r"[,;]", names) if n.strip()]
        return found

    def present(folder: Path, skip: set[str]) -> list[str]:
        return sorted([p.stem for p in folder.glob("*.py") if p.name != "__init__.py"]
                      + [f"{p.name}/" for p in folder.iterdir() if (p / "__init__.py").exists()
                         and p.name not in skip])

    doc = ast.get_docstring(_parse(PACKAGE / "__init__.py"))
    layers = listed(doc)
    for where, folder, skip in (("sandbox", PACKAGE, {"studies"}), ("studies", PACKAGE / "studies", set())):
        names = layers[where]
        twice = sorted(n for n, k in Counter(names).items() if k > 1)
        missing = sorted(set(present(folder, skip)) - set(names))
        stale = sorted(set(names) - set(present(folder, skip)))
        assert not (twice or missing or stale), (
            f"sandbox/__init__.py's layer list for {rel(folder)}/: not named {missing} (add each to "
            f"its layer's line, a package with a trailing '/'), no such module {stale}, named twice {twice}")
    fake = "Layers:\n    world, render/;  a\n        drawing\nThe studies shelf:\n    gym, transfer/\n"
    assert listed(fake) == {"sandbox": ["world", "render/"], "studies": ["gym", "transfer/"]}
