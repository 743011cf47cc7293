"""Gymnasium environment ``revolt/ProcHouse-v0``: ObjectNav in ``prochouse``.

``import revolt`` registers the id (by an entry-point string, :mod:`revolt.envs`; importing this
module does too), so::

    import gymnasium, revolt
    env = gymnasium.make("revolt/ProcHouse-v0", simulator={"width": 160, "height": 120})
    # or, without the import: gymnasium.make("revolt.simulators.gym_env:revolt/ProcHouse-v0")

The package also declares the ``gymnasium.envs`` entry point (``setup.cfg``,
:func:`revolt.envs.register_envs`): with Gymnasium < 1.0, ``import gymnasium;
gymnasium.make("revolt/ProcHouse-v0")`` works in a fresh interpreter. Gymnasium 1.x no longer
loads that entry-point group (its plugin hook was removed), so there the ``module:id`` form above
is the import-free spelling.

Episodes come from an ObjectNav ``json.gz`` file (``episodes=PATH``) or, by default,
are drawn on the fly in a small pool of houses generated from a grammar. Spaces:

* observation ``Dict``: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 in
  ``[0, max_depth_m]``, ``semantic`` (H, W) int32 ids, ``gps`` (2,) float32, ``compass``
  (1,) float32 in ``[-pi, pi]`` (:data:`revolt.types.Observations`), and ``objectgoal``
  (1,) int64, the target's index in :data:`revolt.types.OBJECTNAV_CATEGORIES` (habitat's
  ``objectgoal`` sensor);
* action ``Discrete(6)``: :class:`revolt.types.Action`.

Reward (habitat-lab's ObjectNav reward): the decrease of the geodesic distance to the
nearest view point, minus a slack of 0.01 per step, plus 2.5 on success. ``STOP``
terminates the episode (success when the any-angle geodesic distance to a view point is ≤
``success_distance_m``); ``max_steps`` truncates it. ``distance="field"`` takes the shaping
distance (and ``info["distance_to_goal"]``) from the episode's cached 8-connected distance field
instead of an any-angle shortest path every step (a lookup instead of ≈ 6 ms of string pulling;
up to 8 % longer than the geodesic); success is still judged on the any-angle geodesic. ``info`` holds ``success``,
``spl``, ``distance_to_goal``, ``episode_id``, ``object_category`` and ``collided``.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from revolt.envs import ENV_ID  # noqa: F401  (the id, re-exported)
from revolt.scenes.episodes import Episode, generate_episodes, goals_for_house, load_episodes
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.types import OBJECTNAV_CATEGORIES, Action


class ProcHouseEnv(gym.Env):
    """ObjectNav as a Gymnasium environment.

    Args:
        simulator: keyword arguments of :class:`~revolt.simulators.prochouse.ProcHouseSimulator`
            (e.g. ``{"width": 640, "height": 480}``).
        episodes: an ObjectNav ``json.gz`` file; when given, ``reset`` draws its episodes.
        houses_dir: the houses of ``episodes`` (default: beside the file).
        grammar: grammar (name or path) of the generated houses (default: the simulator's).
        houses: size of the generated house pool.
        house_seed: seed of the first pool house (house ``i`` has ``house_seed + i``).
        n_rooms: rooms per generated house (default: the grammar's range).
        categories: allowed targets (default: all 21).
        max_steps: steps before truncation.
        success_distance_m: habitat's success distance, metres.
        min_geodesic_m, max_geodesic_m: geodesic bounds of generated episodes, metres.
        render_mode: ``None`` or ``"rgb_array"`` (the current RGB frame).
        distance: ``"geodesic"`` (the any-angle geodesic every step, as habitat) or ``"field"``
            (the 8-connected distance-field lookup for shaping; success still on the geodesic).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        simulator: dict[str, Any] | None = None,
        episodes: str | None = None,
        houses_dir: str | None = None,
        grammar: str | None = None,
        houses: int = 4,
        house_seed: int = 5_000_000,
        n_rooms: int | None = None,
        categories: Sequence[str] | None = None,
        max_steps: int = 500,
        success_distance_m: float = 0.1,
        min_geodesic_m: float = 1.0,
        max_geodesic_m: float = 30.0,
        render_mode: str | None = None,
        distance: str = "geodesic",
    ) -> None:
        if distance not in ("geodesic", "field"):
            raise ValueError(f"ProcHouseEnv: distance must be 'geodesic' or 'field', got {distance!r}")
        self.distance = distance
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"ProcHouseEnv: render_mode must be None or 'rgb_array', got {render_mode!r}")
        cfg = {k: v for k, v in dict(simulator or {}).items() if k != "type"}
        self.sim = ProcHouseSimulator(**cfg)
        self.render_mode = render_mode
        self.grammar = grammar or self.sim.grammar
        self.n_houses = int(houses)
        self.house_seed = int(house_seed)
        self.n_rooms = n_rooms
        self.categories = list(categories) if categories is not None else None
        self.max_steps = int(max_steps)
        self.success_distance_m = float(success_distance_m)
        self.min_geodesic_m = float(min_geodesic_m)
        self.max_geodesic_m = float(max_geodesic_m)
        self._episodes: list[Episode] | None = None
        if episodes is not None:
            self._episodes = load_episodes(episodes, houses_dir, agent_radius_m=self.sim.agent_radius_m,
                                           grid_resolution_m=self.sim.grid_resolution_m)
            if not self._episodes:
                raise ValueError(f"ProcHouseEnv: {episodes} holds no episodes")
        self._pool: dict[int, tuple[str, Any]] = {}
        k = self.sim.camera.intrinsics
        H, W = k.height, k.width
        self.observation_space = spaces.Dict({
            "rgb": spaces.Box(0, 255, (H, W, 3), np.uint8),
            "depth": spaces.Box(0.0, self.sim.camera.max_depth_m, (H, W), np.float32),
            "semantic": spaces.Box(0, np.iinfo(np.int32).max, (H, W), np.int32),
            "gps": spaces.Box(-1000.0, 1000.0, (2,), np.float32),  # metres; houses are far smaller
            "compass": spaces.Box(-math.pi, math.pi, (1,), np.float32),
            "objectgoal": spaces.Box(0, len(OBJECTNAV_CATEGORIES) - 1, (1,), np.int64),
        })
        self.action_space = spaces.Discrete(len(Action))
        self.episode: Episode | None = None
        self._obs: dict[str, np.ndarray] | None = None

    # -- episodes ------------------------------------------------------------------------------
    def _pool_house(self, i: int) -> tuple[str, Any]:
        if i not in self._pool:
            from revolt.scenes.generator import generate_house

            seed = self.house_seed + i
            house = generate_house(self.grammar, seed, house_id=f"gym_{seed}", n_rooms=self.n_rooms)
            key = self.sim.add_house(house, f"gym://{seed}")
            _, grid, _ = self.sim.load_scene(key)
            self._pool[i] = (key, goals_for_house(house, grid, self.categories,
                                                  camera_height_m=self.sim.camera.height_m))
        return self._pool[i]

    def _draw_episode(self) -> Episode:
        rng = self.np_random
        if self._episodes is not None:
            return self._episodes[int(rng.integers(len(self._episodes)))]
        for _ in range(4 * self.n_houses):
            i = int(rng.integers(self.n_houses))
            key, goals = self._pool_house(i)
            house, grid, _ = self.sim.load_scene(key)
            eps = generate_episodes(house, grid, 1, rng, key, min_geodesic_m=self.min_geodesic_m,
                                    max_geodesic_m=self.max_geodesic_m, goals=goals,
                                    episode_prefix=f"{house.house_id}_{int(rng.integers(1 << 30))}")
            if eps:
                return eps[0]
        raise RuntimeError(f"ProcHouseEnv: no episode could be drawn from {self.n_houses} houses of grammar {self.grammar}")

    def _distance(self, exact: bool = False) -> float:
        """Distance to the nearest view point: the any-angle geodesic, or with ``distance="field"``
        (and not ``exact``) the lookup in the view points' distance field."""
        assert self.episode is not None
        xy = self.sim.agent_pose().xy
        if self.distance == "field" and not exact:
            d = self.sim.navgrid.field_distance(xy, self.episode.view_points) if self.sim.navgrid is not None else math.inf
            if math.isfinite(d):
                return d
        return self.sim.geodesic_distance(xy, self.episode.view_points)

    def _success_distance(self) -> float:
        """The any-angle geodesic at a STOP. With ``distance="field"`` it is computed only where the
        field allows a success: the field is an 8-connected distance, so the geodesic is at least
        ``field / GRID_DETOUR - 2 resolution`` (:meth:`NavGrid.multi_goal_path`'s bound); a STOP
        farther than that fails without the any-angle search (≈ 0.5 s on a large house)."""
        if self.distance == "geodesic":
            return self._d
        grid = self.sim.navgrid
        if grid is not None and self._d / grid.GRID_DETOUR - 2.0 * grid.resolution_m > self.success_distance_m:
            return math.inf
        return self._distance(exact=True)

    def stop_would_succeed(self) -> bool:
        """Whether a STOP now would be a success (habitat's rule, as :meth:`step` judges it): the label
        a demonstration's STOP relabelling needs (docs/learned.md)."""
        if self.episode is None:
            raise RuntimeError("ProcHouseEnv: stop_would_succeed() before reset()")
        return bool(self._success_distance() <= self.success_distance_m)

    def _full_obs(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        assert self.episode is not None
        obs = dict(obs)
        obs["objectgoal"] = np.array([OBJECTNAV_CATEGORIES.index(self.episode.object_category)
                                      if self.episode.object_category in OBJECTNAV_CATEGORIES else 0], np.int64)
        self._obs = obs
        return obs

    # -- gymnasium API ------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        ep = (options or {}).get("episode") or self._draw_episode()
        self.episode = ep
        obs = self.sim.reset(ep)
        self._steps = 0
        self._path_m = 0.0
        self._d = self._distance()
        self._d0 = float(ep.geodesic_distance) if math.isfinite(ep.geodesic_distance) else self._d
        return self._full_obs(obs), self._info(False)

    def _info(self, success: bool) -> dict[str, Any]:
        assert self.episode is not None
        spl = float(success) * self._d0 / max(self._path_m, self._d0, 1e-9)
        return {"success": bool(success), "spl": spl, "distance_to_goal": float(self._d),
                "episode_id": self.episode.episode_id, "object_category": self.episode.object_category,
                "collided": bool(self.sim.collided)}

    def step(self, action: Any):
        if self.episode is None:
            raise RuntimeError("ProcHouseEnv: step() before reset()")
        a = int(action)
        if not self.action_space.contains(a):
            raise ValueError(f"ProcHouseEnv: action {action!r} outside Discrete({self.action_space.n})")
        before = self.sim.agent_pose().xy
        obs = self.sim.step(a)
        self._steps += 1
        self._path_m += float(np.hypot(*(self.sim.agent_pose().xy - before)))
        d_prev, self._d = self._d, self._distance()
        terminated = a == Action.STOP
        success = bool(terminated and self.stop_would_succeed())
        delta = (d_prev - self._d) if math.isfinite(d_prev) and math.isfinite(self._d) else 0.0
        reward = float(delta - 0.01 + (2.5 if success else 0.0))
        truncated = (not terminated) and self._steps >= self.max_steps
        return self._full_obs(obs), reward, bool(terminated), bool(truncated), self._info(success)

    def render(self):
        if self.render_mode == "rgb_array" and self._obs is not None:
            return self._obs["rgb"].copy()
        return None

    def close(self) -> None:
        self.sim.close()
        self._pool.clear()


def register_envs() -> None:
    """Register :data:`ENV_ID` with Gymnasium (idempotent; :func:`revolt.envs.register_envs`).

    ``import revolt`` does it already; importing this module does it again (a no-op then), which
    the module-qualified id ``gymnasium.make("revolt.simulators.gym_env:revolt/ProcHouse-v0")``
    relies on.
    """
    from revolt.envs import register_envs as _register

    _register()


register_envs()
