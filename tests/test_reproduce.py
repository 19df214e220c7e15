"""``reproduce --scale quick``: every paper item is written; an interrupted run resumes exactly."""

import json
import re
from dataclasses import replace

import pytest

from sandbox.params import A_READING, preset
from sandbox.analysis import summarize
from sandbox.experiment import DEFAULT_SETTING, Config, run_trial
from sandbox.reproduce import REPRODUCE_SCALES, paper_configs, reproduce, study_configs
from sandbox.records import Job
from sandbox.store import Store

PAPER_ITEMS = [
    "fig01_random_motion.png", "fig02a_extraction.png", "fig02b_generation.png", "fig03_flowchart.png",
    "fig04a_environment.png", "fig04b_regions.png", "fig05_frame.png", "fig06_motion_vectors.png",
    "fig07_cover_rate.png", "table2_std.csv", "table2_std.md", "fig08_heatmaps.png",
    "fig09_heatmaps_per_trial.png", "fig10_quarters.png", "fig11_cover_rate_rr.png",
    "fig12_heatmaps_rr.png", "fig13_heatmaps_tprime.png", "study_discard_readings.png", "summary.json",
]
PROVENANCE = ("commit", "date", "wall_time_s", "cores")


class Interrupt(Exception):
    pass


@pytest.fixture(scope="module")
def uninterrupted(quick_reproduction):
    return quick_reproduction


def test_every_paper_item_is_written(uninterrupted):
    for name in PAPER_ITEMS:
        path = uninterrupted.out / name
        assert path.exists() and path.stat().st_size > 0, name
    with open(uninterrupted.out / "fig07_cover_rate.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_summary_has_every_field(uninterrupted):
    s = json.loads((uninterrupted.out / "summary.json").read_text())
    for key in ("scale", "trials", "resets", "steps_per_reset", "configs", "gap_A_minus_Random_final",
                "order_A_gt_Aprime_gt_Random", "heatmap_peak_mass_t50", "discard_study", *PROVENANCE,
                "setting", "a_reading", "claims_at_this_scale"):
        assert key in s, key
    sc = REPRODUCE_SCALES["quick"]
    assert (s["scale"], s["trials"], s["resets"], s["steps_per_reset"]) == ("quick", sc.trials, sc.resets,
                                                                            sc.steps_per_reset)
    assert set(s["configs"]) == {c.name for c in paper_configs()}
    for stats in s["configs"].values():
        fc = stats["final_cover_rate"]
        assert fc["min"] <= fc["mean"] <= fc["max"] and fc["std"] >= 0
    a, r = s["configs"]["A"]["final_cover_rate"]["mean"], s["configs"]["Random"]["final_cover_rate"]["mean"]
    assert s["gap_A_minus_Random_final"] == pytest.approx(a - r)
    assert set(s["discard_study"]["readings"]) == {c.name for c in study_configs()}
    for masses in s["heatmap_peak_mass_t50"].values():
        assert all(0 <= m <= 1 for m in masses.values())
    assert s["setting"] == DEFAULT_SETTING and s["a_reading"] == dict(A_READING)
    assert sorted(s["claims_at_this_scale"]["verdicts"]) == [f"C{i}" for i in range(1, 8)]


def test_interrupted_run_resumes_without_recomputing(tmp_path, uninterrupted):
    out, stored = tmp_path / "resumed", []

    def stop_after_three(job, summary):
        stored.append(job)
        if len(stored) == 3:
            raise Interrupt

    with pytest.raises(Interrupt):
        reproduce("quick", out, workers=2, on_trial=stop_after_three)
    assert not (out / "summary.json").exists()
    trials = out / "data" / "trials"
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in trials.iterdir()}
    first_keys = {job.key for job in stored}
    assert len(first_keys) >= 3

    resumed = reproduce("quick", out, workers=2)
    assert first_keys.isdisjoint(resumed.computed)  # finished trials were not recomputed
    for name, (mtime, data) in before.items():
        path = trials / name
        assert path.stat().st_mtime_ns == mtime and path.read_bytes() == data, name
    stored_keys = {name.split(".")[0] for name in before}
    assert stored_keys == first_keys
    assert len(resumed.computed) == len(uninterrupted.computed) - len(first_keys)

    strip = lambda s: {k: v for k, v in s.items() if k not in PROVENANCE}  # noqa: E731
    assert strip(resumed.summary) == strip(uninterrupted.summary)
    for name in PAPER_ITEMS[:-1]:
        assert (out / name).read_bytes() == (uninterrupted.out / name).read_bytes(), name


def test_a_stored_trial_is_reused_only_for_the_same_job(tmp_path):
    store = Store(tmp_path)
    job = Job(Config(preset("A"), name="A"), seed=1, resets=1, steps_per_reset=2_000)
    store.save(job, summarize(run_trial(job.config, job.seed, job.resets, job.steps_per_reset)))
    assert job in store
    assert store.load(job).seed == 1
    assert replace(job, seed=2) not in store
    assert replace(job, steps_per_reset=2_001) not in store
    assert Job(Config(preset("A", r_r=0.31), name="A"), 1, 1, 2_000) not in store
    # a record that does not match its job (edited by hand, or a key collision) is not trusted
    record = next(tmp_path.glob("*.job.json"))
    identity = json.loads(record.read_text())
    identity["seed"] = 99
    record.write_text(json.dumps(identity))
    assert job not in store


def test_a_redraw_keeps_the_computing_time(redrawn_reproduction):
    """Drawn again from a complete folder: no trial runs, and summary.json keeps the computing
    time of the run that made the trials beside the redraw's own."""
    before, after = redrawn_reproduction.before, redrawn_reproduction.after
    told = redrawn_reproduction.stderr
    assert redrawn_reproduction.code == 0 and " 0 to run" in told and not re.search(r"\b[1-9]\d* to run", told)
    assert after["wall_time_s"] == before["wall_time_s"] and "redraw_wall_time_s" in after


def test_a_damaged_summary_or_claims_json_is_moved_aside_and_the_run_goes_on(quick_reproduction, tmp_path):
    """Issue 19, item 9: a damaged OUT/summary.json or OUT/claims.json used to stop every later
    reproduce with a JSONDecodeError; now each is named in one line, moved into damaged/, and
    summary.json is written again."""
    import shutil
    import subprocess
    import sys
    out = tmp_path / "figs"
    shutil.copytree(quick_reproduction.out, out)
    for name in ("summary.json", "claims.json"):
        (out / name).write_text('{"broken')
    done = subprocess.run([sys.executable, "-m", "sandbox", "reproduce", "--scale", "quick", "--out", str(out),
                           "--workers", "1"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    damaged = [line for line in done.stderr.splitlines() if line.startswith("damaged file:")]
    assert len(damaged) == 2 and all("moved" in line for line in damaged), done.stderr[-2000:]
    assert sorted(p.name.split("_", 1)[1] for p in (out / "damaged").iterdir()) == ["claims.json", "summary.json"]
    assert json.loads((out / "summary.json").read_text())["scale"] == "quick"
    assert "Traceback" not in done.stderr
