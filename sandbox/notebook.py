"""What the notebooks call so that they stay narrative: their scale switch, and the text that
sets our numbers beside the paper's.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161 (Figs 7-13, Table 2).

NotebookScale / notebook_scale()
    ``SANDBOX_SCALE=quick`` (the tests set it) makes every heavy cell small; ``SANDBOX_FIGURES``
    names the reproduction folder the figures are read from (default: ``figures/`` of the
    repository, found by walking up from the working directory to ``pyproject.toml``).
compare_* / fragment_table / peak_table / calibration_table / selection_table / claims_table
    Markdown that sets our numbers (read from ``summary.json``, ``claims.json`` or the stored
    trials at run time, never typed in) beside what the paper reports.
    (the claims' tables live in ``claims_tables`` and are reachable from here too.)
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from . import analysis, motion, voice
from .params import A_READING, T_PRIME
from .scales import ScaleTable
from .style import PAPER, PAPER_SCALE
from .world import WorldParams

__all__ = ["NotebookScale", "NotebookSizes", "NOTEBOOK_SCALES", "notebook_scale", "find_repo_root",
           "PANEL_EPISODES", "compare_cover_rate", "compare_heatmaps", "compare_random_rate",
           "compare_discard", "compare_time_interval", "fragment_table", "peak_table",
           "calibration_table", "selection_table", "claims_table", "selection_table_2",
           "claims_side_by_side", "claim_lines", "map_settings", "map_effects", "map_reasons",
           "orders_table"]

PANEL_EPISODES = 4  # of 50,000 steps: a live panel's move answers in 1-2 s (bench: slider_response_s)


# --------------------------------------------------------------------------- scale switch

@dataclass(frozen=True)
class NotebookSizes:
    """How big the heavy cells of a notebook are (a scale of ``NOTEBOOK_SCALES``).

    panel_episodes, panel_steps: size of the ExperimentPanel's trial (episodes x steps).
    record_steps: steps of the recorded episode behind Figs 2, 5 and the animations.
    record_learned, record_steps_per_reset: episodes of learning (x steps) before it.
    anim_every: record steps per animation frame; anim_dpi: its resolution.
    """

    panel_episodes: int
    panel_steps: int
    record_steps: int
    record_learned: int
    record_steps_per_reset: int
    anim_every: int
    anim_dpi: float


@dataclass(frozen=True)
class NotebookScale(NotebookSizes):
    """The sizes of a scale, and where the notebooks read from.

    name: "paper" (the classroom: the paper's scale) or "quick" (the tests; ``SANDBOX_SCALE=quick``).
    root: the repository (the folder holding pyproject.toml).
    figures: the reproduction folder whose data/ and summary.json the figures are read from.
    """

    name: str
    root: Path
    figures: Path

    @classmethod
    def of(cls, name: str, root: Path, figures: Path) -> "NotebookScale":
        """The scale ``name`` of ``NOTEBOOK_SCALES`` (ValueError naming SANDBOX_SCALE)."""
        return cls(name=name, root=root, figures=figures,
                   **asdict(NOTEBOOK_SCALES.pick(name, "SANDBOX_SCALE")))

    @property
    def quick(self) -> bool:
        return self.name == "quick"

    def panel(self, **kwargs) -> dict:
        """Keyword arguments of ExperimentPanel for this scale (kwargs win)."""
        return {"episodes": self.panel_episodes, "steps_per_reset": self.panel_steps, **kwargs}

    def record(self) -> dict:
        """Keyword arguments of experiment.record_episode for this scale."""
        return {"steps": self.record_steps, "learned_resets": self.record_learned,
                "steps_per_reset": self.record_steps_per_reset}

    def summary(self) -> dict:
        """The reproduction's summary.json (FileNotFoundError with the command to make it)."""
        path = self.figures / "summary.json"
        if not path.exists():
            raise FileNotFoundError(f"{path} not found: run `python -m sandbox reproduce --scale "
                                    f"paper` (or set SANDBOX_FIGURES to a reproduction folder)")
        return json.loads(path.read_text())

    def claims(self) -> dict | None:
        """The protocol's claims.json beside the figures (None if it is not there)."""
        path = self.figures / "claims.json"
        return json.loads(path.read_text()) if path.exists() else None

    def _repr_markdown_(self) -> str:
        dt = WorldParams.dt  # s, the world the notebooks' trials run in
        root = Path(__file__).resolve().parent.parent  # the repository: shown relative to it
        shown = (self.figures.resolve().relative_to(root) if root in self.figures.resolve().parents
                 else f"…/{self.figures.name}")  # no folder of this machine in a page that is handed out
        return (f"**scale `{self.name}`** — figures from `{shown}`; live panel: "
                f"{self.panel_episodes} episode(s) × {self.panel_steps * dt:g} s; recorded "
                f"episode: {self.record_steps * dt:g} s after {self.record_learned} episode(s) "
                f"of learning. Set `SANDBOX_SCALE=quick` for a small run.")


NOTEBOOK_SCALES = ScaleTable({
    "paper": NotebookSizes(panel_episodes=PANEL_EPISODES, panel_steps=50_000, record_steps=1500,
                           record_learned=10, record_steps_per_reset=50_000, anim_every=6, anim_dpi=60),
    "quick": NotebookSizes(panel_episodes=1, panel_steps=1000, record_steps=200, record_learned=1,
                           record_steps_per_reset=2000, anim_every=20, anim_dpi=40),
}, about={"paper": "as in class, figures from the committed figures/", "quick": "every heavy cell small"})


def find_repo_root(start: "str | Path | None" = None) -> Path:
    """The nearest folder at or above ``start`` (default: the working directory) that holds
    pyproject.toml; failing that, the folder above this package (an editable install)."""
    here = Path(start if start is not None else Path.cwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "pyproject.toml").is_file():
            return folder
    return Path(__file__).resolve().parent.parent


def notebook_scale(environ: Mapping[str, str] | None = None,
                   start: "str | Path | None" = None) -> NotebookScale:
    """The notebooks' scale from ``SANDBOX_SCALE`` ("paper", the default, or "quick") and
    ``SANDBOX_FIGURES`` (default: ``<repo>/figures``). ``environ`` defaults to os.environ."""
    env = os.environ if environ is None else environ
    name = env.get("SANDBOX_SCALE", "").strip() or "paper"
    root = find_repo_root(start)
    figures = env.get("SANDBOX_FIGURES", "").strip()
    figures = Path(figures).expanduser() if figures else root / "figures"
    if not figures.is_absolute():
        figures = root / figures
    return NotebookScale.of(name, root, figures)


# --------------------------------------------------------------------------- paper vs ours

# PAPER (style.py): the paper's reported numbers
_PEAK_NAMES = (("0.0", "forward"), (repr(math.pi / 2), "turn left"),
               (repr(-math.pi / 2), "turn right"), (repr(math.pi), "backward"))


def _scale_line(summary: Mapping) -> str:
    return (f"Our run: {summary['trials']} trials × {summary['resets']} episodes × "
            f"{summary['steps_per_reset'] * summary['dt_s']:g} s (scale `{summary['scale']}`); "
            f"the paper: {PAPER_SCALE}.")


def _final(summary: Mapping, name: str) -> tuple[float, float]:
    s = summary["configs"][name]["final_cover_rate"]
    return float(s["mean"]), float(s["std"])


def _finals(runs) -> np.ndarray:
    return np.array([s.final_cover_rate for s in runs])


def _described(lines: Sequence[voice.Statement], size: str) -> list[str]:
    """Markdown: descriptions in the one voice, under a line saying they decide nothing."""
    return [f"Description at this scale ({size}; decides nothing under the protocol): a "
            "difference is stated only where its 95 % bootstrap interval excludes 0.", "",
            *[f"- {s.subject}: **{s.verdict}** — {s.reason}" for s in lines]]


def claim_lines(claims: Mapping | None, ids: Sequence[str], protocol: int | None = None) -> str:
    """Markdown: the registered verdict of each claim in ``ids`` with its one-sentence reason
    (``voice.say``), from the current protocol (2 if it ran); where protocol 1 decided
    otherwise, its verdict too; protocol 3's beside it once it ran. ``claims``: claims.json
    (None: not there)."""
    if not claims:
        return ("The registered verdicts are in `claims.json`, which is not there yet: "
                "`python -m sandbox claims --scale medium`.")
    _, source = voice.stage_of(claims, protocol)
    lines = [f"Registered verdicts ({source}, `docs/protocol.md`; notebook 09):", ""]
    for cid in ids:
        said = voice.say(claims=claims, claim=cid, protocol=protocol)
        line = f"- **{cid}** — {voice.PLAIN_CLAIMS[cid]}. {said.markdown(with_subject=False)}"
        if "protocol 2" in source and claims.get("claims"):
            first = voice.say(claims=claims, claim=cid, protocol=1)
            if first.verdict != said.verdict:
                line += f". Under protocol 1 (A's reading `{claims['claims']['reading']}`): {first.verdict}."
        if protocol is None and (claims.get("protocol_3") or {}).get("claims"):
            third = voice.say(claims=claims, claim=cid, protocol=3)  # the confirmatory replication
            line += (f"{' ' if line.endswith('.') else '. '}**Protocol 3** (the confirmatory replication, "
                     f"{third.source.split(', ')[1]}): "
                     f"{third.markdown(with_subject=False)}")
        lines.append(line)
    return "\n".join(lines)


def compare_cover_rate(summary: Mapping, runs: Mapping | None = None,
                       claims: Mapping | None = None) -> str:
    """Markdown: the paper's eq 22 (A > A' > Random at every time), its final gap and Table 2
    beside ours (summary.json); the final r_s of A, A' and Random compared in the one voice
    (``runs``: name -> the stored trials); the registered verdicts C1-C3 (``claims``)."""
    gap, bins = summary["gap_A_minus_Random_final"], summary["gap_A_minus_Random_bins"]
    rows = ["| | paper | ours |", "|---|---:|---:|"]
    for name in ("A", "A'", "Random"):
        mean, std = _final(summary, name)
        rows.append(f"| final $r_s$ of {name}: mean ± std | not given ± {PAPER['table2_std'][name]:.4f} "
                    f"| {mean:.4f} ± {std:.4f} |")
    rows.append(f"| A − Random at the end | {PAPER['gap_A_minus_Random_final']:.3f} "
                f"({PAPER['gap_A_minus_Random_bins']} bins) | {gap:.4f} ({bins:.1f} bins) |")
    out = [*rows, "", _scale_line(summary)]
    if runs:
        f = {k: _finals(runs[k]) for k in ("A", "A'", "Random")}
        said = [voice.say(x=f[x], y=f[y], names=(x.replace("'", "′"), y.replace("'", "′")),
                          what="final r_s") for x, y in (("A", "A'"), ("A'", "Random"), ("A", "Random"))]
        out += ["", *_described(said, f"{summary['trials']} trials each")]
    return "\n".join(out + ["", claim_lines(claims, ("C1", "C2", "C3"))])


def _peaks(summary: Mapping, name: str) -> dict:
    masses = summary["heatmap_peak_mass_t50"][name]
    return {label: float(masses[key]) for key, label in _PEAK_NAMES if key in masses}


def peak_table(heatmaps: Mapping[str, np.ndarray]) -> str:
    """Markdown: for each heat map (name -> counts), the share of its vectors within ±15° of
    go forward (θ = 0), turn left (π/2), turn right (−π/2) and go backward (π)
    (``motion.peak_mass``); a uniform θ would put 8.3 % in each."""
    rows = ["| | forward | turn left | turn right | backward | all four |",
            "|---|---:|---:|---:|---:|---:|"]
    for name, counts in heatmaps.items():
        m = list(motion.peak_mass(counts).values())
        cells = " | ".join("n/a" if not np.isfinite(x) else f"{100 * x:.1f} %" for x in m)
        total = sum(m)
        rows.append(f"| {name} | {cells} | {'n/a' if not np.isfinite(total) else f'{100 * total:.1f} %'} |")
    rows.append("")
    rows.append("Share of the motion vectors whose angle θ lies within ±15° of each direction "
                "(6 of the 72 columns; a uniform θ puts 8.3 % in each, 33 % in all four).")
    return "\n".join(rows)


def _shares(runs, t_prime: int = T_PRIME) -> dict[str, np.ndarray]:
    """Per trial: the share of its motion vectors (eq 21, t' steps) within ±15° of each of the
    four directions, and of all four ("all four")."""
    per = [list(motion.peak_mass(s.heatmaps[t_prime]).values()) for s in runs]
    per = np.array(per, dtype=float).reshape(len(runs), 4)
    out = {label: per[:, k] for k, (_, label) in enumerate(_PEAK_NAMES)}
    out["turns"] = per[:, 1] + per[:, 2]
    out["all four"] = per.sum(axis=1)
    return out


def compare_heatmaps(summary: Mapping, runs: Mapping | None = None,
                     claims: Mapping | None = None) -> str:
    """Markdown: the paper's Fig 8 (A: four strong responses; Random: spread evenly over
    −π/2 .. π/2) beside our peak shares at t' = 50 (summary.json); A's shares against
    Random's per trial in the one voice (``runs``); the registered verdict C4 (``claims``)."""
    peaks = {name: _peaks(summary, name) for name in ("A", "A'", "Random")}
    rows = [f"| t' = {T_PRIME} | forward | turn left | turn right | backward | all four |",
            "|---|---:|---:|---:|---:|---:|"]
    for name, p in peaks.items():
        rows.append(f"| {name} | " + " | ".join(f"{100 * v:.1f} %" for v in p.values())
                    + f" | {100 * sum(p.values()):.1f} % |")
    out = ["The paper: A shows four strong responses (forward, backward, 90° right, 90° left); "
           "Random spreads evenly from −π/2 to π/2.", "", *rows, "", "Share of vectors within "
           "±15° of each direction; a uniform θ gives 8.3 % each.", "", _scale_line(summary)]
    if runs:
        a, r = _shares(runs["A"]), _shares(runs["Random"])
        said = [voice.say(x=a[k], y=r[k], names=("A", "Random"), what=f"share {k}")
                for k in ("forward", "backward", "turns", "all four")]
        out += ["", *_described(said, f"{len(runs['A'])} trials each, t′ = {T_PRIME}")]
    return "\n".join(out + ["", claim_lines(claims, ("C4",))])


def compare_random_rate(summary: Mapping, by_rr: Mapping | None = None,
                        claims: Mapping | None = None) -> str:
    """Markdown: the paper's Fig 11 (r_s rises as r_r falls from 0.7 to 0.3, about the same
    from 0.3 to 0.1) beside our final r_s per r_r (Random = r_r 1.0); neighbouring r_r
    compared in the one voice (``by_rr``: r_r -> trials); the registered verdict C6."""
    names = {0.1: "A r_r=0.1", 0.3: "A", 0.5: "A r_r=0.5", 0.7: "A r_r=0.7", 1.0: "Random"}
    finals = {rr: _final(summary, n) for rr, n in names.items() if n in summary["configs"]}
    rows = ["| r_r | final $r_s$ (mean ± std) |", "|---:|---:|"]
    rows += [f"| {rr:g}{' (Random)' if rr == 1.0 else ''} | {m:.4f} ± {s:.4f} |"
             for rr, (m, s) in finals.items()]
    out = [*rows, "", _scale_line(summary)]
    if by_rr:
        pairs = [(x, y) for x, y in ((0.3, 0.7), (0.3, 0.5), (0.5, 0.7), (0.1, 0.3)) if x in by_rr and y in by_rr]
        said = [voice.say(x=_finals(by_rr[x]), y=_finals(by_rr[y]), names=(f"r_r = {x:g}", f"r_r = {y:g}"),
                          what="final r_s") for x, y in pairs]
        out += ["", *_described(said, f"{summary['trials']} trials each")]
    return "\n".join(out + ["", claim_lines(claims, ("C6",))])


def compare_time_interval(summaries, t_primes: Sequence[int] = motion.T_PRIMES,
                          claims: Mapping | None = None) -> str:
    """Markdown: the paper's Fig 13 (strong responses only when t' = l_u = 50) beside the
    share of our vectors near the four directions at each t' (``peak_table``); t' = l_u
    against each other t' per trial (paired) in the one voice; the registered verdict C7."""
    runs = analysis.summaries_of(summaries)
    l_u = int(runs[0].explorer["l_u"])
    heat = {int(t): analysis.total_heatmap(runs, t) for t in t_primes}
    table = peak_table({f"t' = {t} ({t * runs[0].dt:g} s)": c for t, c in heat.items()})
    out = [table]
    if l_u in heat:
        base = _shares(runs, l_u)["all four"]
        said = [voice.say(x=base, y=_shares(runs, t)["all four"], paired=True,
                          names=(f"t′ = {l_u}", f"t′ = {t}"), what="share in the four directions")
                for t in heat if t != l_u]
        out += ["", *_described(said, f"{len(runs)} trials of A")]
    return "\n".join(out + ["", claim_lines(claims, ("C7",))])


def compare_discard(summary: Mapping) -> str:
    """Markdown: the project's study of the discard readings (eq 18 with w = 0): final r_s and
    n(U_I) per reading, from summary.json."""
    study = summary["discard_study"]
    rows = ["| reading | final $r_s$ (mean ± std) | n(U_I) at the end |", "|---|---:|---:|"]
    for name, d in study["readings"].items():
        s = d["final_cover_rate"]
        rows.append(f"| {name} | {s['mean']:.4f} ± {s['std']:.4f} | "
                    f"{', '.join(str(n) for n in d['final_n_fragments'])} |")
    default = ", ".join(f"{k} = {v}" for k, v in A_READING.items())
    return "\n".join([f"Algorithm A's reading in this project is `{default}` "
                      f"(``params.A_READING``, chosen by protocol 2's selection stage).", "",
                      *rows, "",
                      f"Study: {study['trials']} trials × {study['resets']} episodes × "
                      f"{summary['steps_per_reset'] * summary['dt_s']:g} s per reading "
                      f"(scale `{summary['scale']}`; not in the paper)."])


def fragment_table(fragments: Sequence[Mapping], limit: int = 12) -> str:
    """Markdown: the extracted fragments I_i in U_I with u_i, v_i and w_i = v_i / u_i (eq 18),
    most played first. ``fragments``: dicts as in EpisodeRecord.fragments / TrialResult.fragments."""
    if not fragments:
        return "U_I is empty: every extracted fragment has been discarded (or none was extracted)."
    rows = ["| I_i | length (steps) | plays | u_i (steps played) | v_i (steps credited) | "
            "w_i = v_i / u_i |", "|---:|---:|---:|---:|---:|---:|"]
    ordered = sorted(fragments, key=lambda f: (-int(f["u"]), int(f["id"])))
    for f in ordered[:limit]:
        u, v = int(f["u"]), int(f["v"])
        w = f"{v / u:.3f}" if u else "n/a"
        rows.append(f"| I_{f['id']} | {len(f['actions'])} | {f['plays']} | {u} | {v} | {w} |")
    if len(ordered) > limit:
        rows.append(f"| … {len(ordered) - limit} more | | | | | |")
    return "\n".join(rows)


# the claims' tables (notebook 09), reachable as ``notebook.claims_table`` and so on
from .claims_tables import (calibration_table, claims_side_by_side, claims_table,  # noqa: E402
                            map_effects, map_reasons, map_settings, orders_table, selection_table,
                            selection_table_2)
