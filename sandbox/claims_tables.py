"""The claims in Markdown, for notebook 09 and docs/decisive-test.md: the calibration, the
selections, the seven verdicts per protocol side by side (each with its reason from the one
voice, ``voice.say``), every verdict under both orders of the rule's branches, and what a
claims-map cell's effect is.

Every number is read from ``claims.json`` at run time, never typed in (docs/protocol.md).
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from . import voice
from .world import WorldParams

__all__ = ["calibration_table", "map_settings", "selection_table", "claims_table",
           "selection_table_2", "claims_side_by_side", "orders_table", "map_effects", "map_reasons"]


def _num(x, digits: int = 3) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{digits}f}"


def calibration_table(claims: Mapping) -> str:
    """Markdown: every world tried on Random (claims.json "calibration"), R1-R3, the choice,
    and the descriptive probes (which choose nothing)."""
    cal = claims["calibration"]
    c = cal["criteria"]
    mark = {True: "✓", False: "✗"}
    lines = [f"| setting | θ share (R1 ≥ {c['R1_theta_share_min']:g}) | box near a wall "
             f"(R2 ≥ {c['R2_near_wall_episodes_min']:g}) | box travel, m (R3 ≥ {c['R3_box_travel_min_m']:g}) "
             f"| discoveries (R3 ≥ {c['R3_discoveries_min']:g}) | passes |", "|---|---:|---:|---:|---:|:---:|"]
    rows = [(r, "") for r in cal["rows"]] + [(r, " (probe)") for r in cal.get("probes", [])]
    for r, note in rows:
        name = f"**{r['setting']}**" if r["setting"] == cal["choice"]["setting"] else r["setting"]
        lines.append(f"| {name}{note} | {r['theta_share_within_90deg']:.3f} {mark[r['R1']]} | "
                     f"{r['share_episodes_box_near_wall']:.2f} {mark[r['R2']]} | "
                     f"{r['box_travel_m_per_episode']:.2f} | {r['discoveries_per_episode']:.2f} "
                     f"{mark[r['R3']]} | {mark[r['passes']]} |")
    first = cal["rows"][0]
    lines.append("")
    lines.append(f"Random only, {first['trials']} trials × {first['episodes_per_trial']} episodes per "
                 f"setting (seeds {cal['seeds'][0]}–{cal['seeds'][-1]}). Frozen: "
                 f"**{cal['choice']['setting']}** — {cal['choice']['reason']}.")
    return "\n".join(lines)


def map_settings(claims: Mapping) -> str:
    """Markdown: the settings of the claims map in order, each with what it changes from the
    one before (claims.json "calibration" rows: eq 14's time base and coefficients, the motor,
    the solver iterations)."""
    keys = ("time_base", "coefficients", "motor", "solver_iterations")
    rows = {r["setting"]: r for r in claims["calibration"]["rows"]}
    lines, before = [], None
    for name in claims["map"]["settings"]:
        row = rows.get(name)
        if row is None:
            lines.append(f"- `{name}`")
            continue
        what = ", ".join(f"{k.replace('_', ' ')} {row[k]}" for k in keys)
        if before is None:
            lines.append(f"- `{name}`: {what}")
        else:
            changed = [f"{k.replace('_', ' ')} {before[k]} → {row[k]}" for k in keys if row[k] != before[k]]
            lines.append(f"- `{name}`: as the one above but {', '.join(changed) or 'nothing'}")
        before = row
    chosen = claims["map"]["chosen"]["setting"]
    return "\n".join([f"The claims map's {len(claims['map']['settings'])} settings, in its order "
                      f"(the frozen one: `{chosen}`):", "", *lines])


def selection_table(claims: Mapping) -> str:
    """Markdown: A with each candidate discard reading on the selection seeds, and the choice."""
    sel = claims["selection"]
    lines = ["| reading | mean final r_s | median final n(U_I) | n(U_I) per trial | "
             "most played lineage's share of plays (median) |", "|---|---:|---:|---|---:|"]
    for r in sel["rows"]:
        name = f"**{r['reading']}**" if r["reading"] == sel["choice"]["reading"] else r["reading"]
        shares = [x for x in r["top_lineage_share"] if x is not None and math.isfinite(x)]
        lines.append(f"| {name} | {r['final_cover_rate_mean']:.3f} | {r['median_final_n_fragments']:g} | "
                     f"{', '.join(map(str, r['final_n_fragments']))} | "
                     f"{_num(float(np.median(shares)) if shares else None, 2)} |")
    lines.append("")
    lines.append(f"Algorithm A on `{sel['setting']}`, seeds {sel['rows'][0]['seeds'][0]}–"
                 f"{sel['rows'][0]['seeds'][-1]}. Frozen: **{sel['choice']['reading']}** — "
                 f"{sel['choice']['reason']}.")
    return "\n".join(lines)


def claims_table(claims: Mapping, sensitivity: bool = True, protocol: int = 1) -> str:
    """Markdown: the seven verdicts of a protocol's 30-trial stage (default protocol 1), each
    with its reason in plain words (``voice.say``), effect and 95 % CI."""
    stage, _ = voice.stage_of(claims, protocol)
    lines = ["| claim | the paper says | verdict, and why | effect [95 % CI] |", "|---|---|---|---|"]
    for cid, item in stage["verdicts"].items():
        v, said = item["verdict"], voice.say(claims=claims, claim=cid, protocol=protocol)
        lines.append(f"| {cid} | {item['text']} | {said.markdown(with_subject=False)} | {_num(v['effect'])} "
                     f"[{_num(v['ci_low'])}, {_num(v['ci_high'])}] |")
    lines.append("")
    lines.append(f"{stage['trials']} fresh trials per configuration (seeds {stage['seeds'][0]}–"
                 f"{stage['seeds'][-1]}) × {stage['resets']} episodes of "
                 f"{stage['steps_per_reset'] * WorldParams.dt:g} s, on `{stage['setting']}` with A's "
                 f"reading `{stage['reading']}`; bootstrap B = {claims['bootstrap']['B']:,}, seed "
                 f"{claims['bootstrap']['seed']}, α = {claims['bootstrap']['alpha']} per claim (Holm). "
                 f"For a claim in parts the effect is its first part's. A \"greater\" claim also "
                 f"fails when its difference is shown to lie within the margin (±0.03 for r_s) and "
                 f"its lead is not shown: the equivalence rule, which counts a lead that small as "
                 f"none. Where both are shown (a lead, inside the margin) the verdict takes "
                 f"\"holds\", and says so (protocol 3 fixed this order; protocols 1 and 2 never "
                 f"wrote one down: docs/protocol.md, deviation 5).")
    if sensitivity and "sensitivity" in stage:
        extra = "; ".join(f"{cid} {voice.say(claims=claims, claim=cid, protocol=protocol, sensitivity=True).text}"
                          for cid in stage["sensitivity"]["verdicts"])
        lines.append(f"Sensitivity ({stage['sensitivity']['note']}): {extra}.")
    return "\n".join(lines)




def selection_table_2(claims: Mapping) -> str:
    """Markdown: protocol 2's candidates on its selection seeds (claims.json "protocol_2"),
    every figure the addendum reports, and the choice."""
    sel = claims["protocol_2"]["selection"]
    lines = ["| reading | seeds keeping a set | n(U_I) at episode 10 / 50 / 100 / 200 (median [min, max]) "
             "| most ever held (median) | discards in the 2nd half (median) | final r_s, mean ± sd "
             "| top lineage's share (median) |", "|---|---:|---|---:|---:|---:|---:|"]
    for r in sel["rows"]:
        name = f"**{r['reading']}**" if r["reading"] == sel["choice"]["reading"] else r["reading"]
        at = " / ".join(f"{a['median']:g} [{a['min']}, {a['max']}]" for a in r["n_fragments_at_episode_end"].values())
        shares = [x for x in r["top_lineage_share"] if x is not None and math.isfinite(x)]
        lines.append(f"| {name} | {r['seeds_keeping']} of {len(r['seeds'])} | {at} | "
                     f"{float(np.median(r['max_held'])):g} | {float(np.median(r['discards_in_second_half'])):g} | "
                     f"{r['final_cover_rate_mean']:.3f} ± {r['final_cover_rate_std']:.3f} | "
                     f"{_num(float(np.median(shares)) if shares else None, 2)} |")
    seeds = sel["rows"][0]["seeds"]
    lines += ["", f"Algorithm A on `{sel['setting']}`, seeds {seeds[0]}–{seeds[-1]} × 200 episodes "
              f"(docs/protocol.md, addendum). Chosen: **{sel['choice']['reading']}** — "
              f"{sel['choice']['reason']}."]
    return "\n".join(lines)


def claims_side_by_side(claims: Mapping) -> str:
    """Markdown: each claim's verdict under every protocol that ran (1; 2: fresh seeds, A's
    reading chosen again; 3: the confirmatory replication), each with its reason in plain
    words. Earlier protocols' verdicts stand as made."""
    stages = [(n, stage) for n, stage in ((1, claims["claims"]),
                                          (2, claims.get("protocol_2", {}).get("claims")),
                                          (3, claims.get("protocol_3", {}).get("claims"))) if stage]
    head = "| claim | the paper says | " + " | ".join(
        f"protocol {n} (`{st['reading']}`, seeds {st['seeds'][0]}–{st['seeds'][-1]})" for n, st in stages) + " |"
    lines = [head, "|---|---|" + "---|" * len(stages)]
    for cid, item in claims["claims"]["verdicts"].items():
        shown = [voice.say(claims=claims, claim=cid, protocol=n).markdown(with_subject=False)
                 for n, _ in stages]
        lines.append(f"| {cid} | {item['text']} | " + " | ".join(shown) + " |")
    sizes = [f"{st['trials']} trials per configuration × {st['resets']} episodes (protocol {n})"
             for n, st in stages]
    lines += ["", "; ".join(sizes) + ". The statistics, margins and rules are the same "
              "(docs/protocol.md). Each reason quotes the interval and the branch of the rule that decided."]
    return "\n".join(lines)


