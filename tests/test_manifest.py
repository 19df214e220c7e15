"""MANIFEST.json: every file of figures/ names the command and scale that made it, and no
smaller run may replace a larger one's file (sandbox/manifest.py)."""

import json
from pathlib import Path

import pytest

from sandbox import manifest
from sandbox.cli import main
from sandbox.studies.transfer.downstream_run import DOWNSTREAM_SCALES, _producer, plan_downstream
from sandbox.studies.protocols import plan_claims
from sandbox.gifs import GifRequest, check_out
from sandbox.manifest import Producer
from sandbox.reproduce import check_reproduce

FIGURES = Path(__file__).resolve().parent.parent / "figures"
PAPER, QUICK = (_producer(DOWNSTREAM_SCALES[s]) for s in ("paper", "quick"))


def test_a_smaller_run_may_not_replace_a_larger_ones_file(tmp_path):
    (tmp_path / "a.png").write_bytes(b"paper")
    manifest.record(tmp_path, PAPER, [tmp_path / "a.png"])
    with pytest.raises(ValueError, match=r"holds a.png, made by `python -m sandbox downstream --scale paper` "
                                         r"\(paper scale: 10 seeds x 400 episodes\); this run \(quick scale: "
                                         r"2 seeds x 20 episodes\) would replace it: choose another --out"):
        manifest.guard(tmp_path, QUICK)
    manifest.guard(tmp_path, PAPER)  # the same scale may redo it
    manifest.guard(tmp_path, Producer.of_scale("reproduce", "x", "quick"))  # another kind: its own files
    manifest.guard(tmp_path, QUICK, names=["b.png"])  # a single-file command names its file
    (tmp_path / "a.png").unlink()
    manifest.guard(tmp_path, QUICK)  # gone: nothing to lose


def test_record_keeps_other_entries_and_drops_vanished_files(tmp_path):
    for name in ("a.png", "b.gif"):
        (tmp_path / name).write_bytes(b"x")
    manifest.record(tmp_path, PAPER, [tmp_path / "a.png", tmp_path / "b.gif"])
    (tmp_path / "b.gif").unlink()
    (tmp_path / "c.json").write_text("{}")
    manifest.record(tmp_path, QUICK, [tmp_path / "c.json"])
    assert manifest.read(tmp_path) == {"a.png": PAPER, "c.json": QUICK}


def test_a_damaged_manifest_is_named(tmp_path):
    (tmp_path / "MANIFEST.json").write_text("{not json")
    with pytest.raises(ValueError, match="MANIFEST.json cannot be read"):
        manifest.read(tmp_path)


