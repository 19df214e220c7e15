"""plots/claims.py: the claims map and the calibration figure drawn from a synthetic claims.json
dict (3 settings x 4 columns, one cell missing); no trials are run."""

import io

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from sandbox.plots.claims import R3_COLOURS, calibration_figure, claims_map_figure  # noqa: E402
from sandbox.style import MISSING_COLOUR, VERDICT_COLOURS  # noqa: E402

IDS = [f"C{i}" for i in range(1, 8)]
SETTINGS = ["original", "periods-symmetric-speed", "periods-positive-speed"]
COLUMNS = ["after_plays", "after_window", "base_rate k=3", "A'"]
MISSING = ("original", "after_window")
WORDS = ("holds", "fails", "undecided")


def verdict(cid: str, setting: str, column: str) -> str:
    """A deterministic mix of the three verdicts over the grid."""
    return WORDS[(IDS.index(cid) + SETTINGS.index(setting) + COLUMNS.index(column)) % 3]


DECISIVE = {"C1": "holds", "C2": "fails", "C3": "undecided", "C4": "holds", "C5": "fails",
            "C6": "holds", "C7": "undecided"}


@pytest.fixture(scope="module")
def claims():
    cells = [{"setting": s, "column": c, "verdicts": {k: verdict(k, s, c) for k in IDS},
              "effects": {k: (0.01 * i if i % 2 else None) for i, k in enumerate(IDS)}}
             for s in SETTINGS for c in COLUMNS if (s, c) != MISSING]
    return {"scale": "medium",
            "claims_text": {k: f"claim {k}: some words about what the paper says, long enough "
                               f"to need wrapping" for k in IDS},
            "claims": {"setting": "periods-positive-speed", "reading": "base_rate k=3", "trials": 30,
                       "verdicts": {k: {"text": "t", "verdict": {"verdict": v, "effect": 0.1}}
                                    for k, v in DECISIVE.items()}},
            "map": {"trials": 10, "resets": 50, "episode_s": 1000.0, "settings": SETTINGS,
                    "columns": COLUMNS, "cells": cells,
                    "chosen": {"setting": "periods-positive-speed", "column": "base_rate k=3"}}}


@pytest.fixture(scope="module")
def map_fig(claims):
    return claims_map_figure(claims)


def calib_row(name, r1, r2, travel, disc):
    row = {"setting": name, "time_base": "periods", "coefficients": "symmetric", "motor": "speed",
           "solver_iterations": 5, "theta_share_within_90deg": r1, "share_episodes_box_near_wall": r2,
           "box_travel_m_per_episode": travel, "discoveries_per_episode": disc,
           "trials": 10, "episodes_per_trial": 20}
    row.update(R1=r1 >= 0.9, R2=r2 >= 0.5, R3=travel >= 3.0 and disc >= 1.5)
    row["passes"] = row["R1"] and row["R2"] and row["R3"]
    return row


@pytest.fixture(scope="module")
def calibration():
    rows = [calib_row("original", 0.58, 0.16, 3.11, 1.52),
            calib_row("periods-symmetric-speed", 0.585, 0.17, 3.09, 1.50),
            calib_row("periods-positive-speed", 0.86, 0.55, 3.4, 1.7),
            calib_row("seconds-symmetric-dc", 0.95, 0.62, 1.2, 0.9),
            calib_row("steps-positive-speed", 0.93, 0.2, 4.0, 2.0)]
    return {"criteria": {"R1_theta_share_min": 0.9, "R2_near_wall_episodes_min": 0.5,
                         "R3_box_travel_min_m": 3.0, "R3_discoveries_min": 1.5},
            "rows": rows, "choice": {"setting": "periods-positive-speed", "passes": False,
                                     "reason": "no candidate passes R1-R3; ..."}}


def texts(fig):
    return [t for ax in fig.axes for t in ax.texts] + list(fig.texts)


def same_colour(a, b) -> bool:
    return to_rgba(a) == pytest.approx(to_rgba(b))


# --------------------------------------------------------------------------- claims map

