"""The README's Python example runs the committed runs' configuration: the same trial as the
command line, bit for bit, and at the paper's size the config of a stored trial."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from sandbox.experiment import DEFAULT_SETTING, Config, TrialResult, as_config, setting
from sandbox.params import ExplorerParams, preset
from sandbox.world import WorldParams

ROOT = Path(__file__).resolve().parents[1]
SMALL = {"resets=20": "resets=2", "steps_per_reset=50_000": "steps_per_reset=1_500"}


def readme_python() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_one_default_configuration_whatever_the_entry_point():
    frozen = setting(DEFAULT_SETTING).config("A")
    for config in (as_config(ExplorerParams()), as_config(preset("A")), as_config("A"), Config()):
        assert (config.explorer, config.world) == (frozen.explorer, frozen.world)
    assert as_config(preset("random")).explorer == as_config("random").explorer
    assert WorldParams() == frozen.world and ExplorerParams() == frozen.explorer
    assert setting("original").config("A").world.solver_iterations == 10  # only by name


def test_the_readme_example_is_the_cli_trial_bit_for_bit(tmp_path, capsys):
    (block,) = readme_python()
    assert all(size in block for size in SMALL)
    for paper, small in SMALL.items():
        block = block.replace(paper, small)
    namespace: dict = {}
    exec(block, namespace)  # noqa: S102 - the README's own code
    capsys.readouterr()
    ours = namespace["result"]
    done = subprocess.run([sys.executable, "-m", "sandbox", "run", "--algorithm", "A", "--rr", "0.5",
                           "--resets", "2", "--steps-per-reset", "1500", "--seed", "0",
                           "--out", str(tmp_path)], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    (stem,) = {p.with_suffix("") for p in tmp_path.glob("*_seed0.npz")}
    cli = TrialResult.load(stem)
    assert (cli.config.explorer, cli.config.world) == (ours.config.explorer, ours.config.world)
    for name in ("discoveries", "ui_size", "poses", "box_travel", "lineage"):
        np.testing.assert_array_equal(getattr(cli, name), getattr(ours, name), err_msg=name)


def test_at_the_papers_size_the_readme_example_is_a_stored_trial():
    """`run_trial(preset("A", r_r=0.5), seed=0, resets=200, ...)` runs the config of the
    committed trial "A r_r=0.5", seed 0, 200 x 50,000 steps (figures/data/trials)."""
    example = as_config(preset("A", r_r=0.5))
    stored = []
    for path in (ROOT / "figures" / "data" / "trials").glob("*.job.json"):
        job = json.loads(path.read_text())
        if (job["config"]["name"], job["seed"], job["resets"], job["steps_per_reset"]) == \
                ("A r_r=0.5", 0, 200, 50_000):
            stored.append(Config.from_dict(job["config"]))
    assert any((c.explorer, c.world) == (example.explorer, example.world) for c in stored), \
        [c.explorer.discard for c in stored]


def test_the_readme_test_command_is_what_ci_runs():
    """The README's second command is ``.ci/run``'s: two workers (pytest-xdist; the tests of the
    shared session fixtures on one of them, conftest.py), and the 25 slowest tests printed."""
    ci = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if "pytest" in line]
    assert len(ci) == 1 and ci[0].endswith("python -m pytest -q -n 2 --dist loadgroup --durations=25")
    assert f"```bash\n{ci[0]}\n```" in (ROOT / "README.md").read_text()