def orders_table(claims: Mapping) -> str:
    """Markdown: each claim's verdict under both orders of the rule's branches ("holds" first,
    "fails" first; ``verdicts.branch_verdicts``) for every protocol that ran, the reported one
    in bold, and protocol 3's status (docs/protocol.md, deviation 5 and addendum 3)."""
    from .verdicts import branch_verdicts
    stages = [(n, stage) for n, stage in ((1, claims["claims"]),
                                          (2, claims.get("protocol_2", {}).get("claims")),
                                          (3, claims.get("protocol_3", {}).get("claims"))) if stage]
    lines = ["| claim | " + " | ".join(f"protocol {n}: holds first / fails first" for n, _ in stages) + " |",
             "|---|" + "---|" * len(stages)]
    for cid in claims["claims"]["verdicts"]:
        cells = []
        for n, stage in stages:
            item = stage["verdicts"][cid]
            both = branch_verdicts(item["description"], item["verdict"])
            reported = item["verdict"]["verdict"]
            words = [f"**{v}**" if v == reported and i == 0 else v
                     for i, v in enumerate((both["holds_first"], both["fails_first"]))]
            cells.append(" / ".join(words) + (" (both branches met)" if both["both_met"] else ""))
        lines.append(f"| {cid} | " + " | ".join(cells) + " |")
    note = ("Protocol 3 registered \"holds\" first before its runs." if len(stages) == 3 else
            "Protocol 3, the confirmatory replication that fixes the order in advance (100 fresh "
            "trials per configuration), has not finished: its runs resume with `python -m sandbox "
            "claims --protocol 3 --scale medium`.")
    return "\n".join(lines + ["", "Bold: the reported verdict (the code checks \"holds\" first). " + note])


