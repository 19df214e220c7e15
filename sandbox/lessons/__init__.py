"""The notebooks' "predict, try, check" tasks: their answers, computed from the stored data,
their levels, and the notes a teacher reads beside them.

Each notebook (00-07, 09) poses 3-4 tasks at three levels (``LEVELS``): a warm-up, one or two
core tasks and an extension, which changes code (a 5-line experiment, a claim tested on new
seeds, or in 03 "write your own discard rule", ``try_reading``). A task is a Markdown cell
tagged ``task``, at once followed by one tagged ``prediction`` for the student; the evidence
comes after the prediction (code cells tagged ``evidence-<nb>.<N>``, or drawn in the "try"
step), then a code cell tagged ``answer`` that calls ``answer("<notebook>.<N>", scale,
results)``. The answer is read from what the notebook reads (``NotebookScale.figures``), and
every comparison in it comes from the one voice (``voice``): an interval, never a bare
difference of means; few seeds are told by ``voice.say_few`` (a t interval, at least
``voice.FEW_MIN_N`` seeds), two stored means by the interval of their difference
(``voice.say_between``), never by whether their intervals overlap.

``notes.NOTES`` holds each task's level, the reasoning and the misconceptions to expect: the teacher
copies of the course pack show them (``export``), the student copies hold no answer at all.
tests/test_tasks.py recomputes each answer. ``runs`` holds the seeds lesson and the extensions'
runs, ``pack`` the course pack's student and teacher copies and its handout.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161 (eqs 14, 17-21; Figs 7-13; Table 2).
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Callable

import numpy as np

from .. import motion, voice
from ..notebook import NotebookScale
from ..params import T_PRIME
from ..reproduce import load_results
from ..slider_grid import SliderGrid
from .common import Answer, _grid, peak_shares, stage_rates, trials_until_clear
from .notes import LEVELS, NOTES, Note, notes_markdown
from .runs import EXTENSION_SEEDS, ReadingTrial, SeedRows, by_seeds, extension_size, try_reading

__all__ = ["Answer", "TASKS", "NOTES", "LEVELS", "Note", "answer", "trials_until_clear",
           "stage_rates", "peak_shares", "grid_ranking", "by_seeds", "SeedRows", "extension_size",
           "try_reading", "ReadingTrial", "answer_strings", "EXTENSION_SEEDS", "notes_markdown"]



def _until_lines(clear, said, names) -> list[str]:
    x, y = names
    shown = [(n, s) for n, s in enumerate(said, start=1) if n in (1, 3, 5, 10, len(said)) or n == clear]
    lines = [f"first {n} seed{'s' if n > 1 else ''}: {s.text}" for n, s in shown]
    head = (f"{x} − {y} is clear (95 % t interval excludes 0, and stays so) from {clear} trials each on"
            + (f", the smallest number the rule allows ({voice.FEW_MIN_N}): the effect is large "
               "against the scatter of single trials." if clear == voice.FEW_MIN_N else ".")
            if clear else f"{x} − {y} is not clear within the {len(said)} trials stored.")
    return [head, *lines, f"Below {voice.FEW_MIN_N} seeds the rule says it cannot tell: with one or two "
            "numbers the scatter of a trial cannot be estimated well enough to trust an interval."]


_DIRECTIONS = ("forward", "turn left", "turn right", "backward")


def grid_ranking(grid: SliderGrid, cells: dict) -> tuple[object, list, list[voice.Statement]]:
    """Of ``cells`` (label -> Cell), the one with the highest mean final r_s, the labels it is
    not clearly ahead of (the 95 % interval of the DIFFERENCE includes 0, from the two cells'
    intervals: ``voice.say_between``; overlapping intervals are not a test), and the statements
    against each other cell."""
    best = max(cells, key=lambda k: cells[k].final[0])
    n = grid.random.n
    said = {k: voice.say_between((cells[best].final, c.final), names=(f"{best}", f"{k}"),
                                 what="final r_s", n=f"{n} seeds each; the interval of the difference")
            for k, c in cells.items() if k != best}
    return best, [k for k, s in said.items() if s.verdict == voice.NO_DIFFERENCE], list(said.values())


def _grid_answer(task: str, scale: NotebookScale, axis: str) -> Answer:
    grid = _grid(scale)
    if grid is None:
        return Answer(task, None, (f"The stored grid is not in {scale.figures.name}/data: "
                                   "`python -m sandbox slider-grid` makes it.",))
    if axis == "l_u":
        cells = {f"l_u = {l}": grid.cell(grid.spec.reference[0], l) for l in grid.spec.l_u}
    else:
        cells = {f"r_r = {r:g}": grid.cell(r, grid.spec.reference[1]) for r in grid.spec.r_r}
    best, tied, said = grid_ranking(grid, cells)
    end = grid.times_s[-1]
    lines = [f"Highest mean r_s at {end / 1e3:g} × 10³ s: {best} ({voice.num(cells[best].final[0], sign=False)}, "
             f"95 % interval {voice.interval(*cells[best].final[1:], sign=False)}; {grid.random.n} seeds per cell).",
             ("Not clearly behind it (the interval of the difference includes 0): " + ", ".join(tied) + "."
              if tied else "It is clearly ahead of every other cell (each difference's interval excludes 0).")]
    lines += [s.text for s in said]
    return Answer(task, {"best": best, "not_separated": tied}, tuple(lines))


def _registered(claims, cid: str) -> voice.Statement:
    return voice.say(claims=claims, claim=cid)


def _no_claims(task, scale) -> Answer:
    return Answer(task, None, (f"`claims.json` is not in {scale.figures.name}/: "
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
                   "New values get rarer as the histogram fills: the method lives on rare events."),
                  (said.text,))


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
    share = np.array([motion.share_within(s.heatmaps[T_PRIME]) for s in results.main["Random"]])
    lines = [f"Random's share of motion vectors with |θ| < π/2 at t′ = {T_PRIME}: {share.mean():.3f} "
             f"(trials {share.min():.3f}-{share.max():.3f}); a θ spread evenly over the circle gives 0.5, "
             "the paper's Random nearly 1."]
    claims = scale.claims()
    if claims:
        reg = voice.say(claims=claims, claim='C4')
        lines.append(f"Claim C4 (its part C4b asks at least 0.9), registered: {reg.text}.")
        return Answer(task, round(float(share.mean()), 3), tuple(lines), (reg.reason,))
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
    return Answer(task, said.verdict, (f"Ten trials each: {said.text}.",))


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
    verdict, evidence = None, ()
    if claims:
        said = _registered(claims, "C3")
        verdict, evidence = said.verdict, (said.reason,)
        lines.append(f"Claim C3 (Table 2's order), registered: {said.text}.")
    return Answer(task, verdict, tuple(lines), evidence)


def _largest_direction(task, scale, results):
    per = peak_shares(results.main["A"])
    order = np.argsort(-per.mean(axis=0), kind="stable")
    first, second = _DIRECTIONS[order[0]], _DIRECTIONS[order[1]]
    said = voice.say(x=per[:, order[0]], y=per[:, order[1]], paired=True, names=(first, second),
                     what="A's share within ±15°")
    return Answer(task, {"largest": first, "verdict": said.verdict},
                  (f"A's largest share at t′ = {T_PRIME} is {first} ({100 * per[:, order[0]].mean():.1f} %), then "
                   f"{second} ({100 * per[:, order[1]].mean():.1f} %).", f"Trial by trial: {said.text}."))


def _quarters(task, scale, results):
    q1, q2 = (peak_shares(results.main["A"], heat=f"quarter:{k}")[:, 1:3].sum(axis=1) for k in (0, 1))
    said = voice.say(x=q2, y=q1, paired=True, names=("quarter 2", "quarter 1"), what="A's share of ±90° turns")
    lines = [f"Description at this scale: {said.text}."]
    claims = scale.claims()
    verdict, evidence = None, ()
    if claims:
        reg = _registered(claims, "C5")
        verdict, evidence = reg.verdict, (reg.reason,)
        lines.append(f"Claim C5, registered: {reg.text}.")
    return Answer(task, {"C5": verdict, "description": said.verdict}, tuple(lines), evidence)


def _grid_r_r(task, scale, results):
    return _grid_answer(task, scale, "r_r")


def _level_01_03(task, scale, results):
    rr = results.by_rr()
    lines, value, evidence = [], {}, []
    if 0.1 in rr and 0.3 in rr:
        said = voice.say(x=[s.final_cover_rate for s in rr[0.1]], y=[s.final_cover_rate for s in rr[0.3]],
                         names=("r_r = 0.1", "r_r = 0.3"), what="final r_s")
        lines.append(f"Description at this scale: {said.text}.")
        value["description"] = said.verdict
        evidence.append(said.reason)
    claims = scale.claims()
    if claims:
        reg = _registered(claims, "C6")
        lines.append(f"Claim C6 (its part C6b asks 'level within ±0.03'), registered: {reg.text}.")
        value["C6"] = reg.verdict
        evidence.append(reg.reason)
    return Answer(task, value, tuple(lines), tuple(evidence))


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
                   f"({100 * shares[order[1]].mean():.1f} %); the paper expects t′ = l_u = 50.",
                   f"The same trials at both t′: {said.text}."))


def _c7(task, scale, results):
    claims = scale.claims()
    if claims is None:
        return _no_claims(task, scale)
    reg = _registered(claims, "C7")
    return Answer(task, reg.verdict, (f"Claim C7, registered: {reg.text}.",), (reg.reason,))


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
                   f"is {top['theta_share_within_90deg']:.3f} ({top['setting']}).",),
                  (f"{top['theta_share_within_90deg']:.3f}",))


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


def _headline(task, scale, results):
    f = {k: np.array([s.final_cover_rate for s in results.main[k]]) for k in ("A", "Random")}
    said = voice.say(x=f["A"], y=f["Random"], names=("A", "Random"), what="final r_s")
    ratio = f["A"].mean() / f["Random"].mean()
    return Answer(task, said.verdict,
                  (f"At the paper's scale A ends at r_s {f['A'].mean():.3f} ({f['A'].mean() * 729:.0f} of 729 "
                   f"bins), Random at {f['Random'].mean():.3f}: A finds {ratio:.1f} times as many "
                   f"({len(f['A'])} trials each).", f"As a difference: {said.text}.",
                   "The paper's own gap is 0.092 (67 bins): ours is larger, on a world the paper does not "
                   "describe in full (notebook 09)."), (said.reason,))


def _stage_few(claims, x_name, y_name, names, n=3, level=0.95) -> voice.Statement:
    rates = stage_rates(claims)
    return voice.say_few(rates[x_name][:n], rates[y_name][:n], names=names, what="final r_s", level=level)


def _new_seeds_answer(task, scale, x_name, y_name, names, extra=()) -> Answer:
    """A reference for a claim tested on new seeds: the first three seeds of the claims stage
    (50 episodes) and all 30, told as the student's run is told (``voice.say_few``)."""
    claims = scale.claims()
    if claims is None:
        return _no_claims(task, scale)
    three = _stage_few(claims, x_name, y_name, names)
    rates = stage_rates(claims)
    every = voice.say_few(rates[x_name], rates[y_name], names=names, what="final r_s")
    return Answer(task, {"three": three.verdict, "all": every.verdict},
                  ("Your run is yours: judge it by its t interval, not by its sign alone.",
                   f"For reference, the first 3 seeds of the claims stage (50 episodes each): {three.text}.",
                   f"All {len(rates[x_name])} seeds of the claims stage: {every.text}.", *extra))


