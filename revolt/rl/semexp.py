"""``revolt-train task=semexp``: the SemExp-style goal policy's env and training (Stable-Baselines3 PPO).

**Env** (:class:`SemExpGoalEnv`): one Gymnasium step is one *goal decision*. It wraps
:class:`revolt.simulators.gym_env.ProcHouseEnv` (the simulator, episodes, geodesic distance)
and a policy-less :class:`revolt.agents.semexp.SemExpAgent` (mapper, detector, target memory,
approach + STOP, astar controller). ``reset`` starts an episode and runs the initial look-around;
``step(a)`` makes goal cell ``a`` the long-term goal and runs the core for ``decision_steps``
(25) low-level steps, or until the episode ends. Observation: the semantic map
(:func:`revolt.agents.semexp.semantic_map`); action: ``Discrete(goal_grid**2)``.

**Reward** (SemExp's goal reward for ObjectNav): summed over the low-level steps of the decision,
``distance_weight x`` the decrease of the geodesic distance to the nearest view point ``+ slack``
per low-level step ``+ success`` on success (:class:`revolt.rl.env.ObjectNavReward`).

**Training** writes into the run directory: ``semexp_goal_policy.zip`` (what ``agent=semexp``
loads), ``checkpoints/semexp_<decisions>_steps.zip``, ``tb/`` (TensorBoard), ``curve.csv``
(one row per rollout: decisions, low-level steps, wall s, episode reward / length / success
means) and ``metrics.json``. ``semexp.resume=PATH`` continues a saved run.
"""
from __future__ import annotations

import logging
import math
import os
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from omegaconf import DictConfig, OmegaConf

from revolt.errors import ConfigError
from revolt.rl.env import ObjectNavReward
from revolt.rl.train import (_require_sb3, buffer_stats, check_max_minutes, curve_callback, learn_after_clone,
                             ppo_model, vec_env_of, write_metrics)
from revolt.types import AgentContext

log = logging.getLogger(__name__)

#: File name of the final goal policy in the run directory.
FINAL_NAME = "semexp_goal_policy.zip"
#: File name of the goal policy cloned from the teacher (``semexp.bc``), before RL.
BC_NAME = "semexp_bc_policy.zip"