def _effect_words(claims: Mapping, cid: str) -> str:
    """What a verdict's "effect" is for claim ``cid`` (verdicts.py): the weakest comparison's
    difference for a family of comparisons, the first part's for a claim in parts."""
    v = voice.stage_of(claims)[0]["verdicts"][cid]["verdict"]
    if v.get("test", "").startswith("combination"):
        first = v["parts"][0]
        return f"its first part {first['claim']}'s effect: {_effect_of(first)}"
    return _effect_of(v)


def _effect_of(v: Mapping) -> str:
    k = len(v.get("parts", []))
    what = v["statistic"]
    if "standard deviations" in v.get("test", "") or what.startswith("log ratio"):
        return f"{what} (0: equal spreads; the weakest of {k} pairs)" if k > 1 else f"{what} (0: equal spreads)"
    if k > 1 and "Holm" in v.get("test", ""):
        return f"{what}: the weakest of its {k} comparisons (the largest Holm-adjusted p)"
    return what


def map_effects(claims: Mapping) -> str:
    """Markdown: what the number in each cell of the claims map (its "effect") is, claim by
    claim, and the rule each cell applies (read from claims.json)."""
    stage = voice.stage_of(claims)[0]
    lines = ["**What a map cell shows.** Each cell is one claim's verdict on that cell's "
             f"{claims['map']['trials']} trials under the registered rule, and its *effect*: the "
             "number the rule looked at, in the units of the claim's statistic (r_s where the claim "
             "compares cover rates). Positive means the paper's direction. Per claim:", ""]
    for cid, item in stage["verdicts"].items():
        lines.append(f"- **{cid}** — effect = {_effect_words(claims, cid)}. Rule: {item['verdict']['rule']}.")
    lines += ["", "A cell keeps no interval (claims.json stores only the verdict and the effect), so an "
              "effect near 0 can come with any verdict: the rule decided on the interval around it."]
    return "\n".join(lines)


def map_reasons(claims: Mapping, setting: str | None = None) -> str:
    """Markdown: every cell of the claims map on ``setting`` (default: the frozen one), one row per
    column, each claim's verdict with its effect (``voice.say`` on the map cell), then the reason
    the registered rule gives for that verdict."""
    setting = setting or claims["map"]["chosen"]["setting"]
    columns = [c for c in claims["map"]["columns"]]
    second = (claims.get("protocol_2") or {}).get("map") or {}
    if second.get("column"):
        columns.append(second["column"])
    ids = list(voice.stage_of(claims)[0]["verdicts"])
    lines = [f"Cells of the claims map on `{setting}` ({claims['map']['trials']} trials each): verdict (effect).", "",
             "| column | " + " | ".join(ids) + " |", "|---|" + "---|" * len(ids)]
    for column in columns:
        said = [voice.say(claims=claims, claim=cid, setting=setting, column=column) for cid in ids]
        lines.append(f"| {column} | " + " | ".join(f"{s.label} ({voice.num(s.effect)})" for s in said) + " |")
    return "\n".join(lines)
