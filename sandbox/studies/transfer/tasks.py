"""The transfer study's tasks, fixed before any action set was tried on them (docs/transfer.md).

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161: the abstract asks for a base action
set "usable universally", over "multiple tasks and machine learning methods"; section 5
leaves that test to future work. Section 3.1 gives the world: robot in the centre facing east,
box 1 at (5, 6) m, box 2 at (4.13, 4.5) m, box 3 at (5.87, 4.5) m, all in region 5.

``TransferTask``   one task: a box into a region (``tasks.BoxToRegion``), or novelty (new s(t)
                   in the episode, sec 2.4's undiscovered values as a reward).
``TASKS``          the pre-registered tasks, in the order of the study.
``reachability``   the share of Algorithm Random episodes (r_r = 1, ``record_episode``) that
                   reach each box task: the only check made before the tasks were fixed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...experiment import DEFAULT_SETTING, as_config, record_episode, setting
from ...limits import check_choice, check_int
from ..tasks import BoxToRegion, box_to_region

__all__ = ["TransferTask", "TASKS", "BOX_TASKS", "NOVELTY", "reachability", "REACH_SEEDS"]

KINDS = ("box", "novelty")
REACH_SEEDS = range(7900, 8100)  # the reachability check's Random episodes: used nowhere else


@dataclass(frozen=True)
class TransferTask:
    """One task of the study. Validated on creation.

    name: short label ("box1-north", ...); kind: "box" (box ``box`` into region ``region``,
    reward +1, terminal) or "novelty" (+1 per s(t) not seen before in this episode, the state
    after the reset counted as seen; never terminal); time_limit_steps: physics steps of dt
    per episode (3000 = 60 s), truncated there; words: what it asks, for tables.
    """

    name: str
    kind: str
    box: int = 0
    region: int = 0
    time_limit_steps: int = 3000
    words: str = ""

    def __post_init__(self):
        check_choice("kind", self.kind, KINDS)
        check_int("time_limit_steps", self.time_limit_steps, 1)
        if self.kind == "box":
            box_to_region(self.box, self.region, setting(DEFAULT_SETTING).world())

    @property
    def goal(self) -> BoxToRegion | None:
        return BoxToRegion(self.box, self.region) if self.kind == "box" else None

    @property
    def metric(self) -> str:
        """The per-episode score of the greedy policy: success (0/1) or new s(t) found."""
        return "success" if self.kind == "box" else "new sensor values"

    def to_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "box": self.box, "region": self.region,
                "time_limit_steps": self.time_limit_steps}


# distances: from the box's start centre to the goal region's nearest edge (region side 10/3 m)
BOX_TASKS = (
    TransferTask("box1-north", "box", 0, 2, words="box 1 north into region 2 (0.67 m; the robot faces east: a left turn first)"),
    TransferTask("box3-east", "box", 2, 6, words="box 3 east into region 6 (0.80 m; the robot starts north-west of it)"),
    TransferTask("box2-south", "box", 1, 8, words="box 2 south into region 8 (1.17 m; a turn to the south first)"),
    TransferTask("box3-corner", "box", 2, 9, words="box 3 into corner region 9 (0.80 m east and 1.17 m south)"),
)
NOVELTY = TransferTask("novelty", "novelty", words="new sensor values s(t) in 60 s (the discovery objective)")
TASKS = BOX_TASKS + (NOVELTY,)


def reachability(tasks: Sequence[TransferTask], seeds: Sequence[int] = REACH_SEEDS,
                 steps: int = 3000) -> dict[str, float]:
    """Share of Algorithm Random episodes (``preset("Random")``, the frozen world; episode 0 of
    ``record_episode(config, seed, steps)`` for each seed) in which each box task's goal is
    reached within ``steps`` physics steps. No learner and no action set is involved."""
    config = as_config("Random")
    hits = {t.name: 0 for t in tasks if t.kind == "box"}
    for seed in seeds:
        sensors = record_episode(config, int(seed), steps).sensors
        for t in tasks:
            if t.kind == "box":
                hits[t.name] += bool(np.any(t.goal.reached(sensors)))
    return {name: n / len(seeds) for name, n in hits.items()}
