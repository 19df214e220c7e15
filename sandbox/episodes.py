"""The one loop that plays an explorer's pieces through the world (DESIGN.md, "Data flow").

Paper: section 2.4, eq 16: each piece g(j), a random fragment f_rnd (eq 14) or an extracted
fragment I_i, is played whole; the explorer looks at its sensor values s(t) at once and
chooses the next piece when it ends; the reset at the end of an episode cuts the last piece.

``play`` is that loop for one episode, with a hook after each piece for whoever records
(``experiment.run_trial`` keeps discoveries and n(U_I), ``record_episode`` every step);
``learn`` plays whole episodes unrecorded; ``from_rest`` plays one given actuator array from
a fresh reset (the effect of a base action, its GIF). Only this module and ``experiment.py``
join the algorithm and the world.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .algorithm import Explorer, Piece
from .world import World

__all__ = ["play", "learn", "from_rest", "FromRest", "PieceHook", "TOUCH_M"]

TOUCH_M = 0.01  # m: a box moved this much was touched (a fragment played from rest)

# called after each piece: (piece, actions played (k, n), sensors (k, m), indices into
# the piece of the undiscovered values, episode step at which the piece began)
PieceHook = Callable[[Piece, np.ndarray, np.ndarray, np.ndarray, int], None]


def play(explorer: Explorer, world: World, steps: int, on_piece: PieceHook | None = None) -> None:
    """Play pieces from the world's current state until the episode has ``steps`` steps
    (the explorer's ``episode_step``; call ``explorer.start_episode`` after the reset)."""
    while explorer.episode_step < steps:
        piece = explorer.next_piece()
        start = explorer.episode_step
        actions = piece.actions[: steps - start]  # the reset cuts the last piece (eq 16)
        sensors = world.run(actions)
        found = explorer.observe(sensors)
        if on_piece is not None:
            on_piece(piece, actions, sensors, found, start)


def learn(explorer: Explorer, world: World, episodes: int, steps_per_episode: int) -> None:
    """``episodes`` whole episodes, each from a reset, nothing recorded (the explorer learns)."""
    for _ in range(episodes):
        explorer.start_episode(world.reset())
        play(explorer, world, steps_per_episode)


@dataclass(frozen=True)
class FromRest:
    """One actuator array played from the reset pose, at rest.

    path: (l + 1, 3) robot x, y (m), heading (rad, unwrapped) from the start pose on;
    box_moved_m: the largest displacement of a box (m) between the start and the end."""

    path: np.ndarray
    box_moved_m: float

    @property
    def touched_a_box(self) -> bool:
        return self.box_moved_m > TOUCH_M


def from_rest(world: World, actions: np.ndarray) -> FromRest:
    """Reset ``world`` (built with ``sample_every=1``) and play ``actions`` (l, 2) whole."""
    world.reset()
    start_robot, start_boxes = world.robot_pose(), world.box_positions()
    world.run(actions)
    path = np.vstack([np.asarray(start_robot)[None], world.pose_samples().reshape(-1, 3)])
    return FromRest(path, float(np.linalg.norm(world.box_positions() - start_boxes, axis=1).max()))
