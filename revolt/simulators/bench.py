"""Benchmark ``sim``: ``prochouse`` steps per second and house generation time.

``revolt-bench only=[sim]`` measures, on one core (``revolt.bench`` pins the process):

* ``step()`` rate with RGB-D + semantic at each resolution (default 160x120 and
  640x480) under uniformly random actions (all six, so about two thirds of the frames
  are pitched ±30°) in a generated house, and under forward/turn actions only
  (level camera); wall-clock and CPU-time rates (the CPU-time rate is what one
  core gives when the machine is shared; ``load_average_1min`` says how shared it was);
* the time to generate a house of ``n_rooms`` (default 8) rooms, and to build its
  navigation grid.

Parameters (``cfg.sim``): ``steps`` (160x120 steps; larger images use a third; 200 untimed warm-up steps each),
``resolutions`` (list of ``[w, h]``), ``n_rooms``, ``houses`` (generation repeats), ``seed``.
"""
from __future__ import annotations

import os
import time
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


@benchmark("sim")
def sim_benchmark(cfg: DictConfig) -> dict[str, Any]:
    from revolt.scenes.episodes import Episode
    from revolt.scenes.generator import generate_house
    from revolt.scenes.grammar import load_grammar
    from revolt.scenes.navgrid import NavGrid
    from revolt.simulators.prochouse import ProcHouseSimulator

    p = cfg.get("sim", {}) or {}
    steps = int(p.get("steps", 3000))
    resolutions = [tuple(r) for r in p.get("resolutions", [[160, 120], [640, 480]])]
    n_rooms = int(p.get("n_rooms", 8))
    n_houses = int(p.get("houses", 5))
    seed = int(p.get("seed", 0))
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
    rng = np.random.default_rng(seed)
    for w, h in resolutions:
        sim = ProcHouseSimulator(**{**sim_cfg, "width": int(w), "height": int(h)})
        key = sim.add_house(house, "bench://house")
        _, grid, _ = sim.load_scene(key)
        start = grid.sample_navigable(rng, 1)[0]
        ep = Episode("bench", key, np.array([start[0], start[1], 0.0]), 0.0, "chair", [])
        n = steps if w * h <= 160 * 120 else max(steps // 3, 50)
        sim.reset(ep)
        for a in rng.integers(0, 6, 200):  # warm-up (per-pitch/heading tables), not timed
            sim.step(int(a))
        sim.reset(ep)
        all_wall, all_cpu = _rate(sim, rng.integers(0, 6, n))
        sim.reset(ep)
        lvl_wall, lvl_cpu = _rate(sim, rng.integers(1, 4, n))
        out[f"{w}x{h}"] = {
            "steps": n,
            "steps_per_s_random_actions": round(all_wall, 1),
            "steps_per_s_random_actions_cpu": round(all_cpu, 1),
            "steps_per_s_level_camera": round(lvl_wall, 1),
            "steps_per_s_level_camera_cpu": round(lvl_cpu, 1),
        }
        sim.close()
    return out
