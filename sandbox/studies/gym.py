"""The Gymnasium face of the world (optional extra: ``pip install base-action-sandbox[gym]``).

Paper: "Algorithm for Base Action Set Generation Focusing on Undiscovered Sensor Values",
Applied Sciences 2019, 9(1), 161, doi:10.3390/app9010161, section 3.1 (the world) and
section 2 (fragments, undiscovered sensor values).

Only this module imports gymnasium; the core package never does. It sits on the studies shelf's second layer:
it is gymnasium's API around the one environment of every learner, ``env.TaskEnv`` (the world,
its reset, the limit that cuts the last piece, the reward of ``tasks.py``'s rules), with
``sandbox.render`` (the picture) and ``actions.FragmentSet`` (the fragments of
``FragmentActions``).

``BoxPushEnv`` (registered as ``sandbox/BoxPush-v0`` on import of this module): the spaces,
reset, episode end, reward and render are spelled out in its class docstring.

``BoxPushEnv.play(actions)`` plays a whole piece (k, 2), one physics step per row, through one
``World.run`` call (the fast path the explorer uses; ``TaskEnv.play``, which scores every step
of the piece, the steps after the goal too) and returns a step tuple.

``FragmentActions(env, fragments)``: Discrete(K) actions, action k plays fragment k whole
(l_k physics steps); reward summed over the piece, observation at its end, info["steps"] the
physics steps played. ``fragments``: an ``actions.FragmentSet`` (the one fragment-set type,
the one the tabular learners of transfer/ learn with) or anything ``FragmentSet.of`` turns into one.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import RecordConstructorArgs

from .actions import FragmentSet
from .env import TaskEnv
from ..limits import (MAX_RENDER_PX, MAX_STEPS_PER_RESET, MAX_TRIAL_STEPS, check_bool, check_choice,
                     check_int, check_real)
from ..render import RgbRenderer
from .tasks import box_to_region
from ..world import WorldParams

__all__ = ["ENV_ID", "TASKS", "BoxPushEnv", "FragmentActions", "make_vector_env"]

ENV_ID = "sandbox/BoxPush-v0"
MAX_FRAME_SKIP = MAX_STEPS_PER_RESET  # physics steps per step call (an (n, 2) piece in memory)
MAX_VECTOR_ENVS = 1_024               # copies of the world in one vector env (each ~1 MB)
TASKS = (None, "box_to_region", "novelty")


class BoxPushEnv(gymnasium.Env):
    """The robot and three boxes of section 3.1 as a Gymnasium environment.

    action       Box(-1, 1, (2,), float32): the left / right wheel commands a_1, a_2 (fractions
                 of v_max), held for ``frame_skip`` physics steps of dt = 0.02 s (default 1).
                 Out-of-range actions raise (use ``gymnasium.wrappers.ClipAction`` to clip).
    observation  MultiDiscrete([9, 9, 9]): the region of each box, 0-BASED, i.e. the paper's
                 sensor value s(t) minus 1 (region 1 = north-west -> 0, region 9 -> 8).
                 ``observe_pose=True``: Dict(regions=that, pose=Box(4,) float32 holding the
                 robot's x, y (m, in [0, L]) and cos, sin of its heading).
    reset        always the paper's fixed start (robot in the centre facing east, the boxes
                 around it). ``random_start=True`` draws the start heading from
                 U(-heading_jitter, heading_jitter) rad using ``self.np_random`` only.
                 info: robot_pose (x, y, heading), box_positions (n, 2), box_angles (n,),
                 sensors (the paper's s(t), 1..9), steps (physics steps played by this call),
                 episode_steps (physics steps since the reset).
    episode end  none by default (exploration, as in the paper: the run decides when to reset).
                 ``max_episode_steps=N`` truncates after N PHYSICS steps (the paper's episode is
                 50,000 = 1000 s); passed to ``gymnasium.make`` the same keyword instead adds
                 gymnasium's TimeLimit wrapper, which counts ``step`` calls. Either works.
    reward       ``task=None``: 0.0. ``task="box_to_region"``: 1.0 and terminated as soon as
                 box ``target_box`` (0-based index, as in the observation) has its centre in
                 region ``target_region`` (the paper's 1..9 numbering) at any physics step of
                 the call. ``task="novelty"``: +1 for every sensor value s(t) never seen in this
                 env's lifetime (the paper's undiscovered values, sec 2.4); the state right
                 after a reset is counted as seen, never rewarded; memory survives resets
                 (``reset(options={"forget_seen": True})`` clears it); never terminates.
    render       render_mode="rgb_array": (render_size, render_size, 3) uint8 (400 px by
                 default) from ``render.RgbRenderer``, the same picture as the project's
                 renderer (``render.render_rgb``).

    Args:
        render_mode: None or "rgb_array".
        params: the physical constants (``world.WorldParams``).
        frame_skip: physics steps (dt each) per ``step``, the action held throughout.
        observe_pose: also observe the robot pose (Dict observation, see above).
        random_start: draw the start heading from U(-heading_jitter, heading_jitter) rad with
            ``self.np_random``; False (default): the paper's fixed start, heading 0 (east).
        heading_jitter: rad, half-width of that heading range (default pi: any heading).
        max_episode_steps: physics steps after which the episode is truncated; None (default)
            never truncates. A piece longer than what is left is cut, like a reset cuts one.
        task: None (reward 0), "box_to_region" or "novelty" (see above).
        target_box: box index 0..n_boxes-1 for "box_to_region".
        target_region: region 1..9 (keypad order, Fig 4b) for "box_to_region"; it must differ
            from the box's start region.
        render_size: px, side of the rendered picture.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, render_mode: str | None = None, *, params: WorldParams = WorldParams(),
                 frame_skip: int = 1, observe_pose: bool = False, random_start: bool = False,
                 heading_jitter: float = math.pi, max_episode_steps: int | None = None,
                 task: str | None = None, target_box: int = 0, target_region: int = 2,
                 render_size: int = 400):
        self.render_mode = check_choice("render_mode", render_mode,
                                        (None, *self.metadata["render_modes"]))
        self.task = check_choice("task", task, TASKS)
        self.heading_jitter = check_real("heading_jitter", heading_jitter, 0.0, math.pi)  # rad
        # frame_skip x dt: at most one of the paper's episodes (50,000 steps) per step call
        self.frame_skip = check_int("frame_skip", frame_skip, 1, MAX_FRAME_SKIP)
        self.max_episode_steps = (None if max_episode_steps is None
                                  else check_int("max_episode_steps", max_episode_steps, 1,
                                                 MAX_TRIAL_STEPS))
        self.observe_pose = check_bool("observe_pose", observe_pose)
        self.random_start = check_bool("random_start", random_start)
        if task == "box_to_region":  # an index, not a bool or a string
            check_int("target_box", target_box, 0, params.n_boxes - 1)
            check_int("target_region", target_region, 1, params.n_regions)
        # the world, the limit and novelty's memory (kept over resets: the env's lifetime)
        self._core = TaskEnv(params, novelty=task == "novelty", limit_steps=self.max_episode_steps,
                             forget_on_reset=False)
        self.world = self._core.world
        p = self.params = self.world.params
        # the task's rule (tasks.py): validated against the world for "box_to_region"
        self._goal = self._core.goal = (box_to_region(target_box, target_region, p, box_name="target_box",
                                                      region_name="target_region")
                                        if task == "box_to_region" else None)
        self.target_box, self.target_region = int(target_box), int(target_region)
        self.render_size = check_int("render_size", render_size, 16, MAX_RENDER_PX)  # px
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / (p.dt * self.frame_skip)}

        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        regions = spaces.MultiDiscrete([p.n_regions] * p.n_boxes)
        if self.observe_pose:
            L = p.field_size
            pose = spaces.Box(np.array([0, 0, -1, -1], dtype=np.float32),
                              np.array([L, L, 1, 1], dtype=np.float32), dtype=np.float32)
            self.observation_space = spaces.Dict({"regions": regions, "pose": pose})
        else:
            self.observation_space = regions
        self._renderer: RgbRenderer | None = None

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Back to the fixed start (heading drawn from ``np_random`` if ``random_start``).

        options: {"forget_seen": True} clears the novelty memory.
        """
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options must be a dict such as {{'forget_seen': True}}, got {options!r}")
        unknown = sorted(set(options or {}) - {"forget_seen"})
        if unknown:
            raise ValueError(f"options has unknown keys {', '.join(map(repr, unknown))}: the only "
                             f"option is 'forget_seen'")
        super().reset(seed=seed)
        options = options or {}
        if "forget_seen" in options:
            check_bool("options['forget_seen']", options["forget_seen"])
        # the robot in the centre, the boxes at box_start_radius: any heading leaves no overlap
        heading = (float(self.np_random.uniform(-self.heading_jitter, self.heading_jitter))
                   if self.random_start else None)
        # s after a reset is seen, never a discovery
        self._core.reset(heading=heading, forget=bool(options.get("forget_seen")))
        return self._obs(), self._info(0)

    def step(self, action):
        _check_numbers("action", action)
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {a.shape}")
        return self.play(np.broadcast_to(a, (self.frame_skip, 2)))

    def play(self, actions):
        """Play a piece of wheel commands (k, 2) in [-1, 1], one physics step per row, through
        a single ``World.run`` call; return (obs, reward, terminated, truncated, info) of the
        whole piece. ``frame_skip`` does not apply: each row is one step of dt."""
        _check_numbers("actions", actions)
        a = np.asarray(actions, dtype=np.float64)
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"actions must have shape (k, 2), got {a.shape}")
        sensors, reward, terminated, truncated = self._core.play(a)  # cut at max_episode_steps
        return self._obs(), reward, terminated, truncated, self._info(len(sensors))

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode; "
                                  'make the env with render_mode="rgb_array"')
            return None
        if self._renderer is None:
            self._renderer = RgbRenderer(self.params, self.render_size)
        w = self.world
        boxes = np.column_stack([w.box_positions(), w.box_angles()])
        return self._renderer(w.robot_pose(), boxes, sensors=w.sensors())

    def close(self):
        self._renderer = None

    # ------------------------------------------------------------------ helpers
    def _obs(self):
        regions = self.world.sensors() - 1  # 0-based: region r -> r - 1
        if not self.observe_pose:
            return regions
        x, y, heading = self.world.robot_pose()
        pose = np.array([x, y, math.cos(heading), math.sin(heading)], dtype=np.float32)
        L = np.float32(self.params.field_size)
        np.clip(pose[:2], 0, L, out=pose[:2])  # the walls keep it inside; guard float noise
        return {"regions": regions, "pose": pose}

    def _info(self, steps: int) -> dict:
        w = self.world
        return {"robot_pose": np.array(w.robot_pose(), dtype=float),
                "box_positions": w.box_positions(), "box_angles": w.box_angles(),
                "sensors": w.sensors(), "steps": int(steps), "episode_steps": int(w.steps)}


# ----------------------------------------------------------------------------- fragments
class FragmentActions(gymnasium.Wrapper, RecordConstructorArgs):
    """Discrete(K) actions: action k plays fragment k, all l_k physics steps, in one call.

    Args:
        env: a BoxPushEnv, bare or from ``gymnasium.make`` (its checker / order wrappers are
            fine). Other wrappers must go outside this one: the fragment is played straight
            through ``env.unwrapped.play`` (one ``World.run``), which would bypass them. Put a
            TimeLimit outside to count fragments, or use BoxPushEnv's ``max_episode_steps`` to
            count physics steps.
        fragments: an ``actions.FragmentSet``, or what ``FragmentSet.of`` converts: a base
            action set, a TrialResult's final U_I, a list of (l, 2) arrays in [-1, 1] (the
            algorithm's fragment format), of objects with ``.actions`` (ActionFragment,
            ExtractedFragment) or of dicts with "actions".

    Rewards are summed over the piece; the observation is the one at its end; info["steps"]
    is the number of physics steps played (l_k, fewer only when max_episode_steps cuts it).
    """

    _TRANSPARENT = (gymnasium.wrappers.OrderEnforcing, gymnasium.wrappers.PassiveEnvChecker)

    def __init__(self, env: gymnasium.Env, fragments):
        self.fragment_set = FragmentSet.of(fragments)
        frags = self.fragment_set.fragments
        RecordConstructorArgs.__init__(self, fragments=[f.tolist() for f in frags])
        gymnasium.Wrapper.__init__(self, env)
        inner = env
        while isinstance(inner, gymnasium.Wrapper):
            if not isinstance(inner, self._TRANSPARENT):
                raise TypeError(f"FragmentActions must wrap BoxPushEnv directly, found "
                                f"{type(inner).__name__} in between: put that wrapper "
                                "outside FragmentActions")
            inner = inner.env
        if not isinstance(inner, BoxPushEnv):
            raise TypeError(f"FragmentActions needs a BoxPushEnv, got {type(inner).__name__}")
        self.fragments = frags  # the set's read-only (l_k, 2) arrays
        self.action_space = spaces.Discrete(len(frags))

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in 0..{self.action_space.n - 1}, "
                             f"got {action!r}")
        return self.env.unwrapped.play(self.fragments[int(action)])


def _check_numbers(name: str, value) -> None:
    """ValueError if ``value`` holds bools or anything but real numbers (a bool array is not a
    wheel command)."""
    kind = np.asarray(value).dtype.kind
    if kind not in "iuf":
        raise ValueError(f"{name} must hold real numbers in [-1, 1], got an array of "
                         f"{np.asarray(value).dtype}")


def make_vector_env(num_envs: int = 1, **kwargs) -> gymnasium.vector.SyncVectorEnv:
    """``num_envs`` copies of ``BoxPushEnv(**kwargs)`` stepped in turn: the vector entry point
    behind ``gymnasium.make_vec(ENV_ID, num_envs, vectorization_mode="vector_entry_point")``.
    At most MAX_VECTOR_ENVS copies (each holds a physics world)."""
    check_int("num_envs", num_envs, 1, MAX_VECTOR_ENVS)
    return gymnasium.vector.SyncVectorEnv([lambda: BoxPushEnv(**kwargs) for _ in range(num_envs)])


if ENV_ID not in gymnasium.registry:  # re-importing (reload, notebooks) must not warn
    gymnasium.register(id=ENV_ID, entry_point="sandbox.studies.gym:BoxPushEnv",
                       vector_entry_point="sandbox.studies.gym:make_vector_env")
