"""The ObjectNav task as the PPO baseline sees it (habitat-lab's ObjectNav RL setup).

* **Actions**: habitat's ObjectNav set, ``Discrete(4)`` = :data:`ACTIONS`
  (``stop, move_forward, turn_left, turn_right``).
* **Observations** (:func:`policy_observation`, shared by training and :mod:`revolt.agents.ppo`):
  ``rgbd`` (h, w, 4) uint8 — the RGB frame and the depth frame scaled to ``0..255`` over
  ``[0, max_depth_m]``, resized to the policy's ``width x height`` (area for RGB, nearest
  for depth) — and ``state`` (4 + C,) float32: GPS / ``gps_scale_m``, cos and sin of
  the compass, and the one-hot goal category (C = 21, :data:`revolt.types.OBJECTNAV_CATEGORIES`).
* **Reward** (:class:`ObjectNavReward`, habitat-lab's ObjectNav reward config):
  ``distance_weight x`` (decrease of the geodesic distance to the nearest view point)
  ``+ slack`` (−0.01) per step ``+ success`` (2.5) when ``STOP`` is called within the
  success distance (``failed_stop``, 0 as in habitat, is added to a STOP away from the
  goal). ``info["is_success"]`` is set at the end of every episode, so
  Stable-Baselines3 logs ``rollout/success_rate``.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import cv2
import gymnasium as gym
import numpy as np
from gymnasium import spaces

from revolt.errors import ConfigError
from revolt.types import OBJECTNAV_CATEGORIES, Action

#: The policy's actions, in order: index i of the policy output is ``ACTIONS[i]``.
ACTIONS: tuple[Action, ...] = (Action.STOP, Action.MOVE_FORWARD, Action.TURN_LEFT, Action.TURN_RIGHT)


@dataclass(frozen=True)
class ObsSpec:
    """What the policy sees: image size, depth range and GPS scale."""

    width: int = 80
    height: int = 60
    max_depth_m: float = 5.0
    gps_scale_m: float = 10.0

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 36:  # the NatureCNN's three convolutions need 36 px
                raise ConfigError("must be an integer >= 36", field=f"obs.{name}", value=v)
        for name in ("max_depth_m", "gps_scale_m"):
            v = getattr(self, name)
            if not float(v) > 0:
                raise ConfigError("must be > 0", field=f"obs.{name}", value=v)

    def space(self) -> spaces.Dict:
        n = 4 + len(OBJECTNAV_CATEGORIES)
        return spaces.Dict({
            "rgbd": spaces.Box(0, 255, (self.height, self.width, 4), np.uint8),
            "state": spaces.Box(-np.inf, np.inf, (n,), np.float32),
        })


def policy_observation(obs: dict[str, np.ndarray], goal: str | int, spec: ObsSpec) -> dict[str, np.ndarray]:
    """A simulator observation (``rgb``, ``depth``, ``gps``, ``compass``) → the policy's input."""
    rgb, depth = obs["rgb"], obs["depth"]
    size = (spec.width, spec.height)
    if rgb.shape[1::-1] != size:
        rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
    if depth.shape[1::-1] != size:
        depth = cv2.resize(depth, size, interpolation=cv2.INTER_NEAREST)
    # a NaN depth pixel is a missing reading (0, as habitat's sensor gives); +inf is beyond range
    depth = np.nan_to_num(np.asarray(depth, np.float32), nan=0.0, posinf=spec.max_depth_m, neginf=0.0)
    d8 = np.clip(depth * np.float32(255.0 / spec.max_depth_m) + np.float32(0.5), 0, 255)
    rgbd = np.concatenate([rgb, d8.astype(np.uint8)[..., None]], axis=-1)
    state = np.zeros(4 + len(OBJECTNAV_CATEGORIES), np.float32)
    gps = np.asarray(obs["gps"], np.float32).reshape(-1)[:2]
    compass = float(np.asarray(obs["compass"]).reshape(-1)[0])
    state[0:2] = gps / np.float32(spec.gps_scale_m)
    state[2], state[3] = math.cos(compass), math.sin(compass)
    gi = goal if isinstance(goal, (int, np.integer)) else (
        OBJECTNAV_CATEGORIES.index(goal) if goal in OBJECTNAV_CATEGORIES else -1)
    if 0 <= int(gi) < len(OBJECTNAV_CATEGORIES):
        state[4 + int(gi)] = 1.0
    return {"rgbd": np.ascontiguousarray(rgbd), "state": state}


@dataclass(frozen=True)
class ObjectNavReward:
    """habitat-lab's ObjectNav reward: distance shaping, slack per step, success bonus."""

    success: float = 2.5
    slack: float = -0.01
    distance_weight: float = 1.0
    #: added when STOP is called away from the goal (0 in habitat; a small-budget aid, see docs/learned.md)
    failed_stop: float = 0.0

    def __call__(self, d_prev: float, d_now: float, success: bool, stopped: bool = False) -> float:
        delta = (d_prev - d_now) if math.isfinite(d_prev) and math.isfinite(d_now) else 0.0
        bonus = self.success if success else (self.failed_stop if stopped else 0.0)
        return float(self.distance_weight * delta + self.slack + bonus)


class ObjectNavRLEnv(gym.Wrapper):
    """:class:`revolt.simulators.gym_env.ProcHouseEnv` with the 4 actions, the policy's
    observations and the configured reward (see the module doc)."""

    def __init__(self, env: gym.Env, obs: ObsSpec | None = None, reward: ObjectNavReward | None = None) -> None:
        super().__init__(env)
        self.spec_obs = obs or ObsSpec()
        self.reward_fn = reward or ObjectNavReward()
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.observation_space = self.spec_obs.space()
        self._d = math.inf

    def _goal(self) -> str:
        return self.env.unwrapped.episode.object_category

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._d = float(info["distance_to_goal"])
        return policy_observation(obs, self._goal(), self.spec_obs), info

    def step(self, action: Any):
        a = int(action)
        if not 0 <= a < len(ACTIONS):
            raise ValueError(f"ObjectNavRLEnv: action {action!r} outside Discrete({len(ACTIONS)})")
        obs, _, terminated, truncated, info = self.env.step(int(ACTIONS[a]))
        d_prev, self._d = self._d, float(info["distance_to_goal"])
        reward = self.reward_fn(d_prev, self._d, bool(info["success"]), stopped=ACTIONS[a] == Action.STOP)
        if terminated or truncated:
            info = {**info, "is_success": bool(info["success"])}
        return policy_observation(obs, self._goal(), self.spec_obs), reward, terminated, truncated, info


def make_env_fn(env_kwargs: dict[str, Any], obs: ObsSpec, reward: ObjectNavReward, seed: int,
                monitor: bool = True) -> Callable[[], gym.Env]:
    """A picklable factory of one wrapped env (for Stable-Baselines3's vectorised envs)."""

    def _make() -> gym.Env:
        from revolt.simulators.gym_env import ProcHouseEnv

        env: gym.Env = ObjectNavRLEnv(ProcHouseEnv(**env_kwargs), obs, reward)
        if monitor:
            from stable_baselines3.common.monitor import Monitor

            env = Monitor(env, info_keywords=("spl",))
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return _make
