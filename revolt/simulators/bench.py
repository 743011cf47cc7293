"""Benchmark ``sim``: ``prochouse`` steps per second and house generation time.

``revolt-bench only=[sim]`` measures, on one core (``revolt.bench`` pins the process):

* ``step()`` rate with RGB-D + semantic at each resolution (default 160x120 and
  640x480) under uniformly random actions (all six, so about two thirds of the frames
  are pitched ±30°) in a generated house, and under forward/turn actions only
  (level camera); wall-clock and CPU-time rates (the CPU-time rate is what one
  core gives when the machine is shared; ``load_average_1min`` says how shared it was);
* both ray-caster backends side by side in the same run (``160x120`` holds the default
  backend, ``160x120_numpy`` / ``160x120_numba`` each one, on the same house, start and
  actions; ``numba`` only where it is installed, see :mod:`revolt.scenes.render`);
* the time to generate a house of ``n_rooms`` (default 8) rooms, and to build its
  navigation grid.

Parameters (``cfg.sim``): ``steps`` (160x120 steps; larger images use a third), ``warmup`` (untimed steps before each, default 600),
``resolutions`` (list of ``[w, h]``), ``n_rooms``, ``houses`` (generation repeats), ``seed``.
"""
from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from revolt.bench import benchmark


def _rate(sim: Any, actions: np.ndarray) -> tuple[float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        sim.step(int(a))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return len(actions) / wall, len(actions) / max(cpu, 1e-9)


@contextlib.contextmanager
def render_backend(name: str | None) -> Iterator[None]:
    """Renderers built inside use ray-caster backend ``name`` (``REVOLT_RENDER_BACKEND``)."""
    old = os.environ.get("REVOLT_RENDER_BACKEND")
    if name is not None:
        os.environ["REVOLT_RENDER_BACKEND"] = name
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("REVOLT_RENDER_BACKEND", None)
        else:
            os.environ["REVOLT_RENDER_BACKEND"] = old


@benchmark("sim")
def sim_benchmark(cfg: DictConfig) -> dict[str, Any]:
    from revolt.scenes.episodes import Episode
    from revolt.scenes.generator import generate_house
    from revolt.scenes.grammar import load_grammar
    from revolt.scenes.navgrid import NavGrid
    from revolt.scenes.render import BACKENDS, default_backend
    from revolt.simulators.prochouse import ProcHouseSimulator

    p = cfg.get("sim", {}) or {}
    steps = int(p.get("steps", 3000))
    resolutions = [tuple(r) for r in p.get("resolutions", [[160, 120], [640, 480]])]
    n_rooms = int(p.get("n_rooms", 8))
    n_houses = int(p.get("houses", 5))
    seed = int(p.get("seed", 0))
    warmup = int(p.get("warmup", 600))
    sim_cfg = OmegaConf.to_container(cfg.simulator, resolve=True) if cfg.get("simulator") else {}
    sim_cfg = {k: v for k, v in dict(sim_cfg).items() if k != "type"}
    grammar = load_grammar(sim_cfg.get("grammar", "default"))

    gen_s, grid_s = [], []
    house = None
    for i in range(n_houses):
        t0 = time.perf_counter()
        h = generate_house(grammar, seed + i, n_rooms=n_rooms)
        gen_s.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        NavGrid(h, float(sim_cfg.get("grid_resolution_m", 0.05)), float(sim_cfg.get("agent_radius_m", 0.18)))
        grid_s.append(time.perf_counter() - t0)
        house = house or h
    out: dict[str, Any] = {
        "load_average_1min": round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None,
        "house_rooms": n_rooms,
        "house_generate_s_mean": round(float(np.mean(gen_s)), 4),
        "house_generate_s_max": round(float(np.max(gen_s)), 4),
        "navgrid_build_s_mean": round(float(np.mean(grid_s)), 4),
        "house_objects": len(house.objects) if house else 0,
    }
    out["render_backend_default"] = default_backend()
    for w, h in resolutions:
        n = steps if w * h <= 160 * 120 else max(steps // 3, 50)
        for backend in [None, *BACKENDS]:  # the same house, start and actions for each
            rng = np.random.default_rng(seed)
            with render_backend(backend):
                sim = ProcHouseSimulator(**{**sim_cfg, "width": int(w), "height": int(h)})
                key = sim.add_house(house, "bench://house")
                _, grid, _ = sim.load_scene(key)
            start = grid.sample_navigable(rng, 1)[0]
            ep = Episode("bench", key, np.array([start[0], start[1], 0.0]), 0.0, "chair", [])
            sim.reset(ep)
            for a in rng.integers(0, 6, warmup):  # warm-up (per-pitch/heading tables, JIT), not timed
                sim.step(int(a))
            sim.reset(ep)
            all_wall, all_cpu = _rate(sim, rng.integers(0, 6, n))
            sim.reset(ep)
            lvl_wall, lvl_cpu = _rate(sim, rng.integers(1, 4, n))
            out[f"{w}x{h}" + ("" if backend is None else f"_{backend}")] = {
                "backend": sim.renderer.backend if sim.renderer is not None else backend,
                "steps": n,
                "steps_per_s_random_actions": round(all_wall, 1),
                "steps_per_s_random_actions_cpu": round(all_cpu, 1),
                "steps_per_s_level_camera": round(lvl_wall, 1),
                "steps_per_s_level_camera_cpu": round(lvl_cpu, 1),
            }
            sim.close()
    return out


@benchmark("rl")
def rl_benchmark(cfg: DictConfig) -> dict[str, Any]:
    """PPO training throughput (``revolt-train task=ppo``'s loop) with 1 and 2 envs.

    For each env count: env steps/s with the policy in the loop and no updates
    (``rollout``: render, preprocess, policy forward) and with PPO's updates
    (``train``: ``learn()`` on the same envs), wall and CPU time, one process
    (``DummyVecEnv``). Parameters (``cfg.rl_bench``): ``steps`` (per measurement, default
    512), ``n_envs`` (default ``[1, 2]``); the rest is ``conf/rl/ppo.yaml``'s defaults
    (``rl.env``, ``rl.obs``, PPO settings with ``n_steps`` = steps / n_envs / 2) but a pool of
    ``houses`` (default 2) houses per env (``grammar`` / ``n_rooms`` override the env's), generated in
    an untimed warm-up of ``warmup`` (200) steps.
    ``semexp_n_envs_1``: the SemExp-style goal env (``revolt-train task=semexp``, 1 env, the goal
    policy's forward in the loop): goal decisions/s and env steps/s over ``semexp_decisions``
    decisions (default steps / 25; 0 skips it), :func:`revolt.rl.semexp.throughput`.
    Skipped (a note) without Stable-Baselines3.
    """
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        return {"skipped": "stable-baselines3 is not installed (pip install -e '.[rl]')"}
    from importlib import resources

    import torch
    from omegaconf import OmegaConf as OC

    from revolt.rl.train import build_model, make_vec_env

    p = cfg.get("rl_bench", {}) or {}
    steps = int(p.get("steps", 512))
    rl = OC.to_container(OC.load(str(resources.files("revolt") / "conf" / "rl" / "ppo.yaml")), resolve=True)
    out: dict[str, Any] = {"load_average_1min": round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None,
                           "torch_threads": torch.get_num_threads(), "obs": rl["obs"],
                           "render": f"{rl['env']['simulator']['width']}x{rl['env']['simulator']['height']}",
                           "houses_per_env": int(p.get("houses", 2))}
    import tempfile
    from pathlib import Path

    for n in [int(x) for x in p.get("n_envs", [1, 2])]:
        per = max(steps // n // 2, 8)
        env_cfg = {**rl["env"], "houses": int(p.get("houses", 2))}
        for key in ("grammar", "n_rooms"):  # optional overrides (tests use small houses)
            if p.get(key) is not None:
                env_cfg[key] = p.get(key)
        cfg_n = {**rl, "env": env_cfg, "n_envs": n, "n_steps": per, "batch_size": per * n // 2 or 1, "tensorboard": False,
                 "seed": int(cfg.get("seed", 0)), "device": "cpu"}
        env = make_vec_env(cfg_n)
        try:
            with tempfile.TemporaryDirectory() as d:
                model = build_model(cfg_n, env, Path(d))
                obs = env.reset()
                for _ in range(int(p.get("warmup", 200))):  # warm-up: the house pool (generated on first use), torch
                    obs, *_ = env.step(model.predict(obs)[0])
                t0, c0 = time.perf_counter(), time.process_time()
                k = max(steps // n, 1)
                for _ in range(k):
                    obs, *_ = env.step(model.predict(obs)[0])
                r_wall, r_cpu = time.perf_counter() - t0, time.process_time() - c0
                t0, c0 = time.perf_counter(), time.process_time()
                model.learn(total_timesteps=steps)
                t_wall, t_cpu = time.perf_counter() - t0, time.process_time() - c0
                done = int(model.num_timesteps)
        finally:
            env.close()
        out[f"n_envs_{n}"] = {
            "rollout_steps": k * n,
            "rollout_steps_per_s": round(k * n / r_wall, 1),
            "rollout_steps_per_s_cpu": round(k * n / max(r_cpu, 1e-9), 1),
            "train_steps": done,
            "train_steps_per_s": round(done / t_wall, 1),
            "train_steps_per_s_cpu": round(done / max(t_cpu, 1e-9), 1),
        }
    k = int(p.get("semexp_decisions", max(steps // 25, 2)))  # the SemExp goal env, 1 env (revolt.rl.semexp)
    if k > 0:
        from revolt.rl.semexp import throughput

        over = {key: p.get(key) for key in ("grammar", "n_rooms") if p.get(key) is not None}
        out["semexp_n_envs_1"] = throughput(decisions=k, seed=int(cfg.get("seed", 0)), houses=int(p.get("houses", 2)), **over)
    return out