def test_quick_downstream_into_a_paper_folder_stops_before_anything(tmp_path, capsys):
    made = {n: (tmp_path / n) for n in ("downstream_learning.png", "gif_base_action_9.gif")}
    for path in made.values():
        path.write_bytes(b"paper-scale bytes")
    manifest.record(tmp_path, PAPER, made.values())
    assert main(["downstream", "--scale", "quick", "--out", str(tmp_path),
                 "--cache", str(tmp_path / "cache")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--out" in err and "(paper scale: 10 seeds" in err
    assert all(p.read_bytes() == b"paper-scale bytes" for p in made.values())
    assert not (tmp_path / "cache").exists()


def test_quick_downstream_defaults_outside_figures():
    plan = plan_downstream("quick")  # the repository's folders, wherever it runs from
    root = manifest.REPOSITORY
    assert plan.out == root / "runs/quick-downstream" and plan.cache == root / "runs/quick-downstream/cache"
    assert plan_downstream("paper").out == root / "figures"


def test_every_committed_figure_names_its_maker():
    entries = manifest.read(FIGURES)
    files = {p.name for p in FIGURES.iterdir() if p.is_file() and p.name != manifest.MANIFEST}
    assert files == set(entries), files ^ set(entries)
    kinds = {made.kind for made in entries.values()}
    assert kinds == {"reproduce", "claims", "downstream", "gif", "transfer", "transfer-protocol2"}
    assert all(made.config is not None for made in entries.values())  # issue 19: each configuration
    assert not any("quick" in made.scale for made in entries.values())
    assert entries["summary.json"].command == "python -m sandbox reproduce --scale paper"


@pytest.mark.parametrize("attempt", [
    lambda: check_reproduce("quick", FIGURES, None),
    lambda: plan_claims("quick", FIGURES, FIGURES.parent / "runs" / "never-created", "map", None),
    lambda: plan_downstream("quick", FIGURES, FIGURES.parent / "runs" / "never-created"),
    lambda: check_out(FIGURES, folder=True, request=GifRequest(learned_episodes=1, steps_per_reset=100)),
    lambda: check_out(FIGURES / "gif_A_learned.gif", request=GifRequest(learned_episodes=2)),
], ids=["reproduce", "claims", "downstream", "gif --all", "gif"])
def test_no_quick_run_may_write_into_the_committed_figures(attempt):
    before = (FIGURES / manifest.MANIFEST).read_bytes()
    with pytest.raises(ValueError, match=r"(; this run \(.*\) would replace it|names, at full scale)"
                                         r"(.*): choose another --out"):
        attempt()
    assert (FIGURES / manifest.MANIFEST).read_bytes() == before


def test_a_quick_reproduction_records_what_it_wrote(quick_reproduction):
    out = quick_reproduction.out
    entries = manifest.read(out)
    assert {"summary.json", "table2_std.md", "fig07_cover_rate.png"} <= set(entries)
    assert {"claims.json", "claims_map.png"} <= set(entries)
    from sandbox.reproduce import producer
    assert entries["summary.json"] == producer("quick")
    assert entries["summary.json"].command == "python -m sandbox reproduce --scale quick"
    assert json.loads((out / "MANIFEST.json").read_text())["files"]["claims.json"]["kind"] == "claims"


def test_destinations_send_each_scale_to_its_folders(tmp_path, monkeypatch):
    """The full scale writes into the committed folders, any other scale under runs/ with its
    store inside; given folders win; nothing is created; the guard runs on the chosen out."""
    monkeypatch.chdir(tmp_path)
    root = manifest.REPOSITORY  # defaults are the repository's, given folders the working folder's
    where = manifest.Destinations("claims", full="medium", out="figures", quick_out="runs/quick-claims",
                                  store="runs/fidelity")
    assert where.resolve("medium") == (root / "figures", root / "runs/fidelity")
    assert where.resolve("quick") == (root / "runs/quick-claims", root / "runs/quick-claims/store")
    assert where.resolve("quick", "o") == (Path("o"), Path("o/store"))
    assert where.resolve("quick", "o", "s") == (Path("o"), Path("s"))
    inside = manifest.Destinations("reproduce", full="paper", out="figures", quick_out="runs/q")
    assert inside.resolve("paper") == (root / "figures", None)
    assert not any(tmp_path.iterdir())  # resolving created nothing
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "claims.json").write_text("{}")
    manifest.record(tmp_path / "figures", where.producer("medium"), [tmp_path / "figures" / "claims.json"])
    with pytest.raises(ValueError, match="--out 'figures' holds claims.json"):
        where.resolve("quick", "figures")
    (tmp_path / "blocked").write_text("a file where the store should be")
    with pytest.raises(ValueError, match="--cache must be a writable folder"):
        manifest.Destinations("downstream", "paper", "figures", "runs/q", store="x",
                              store_option="--cache").resolve("paper", store="blocked/cache")


def test_a_file_in_the_manifest_is_replaced_only_by_its_maker(tmp_path):
    """Issue 19, items 1-2: `actions --out <a MANIFEST file>` and a `gif` with other options used
    to replace committed files with exit code 0. Each refuses in one line naming the file and
    its maker, and leaves it as it was; the same gif command, or --replace, may replace it."""
    import hashlib
    import subprocess
    import sys
    root = Path(__file__).resolve().parents[1]
    gif = tmp_path / "a.gif"

    def sandbox(*args):
        return subprocess.run([sys.executable, "-m", "sandbox", *args], capture_output=True, text=True,
                              cwd=root, timeout=300)

    small = ["gif", "--learned-episodes", "0", "--seconds", "0.2", "--every", "2", "--dpi", "20"]
    assert sandbox(*small, "--out", str(gif)).returncode == 0
    digest = hashlib.sha256(gif.read_bytes()).hexdigest()
    other = sandbox("gif", "--learned-episodes", "0", "--seconds", "0.4", "--every", "2", "--dpi", "20",
                    "--out", str(gif))
    actions = sandbox("actions", "--from", str(root / "figures" / "data" / "trials"), "--out", str(gif))
    for done, hint in ((other, "or add --replace"), (actions, "choose another --out")):
        assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert "a.gif" in done.stderr and "made by `python -m sandbox gif" in done.stderr and hint in done.stderr
    assert hashlib.sha256(gif.read_bytes()).hexdigest() == digest
    assert sandbox(*small, "--out", str(gif)).returncode == 0  # its maker again: allowed
    again = sandbox("gif", "--learned-episodes", "0", "--seconds", "0.4", "--every", "2", "--dpi", "20",
                    "--out", str(gif), "--replace")
    assert again.returncode == 0 and hashlib.sha256(gif.read_bytes()).hexdigest() != digest


def test_another_setting_never_writes_over_a_reproduction_and_has_its_own_folder(quick_reproduction, tmp_path):
    """Issue 19, item 3: the guard ignored --setting, so a reproduction of another world replaced
    the figures. Now it refuses in one line, changing nothing; by default it writes elsewhere."""
    import hashlib
    import shutil
    import subprocess
    import sys
    from sandbox.reproduce import check_reproduce
    out = tmp_path / "figs"
    shutil.copytree(quick_reproduction.out, out)
    before = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir() if p.is_file()}
    done = subprocess.run([sys.executable, "-m", "sandbox", "reproduce", "--scale", "quick", "--setting",
                           "original", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "made by `python -m sandbox reproduce --scale quick` (setting seconds-symmetric-speed)" in done.stderr
    assert {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir() if p.is_file()} == before
    assert check_reproduce("quick", None, 1, "original") == Path("runs/quick-figures-original")
    assert check_reproduce("paper", None, 1, "original") == Path("runs/figures-original")
    assert check_reproduce("paper", None, 1) == manifest.REPOSITORY / "figures"  # the committed folder


def test_manifest_records_the_effective_configuration_and_guards_it(quick_reproduction, tmp_path):
    """Issue 19: MANIFEST holds each file's configuration (setting, A's reading, scale, sizes).
    A file made under another configuration (here: another A reading, as before a change of
    default) is replaced only with --replace; without it the command refuses in one line."""
    import hashlib
    import json
    import shutil
    import subprocess
    import sys
    from sandbox.params import A_READING
    from sandbox.reproduce import REPRODUCE_SCALES
    out = tmp_path / "figs"
    shutil.copytree(quick_reproduction.out, out)
    doc = json.loads((out / "MANIFEST.json").read_text())
    made = doc["files"]["fig07_cover_rate.png"]
    assert made["config"] == {"setting": "seconds-symmetric-speed", "a_reading": dict(A_READING),
                              "scale": "quick", "sizes": dict(vars(REPRODUCE_SCALES["quick"]))}
    assert doc["files"]["claims.json"]["config"]["setting"] == "chosen by protocol 1"
    made["config"]["a_reading"] = {"discard": "base_rate", "base_rate_k": 3.0}
    (out / "MANIFEST.json").write_text(json.dumps(doc))
    before = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir() if p.is_file()}

    def reproduce(*extra):
        return subprocess.run([sys.executable, "-m", "sandbox", "reproduce", "--scale", "quick", "--out",
                               str(out), *extra], capture_output=True, text=True, timeout=300)

    refused = reproduce()
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1, refused.stderr
    assert ("holds fig07_cover_rate.png, made by `python -m sandbox reproduce --scale quick` with "
            "another a_reading.discard (base_rate; this run: lifetime_rate); this run would replace it") in refused.stderr
    assert {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir() if p.is_file()} == before
    assert reproduce("--replace").returncode == 0
    assert json.loads((out / "MANIFEST.json").read_text())["files"]["fig07_cover_rate.png"]["config"][
        "a_reading"] == dict(A_READING)