def test_one_cell_per_claim_setting_column_coloured_by_its_verdict(map_fig):
    assert isinstance(map_fig, Figure)
    assert set(map_fig.cells) == {(k, s, c) for k in IDS for s in SETTINGS for c in COLUMNS}
    for (cid, s, c), rect in map_fig.cells.items():
        assert rect.get_gid() == f"cell:{cid}:{s}:{c}"
        assert rect.axes is not None and rect in rect.axes.patches
        if (s, c) == MISSING:
            assert same_colour(rect.get_facecolor(), MISSING_COLOUR) and rect.get_hatch()
        else:
            assert same_colour(rect.get_facecolor(), VERDICT_COLOURS[verdict(cid, s, c)]), (cid, s, c)
            assert not rect.get_hatch()


def test_cells_sit_in_the_panel_of_their_setting_in_column_order(map_fig):
    for (cid, s, c), rect in map_fig.cells.items():
        assert rect.axes.get_title().replace("\n", "") == s
        assert int(rect.get_x()) == COLUMNS.index(c) and int(rect.get_y()) == IDS.index(cid)
    # settings left to right in the given order
    lefts = [map_fig.cells[("C1", s, COLUMNS[0])].axes.get_position().x0 for s in SETTINGS]
    assert lefts == sorted(lefts)
    panel = map_fig.cells[("C1", SETTINGS[0], COLUMNS[0])].axes
    assert [t.get_text() for t in panel.get_xticklabels()] == COLUMNS


def test_each_cell_writes_its_verdict_symbol(map_fig):
    labels = {t.get_gid(): t.get_text() for t in texts(map_fig) if t.get_gid()}
    symbols = {"holds": "✓", "fails": "✗", "undecided": "?"}
    for (cid, s, c) in map_fig.cells:
        text = labels[f"cell:{cid}:{s}:{c}:label"]
        if (s, c) == MISSING:
            assert text.replace("\n", " ") == "not run"
        else:
            assert text == symbols[verdict(cid, s, c)]
    not_run = [t for t in texts(map_fig) if t.get_text().replace("\n", " ") == "not run"]
    assert len(not_run) == len(IDS)  # the one missing cell, once per claim


def test_the_chosen_column_is_outlined(map_fig):
    outline = map_fig.chosen_outline
    assert outline is not None and outline.get_gid() == "chosen"
    assert outline.axes is map_fig.cells[("C1", "periods-positive-speed", "A'")].axes
    assert outline.get_x() == COLUMNS.index("base_rate k=3") and outline.get_width() == 1
    assert outline.get_height() == len(IDS) and not outline.get_fill()
    assert outline.get_linewidth() >= 2
    others = [p for ax in map_fig.axes for p in ax.patches if p.get_gid() == "chosen"]
    assert others == [outline]


def test_decisive_column_shows_the_30_trial_verdicts_first(map_fig):
    assert set(map_fig.decisive) == set(IDS)
    first = map_fig.decisive["C1"].axes
    assert first is map_fig.axes[0] and "30 trials" in first.get_title()
    for cid, rect in map_fig.decisive.items():
        assert rect.axes is first
        assert same_colour(rect.get_facecolor(), VERDICT_COLOURS[DECISIVE[cid]]), cid
    # the row labels are on the decisive panel and name every claim
    rows = [t.get_text() for t in first.get_yticklabels()]
    assert len(rows) == len(IDS) and all(cid in r for cid, r in zip(IDS, rows))


def test_legend_and_caption(map_fig):
    legend_labels = [t.get_text() for leg in map_fig.legends for t in leg.get_texts()]
    for word in ("holds", "fails", "undecided", "not run"):
        assert any(word in label for label in legend_labels)
    caption = " ".join(t.get_text() for t in map_fig.texts if t.get_gid() == "footnote")
    for part in ("10 trials per cell", "50 episodes of 1000 s", "medium", "30 trials",
                 "A' column = A without discard"):
        assert part in caption.replace("\n", " ")


def test_partial_and_small_maps_draw(claims):
    one = dict(claims, map=dict(claims["map"], settings=["original"], columns=["A'"],
                                cells=[c for c in claims["map"]["cells"]
                                       if c["setting"] == "original" and c["column"] == "A'"],
                                chosen={"setting": "elsewhere", "column": "A'"}))
    del one["claims"]
    fig = claims_map_figure(one)
    assert len(fig.cells) == len(IDS) and fig.chosen_outline is None
    assert all(r.get_hatch() for r in fig.decisive.values())  # claims stage not run: hatched
    empty = dict(claims, map=dict(claims["map"], cells=[]))
    fig = claims_map_figure(empty)
    assert all(r.get_hatch() for r in fig.cells.values()) and len(fig.cells) == 7 * 3 * 4


