"""The answers of the notebooks' "predict, try, check" tasks, computed from the stored data.

Each notebook (00-07, 09) poses 2-3 tasks: a Markdown cell tagged ``task``, one tagged
``prediction`` for the student, and a hidden code cell tagged ``answer`` that calls
``answer("<notebook>.<N>", scale, results)``. The answer is read from what the notebook reads
(``NotebookScale.figures``: summary.json, claims.json, data/), so it follows the data, and
every comparison in it comes from the one voice (``voice.say``: an interval, never a bare
difference of means). tests/test_tasks.py recomputes each answer.

An ``Answer`` shows as a collapsed ``<details>`` block ("click to show"), so Run All does not
give it away; ``value`` is what the test checks.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161 (eqs 17, 20, 21; Figs 7-13; Table 2).
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable

import numpy as np

from . import motion, voice
from .notebook import NotebookScale
from .reproduce import load_results
from .slider_grid import SliderGrid

__all__ = ["Answer", "TASKS", "answer", "trials_until_clear", "stage_rates", "peak_shares",
           "grid_ranking"]


@dataclass(frozen=True, repr=False)
class Answer:
    """task: "<notebook>.<N>"; value: the checked result (JSON-able); lines: what it says."""

    task: str
    value: object
    lines: tuple[str, ...] = field(default_factory=tuple)

    @property
    def text(self) -> str:
        return "\n".join(self.lines)

    def __repr__(self) -> str:
        return f"Answer to task {self.task}:\n{self.text}"

    def _repr_html_(self) -> str:
        body = "".join(f"<li>{html.escape(line)}</li>" for line in self.lines)
        return (f"<details><summary><b>Answer to task {self.task.split('.')[-1]}</b> "
                f"(click to show)</summary><ul>{body}</ul></details>")


# --------------------------------------------------------------------------- shared pieces

def stage_rates(claims: dict, protocol: int | None = None) -> dict[str, np.ndarray]:
    """Final r_s (eq 20) per trial, in seed order, of each configuration of a claims stage
    ("A", "A'", "A r_r=0.1", "A r_r=0.7", "Random"; ``voice.stage_of``)."""
    stage, _ = voice.stage_of(claims, protocol)
    rates = {k: np.asarray(v["final_cover_rate"], dtype=float) for k, v in stage["lock_in"].items()}
    rates["Random"] = np.asarray(stage["verdicts"]["C2"]["description"]["arguments"]["y"], dtype=float)
    return rates


def trials_until_clear(x: np.ndarray, y: np.ndarray, names: tuple[str, str]
                       ) -> tuple[int | None, list[voice.Statement]]:
    """The first n from which the 95 % interval of mean(x[:n]) - mean(y[:n]) excludes 0 for
    every n up to the last (None: not within the trials there are), and the statement at each n
    from 2 on (``voice.say``)."""
    said = [voice.say(x=x[:n], y=y[:n], names=names, what="final r_s")
            for n in range(2, min(len(x), len(y)) + 1)]
    clear = None
    for k in range(len(said) - 1, -1, -1):
        if not said[k].differs:
            break
        clear = k + 2
    return clear, said


def _until_lines(clear, said, names) -> list[str]:
    x, y = names
    shown = [(n, s) for n, s in enumerate(said, start=2) if n in (2, 3, 5, 10, len(said) + 1) or n == clear]
    lines = [f"first {n} seeds: {s.text}" for n, s in shown]
    head = (f"{x} − {y} is clear (95 % interval excludes 0, and stays so) from {clear} trials each on."
            if clear else f"{x} − {y} is not clear within the {len(said) + 1} trials stored.")
    return [head, *lines, "A bootstrap interval from two or three trials is optimistic: it "
            "cannot see how far a trial may scatter, so count the clear point as a lower bound."]


def peak_shares(runs, t_prime: int = 50, heat: str = "heatmaps") -> np.ndarray:
    """(trials, 4): per trial the share of its motion vectors (eq 21) within ±15° of forward,
    turn left, turn right, backward (``motion.peak_mass``); ``heat="quarter:k"`` reads the
    heat map of quarter k (t' = 50) instead."""
    if heat.startswith("quarter:"):
        maps = [s.quarter_heatmaps[int(heat.split(":")[1])] for s in runs]
    else:
        maps = [s.heatmaps[t_prime] for s in runs]
    return np.array([list(motion.peak_mass(m).values()) for m in maps], dtype=float)


_DIRECTIONS = ("forward", "turn left", "turn right", "backward")


def _grid(scale: NotebookScale) -> SliderGrid | None:
    try:
        return SliderGrid.load(scale.figures / "data")
    except (FileNotFoundError, ValueError):
        return None


def grid_ranking(grid: SliderGrid, cells: dict) -> tuple[object, list, list[voice.Statement]]:
    """Of ``cells`` (label -> Cell), the one with the highest mean final r_s, the labels not
    separated from it (95 % intervals of the means overlap: ``voice.say(means=...)``), and
    the statements against each other cell."""
    best = max(cells, key=lambda k: cells[k].final[0])
    said = {k: voice.say(means=(cells[best].final, c.final), names=(f"{best}", f"{k}"),
                         what="final r_s") for k, c in cells.items() if k != best}
    return best, [k for k, s in said.items() if s.verdict == voice.NO_DIFFERENCE], list(said.values())


def _grid_answer(task: str, scale: NotebookScale, axis: str) -> Answer:
    grid = _grid(scale)
    if grid is None:
        return Answer(task, None, (f"The stored grid is not in {scale.figures / 'data'}: "
                                   "`python -m sandbox slider-grid` makes it.",))
    if axis == "l_u":
        cells = {f"l_u = {l}": grid.cell(grid.spec.reference[0], l) for l in grid.spec.l_u}
    else:
        cells = {f"r_r = {r:g}": grid.cell(r, grid.spec.reference[1]) for r in grid.spec.r_r}
    best, tied, said = grid_ranking(grid, cells)
    end = grid.times_s[-1]
    lines = [f"Highest mean r_s at {end / 1e3:g} × 10³ s: {best} ({voice.num(cells[best].final[0], sign=False)}, "
             f"95 % interval {voice.interval(*cells[best].final[1:], sign=False)}; {grid.random.n} seeds per cell).",
             ("Not separated from it at this size: " + ", ".join(tied) + "." if tied else
              "Every other cell is separated from it.")]
    lines += [s.text for s in said]
    return Answer(task, {"best": best, "not_separated": tied}, tuple(lines))


def _registered(claims, cid: str) -> voice.Statement:
    return voice.say(claims=claims, claim=cid)


def _no_claims(task, scale) -> Answer:
    return Answer(task, None, (f"`claims.json` is not in {scale.figures}: "
                               "`python -m sandbox claims --scale medium` makes it.",))


# --------------------------------------------------------------------------- the tasks

def _grid_l_u(task, scale, results):
    return _grid_answer(task, scale, "l_u")


def _trials_task(task, scale, x_name, y_name, shown) -> Answer:
    claims = scale.claims()
    if claims is None:
        return _no_claims(task, scale)
    rates = stage_rates(claims)
    clear, said = trials_until_clear(rates[x_name], rates[y_name], shown)
    _, source = voice.stage_of(claims)
    return Answer(task, clear, (f"Final r_s of the claims stage ({source}), first n seeds.",
                                *_until_lines(clear, said, shown)))


def _trials_a_random(task, scale, results):
    return _trials_task(task, scale, "A", "Random", ("A", "Random"))


def _discoveries(task, scale, results):
    runs = results.main["Random"]
    per = np.array([np.bincount(s.discoveries[:, 0] // s.steps_per_reset, minlength=s.resets)
                    for s in runs], dtype=float)
    said = voice.say(x=per[:, 0], y=per[:, -1], paired=True, names=("episode 1", f"episode {per.shape[1]}"),
                     what="new sensor values per episode")
    return Answer(task, {"first": float(per[:, 0].mean()), "last": float(per[:, -1].mean()),
                         "verdict": said.verdict},
                  (f"Random finds {per[:, 0].mean():.1f} new sensor values in its first episode of "
                   f"{runs[0].steps_per_reset * runs[0].dt:g} s and {per[:, -1].mean():.1f} in episode "
                   f"{per.shape[1]} (mean of {len(runs)} trials), of 729 bins.", said.text,
                   "New values get rarer as the histogram fills: the method lives on rare events."))


def _near_wall(task, scale, results):
    runs = results.main["Random"]
    near = np.array([(s.box_wall_distance.min(axis=1) < 1.0).mean() for s in runs])
    lines = [f"In {100 * near.mean():.0f} % of Random's episodes some box comes within 1 m of a wall "
             f"(trials range {100 * near.min():.0f}-{100 * near.max():.0f} %, {len(runs)} trials)."]
    claims = scale.claims()
    if claims:
        cal = claims["calibration"]
        row = next((r for r in cal["rows"] if r["setting"] == cal["choice"]["setting"]), None)
        if row:
            lines.append(f"The protocol's R2 asks at least {cal['criteria']['R2_near_wall_episodes_min']:g}; "
                         f"its calibration of `{row['setting']}` measured {row['share_episodes_box_near_wall']:.2f} "
                         f"(R2 {'met' if row['R2'] else 'not met'}).")
    return Answer(task, round(float(near.mean()), 3), tuple(lines))


def _theta_band(task, scale, results):
    share = np.array([motion.share_within(s.heatmaps[50]) for s in results.main["Random"]])
    lines = [f"Random's share of motion vectors with |θ| < π/2 at t′ = 50: {share.mean():.3f} "
             f"(trials {share.min():.3f}-{share.max():.3f}); a θ spread evenly over the circle gives 0.5, "
             "the paper's Random nearly 1."]
    claims = scale.claims()
    if claims:
        lines.append(f"Claim C4 (its part C4b asks at least 0.9), registered: {voice.say(claims=claims, claim='C4').text}.")
    return Answer(task, round(float(share.mean()), 3), tuple(lines))


def _forward_share(task, scale, results):
    shares = peak_shares(results.main["Random"])[:, 0]
    said = voice.say(x=shares, y=np.full(len(shares), 1 / 12), paired=True,
                     names=("Random's forward share", "the uniform 8.3 %"), what="share within ±15° of forward")
    return Answer(task, said.verdict, (said.text, "Straight runs are common even for Random: a "
                                       "fragment of eq 14 is nearly constant over its 0.2-1 s."))


def _empty_sets(task, scale, results):
    empty_a = sum(s.n_fragments == 0 for s in results.main["A"])
    if not results.earlier_a:
        return Answer(task, {"A": int(empty_a)}, (f"{empty_a} of {len(results.main['A'])} seeds end with U_I "
                                                   "empty under A's reading; protocol 1's reading is A's here.",))
    empty_b = sum(s.n_fragments == 0 for s in results.earlier_a)
    seeds = [s.seed for s in results.earlier_a if s.n_fragments == 0]
    return Answer(task, {"base_rate": int(empty_b), "A": int(empty_a)},
                  (f"Under `base_rate` (protocol 1) {empty_b} of {len(results.earlier_a)} seeds end the run "
                   f"with U_I empty (seeds {', '.join(map(str, seeds)) or 'none'}); under A's reading "
                   f"{empty_a} of {len(results.main['A'])}.",))


def _lineage(task, scale, results):
    x = np.array([s.top_lineage_share() for s in results.main["A'"]])
    y = np.array([s.top_lineage_share() for s in results.main["A"]])
    said = voice.say(x=x, y=y, names=("A′", "A"), what="the top lineage's share of plays")
    return Answer(task, said.verdict, (said.text,))


def _r_r_one(task, scale, results):
    rr = results.by_rr()
    lines = ["With r_r = 1 every piece of eq 17 is a fresh random fragment: A still extracts, but "
             "never replays, so it moves like Random (its curve still parts from Random's with the "
             "same seed, because each piece draws one more random number)."]
    value = {}
    if 0.7 in rr and 1.0 in rr:
        said = voice.say(x=[s.final_cover_rate for s in rr[0.7]], y=[s.final_cover_rate for s in rr[1.0]],
                         names=("r_r = 0.7", "Random (r_r = 1)"), what="final r_s")
        lines.append(f"The nearest stored trials: {said.text}.")
        value["rr07_vs_random"] = said.verdict
    grid = _grid(scale)
    if grid is not None:
        top = max(grid.spec.r_r)
        said = voice.say(means=(grid.cell(top, grid.spec.reference[1]).final, grid.random.final),
                         names=(f"r_r = {top:g}", "Random"), what="final r_s")
        lines.append(f"On the stored grid: {said.text}.")
        value["grid_top_vs_random"] = said.verdict
    return Answer(task, value, tuple(lines))


def _trials_a_aprime(task, scale, results):
    return _trials_task(task, scale, "A", "A'", ("A", "A′"))


def _table2(task, scale, results):
    stds = {k: float(np.std([s.final_cover_rate for s in results.main[k]], ddof=1)) for k in ("A", "A'", "Random")}
    lines = ["Our spreads (std of the final r_s, ddof 1): " + ", ".join(f"{k.replace(chr(39), '′')} {v:.4f}"
                                                                        for k, v in stds.items()) + "."]
    claims = scale.claims()
    verdict = None
    if claims:
        said = _registered(claims, "C3")
        verdict = said.verdict
        lines.append(f"Claim C3 (Table 2's order), registered: {said.text}.")
    return Answer(task, verdict, tuple(lines))


def _largest_direction(task, scale, results):
    per = peak_shares(results.main["A"])
    order = np.argsort(-per.mean(axis=0), kind="stable")
    first, second = _DIRECTIONS[order[0]], _DIRECTIONS[order[1]]
    said = voice.say(x=per[:, order[0]], y=per[:, order[1]], paired=True, names=(first, second),
                     what="A's share within ±15°")
    return Answer(task, {"largest": first, "verdict": said.verdict},
                  (f"A's largest share at t′ = 50 is {first} ({100 * per[:, order[0]].mean():.1f} %), then "
                   f"{second} ({100 * per[:, order[1]].mean():.1f} %).", said.text))


def _quarters(task, scale, results):
    q1, q2 = (peak_shares(results.main["A"], heat=f"quarter:{k}")[:, 1:3].sum(axis=1) for k in (0, 1))
    said = voice.say(x=q2, y=q1, paired=True, names=("quarter 2", "quarter 1"), what="A's share of ±90° turns")
    lines = [f"Description at this scale: {said.text}."]
    claims = scale.claims()
    verdict = None
    if claims:
        reg = _registered(claims, "C5")
        verdict = reg.verdict
        lines.append(f"Claim C5, registered: {reg.text}.")
    return Answer(task, {"C5": verdict, "description": said.verdict}, tuple(lines))


def _grid_r_r(task, scale, results):
    return _grid_answer(task, scale, "r_r")


def _level_01_03(task, scale, results):
    rr = results.by_rr()
    lines, value = [], {}
    if 0.1 in rr and 0.3 in rr:
        said = voice.say(x=[s.final_cover_rate for s in rr[0.1]], y=[s.final_cover_rate for s in rr[0.3]],
                         names=("r_r = 0.1", "r_r = 0.3"), what="final r_s")
        lines.append(f"Description at this scale: {said.text}.")
        value["description"] = said.verdict
    claims = scale.claims()
    if claims:
        reg = _registered(claims, "C6")
        lines.append(f"Claim C6 (its part C6b asks 'level within ±0.03'), registered: {reg.text}.")
        value["C6"] = reg.verdict
    return Answer(task, value, tuple(lines))


def _trials_r_r(task, scale, results):
    return _trials_task(task, scale, "A", "A r_r=0.7", ("r_r = 0.3", "r_r = 0.7"))


def _largest_t_prime(task, scale, results):
    runs = results.main["A"]
    t_primes = sorted(runs[0].heatmaps)
    shares = {t: peak_shares(runs, t).sum(axis=1) for t in t_primes}
    order = sorted(t_primes, key=lambda t: -shares[t].mean())
    said = voice.say(x=shares[order[0]], y=shares[order[1]], paired=True,
                     names=(f"t′ = {order[0]}", f"t′ = {order[1]}"), what="share in the four directions")
    return Answer(task, {"largest": int(order[0]), "verdict": said.verdict},
                  (f"A's motion vectors sit most in the four directions at t′ = {order[0]} steps "
                   f"({100 * shares[order[0]].mean():.1f} %), then t′ = {order[1]} "
                   f"({100 * shares[order[1]].mean():.1f} %); the paper expects t′ = l_u = 50.", said.text))


def _c7(task, scale, results):
    claims = scale.claims()
    if claims is None:
        return _no_claims(task, scale)
    reg = _registered(claims, "C7")
    return Answer(task, reg.verdict, (f"Claim C7, registered: {reg.text}.",))


def _ten_seeds(task, scale, results):
    claims = scale.claims()
    second = (claims.get("protocol_2") or {}).get("map") or {}
    if not second.get("column"):
        return Answer(task, None, ("Protocol 2's column of the claims map is not in this claims.json.",))
    setting = claims["map"]["chosen"]["setting"]
    said = voice.say(claims=claims, claim="C1", setting=setting, column=second["column"])
    decisive = _registered(claims, "C1")
    return Answer(task, said.verdict,
                  (f"On the map's {second.get('trials', '?')} seeds ({setting} / {second['column']}), C1 {said.text}.",
                   f"On the decisive 30 seeds, C1 {decisive.text}.",
                   "A lead that shows on 30 seeds need not show on 10: the map's cells decide less."))


def _r1(task, scale, results):
    rows = scale.claims()["calibration"]["rows"]
    meets = [r["setting"] for r in rows if r["R1"]]
    top = max(rows, key=lambda r: r["theta_share_within_90deg"])
    return Answer(task, len(meets),
                  (f"{len(meets)} of {len(rows)} candidate worlds meet R1 (θ share ≥ 0.9); the largest θ share "
                   f"is {top['theta_share_within_90deg']:.3f} ({top['setting']}).",))


def _changed(task, scale, results):
    claims = scale.claims()
    if not (claims.get("protocol_2") or {}).get("claims"):
        return Answer(task, None, ("Protocol 2 has not run on this claims.json.",))
    changed = []
    for cid in claims["claims"]["verdicts"]:
        one, two = (voice.say(claims=claims, claim=cid, protocol=p).verdict for p in (1, 2))
        if one != two:
            changed.append(f"{cid}: {one} → {two}")
    return Answer(task, [c.split(":")[0] for c in changed],
                  ("Changed from protocol 1 to protocol 2: " + ("; ".join(changed) or "none") + ".",))


_Task = Callable[[str, NotebookScale, object], Answer]
TASKS: MappingProxyType = MappingProxyType({  # "<notebook>.<N>": the N-th task of the notebook
    "00.1": _trials_a_random, "00.2": _grid_l_u,
    "01.1": _discoveries, "01.2": _near_wall,
    "02.1": _theta_band, "02.2": _forward_share,
    "03.1": _empty_sets, "03.2": _lineage,
    "04.1": _table2, "04.2": _trials_a_aprime, "04.3": _r_r_one,
    "05.1": _largest_direction, "05.2": _quarters,
    "06.1": _level_01_03, "06.2": _trials_r_r, "06.3": _grid_r_r,
    "07.1": _largest_t_prime, "07.2": _c7,
    "09.1": _r1, "09.2": _changed, "09.3": _ten_seeds,
})
_NEEDS_TRIALS = frozenset({"01.1", "01.2", "02.1", "02.2", "03.1", "03.2", "04.1", "04.3", "05.1",
                           "05.2", "06.1", "07.1"})


def answer(task: str, scale: NotebookScale, results=None) -> Answer:
    """The answer to ``task`` ("<notebook>.<N>", a key of TASKS) from the data ``scale``
    reads; ``results``: the notebook's ``load_results(scale.figures)`` (read again if None)."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
    if results is None and task in _NEEDS_TRIALS:
        results = load_results(scale.figures)
    return TASKS[task](task, scale, results)