class SemExpGoalEnv(gym.Env):
    """Goal-level ObjectNav env (module docstring).

    Args:
        env: :class:`~revolt.simulators.gym_env.ProcHouseEnv` keyword arguments.
        agent: :class:`~revolt.agents.semexp.SemExpAgent` keyword arguments (detector, controller,
            grid, core options, ``decision_steps``); built without a policy.
        map: :class:`~revolt.agents.semexp.MapSpec` keyword arguments.
        reward: the reward weights.
    """

    metadata = {"render_modes": []}

    def __init__(self, env: dict[str, Any] | None = None, agent: dict[str, Any] | None = None,
                 map: dict[str, Any] | None = None, reward: ObjectNavReward | None = None) -> None:
        from revolt.agents.semexp import MapSpec, SemExpAgent
        from revolt.simulators.gym_env import ProcHouseEnv

        self.env = ProcHouseEnv(**dict(env or {}))
        a = {"detector": {"type": "realistic"}, "controller": {"type": "astar"}, **dict(agent or {})}
        a.pop("type", None)
        a.pop("checkpoint", None)
        a.pop("load_policy", None)
        self.agent = SemExpAgent(**a, load_policy=False)
        self.spec = MapSpec(**dict(map or {}))
        self.agent.spec = self.spec
        self.reward_fn = reward or ObjectNavReward()
        self.action_space = spaces.Discrete(self.spec.n_actions)
        self.observation_space = self.spec.space()
        #: low-level (simulator) steps and goal decisions since the env was made
        self.low_steps = 0
        self.decisions = 0
        self._seeded = False

    def _context(self) -> AgentContext:
        sim, ep = self.env.sim, self.env.episode
        assert ep is not None
        return AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                            agent_radius_m=float(sim.agent_radius_m), success_distance_m=self.env.success_distance_m,
                            max_steps=self.env.max_steps, semantic_labels=dict(sim.semantic_labels),
                            episode_id=str(ep.episode_id), scene_id=str(ep.scene_id))

    def _observe(self, obs: dict[str, np.ndarray]) -> None:
        self._frame, self._pose, self._dets = self.agent.observe(obs)

    def _run(self) -> tuple[float, bool, bool, dict[str, Any]]:
        """Low-level steps until a decision is due or the episode ends."""
        total, info = 0.0, self._info
        while True:
            a = self.agent.low_level(self._frame, self._pose, self._dets)
            obs, _, terminated, truncated, info = self.env.step(a)
            self.low_steps += 1
            d_prev, self._d = self._d, float(info["distance_to_goal"])
            total += self.reward_fn(d_prev, self._d, bool(info["success"]), stopped=terminated)
            if terminated or truncated:
                self._info = info
                return total, bool(terminated), bool(truncated), info
            self._observe(obs)
            if self.agent.decision_due():
                self._info = info
                return total, False, False, info

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        for _ in range(100):  # an episode that ends during the look-around is not a decision: draw another
            s = seed if not self._seeded or seed is not None else None
            obs, info = self.env.reset(seed=s, options=options)
            self._seeded, seed = True, None
            self.agent.seed(int(self.np_random.integers(1 << 31)))
            self.agent.reset(self._context(), new_house=True)
            self._d, self._info = float(info["distance_to_goal"]), info
            self._observe(obs)
            if self.agent.decision_due():
                break
            _, terminated, truncated, info = self._run()
            if not (terminated or truncated):
                break
        return self.agent.features(self._pose), info

    def step(self, action: Any):
        a = int(action)
        if not 0 <= a < self.spec.n_actions:
            raise ValueError(f"SemExpGoalEnv: action {action!r} outside Discrete({self.spec.n_actions})")
        self.agent.set_goal(a, self._pose)
        self.decisions += 1
        reward, terminated, truncated, info = self._run()
        if terminated or truncated:
            info = {**info, "is_success": bool(info["success"])}
        return self.agent.features(self._pose), float(reward), terminated, truncated, info


def _validate(rl: dict[str, Any]) -> None:
    bc = int((rl.get("bc") or {}).get("epochs", 0) or 0)
    for key in ("steps", "n_envs", "n_steps", "batch_size", "n_epochs"):
        v = rl.get(key)
        lo = 0 if key == "steps" and bc > 0 else 1  # steps 0: the teacher's goals cloned, no RL
        if not isinstance(v, int) or isinstance(v, bool) or v < lo:
            raise ConfigError(f"must be an integer >= {lo}", field=f"semexp.{key}", value=v)
    if not float(rl.get("lr", 0)) > 0:
        raise ConfigError("must be > 0", field="semexp.lr", value=rl.get("lr"))
    if (rl["n_steps"] * rl["n_envs"]) % rl["batch_size"]:
        raise ConfigError(f"semexp.n_steps x semexp.n_envs ({rl['n_steps'] * rl['n_envs']}) must be a multiple of it",
                          field="semexp.batch_size", value=rl["batch_size"])
    check_max_minutes(rl, "semexp")


def specs_from_config(rl: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any], ObjectNavReward]:
    """``semexp`` config → (ProcHouseEnv kwargs, agent kwargs, map spec kwargs, reward)."""
    r = dict(rl.get("reward") or {})
    reward = ObjectNavReward(float(r.get("success", 2.5)), float(r.get("slack", -0.01)),
                             float(r.get("distance_weight", 1.0)), 0.0)
    return dict(rl.get("env") or {}), dict(rl.get("agent") or {}), dict(rl.get("map") or {}), reward


