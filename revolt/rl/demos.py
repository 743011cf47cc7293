"""Demonstrations for the learned baselines: an expert's trajectories recorded through the
Gymnasium environment, at the policy's resolution (docs/learned.md, "Demonstrations").

The expert is any agent of the registry, built from ``revolt-eval`` overrides (default
``agent=frontier``: it sees what the policy sees, RGB-D, GPS and compass, plus the detector's
output of the same frames). It acts in :class:`revolt.simulators.gym_env.ProcHouseEnv` on
generated training houses (seeds from ``house_seed``, far from the eval splits); at every step the
frame is turned into the policy's input (:func:`revolt.rl.env.policy_observation`) and stored with
the expert's action as an index into :data:`revolt.rl.env.ACTIONS`.

The shortest-path oracle (``agent=oracle``) can be the expert too, **with care**: it sees the goal,
so its actions are a function of things the policy cannot observe (the imitation gap). A policy
cloned from it learns "walk purposefully", not "search"; a frontier expert's actions are
reachable from the policy's own input.

A recording is a :class:`Demos` (``.npz``: the observation arrays, here ``rgbd (N, H, W, 4) uint8``
and ``state (N, S) float32``, ``action (N,) int64``, ``episode_start (N,) bool`` and a per-episode
table), cached under
``<cache_dir>/demos/<key>.npz``, the key a digest of everything that decides its content.
"""
from __future__ import annotations

import hashlib
import json
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from revolt.errors import ConfigError
from revolt.rl.env import ACTIONS, ObsSpec, policy_observation

log = logging.getLogger(__name__)

#: bump when what a recording means changes (invalidates the cache); 2: ``stop_ok`` per step
DEMOS_VERSION = 2


@dataclass
class Demos:
    """Recorded expert steps, episode after episode (module docstring). ``obs`` holds the policy's
    observation arrays by key (``rgbd`` and ``state`` for ``agent=ppo``; ``map`` and ``state`` for the
    SemExp goal policy), one row per step. ``stop_ok`` (where recorded) says, per step, whether a STOP
    there would have been a success: the label of :func:`revolt.rl.bc.stop_relabelled`."""

    obs: dict[str, np.ndarray]
    action: np.ndarray
    episode_start: np.ndarray
    episodes: list[dict[str, Any]] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)
    stop_ok: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.action)
        extra = [("stop_ok", self.stop_ok)] if self.stop_ok is not None else []
        for name, a in [*((f"obs[{k!r}]", v) for k, v in self.obs.items()), ("episode_start", self.episode_start),
                        *extra]:
            if len(a) != n:
                raise ValueError(f"Demos.{name}: {len(a)} rows, expected {n} (one per action)")
        if n and not bool(self.episode_start[0]):
            raise ValueError("Demos.episode_start: the first step must start an episode")

    @property
    def rgbd(self) -> np.ndarray:
        return self.obs["rgbd"]

    @property
    def state(self) -> np.ndarray:
        return self.obs["state"]

    def __len__(self) -> int:
        return int(len(self.action))

    def episode_slices(self) -> list[slice]:
        """The rows of each episode."""
        starts = np.flatnonzero(self.episode_start).tolist() + [len(self)]
        return [slice(a, b) for a, b in zip(starts[:-1], starts[1:])]

    def select(self, episodes: Sequence[int]) -> Demos:
        """The demonstrations of the given episode indices, in that order."""
        sl = self.episode_slices()
        rows = np.concatenate([np.arange(sl[i].start, sl[i].stop) for i in episodes]) if len(episodes) \
            else np.zeros(0, np.int64)
        return Demos({k: v[rows] for k, v in self.obs.items()}, self.action[rows], self.episode_start[rows],
                     [self.episodes[i] for i in episodes], dict(self.meta),
                     self.stop_ok[rows] if self.stop_ok is not None else None)

    @classmethod
    def concat(cls, parts: Sequence[Demos]) -> Demos:
        """One recording of ``parts``' episodes, in order (their observation keys must agree; the
        meta is the first part's, with every part's under ``parts``)."""
        if not parts:
            raise ValueError("Demos.concat: nothing to join")
        keys = sorted(parts[0].obs)
        for d in parts[1:]:
            if sorted(d.obs) != keys:
                raise ValueError(f"Demos.concat: observation keys {sorted(d.obs)} against {keys}")
        stop_ok = np.concatenate([d.stop_ok for d in parts]) if all(d.stop_ok is not None for d in parts) else None
        return cls({k: np.concatenate([d.obs[k] for d in parts]) for k in keys},
                   np.concatenate([d.action for d in parts]), np.concatenate([d.episode_start for d in parts]),
                   [e for d in parts for e in d.episodes], {**parts[0].meta, "parts": [d.meta for d in parts]}, stop_ok)

    def action_counts(self, names: Sequence[str] | None = None) -> dict[str, int]:
        """How often the expert took each action (named by ``names``, default the policy's four)."""
        names = list(names) if names is not None else [a.name.lower() for a in ACTIONS]
        c = np.bincount(self.action, minlength=len(names))
        return {names[i]: int(c[i]) for i in range(len(names)) if c[i] or len(names) <= 8}

    def nbytes(self) -> int:
        return int(sum(v.nbytes for v in self.obs.values()))

    def save(self, path: str | Path) -> Path:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_name(p.name + ".tmp.npz")
        table = {"episodes": self.episodes, "meta": self.meta, "obs_keys": sorted(self.obs)}
        extra = {"stop_ok": self.stop_ok} if self.stop_ok is not None else {}
        np.savez_compressed(tmp, **{f"obs_{k}": v for k, v in self.obs.items()}, action=self.action,
                            episode_start=self.episode_start, **extra,
                            table=np.frombuffer(json.dumps(table).encode(), dtype=np.uint8))
        tmp.replace(p)  # a recording is whole or absent
        return p

    @classmethod
    def load(cls, path: str | Path) -> Demos:
        p = Path(path)
        try:
            with np.load(p) as z:
                table = json.loads(bytes(z["table"]).decode())
                keys = table.get("obs_keys")
                obs = {k: z[f"obs_{k}"] for k in keys} if keys is not None else {"rgbd": z["rgbd"], "state": z["state"]}
                return cls(obs, z["action"].astype(np.int64), z["episode_start"].astype(bool),
                           list(table["episodes"]), dict(table["meta"]),
                           z["stop_ok"].astype(bool) if "stop_ok" in z.files else None)
        except (OSError, KeyError, ValueError) as e:
            raise ValueError(f"{p}: not a demonstrations file of revolt.rl.demos ({type(e).__name__}: {e})") from None


