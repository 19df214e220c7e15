"""The task rules played on the paper's world: bring a box into a region; find new sensor values.

Paper: *Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values*,
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161: section 3.1 (three boxes, nine
regions numbered in keypad order, Fig 4b, the sensor value s(t) = the region of each box),
section 2.4 (undiscovered sensor values) and section 5 (reusing the base action set in a
learner: future work there, ``transfer/`` here).

``BoxToRegion(box, region)``  reached when box ``box`` (0-based index) has its centre in region
                              ``region`` (1..9); ``reached(sensors)`` answers per row of s(t).
``box_to_region(...)``        the same, validated against a world (and the box's start region).
``start_region(params, box)`` the region box ``box`` starts in after a reset.
``Novelty()``                 the memory of the s(t) seen so far; ``reward(sensors)`` counts the
                              rows never seen before and remembers them. Its owner (an env)
                              keeps it: there is no module-level state.

Used by ``gym.py`` (``task="box_to_region"``, ``task="novelty"``) and ``env.TaskEnv``
(``BoxTask``: success, termination and the goal step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..limits import check_int, is_int
from ..world import WorldParams, region_of

__all__ = ["BoxToRegion", "box_to_region", "start_region", "Novelty"]


@dataclass(frozen=True)
class BoxToRegion:
    """The box-to-region rule. Validated on creation (the world's bounds: ``box_to_region``).

    box: index of the box, 0-based (0 = box 1, the one that starts 1 m north of the robot).
    region: the goal region, 1..9 in keypad order (1 = north-west, Fig 4b), as in s(t).
    """

    box: int
    region: int

    def __post_init__(self):
        object.__setattr__(self, "box", check_int("box", self.box, 0))
        object.__setattr__(self, "region", check_int("region", self.region, 1))

    def reached(self, sensors) -> np.ndarray:
        """Per row of s(t) (k, n_boxes), or for one s(t) (n_boxes,): is the box in the region?
        A bool array of shape (k,), or a bool for one s(t)."""
        return np.asarray(sensors)[..., self.box] == self.region


def start_region(params: WorldParams, box: int) -> int:
    """The region box ``box`` starts in: its start position after a reset (``world.World``
    puts it at ``box_start_radius`` m from the centre, at ``box_start_angles_deg[box]``)."""
    deg = params.box_start_angles_deg[box]
    c = params.field_size / 2
    xy = (c + params.box_start_radius * math.cos(math.radians(deg)),
          c + params.box_start_radius * math.sin(math.radians(deg)))
    return int(region_of(xy, params))


def box_to_region(box, region, params: WorldParams, *, box_name: str = "box",
                  region_name: str = "region") -> BoxToRegion:
    """``BoxToRegion(box, region)`` checked against the world ``params``: ``box`` an index
    0..n_boxes-1, ``region`` a region 1..n_regions other than the box's start region. A
    ValueError names the caller's option (``box_name``, ``region_name``)."""
    if not is_int(box) or not 0 <= box < params.n_boxes:
        raise ValueError(f"{box_name} must be an index 0..{params.n_boxes - 1}, got {box!r}")
    if not is_int(region) or not 1 <= region <= params.n_regions:
        raise ValueError(f"{region_name} must be a region 1..{params.n_regions}, got {region!r}")
    if start_region(params, box) == region:
        raise ValueError(f"box {box} starts in region {region}: choose another {region_name}")
    return BoxToRegion(box, region)


class Novelty:
    """The novelty rule: +1 for every sensor value s(t) never seen by this object (sec 2.4's
    undiscovered values, as a reward). ``seen`` holds the s(t) seen, as tuples of regions.

    The owner decides what counts as seen without a reward (``see``: the state right after a
    reset) and when the memory is cleared (``forget``)."""

    def __init__(self):
        self.seen: set[tuple[int, ...]] = set()

    def see(self, sensor) -> None:
        """Remember one s(t) (n_boxes,) as seen, unrewarded."""
        self.seen.add(tuple(np.asarray(sensor).tolist()))

    def forget(self) -> None:
        self.seen.clear()

    def reward(self, sensors) -> int:
        """The number of rows of s(t) (k, n_boxes) never seen before; they are seen now."""
        sensors = np.asarray(sensors)
        if not len(sensors):
            return 0
        changed = np.ones(len(sensors), dtype=bool)  # only rows where s(t) changes can be new
        changed[1:] = np.any(sensors[1:] != sensors[:-1], axis=1)
        new = 0
        for row in map(tuple, sensors[changed].tolist()):
            if row not in self.seen:
                self.seen.add(row)
                new += 1
        return new