def make_env_fn(rl: dict[str, Any], seed: int, monitor: bool = True) -> Any:
    env_kwargs, agent_kwargs, map_kwargs, reward = specs_from_config(rl)

    def _make() -> gym.Env:
        env: gym.Env = SemExpGoalEnv(env_kwargs, agent_kwargs, map_kwargs, reward)
        if monitor:
            from stable_baselines3.common.monitor import Monitor

            env = Monitor(env, info_keywords=("spl",))
        env.reset(seed=seed)
        env.action_space.seed(seed)
        return env

    return _make


def make_vec_env(rl: dict[str, Any], n_envs: int | None = None) -> Any:
    _require_sb3()
    n = int(rl.get("n_envs", 1) if n_envs is None else n_envs)
    fns = [make_env_fn(rl, int(rl.get("seed", 0)) + 1000 * i) for i in range(n)]
    return vec_env_of(fns, str(rl.get("vec_env", "dummy")), "semexp.vec_env")


def goal_action(spec: Any, point: np.ndarray, center: np.ndarray) -> int:
    """The goal action whose cell holds ``point`` (the inverse of :meth:`MapSpec.goal_point` around
    ``center``); a point outside the window is moved along the ray from ``center`` onto its edge."""
    off = np.asarray(point, dtype=np.float64)[:2] - np.asarray(center, dtype=np.float64)[:2]
    half = 0.5 * spec.window_m
    m = float(np.max(np.abs(off)))
    if m >= half:
        off = off * ((half * (1.0 - 1e-6)) / m)
    G = spec.goal_grid
    j = int(np.clip(np.floor((off[0] / spec.window_m + 0.5) * G), 0, G - 1))
    i = int(np.clip(np.floor((off[1] / spec.window_m + 0.5) * G), 0, G - 1))
    return i * G + j


#: the teachers of ``semexp.bc.demos.teacher``: agents whose exploration is a frontier choice
TEACHERS = ("frontier", "room_oracle", "subtree_oracle", "category_oracle")


def _check_teacher(name: str) -> str:
    if name not in TEACHERS:
        raise ConfigError(f"must be one of {', '.join(TEACHERS)}", field="semexp.bc.demos.teacher", value=name)
    return name


def _teacher_strategy(name: str) -> Any:
    """The exploration strategy of ``agent=<name>`` (its frontier cost, and for a ceiling agent its
    ground-truth value), built from the agent's own config."""
    from revolt.agents.base import build_agent
    from revolt.eval.pool import compose_eval

    return build_agent(compose_eval([f"agent={_check_teacher(name)}"])).exploration