def record(expert: Sequence[str], env_kwargs: dict[str, Any], spec: ObsSpec, episodes: int, seed: int = 0,
           max_steps: int = 500, driver: Any = None, beta: float = 1.0) -> Demos:
    """Run the expert for ``episodes`` episodes of the Gymnasium environment and record them.

    With a ``driver`` (an agent: ``reset(context)``, ``act(obs)``; DAgger's clone) the expert still
    sees every frame and gives every label, but the action carried out is the driver's, except with
    probability ``beta`` where it is the expert's: the states are those the driver reaches.

    Args:
        expert: ``revolt-eval`` overrides that build the expert (e.g. ``["agent=frontier"]``); its
            ``simulator`` block is the environment's simulator, so it sees what it sees in evaluation.
        env_kwargs: :class:`~revolt.simulators.gym_env.ProcHouseEnv` arguments (``grammar``, ``houses``,
            ``house_seed``, geodesic bounds; ``simulator`` entries override the expert's).
        spec: the policy's observation (frame size, depth range, GPS scale).
        episodes: episodes to record; episode ``k`` is drawn by ``env.reset(seed=seed + k)``.
        max_steps: the step budget of an episode (the evaluation's 500).
        driver: who acts (``None``: the expert); ``beta``: P(the expert's action is carried out).
    """
    from revolt.agents.base import build_agent
    from revolt.eval.episode import _seed_everything, agent_context, episode_seed, single_threaded
    from revolt.eval.pool import compose_eval, wants_oracle
    from revolt.plugins import load_plugins
    from revolt.simulators.gym_env import ProcHouseEnv
    from revolt.types import Action

    if not isinstance(episodes, int) or episodes <= 0:
        raise ConfigError("must be an integer > 0", field="demos.episodes", value=episodes)
    load_plugins()
    cfg = compose_eval(list(expert))
    sim_cfg = {k: v for k, v in dict(cfg["simulator"]).items() if k not in ("type", "faults")}
    if str(cfg["simulator"].get("type", "prochouse")) != "prochouse":
        raise ConfigError("demonstrations are recorded in the prochouse Gymnasium environment",
                          field="simulator.type", value=cfg["simulator"].get("type"))
    kw = dict(env_kwargs)
    sim_cfg.update({k: v for k, v in dict(kw.pop("simulator", None) or {}).items() if k != "type"})
    kw["distance"] = "field"  # a recording needs no shaping reward: the cheap lookup, not a geodesic per step
    env = ProcHouseEnv(simulator=sim_cfg, max_steps=int(max_steps), **kw)
    agent = build_agent(cfg)
    oracle = wants_oracle(cfg)
    success_m = float(cfg["eval"].get("success_distance_m", 0.1))
    rng = np.random.default_rng(int(seed))
    driven = 0
    rgbd: list[np.ndarray] = []
    state: list[np.ndarray] = []
    act: list[int] = []
    start: list[bool] = []
    stop_ok: list[bool] = []
    table: list[dict[str, Any]] = []
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        with single_threaded():
            for k in range(episodes):
                obs, info = env.reset(seed=int(seed) + k)
                ep = env.episode
                assert ep is not None
                s = episode_seed(int(seed), str(ep.episode_id))
                _seed_everything(s)
                if callable(getattr(agent, "seed", None)):
                    agent.seed(s)
                ctx = agent_context(env.sim, ep, success_m, max_steps, oracle)
                agent.reset(ctx, new_house=True)
                if driver is not None:
                    driver.reset(agent_context(env.sim, ep, success_m, max_steps, False), new_house=True)
                first, steps, done = len(act), 0, False
                while not done:
                    a = Action(int(agent.act(obs)))
                    if a not in ACTIONS:
                        raise ValueError(f"expert {' '.join(expert)} took {a.name}, which the policy cannot take "
                                         f"(its actions: {', '.join(x.name for x in ACTIONS)})")
                    x = policy_observation(obs, ep.object_category, spec)
                    rgbd.append(x["rgbd"])
                    state.append(x["state"])
                    act.append(ACTIONS.index(a))
                    start.append(steps == 0)
                    stop_ok.append(env.stop_would_succeed())
                    if driver is not None:
                        d = Action(int(driver.act(obs)))
                        if rng.random() >= float(beta):  # DAgger: the driver's action is carried out
                            a = d
                            driven += 1
                    obs, _, terminated, truncated, info = env.step(int(a))
                    steps += 1
                    done = bool(terminated or truncated)
                table.append({"id": str(ep.episode_id), "target": ep.object_category, "first": first, "steps": steps,
                              "success": bool(info["success"]), "spl": round(float(info["spl"]), 4),
                              "stopped": bool(a == Action.STOP),
                              "stop_ok_steps": int(sum(stop_ok[first:]))})
                log.info("demos: episode %d/%d %s (%s): %d steps, success %s", k + 1, episodes, ep.episode_id,
                         ep.object_category, steps, info["success"])
    finally:
        env.close()
    H, W = spec.height, spec.width
    meta = {"expert": list(expert), "episodes": episodes, "seed": int(seed), "max_steps": int(max_steps),
            "obs": {"width": spec.width, "height": spec.height, "max_depth_m": spec.max_depth_m,
                    "gps_scale_m": spec.gps_scale_m},
            "wall_s": round(time.perf_counter() - t0, 1), "cpu_s": round(time.process_time() - c0, 1)}
    if driver is not None:
        meta.update(driver="the clone (DAgger)", beta=float(beta), driven_steps=driven)
    return Demos({"rgbd": np.asarray(rgbd, np.uint8).reshape(-1, H, W, 4),
                  "state": np.asarray(state, np.float32).reshape(len(act), -1)},
                 np.asarray(act, np.int64), np.asarray(start, bool), table, meta, np.asarray(stop_ok, bool))


