"""pyproject.toml declares every package the code imports, and nothing redundant."""

import ast
import re
import sys
from pathlib import Path

import pytest

tomllib = pytest.importorskip("tomllib") if sys.version_info >= (3, 11) else pytest.importorskip("tomli")

ROOT = Path(__file__).resolve().parent.parent
# import name -> distribution name, for the third-party packages the package may use
DISTRIBUTIONS = {"pymunk": "pymunk", "numpy": "numpy", "matplotlib": "matplotlib", "PIL": "pillow",
                 "IPython": "ipython", "ipywidgets": "ipywidgets", "gymnasium": "gymnasium",
                 "dask": "dask", "distributed": "dask", "nbconvert": "nbconvert",
                 "nbclient": "nbclient", "nbformat": "nbformat", "mistune": "mistune",
                 "jinja2": "jinja2", "latex2mathml": "latex2mathml",
                 "stable_baselines3": "stable-baselines3", "torch": "torch"}


def _imported(folder: Path) -> set[str]:
    names = set()
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names


def _names(requirements) -> set[str]:
    return {re.match(r"[A-Za-z0-9_.-]+", r).group(0).lower() for r in requirements}


def test_every_third_party_import_of_the_package_is_declared():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = _names(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        declared |= _names(extra)
    stdlib = sys.stdlib_module_names
    third_party = {n for n in _imported(ROOT / "sandbox") if n not in stdlib and n != "sandbox"}
    unknown = third_party - set(DISTRIBUTIONS)
    assert not unknown, f"add these imports to DISTRIBUTIONS and pyproject.toml: {unknown}"
    missing = {DISTRIBUTIONS[n] for n in third_party} - declared
    assert not missing, f"imported but not declared in pyproject.toml: {missing}"


def test_the_test_extra_holds_nothing_jupyter_already_brings():
    test = _names(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["test"])
    assert not test & {"nbclient", "nbformat", "ipykernel", "nbconvert"}, test