def record_teacher(rl: dict[str, Any], episodes: int, seed: int = 0, teacher_name: str = "frontier",
                   driver: Any = None, beta: float = 1.0) -> Any:
    """Goal decisions of a teacher in :class:`SemExpGoalEnv`: at every decision the teacher's
    frontier choice (``agent=<teacher_name>``'s cost with its own weights, and for a ceiling agent
    its ground-truth value; on the same map and core) becomes the goal cell holding it, and the env
    goes on with that goal. A ceiling teacher sees the house's ground truth (``AgentContext.oracle``);
    the policy cloned from it sees only the map (the imitation gap). With a ``driver`` (a goal
    policy with SB3's ``predict``: DAgger) the teacher still labels every decision, but the env goes
    on with the driver's own goal, except with probability ``beta`` where it takes the teacher's: the
    states are those the driver reaches. Returns a :class:`revolt.rl.demos.Demos` of ``map``/``state``
    observations and goal actions."""
    from revolt.eval.episode import agent_context
    from revolt.rl.demos import Demos

    env_kwargs, agent_kwargs, map_kwargs, reward = specs_from_config(rl)
    teacher = _teacher_strategy(str(teacher_name))
    oracle = bool(getattr(getattr(teacher, "provider", None), "uses_oracle", False))
    genv = SemExpGoalEnv(env_kwargs, agent_kwargs, map_kwargs, reward)
    teacher.bind(genv.agent.core)
    obs_rows: dict[str, list[np.ndarray]] = {"map": [], "state": []}
    act: list[int] = []
    start: list[bool] = []
    table: list[dict[str, Any]] = []
    center = (genv.spec.goal_grid // 2) * genv.spec.goal_grid + genv.spec.goal_grid // 2
    t0, c0 = time.perf_counter(), time.process_time()
    valued = changed = 0
    rng = np.random.default_rng(int(seed))
    try:
        for k in range(int(episodes)):
            obs, info = genv.reset(seed=int(seed) + k)
            sim, ep = genv.env.sim, genv.env.episode
            teacher.reset(agent_context(sim, ep, genv.env.success_distance_m, genv.env.max_steps, oracle), True)
            first, n, done = len(act), 0, False
            while not done:
                pose = genv._pose
                teacher.observe(pose)  # a ground-truth value takes its episode frame -> world transform here
                core = genv.agent.core
                dist = core.distance_field(pose)
                point, _ = teacher.choose(pose, dist)
                if oracle:  # how often the ground truth moved the teacher off the plain frontier choice
                    pts = core.frontier_points(pose, dist)
                    if pts:
                        base = np.array([teacher.cost(pose, f) for f in pts])
                        valued += 1
                        changed += int(np.argmin(base + teacher.penalties(pts)) != np.argmin(base))
                g = goal_action(genv.spec, point, pose.xy) if point is not None else center
                for key in obs_rows:
                    obs_rows[key].append(np.asarray(obs[key]))
                act.append(g)
                start.append(n == 0)
                go = g
                if driver is not None and rng.random() >= beta:  # DAgger: the driver's own goal
                    go = int(np.asarray(driver.predict(obs, deterministic=True)[0]).reshape(-1)[0])
                obs, _, terminated, truncated, info = genv.step(go)
                n += 1
                done = bool(terminated or truncated)
            table.append({"id": str(genv.env.episode.episode_id) if genv.env.episode else "", "first": first,
                          "decisions": n, "success": bool(info.get("success")), "spl": round(float(info.get("spl", 0.0)), 4)})
            log.info("semexp teacher: episode %d/%d: %d decisions, success %s", k + 1, episodes, n, info.get("success"))
    finally:
        genv.env.close()
    meta = {"teacher": f"agent={teacher_name}", "episodes": int(episodes), "seed": int(seed),
            "map": {"cells": genv.spec.cells, "cell_m": genv.spec.cell_m, "goal_grid": genv.spec.goal_grid},
            "wall_s": round(time.perf_counter() - t0, 1), "cpu_s": round(time.process_time() - c0, 1)}
    if driver is not None:
        meta.update(driver="the clone (DAgger)", beta=float(beta))
    if oracle:  # decisions with frontiers, and those where the ground truth changed the choice
        meta.update(valued_decisions=valued, changed_by_value=changed)
    return Demos({k: np.asarray(v) for k, v in obs_rows.items()}, np.asarray(act, np.int64), np.asarray(start, bool),
                 table, meta)


def pretrain(rl: dict[str, Any], model: Any, out: Path) -> dict[str, Any]:
    """The goal policy cloned from a teacher's goals (``semexp.bc``): record (cached under
    ``<cache_dir>/demos/``) or load ``semexp.bc.demos.path``, clone; then ``semexp.bc.dagger.rounds``
    DAgger rounds (the clone drives, the teacher labels, clone again on every decision so far);
    write ``semexp_bc_policy.zip``."""
    import hashlib
    import json

    from revolt.rl.bc import behaviour_clone, dagger_rounds, run_dagger
    from revolt.rl.demos import Demos

    bc = dict(rl.get("bc") or {})
    d = dict(bc.get("demos") or {})
    rounds = dagger_rounds(bc, "semexp.bc.dagger")
    if d.get("path"):
        path = Path(str(d["path"]))
    else:
        teacher = _check_teacher(str(d.get("teacher") or "frontier"))
        req = {k: rl.get(k) for k in ("env", "agent", "map")}
        req.update(episodes=int(d.get("episodes", 100)), seed=int(d.get("seed", 0)), teacher=teacher, version=1)
        if teacher != "frontier":  # version 2: a ceiling teacher's recording before its value was read was frontier's
            req["version"] = 2
        key = hashlib.sha256(json.dumps(req, sort_keys=True, default=str).encode()).hexdigest()[:16]
        path = Path(str(bc.get("cache_dir") or "~/.cache/revolt/cache")).expanduser() / "demos" / f"semexp_{key}.npz"
        if not path.is_file() or d.get("force"):
            record_teacher(rl, int(d.get("episodes", 100)), int(d.get("seed", 0)), teacher).save(path)
    demos = Demos.load(path)
    if demos.meta.get("map") != {"cells": model.revolt_semexp["cells"], "cell_m": model.revolt_semexp["cell_m"],
                                 "goal_grid": model.revolt_semexp["goal_grid"]}:
        raise ConfigError(f"teacher decisions recorded with map {demos.meta.get('map')}, the policy has "
                          f"{model.revolt_semexp}", field="semexp.bc.demos.path", value=str(path))
    def clone(data: Any) -> dict[str, Any]:
        return behaviour_clone(model.policy, data, epochs=int(bc["epochs"]), lr=float(bc.get("lr", 3e-4)),
                               batch_episodes=int(bc.get("batch_episodes", 8)),
                               val_episodes=int(bc.get("val_episodes", 8)), balance=float(bc.get("balance", 0.0)),
                               seed=int(rl.get("seed", 0)), max_minutes=check_max_minutes(bc, "semexp.bc"))

    res = clone(demos)
    succ = [e["success"] for e in demos.episodes]
    first = {"teacher_episodes": len(demos.episodes), "teacher_decisions": len(demos),
             "teacher_success_rate": round(float(np.mean(succ)), 4) if succ else None}

    def drive(r: int, episodes: int, seed: int, beta: float) -> Demos:  # DAgger: the clone drives, the teacher labels
        return record_teacher(rl, episodes, seed, str(d.get("teacher") or "frontier"), driver=model, beta=beta)

    res, dagger = run_dagger(bc, rounds, demos, res, int(d.get("seed", 0)), drive, clone, out, "decisions")
    model.save(str(out / BC_NAME))
    return {**{k: v for k, v in res.items() if k != "curve"}, "curve": res["curve"], "demos": str(path), **first,
            "dagger": dagger, "checkpoint": str(out / BC_NAME)}


def build_model(rl: dict[str, Any], env: Any, out_dir: Path) -> Any:
    """A new goal policy (PPO ``MultiInputPolicy``) or, with ``resume``, the saved one on ``env``."""
    _require_sb3()
    from revolt.agents.semexp import MapSpec, map_spec_dict

    model, resumed = ppo_model(rl, env, out_dir, "semexp", algo="ppo")  # feed-forward: the map is its memory
    if not resumed:
        model.revolt_semexp = map_spec_dict(MapSpec(**dict(rl.get("map") or {})))  # agent=semexp reads it back
    return model


def train_semexp(rl: dict[str, Any], out_dir: str | os.PathLike) -> dict[str, Any]:
    """Train (or resume) the goal policy for ``steps`` goal decisions; returns metrics.json's content."""
    _require_sb3()
    import torch
    from stable_baselines3.common.callbacks import CheckpointCallback

    _validate(rl)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if rl.get("threads"):
        torch.set_num_threads(int(rl["threads"]))
    env = make_vec_env(rl)
    try:
        model = build_model(rl, env, out)
        bc = pretrain(rl, model, out) if int((rl.get("bc") or {}).get("epochs", 0) or 0) > 0 and not rl.get("resume") \
            else None
        start = int(model.num_timesteps)
        every = int(rl.get("checkpoint_every", 0) or 0)
        curve = curve_callback(out / "curve.csv", check_max_minutes(rl, "semexp"), low_steps_of=env)
        cbs: list[Any] = [curve]
        if every:
            cbs.append(CheckpointCallback(max(every // env.num_envs, 1), str(out / "checkpoints"), name_prefix="semexp"))
        low0 = int(sum(env.get_attr("low_steps")))
        t0, c0 = time.perf_counter(), time.process_time()
        # the critic warm-up follows a clone: this run's, or a resumed one (semexp.resume=RUN/bc_policy.zip)
        warm = int((rl.get("bc") or {}).get("critic_warmup_steps", 0) or 0) if bc is not None or rl.get("resume") else 0
        learn_after_clone(model, int(rl["steps"]), warm, cbs, "semexp", bool(rl.get("resume")))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        model.save(str(out / FINAL_NAME))
        done = int(model.num_timesteps) - start
        low = int(sum(env.get_attr("low_steps"))) - low0
        metrics = {
            "task": "semexp", "decisions_trained": done, "stopped_at_max_minutes": bool(getattr(curve, "stopped_early", False)),
            "total_decisions": int(model.num_timesteps), "bc": bc,
            "env_steps": low, "n_envs": env.num_envs, "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
            "decisions_per_s": round(done / max(wall, 1e-9), 2), "env_steps_per_s": round(low / max(wall, 1e-9), 1),
            **buffer_stats(model, "ep_decisions_mean", 2),
            "checkpoint": str(out / FINAL_NAME),
        }
    finally:
        env.close()
    return write_metrics(out, metrics, "semexp")


def run_from_config(cfg: DictConfig) -> dict[str, Any]:
    rl = OmegaConf.to_container(cfg.semexp, resolve=True)
    assert isinstance(rl, dict)
    out = cfg.get("paths", {}).get("output_dir") if cfg.get("paths") else None
    cache = cfg.get("paths", {}).get("cache_dir") if cfg.get("paths") else None
    if isinstance(rl.get("bc"), dict) and not rl["bc"].get("cache_dir") and cache:
        rl["bc"]["cache_dir"] = str(cache)
    return train_semexp(rl, out or os.getcwd())


def throughput(decisions: int = 24, seed: int = 0, **env_overrides: Any) -> dict[str, Any]:
    """Goal decisions/s and env steps/s of one :class:`SemExpGoalEnv` with the goal policy's
    forward pass in the loop (``conf/rl/semexp.yaml``'s env, ``env_overrides`` on top), wall and
    CPU time, after an untimed warm-up episode."""
    from importlib import resources

    _require_sb3()
    import tempfile

    rl = OmegaConf.to_container(OmegaConf.load(str(resources.files("revolt") / "conf" / "rl" / "semexp.yaml")),
                                resolve=True)
    assert isinstance(rl, dict)
    rl["env"] = {**rl["env"], **env_overrides}
    rl.update({"n_envs": 1, "n_steps": 8, "batch_size": 8, "tensorboard": False, "device": "cpu", "seed": seed})
    env = make_vec_env(rl)
    try:
        with tempfile.TemporaryDirectory() as d:
            model = build_model(rl, env, Path(d))
            obs = env.reset()
            for _ in range(4):  # warm-up: house generation, torch
                obs, *_ = env.step(model.predict(obs)[0])
            low0 = int(sum(env.get_attr("low_steps")))
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(int(decisions)):
                obs, *_ = env.step(model.predict(obs)[0])
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            low = int(sum(env.get_attr("low_steps"))) - low0
    finally:
        env.close()
    return {"decisions": int(decisions), "env_steps": low, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "decisions_per_s_wall": round(decisions / max(wall, 1e-9), 2),
            "decisions_per_s_cpu": round(decisions / max(cpu, 1e-9), 2),
            "env_steps_per_s_wall": round(low / max(wall, 1e-9), 1),
            "env_steps_per_s_cpu": round(low / max(cpu, 1e-9), 1),
            "env_steps_per_decision": round(low / max(decisions, 1), 1) if not math.isnan(low) else None}