def cache_path(expert: Sequence[str], env_kwargs: dict[str, Any], spec: ObsSpec, episodes: int, seed: int,
               max_steps: int, cache_dir: str | Path) -> Path:
    """Where :func:`collect` keeps the recording of these arguments."""
    req = {"expert": list(expert), "env": env_kwargs, "obs": [spec.width, spec.height, spec.max_depth_m, spec.gps_scale_m],
           "episodes": int(episodes), "seed": int(seed), "max_steps": int(max_steps), "version": DEMOS_VERSION}
    key = hashlib.sha256(json.dumps(req, sort_keys=True, default=str).encode()).hexdigest()[:16]
    return Path(cache_dir).expanduser() / "demos" / f"demos_{key}.npz"


def collect(expert: Sequence[str], env_kwargs: dict[str, Any], spec: ObsSpec, episodes: int, seed: int,
            max_steps: int, cache_dir: str | Path, force: bool = False) -> Path:
    """:func:`record`, cached (``force``: record again). Returns the file."""
    path = cache_path(expert, env_kwargs, spec, episodes, seed, max_steps, cache_dir)
    if path.is_file() and not force:
        return path
    demos = record(expert, env_kwargs, spec, episodes, seed, max_steps)
    return demos.save(path)


def summary(d: Demos) -> dict[str, Any]:
    """Counts of a recording, for logs and metrics."""
    succ = [e["success"] for e in d.episodes]
    return {"episodes": len(d.episodes), "steps": len(d), "success_rate": round(float(np.mean(succ)), 4) if succ else None,
            "mean_steps": round(len(d) / max(len(d.episodes), 1), 1), "actions": d.action_counts(),
            "stop_ok_steps": int(d.stop_ok.sum()) if d.stop_ok is not None else None,
            "mb": round(d.nbytes() / 2**20, 1),
            "record_cpu_s": d.meta.get("cpu_s"), "steps_per_cpu_s": round(len(d) / d.meta["cpu_s"], 1)
            if d.meta.get("cpu_s") else None}