def test_map_saves_to_png(map_fig):
    buffer = io.BytesIO()
    map_fig.savefig(buffer, format="png", dpi=60)
    assert buffer.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"


# --------------------------------------------------------------------------- calibration

def test_calibration_one_marker_per_row_in_each_panel(calibration):
    fig = calibration_figure(calibration)
    names = [r["setting"] for r in calibration["rows"]]
    assert set(fig.points) == {(p, n) for p in ("R1R2", "R3") for n in names}
    for row in calibration["rows"]:
        left, right = fig.points[("R1R2", row["setting"])], fig.points[("R3", row["setting"])]
        assert (left.get_xdata()[0], left.get_ydata()[0]) == (
            row["theta_share_within_90deg"], row["share_episodes_box_near_wall"])
        assert (right.get_xdata()[0], right.get_ydata()[0]) == (
            row["box_travel_m_per_episode"], row["discoveries_per_episode"])
        for mark in (left, right):  # shape and colour say whether R3 is met
            assert same_colour(mark.get_markeredgecolor(), R3_COLOURS[row["R3"]])
            assert mark.get_marker() == ("o" if row["R3"] else "^")
    for ax in fig.axes[:2]:
        assert len([a for a in ax.lines if (a.get_gid() or "").startswith("point:")]) == len(names)


def test_calibration_rings_the_chosen_and_marks_original(calibration):
    fig = calibration_figure(calibration)
    chosen = next(r for r in calibration["rows"] if r["setting"] == "periods-positive-speed")
    ring = fig.chosen_ring
    assert ring.get_gid() == "chosen:R1R2"
    assert (ring.get_xdata()[0], ring.get_ydata()[0]) == (chosen["theta_share_within_90deg"],
                                                          chosen["share_episodes_box_near_wall"])
    rings = [a for ax in fig.axes for a in ax.lines if (a.get_gid() or "").startswith("chosen:")]
    assert len(rings) == 2  # one per panel
    assert fig.original_mark.get_xdata()[0] == 0.58
    # thresholds at the criteria, and a number beside each marker
    left = fig.points[("R1R2", "original")].axes
    gids = {a.get_gid(): a for a in left.lines}
    assert gids["threshold:R1R2:x"].get_xdata()[0] == 0.9
    assert gids["threshold:R1R2:y"].get_ydata()[0] == 0.5
    numbers = sorted(int(t.get_text()) for t in left.texts if (t.get_gid() or "").startswith("number:"))
    assert numbers == list(range(1, len(calibration["rows"]) + 1))
    assert "Random only, 10 trials × 20 episodes per setting" in fig._suptitle.get_text()


def test_calibration_saves_to_png(calibration):
    buffer = io.BytesIO()
    calibration_figure(calibration).savefig(buffer, format="png", dpi=60)
    assert buffer.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"


def test_protocol_2_adds_a_decisive_column_and_a_column_per_panel(claims):
    second = {"C1": "fails", "C2": "holds", "C3": "holds", "C4": "undecided", "C5": "fails",
              "C6": "undecided", "C7": "holds"}
    doc = dict(claims, protocol_2={
        "claims": {"setting": "periods-positive-speed", "reading": "lifetime_rate", "trials": 30,
                   "verdicts": {k: {"text": "t", "verdict": {"verdict": v}} for k, v in second.items()}},
        "map": {"cells": [{"setting": s, "column": "lifetime_rate", "verdicts": {k: "holds" for k in IDS}}
                          for s in SETTINGS]}})
    fig = claims_map_figure(doc)
    assert set(fig.decisive2) == set(IDS)
    for cid, rect in fig.decisive2.items():  # the second decisive column: protocol 2's verdicts
        assert rect.get_facecolor() == to_rgba(VERDICT_COLOURS[second[cid]])
        assert rect.axes is fig.decisive[cid].axes and 1 < rect.get_x() < 1.1  # x = 1 plus the gap
    for s in SETTINGS:  # one column more in every panel, drawn from protocol 2's map cells
        rect = fig.cells[("C1", s, "lifetime_rate (protocol 2)")]
        assert rect.get_facecolor() == to_rgba(VERDICT_COLOURS["holds"])
    assert not getattr(claims_map_figure(claims), "decisive2")  # protocol 1 alone: one column
