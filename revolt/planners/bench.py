"""Benchmarks of the perception front-end and the local graph (``revolt-bench``).

* ``voronoi``: per-update time of ``planner=voronoi`` over a 30-step window at 160x120
  depth in ``prochouse`` houses (median, ms, wall clock and CPU time - the CPU figure is
  what one core gives on a shared machine; the issue's target is ≤ 10 ms on one core),
  split into the mapper and the graph, and, side by side, scikit-image's
  ``medial_axis`` skeleton of the same window's occupancy raster (the classical
  alternative).
* ``detector_mapper``: per-step time of ``detector=semantic`` plus the mapper.

Frames come from the oracle controller driving to random navigable goals (recorded
first, so rendering is not timed). Parameters (``revolt-bench voronoi.houses=5``):
``houses`` (3), ``steps`` (per house, 150), ``window_steps`` (30), ``width``/``height``
(160x120), ``seed`` (0), ``raster_m`` (0.05, medial-axis raster cell).
"""
from __future__ import annotations

import math
import statistics
import time
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from revolt.bench import benchmark
from revolt.types import Action, AgentContext, Pose2D


def _params(cfg: DictConfig, name: str, defaults: dict[str, Any]) -> dict[str, Any]:
    user = cfg.get(name) or {}
    if isinstance(user, DictConfig):
        user = OmegaConf.to_container(user, resolve=True)
    unknown = sorted(set(user) - set(defaults))  # type: ignore[arg-type]
    if unknown:
        raise ValueError(f"benchmark {name}: unknown parameter(s) {unknown} (config key {name}); "
                         f"known: {sorted(defaults)}")
    return {**defaults, **user}  # type: ignore[dict-item]


def make_simulator(cfg: DictConfig, width: int, height: int) -> Any:
    """The benchmark's simulator: ``cfg.simulator`` (default prochouse) at ``width x height``."""
    import revolt.simulators  # noqa: F401
    from revolt.registries import SIMULATORS

    sim_cfg = OmegaConf.to_container(cfg.simulator, resolve=True) if cfg.get("simulator") else {"type": "prochouse"}
    sim_cfg.update(width=int(width), height=int(height))  # type: ignore[union-attr]
    return SIMULATORS.build(sim_cfg)


def record_frames(sim: Any, house_seed: int, steps: int, rng: np.random.Generator) -> list[tuple[dict, Pose2D, float]]:
    """``steps`` frames ``(obs, episode pose, pitch)`` of the oracle controller driving to random goals."""
    import revolt.controllers  # noqa: F401
    from revolt.registries import CONTROLLERS
    from revolt.scenes.episodes import Episode
    from revolt.scenes.generator import generate_house

    key = sim.add_house(generate_house("default", seed=house_seed), f"bench_{house_seed}")
    _, nav, _ = sim.load_scene(key)
    start = nav.sample_navigable(rng, 1)[0]
    obs = sim.reset(Episode("bench", key, np.array([start[0], start[1], 0.0]), float(rng.uniform(-math.pi, math.pi)),
                            "chair", []))
    ctx = AgentContext(target="chair", camera=sim.camera, action_spec=sim.action_spec,
                       agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels, oracle=sim)
    ctrl = CONTROLLERS.build({"type": "oracle"})
    ctrl.reset(ctx)
    out: list[tuple[dict, Pose2D, float]] = []
    goal = None
    start_pose = Pose2D(float(start[0]), float(start[1]), sim.agent_pose().yaw)
    while len(out) < steps:
        if goal is None:
            goal = start_pose.to_local(nav.sample_navigable(rng, 1)[0])
        pose = Pose2D.from_gps_compass(obs)
        out.append((obs, pose, float(sim.pitch_rad)))
        a = ctrl.act(obs, pose, goal, 0.25)
        if a == Action.STOP:
            goal = None
            a = int(Action.TURN_LEFT)  # look around while picking the next goal
        obs = sim.step(a)
    return out


def _occupancy_raster(planner: Any, cell_m: float) -> np.ndarray:
    """The window's free raster: observed-free area at ``cell_m`` minus the obstacle scatter."""
    from revolt.planners.mapper import rasterize_scans

    m = planner.mapper
    ext = m.extent(margin_m=0.2)
    if ext is None:
        return np.zeros((1, 1), bool)
    origin = np.floor(np.array(ext[:2]) / cell_m) * cell_m
    w = int(math.ceil((ext[2] - origin[0]) / cell_m)) + 1
    h = int(math.ceil((ext[3] - origin[1]) / cell_m)) + 1
    free = rasterize_scans(m.window, origin, cell_m, (h, w)) > 0
    pts = m.obstacles_xy()
    if len(pts):
        ij = np.floor((pts - origin) / cell_m).astype(np.int64)
        ok = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
        free[ij[ok, 1], ij[ok, 0]] = False
    return free


def _ms(xs: list[float]) -> float:
    return round(1000.0 * statistics.median(xs), 3) if xs else float("nan")