def _new_seeds_a_random(task, scale, results):
    return _new_seeds_answer(task, scale, "A", "Random", ("A", "Random"),
                             ("A difference this large against the scatter of single trials shows on "
                              "three seeds even at 10 episodes.",))


def _new_seeds_a_aprime(task, scale, results):
    return _new_seeds_answer(task, scale, "A", "A'", ("A", "A′"),
                             ("A and A′ are one algorithm until discards matter: three seeds of 10 "
                              "episodes will rarely tell them apart.",))


def _new_seeds_r_r(task, scale, results):
    return _new_seeds_answer(task, scale, "A", "A r_r=0.7", ("r_r = 0.3", "r_r = 0.7"))


def _new_seeds_level(task, scale, results):
    claims = scale.claims()
    if claims is None:
        return _no_claims(task, scale)
    three = _stage_few(claims, "A r_r=0.1", "A", ("r_r = 0.1", "r_r = 0.3"), level=0.90)
    inside = -0.03 < three.low and three.high < 0.03
    return Answer(task, {"three_inside_margin": bool(inside)},
                  ("To call two settings level, the interval of their difference must lie inside the "
                   "margin ±0.03, not merely include 0.",
                   f"The first 3 seeds of the claims stage: {three.text}; "
                   + ("inside ±0.03: level." if inside else "not inside ±0.03: three seeds cannot show level."),
                   "Absence of a clear difference is not evidence of no difference."))


