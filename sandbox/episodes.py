"""Where the explorer meets the world: its episodes played through ``World.run``.

Paper: section 2.4, eqs 15-16 are ``algorithm.Explorer.play_episode`` (each piece g(j), a
random fragment f_rnd or an extracted fragment I_i, is played whole, the explorer looks at its
sensor values s(t) at once and draws the next when it ends; the reset cuts the last piece).

``play`` runs that step on a world for one episode, with a hook after each piece for whoever records
(``experiment.run_trial`` keeps discoveries and n(U_I), ``record_episode`` every step);
``learn`` plays whole episodes unrecorded; ``from_rest`` plays one given actuator array from
a fresh reset (the effect of a base action, its GIF). ``play_until`` plays one fragment and
finds the goal step in it; ``play_fragments`` lets a policy (sec 5's learner reusing the base
action set, studies/transfer/) choose whole fragments until a goal or a time limit, and
``record_fragments`` records that episode step by step, as an ``EpisodeRecord`` (the
record ``experiment.record_episode`` makes too). ``start_state`` reads the reset state (Figs
4a, 4b draw it) and ``first_pieces`` the first pieces of an explorer that has observed
nothing (Fig 1). Only this module and ``experiment.py`` join the algorithm and the world.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from .algorithm import Explorer, PieceHook

from .params import ExplorerParams
from .world import World, WorldParams

__all__ = ["cut_at_limit", "play", "learn", "from_rest", "play_from_rest", "FromRest", "TOUCH_M", "play_until",
           "play_fragments", "record_fragments", "Policy", "Goal", "FragmentHook", "StartState",
           "start_state", "first_pieces", "EpisodeRecord"]

TOUCH_M = 0.01  # m: a box moved this much was touched (a fragment played from rest)

def cut_at_limit(actions: np.ndarray, played: int, limit: int) -> np.ndarray:
    """The rows of a fragment ``actions`` (k, n) that fit in an episode of ``limit`` steps of
    which ``played`` are played: a time limit cuts the last fragment, as the reset cuts the
    explorer's last piece (eq 16); none are left once the limit is reached."""
    return actions[: max(0, limit - played)]


def play(explorer: Explorer, world: World, steps: int, on_piece: PieceHook | None = None) -> None:
    """Eqs 15-16 on ``world`` (``Explorer.play_episode``): pieces from the world's current
    state until the episode has ``steps`` steps (call ``explorer.start_episode`` after the reset)."""
    explorer.play_episode(world.run, steps, on_piece)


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


def play_from_rest(fragments: Sequence[np.ndarray], params: WorldParams) -> list[FromRest]:
    """``from_rest`` for each actuator array (l, 2), in one ``World(params, sample_every=1)``
    reset before each: what measuring a base action or drawing its GIF plays."""
    world = World(params, sample_every=1)
    return [from_rest(world, actions) for actions in fragments]


# ----------------------------------------------------------------------------- whole fragments
# a policy over whole fragments: (s(t) (m,) now, the fragment played last, -1 after the
# reset) -> the index k of the next fragment to play
Policy = Callable[[np.ndarray, int], int]
# a goal: per row of s(t) (k, m), has it been reached? (``tasks.BoxToRegion.reached``)
Goal = Callable[[np.ndarray], np.ndarray]
# called after each fragment: (k, actions that count (n, 2), their s(t) (n, m), episode step
# at which the fragment began)
FragmentHook = Callable[[int, np.ndarray, np.ndarray, int], None]


def play_until(world: World, actions: np.ndarray, goal: Goal | None = None) -> tuple[np.ndarray, int, bool]:
    """Play ``actions`` (l, 2) whole through one ``world.run``; return (s(t) of every step
    (l, m), the steps that count, reached). The steps that count end at the first step whose
    s(t) reaches ``goal`` (the goal step: the clock stops there); all l when none does."""
    sensors = world.run(actions)
    hit = np.flatnonzero(goal(sensors)) if goal is not None else np.zeros(0, np.int64)
    reached = bool(hit.size)
    return sensors, (int(hit[0]) + 1 if reached else len(actions)), reached


def play_fragments(world: World, fragments: Sequence[np.ndarray], policy: Policy, steps: int, *,
                   goal: Goal | None = None, on_fragment: FragmentHook | None = None) -> tuple[int, bool]:
    """From the world's current state (call ``world.reset()`` first), let ``policy`` choose
    whole fragments (l_k, 2) of ``fragments`` from the last s(t) and play each with
    ``play_until``, until ``goal`` is reached or the episode has ``steps`` physics steps (dt
    each; the last fragment is cut there). Returns (steps played up to the goal step, reached).

    One call of ``policy`` per fragment, in order: a policy drawing random numbers draws them
    exactly as a learner stepping ``studies.env.TaskEnv`` (the paper-sensor ``BoxTask``)
    would (sec 5: the base action set reused as the actions of a learner)."""
    sensor, last, t = world.sensors(), -1, 0
    while t < steps:
        k = policy(sensor, last)
        actions = cut_at_limit(fragments[k], t, steps)
        sensors, n, reached = play_until(world, actions, goal)
        if on_fragment is not None:
            on_fragment(k, actions[:n], sensors[:n], t)
        t += n
        if reached:
            return t, True
        sensor, last = sensors[n - 1], k
    return t, False


