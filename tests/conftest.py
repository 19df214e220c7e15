"""Shared fixtures, each made once per test session and read by every test that needs it
(docs/speed.md, "The suite"): one quick reproduction and one quick claims run in one folder
(reproduce, fidelity, the CLI, the manifest and the notebooks read them), and one run of each
notebook at quick scale on that folder (tests/test_notebooks.py checks every run; the export's
pages in tests/test_export.py are made from the same runs).

Nothing of ``sandbox`` is imported here at import time: every test file loads this module, and
``tests/test_algorithm.py`` must run where pymunk and matplotlib cannot be imported
(tests/test_house_rules.py), so the upper layers are imported inside the fixtures.
"""

import copy
import os
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"


SHARED = ("quick_reproduction", "notebook_runs", "redrawn_reproduction")


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist's ``--dist loadgroup`` (the README's test command): every test that
    reads a session fixture of ``SHARED`` goes to one worker, which makes it once; the other
    tests spread over the workers."""
    for item in items:
        if set(SHARED) & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.xdist_group("shared"))


@pytest.fixture(scope="session")
def quick_reproduction(tmp_path_factory):
    """``reproduce --scale quick``, ``claims --scale quick`` and ``claims --protocol 2 --scale
    quick`` into a temporary folder, made once (claims.json beside summary.json, as in
    figures/); ``protocol1_claims``: claims.json as protocol 1 left it."""
    import json

    from sandbox.studies.protocols import plan_claims, plan_protocol2, run_claims, run_protocol2
    from sandbox.reproduce import reproduce

    out = tmp_path_factory.mktemp("quick-figures")
    result = reproduce("quick", out, workers=2)
    result.claims = run_claims(plan_claims("quick", out, None, workers=2))
    result.protocol1_claims = json.loads((out / "claims.json").read_text())
    result.claims = run_protocol2(plan_protocol2("quick", out, None, workers=2))
    return result


@pytest.fixture(scope="session")
def redrawn_reproduction(quick_reproduction, tmp_path_factory):
    """The quick reproduction copied and drawn again by ``python -m sandbox reproduce --scale
    quick --out COPY`` in this process, once: ``out``, the exit ``code``, what it printed
    (``stdout``, ``stderr``) and summary.json ``before`` and ``after`` (test_cli and
    test_reproduce read it)."""
    import contextlib
    import io
    import json
    import shutil
    from types import SimpleNamespace

    from sandbox.cli import main

    out = tmp_path_factory.mktemp("redrawn") / "figures"
    shutil.copytree(quick_reproduction.out, out)
    before = json.loads((out / "summary.json").read_text())
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["reproduce", "--scale", "quick", "--out", str(out), "--workers", "1"])
    return SimpleNamespace(out=out, code=code, stdout=stdout.getvalue(), stderr=stderr.getvalue(),
                           before=before, after=json.loads((out / "summary.json").read_text()))


class NotebookRuns:
    """Each notebook of notebooks/ run top to bottom on a fresh kernel, like a reader's "Run
    all", at ``SANDBOX_SCALE=quick`` with ``SANDBOX_FIGURES`` at the session's quick
    reproduction, in notebooks/ (as ``sandbox.export.execute`` runs it): run on first asking,
    kept for the session, handed out as a copy (a test may change its copy).
    ``allow_errors=True``: a cell that raises leaves its error output and the run goes on, so a
    check of the outputs names every failing cell at once."""

    def __init__(self, figures: Path):
        self.figures = figures
        self.env = {"SANDBOX_SCALE": "quick", "SANDBOX_FIGURES": str(figures)}
        self._done = {}

    def __getitem__(self, name: str):
        if name not in self._done:
            import nbformat

            self._done[name] = execute(nbformat.read(NOTEBOOKS / name, as_version=4), env=self.env)
        return copy.deepcopy(self._done[name])


def execute(nb, timeout=300, env=None):
    """Run every cell of ``nb`` on a fresh kernel in notebooks/ (``env``: variables set for the
    kernel on top of this process's), errors kept as outputs; returns ``nb``."""
    from nbclient import NotebookClient

    NotebookClient(nb, timeout=timeout, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(NOTEBOOKS)}}).execute(
        env={**os.environ, **(env or {})}, cwd=str(NOTEBOOKS))
    return nb


@pytest.fixture(scope="session")
def run_notebook():
    """``execute``, the one way the tests run a notebook (so the check that it keeps going past
    an error checks the runs that are shared)."""
    return execute


@pytest.fixture(scope="session")
def notebook_runs(quick_reproduction):
    """{notebook file name: the notebook run at quick scale, outputs kept} (``NotebookRuns``)."""
    return NotebookRuns(quick_reproduction.out)