@benchmark("voronoi")
def bench_voronoi(cfg: DictConfig) -> dict[str, Any]:
    """Voronoi local graph per update vs skimage's medial axis on the window's raster."""
    import revolt.planners  # noqa: F401
    from skimage.morphology import medial_axis

    from revolt.registries import PLANNERS

    p = _params(cfg, "voronoi", dict(houses=3, steps=150, window_steps=30, width=160, height=120, seed=0,
                                     raster_m=0.05))
    sim = make_simulator(cfg, p["width"], p["height"])
    rng = np.random.default_rng(p["seed"])
    t_update: list[float] = []
    c_update: list[float] = []
    t_mapper: list[float] = []
    t_medial: list[float] = []
    c_medial: list[float] = []
    sizes: dict[str, list[float]] = {"scatter_points": [], "vertices": [], "edges": [], "cliques": [], "ghosts": [],
                                     "raster_cells": []}
    for h in range(p["houses"]):
        frames = record_frames(sim, 5000 + p["seed"] * 100 + h, p["steps"], rng)
        planner = PLANNERS.build({"type": "voronoi", "window_steps": p["window_steps"]})
        mapper_only = PLANNERS.build({"type": "voronoi", "window_steps": p["window_steps"]}).mapper
        ctx = AgentContext(target="chair", camera=sim.camera, agent_radius_m=sim.agent_radius_m)
        planner.reset(ctx)
        mapper_only.reset(sim.camera)
        for i, (obs, pose, pitch) in enumerate(frames):
            c0, t0 = time.process_time(), time.perf_counter()
            g = planner.update(obs, pose, [], pitch)
            t1, c1 = time.perf_counter(), time.process_time()
            mapper_only.integrate(obs["depth"], pose, pitch)
            mapper_only.obstacles_xy()
            t2 = time.perf_counter()
            if i < p["window_steps"]:
                continue  # time full windows only
            t_update.append(t1 - t0)
            c_update.append(c1 - c0)
            t_mapper.append(t2 - t1)
            raster = _occupancy_raster(planner, p["raster_m"])
            c3, t3 = time.process_time(), time.perf_counter()
            medial_axis(raster)
            t_medial.append(time.perf_counter() - t3)
            c_medial.append(time.process_time() - c3)
            sizes["scatter_points"].append(len(planner.mapper.obstacles_xy()))
            sizes["vertices"].append(len(g.vertices))
            sizes["edges"].append(len(g.edges))
            sizes["cliques"].append(len(g.cliques))
            sizes["ghosts"].append(len(g.ghosts))
            sizes["raster_cells"].append(raster.size)
    sim.close()
    res = {
        "voronoi_update_ms_median": _ms(t_update),
        "voronoi_update_ms_p90": round(1000 * float(np.percentile(t_update, 90)), 3) if t_update else None,
        "voronoi_update_cpu_ms_median": _ms(c_update),
        "mapper_part_ms_median": _ms(t_mapper),
        "medial_axis_ms_median": _ms(t_medial),
        "medial_axis_cpu_ms_median": _ms(c_medial),
        "medial_axis_raster_m": p["raster_m"],
        "updates_timed": len(t_update),
        "window_steps": p["window_steps"],
        "depth": f"{p['width']}x{p['height']}",
        "target_ms": 10.0,
    }
    res.update({f"median_{k}": float(np.median(v)) if v else 0.0 for k, v in sizes.items()})
    print(f"voronoi: update {res['voronoi_update_ms_median']} ms median (mapper part {res['mapper_part_ms_median']} ms) "
          f"vs medial_axis {res['medial_axis_ms_median']} ms on a {p['raster_m']} m raster; "
          f"{res['median_vertices']:.0f} vertices, {res['median_cliques']:.0f} cliques, {res['median_ghosts']:.0f} ghosts")
    return res


@benchmark("detector_mapper")
def bench_detector_mapper(cfg: DictConfig) -> dict[str, Any]:
    """Per-step time of ``detector=semantic`` (noise-free and the noisy preset) plus the mapper."""
    import revolt.detectors  # noqa: F401
    from revolt.planners.mapper import Mapper
    from revolt.registries import DETECTORS

    p = _params(cfg, "detector_mapper", dict(houses=2, steps=150, width=160, height=120, seed=0, stride=2))
    sim = make_simulator(cfg, p["width"], p["height"])
    rng = np.random.default_rng(p["seed"])
    t_det: list[float] = []
    t_noisy: list[float] = []
    t_map: list[float] = []
    n_det: list[int] = []
    for h in range(p["houses"]):
        frames = record_frames(sim, 6000 + p["seed"] * 100 + h, p["steps"], rng)
        ctx = AgentContext(target="chair", camera=sim.camera, semantic_labels=sim.semantic_labels, episode_id=f"b{h}")
        det = DETECTORS.build({"type": "semantic"})
        noisy = DETECTORS.build({"type": "semantic", "miss_prob": 0.2, "confusion_prob": 0.05,
                                 "false_positives_per_frame": 0.05, "min_pixel_area": 100, "max_range_m": 4.0})
        det.reset(ctx)
        noisy.reset(ctx)
        mapper = Mapper(window_steps=30, stride=p["stride"])
        mapper.reset(sim.camera)
        for obs, pose, pitch in frames:
            t0 = time.perf_counter()
            d = det.detect(obs, pitch)
            t1 = time.perf_counter()
            noisy.detect(obs, pitch)
            t2 = time.perf_counter()
            mapper.integrate(obs["depth"], pose, pitch)
            mapper.obstacles_xy()
            t3 = time.perf_counter()
            t_det.append(t1 - t0)
            t_noisy.append(t2 - t1)
            t_map.append(t3 - t2)
            n_det.append(len(d))
    sim.close()
    total = [a + b for a, b in zip(t_det, t_map)]
    res = {
        "semantic_ms_median": _ms(t_det),
        "semantic_noisy_ms_median": _ms(t_noisy),
        "mapper_ms_median": _ms(t_map),
        "semantic_plus_mapper_ms_median": _ms(total),
        "detections_per_frame_mean": round(float(np.mean(n_det)), 2) if n_det else 0.0,
        "steps_timed": len(total),
        "depth": f"{p['width']}x{p['height']}",
    }
    print(f"detector_mapper: semantic {res['semantic_ms_median']} ms + mapper {res['mapper_ms_median']} ms "
          f"= {res['semantic_plus_mapper_ms_median']} ms per step (median)")
    return res