def _discoveries_per_episode(task, scale, results):
    runs = results.main["Random"]
    per = np.array([np.bincount(s.discoveries[:, 0] // s.steps_per_reset, minlength=s.resets)
                    for s in runs], dtype=float)
    first = per[:, :10].mean(axis=0)
    return Answer(task, [round(float(v), 1) for v in first],
                  ("Mean new sensor values per episode of the stored Random trials, episodes 1-10: "
                   + ", ".join(f"{v:.1f}" for v in first) + f" ({len(runs)} trials).",
                   "One seed scatters around this: a single episode may find none or a dozen."))


def _time_bases(task, scale, results):
    from ..algorithm import f_rnd

    rng = np.random.default_rng(9301)
    jumps, clipped = {}, {}
    for base in ("seconds", "steps", "periods"):
        pieces = [f_rnd(50, rng, time_base=base) for _ in range(500)]
        jumps[base] = round(float(np.mean([np.abs(np.diff(p, axis=0)).mean() for p in pieces])), 3)
        clipped[base] = round(float(np.mean(np.abs(np.concatenate(pieces)) >= 1)), 2)
    smooth = min(jumps, key=jumps.get)
    return Answer(task, {"step_change": jumps, "clipped": clipped},
                  ("500 fragments of 50 steps per time base, seed 9301: mean change of a wheel value from "
                   "one step to the next " + ", ".join(f"{k} {v:.3f}" for k, v in jumps.items())
                   + "; share clipped at full speed " + ", ".join(f"{k} {v:.2f}" for k, v in clipped.items()) + ".",
                   f"The smoothest signal comes from `{smooth}`; how often a wheel saturates hardly depends "
                   "on the time base: the time base changes how a wheel moves, not how hard."))


def _new_seed_peaks(task, scale, results):
    per = {k: peak_shares(results.main[k]).mean(axis=0) for k in ("A", "Random")}
    return Answer(task, {k: round(float(v[0]), 3) for k, v in per.items()},
                  (f"Stored trials at t′ = {T_PRIME}, share within ±15° of forward / turn left / turn right / "
                   "backward: " + "; ".join(f"{k} " + " / ".join(f"{100 * x:.1f} %" for x in v)
                                            for k, v in per.items()) + ".",
                   "A run of 5 episodes on one seed scatters around these; compare directions within "
                   "the run rather than the run with these means."))


def _l_u_100(task, scale, results):
    grid = _grid(scale)
    lines = ["The paper's explanation predicts the structure to move to t′ = l_u = 100."]
    value = None
    if grid is not None and 100 in grid.spec.l_u:
        cell = grid.cell(grid.spec.reference[0], 100)
        shares = {t: float(sum(motion.peak_mass(cell.heat[k]).values()))
                  for k, t in enumerate(grid.t_primes)}
        value = {int(t): round(v, 3) for t, v in shares.items()}
        lines.append(f"The stored grid's cell r_r = {grid.spec.reference[0]:g}, l_u = 100 ({cell.n} seeds "
                     "summed): share in the four directions " + ", ".join(
                         f"t′ = {t} {100 * v:.1f} %" for t, v in shares.items()) + ".")
    return Answer(task, value, tuple(lines))


def _own_reading(task, scale, results):
    claims = scale.claims()
    lines = ["Your reading is judged beside lifetime_rate on the same seeds (paired), by a t interval: "
             "with three seeds only a large difference shows."]
    if claims and (claims.get("protocol_2") or {}).get("selection"):
        rows = claims["protocol_2"]["selection"]["rows"]
        lines.append("For reference, protocol 2's candidates on its selection seeds (200 episodes): " + "; ".join(
            f"{r['reading']} r_s {r['final_cover_rate_mean']:.3f}, a set kept on {r['seeds_keeping']} of "
            f"{len(r['seeds'])} seeds" for r in rows) + ".")
    lines.append("A reading that never discards is A′; one that discards everything soon is close to "
                 "Random: the interesting readings sit between.")
    return Answer(task, None, tuple(lines))


_Task = Callable[[str, NotebookScale, object], Answer]
TASKS: MappingProxyType = MappingProxyType({  # "<notebook>.<N>": the N-th task of the notebook
    "00.1": _headline, "00.2": _trials_a_random, "00.3": _grid_l_u, "00.4": _new_seeds_a_random,
    "01.1": _discoveries, "01.2": _near_wall, "01.3": _discoveries_per_episode,
    "02.1": _theta_band, "02.2": _forward_share, "02.3": _time_bases,
    "03.1": _empty_sets, "03.2": _lineage, "03.3": _own_reading,
    "04.1": _table2, "04.2": _trials_a_aprime, "04.3": _r_r_one, "04.4": _new_seeds_a_aprime,
    "05.1": _largest_direction, "05.2": _quarters, "05.3": _new_seed_peaks,
    "06.1": _level_01_03, "06.2": _trials_r_r, "06.3": _grid_r_r, "06.4": _new_seeds_r_r,
    "07.1": _largest_t_prime, "07.2": _c7, "07.3": _l_u_100,
    "09.1": _r1, "09.2": _changed, "09.3": _ten_seeds, "09.4": _new_seeds_level,
})
_NEEDS_TRIALS = frozenset({"00.1", "01.1", "01.2", "01.3", "02.1", "02.2", "03.1", "03.2", "04.1", "04.3",
                           "05.1", "05.2", "05.3", "06.1", "07.1"})


def answer_strings(answers) -> list[str]:
    """Every line of every answer in ``answers`` (an iterable of Answer), as shown: what a
    student copy must not hold."""
    return [line for a in answers for line in a.lines if line.strip()]


def answer(task: str, scale: NotebookScale, results=None) -> Answer:
    """The answer to ``task`` ("<notebook>.<N>", a key of TASKS) from the data ``scale``
    reads; ``results``: the notebook's ``load_results(scale.figures)`` (read again if None)."""
    if task not in TASKS:
        raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
    if results is None and task in _NEEDS_TRIALS:
        results = load_results(scale.figures)
    return TASKS[task](task, scale, results)