# ----------------------------------------------------------------------------- recorded episodes
@dataclass
class EpisodeRecord:
    """One episode recorded step by step, for figures and animations (small runs only):
    ``experiment.record_episode`` (an explorer's episode) and ``record_fragments`` (a policy
    over whole fragments) make it.

    Row t of every array belongs to step t of the episode (the state after that step).
    """

    config: Any  # the experiment.Config that ran it (its name, explorer and world are read)
    seed: int
    learned_resets: int  # episodes the explorer had played before this one
    actions: np.ndarray  # (k, 2) float: a_1, a_2 (left, right wheel command) in [-1, 1]
    source: np.ndarray  # (k,) int: -1 for an f_rnd piece, else the id of the I_i played
    piece_start: np.ndarray  # (k,) bool: a new piece g(j) begins at this step
    sensors: np.ndarray  # (k, n_boxes) int: s(t), regions 1..9
    robot: np.ndarray  # (k, 3) float: x, y (m), heading (rad)
    boxes: np.ndarray  # (k, n_boxes, 3) float: x, y (m), angle (rad)
    discoveries: np.ndarray  # (d,) int: steps whose sensor value was undiscovered
    extracted: list[dict]  # I_i extracted in this episode: {"id", "start", "end"} (steps, end inclusive)
    fragments: list[dict]  # U_I at the end: {"id", "actions", "u", "v", "plays", "born_step"}
    start_robot: tuple[float, float, float]  # robot pose right after the reset
    start_boxes: np.ndarray  # (n_boxes, 3) box poses right after the reset

    @property
    def dt(self) -> float:
        return self.config.world.dt


def record_fragments(world: World, fragments: Sequence[np.ndarray], policy: Policy, steps: int,
                     config: Any, *, goal: Goal | None = None,
                     sources: Sequence[int] | None = None) -> tuple[EpisodeRecord, bool]:
    """Reset ``world`` (built with ``sample_every=1``), play ``play_fragments`` and record
    every step as an ``EpisodeRecord`` (for ``render.save_gif``), ending at the
    goal step. ``source`` of a step: ``sources[k]`` of the fragment k played (the id of the
    extracted fragment I_i it is; -1 for every fragment when ``sources`` is None).
    ``config`` (an ``experiment.Config``) only labels the record (seed 0, no explorer state:
    no discoveries, no U_I). Returns (record, reached)."""
    world.reset()
    start_robot = world.robot_pose()
    start_boxes = np.column_stack([world.box_positions(), world.box_angles()])
    acts, source, starts, sens = [], [], [], []

    def keep(k, actions, sensors, start):
        acts.append(actions)
        source.append(np.full(len(actions), -1 if sources is None else sources[k]))
        starts.append(np.arange(len(actions)) == 0)
        sens.append(sensors)

    played, reached = play_fragments(world, fragments, policy, steps, goal=goal, on_fragment=keep)
    record = EpisodeRecord(
        config=config, seed=0, learned_resets=0, actions=np.concatenate(acts),
        source=np.concatenate(source), piece_start=np.concatenate(starts),
        sensors=np.concatenate(sens).astype(np.int64), robot=world.pose_samples()[:played],
        boxes=world.box_samples()[:played], discoveries=np.zeros(0, np.int64), extracted=[],
        fragments=[], start_robot=start_robot, start_boxes=start_boxes)
    return record, reached


# ----------------------------------------------------------------------------- before any play
class StartState(NamedTuple):
    """The world's reset state: robot (x m, y m, heading rad), boxes (n, 3) x, y (m) and
    angle (rad) of each box, sensors s(0) (n,), the region 1..9 of each box."""

    robot: np.ndarray
    boxes: np.ndarray
    sensors: np.ndarray


def start_state(params: WorldParams) -> StartState:
    """The reset state of a fresh ``World(params)``, read before any step (what Figs 4a and
    4b draw: ``render.environment_figure``, ``render.regions_figure``)."""
    world = World(params)
    boxes = np.column_stack([world.box_positions(), world.box_angles()])
    return StartState(world.robot_pose(), boxes, world.sensors())


def first_pieces(params: ExplorerParams, world: WorldParams, seed: int, n: int) -> list[np.ndarray]:
    """The first ``n`` pieces (actuator arrays (l, 2)) an ``Explorer`` on ``params`` with
    ``default_rng(seed)`` hands out (``next_piece``) in a world of ``world``'s sensor sizes.
    With U_I empty (nothing observed) each is f_rnd(l_g) of eq 14, l_g and the coefficients
    from the one rng, as in Algorithm Random's trial (Fig 1). s(0) enters no random piece, so
    a start value of ones stands for it."""
    explorer = Explorer(params, n_sensors=world.n_boxes, n_values=world.n_regions,
                        rng=np.random.default_rng(seed))
    explorer.start_episode(np.ones(world.n_boxes, dtype=np.int64))
    return [explorer.next_piece().actions for _ in range(n)]
