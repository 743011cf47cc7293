"""Benchmark ``pointnav``: point-goal success and path efficiency of the controllers.

``revolt-bench only=[pointnav]`` drives each controller (default ``astar`` and ``oracle``)
from random navigable starts (random heading) to random navigable goals whose geodesic
distance is 1–8 m, in generated ``prochouse`` houses, with the episode budget of 500 steps.
An episode succeeds when the controller reports ``reached`` and the true distance to the
goal is within the tolerance (0.25 m). Reported: success rate (target ≥ 95 % for
``astar``), the path-length ratio :math:`P / L` of successful episodes (distance driven
over the geodesic shortest path, target ≤ 1.3; below 1 is possible since reaching within
the tolerance ends the episode), steps, per-step time and the failure reasons.

Parameters (``revolt-bench pointnav.houses=20``): ``houses`` (10), ``goals_per_house``
(5), ``controllers`` (``[astar, oracle]``), ``min_m``/``max_m`` (1, 8), ``tolerance_m``
(0.25), ``max_steps`` (500), ``seed`` (0).
"""
from __future__ import annotations

import math
import re
import time
from collections import Counter
from typing import Any

import numpy as np
from omegaconf import DictConfig

from revolt.bench import benchmark
from revolt.types import Action, AgentContext, Pose2D


def sample_point_goals(nav: Any, rng: np.random.Generator, n: int, min_m: float, max_m: float,
                       tries: int = 5000) -> list[tuple[np.ndarray, np.ndarray, float, float]]:
    """``n`` ``(start, goal, geodesic, start_yaw)`` with the geodesic in ``[min_m, max_m]``."""
    out = []
    for _ in range(tries):
        if len(out) == n:
            break
        s, t = nav.sample_navigable(rng, 2)
        gd = nav.geodesic_distance(s, t[None])
        if min_m <= gd <= max_m:
            out.append((s, t, float(gd), float(rng.uniform(-math.pi, math.pi))))
    return out


def run_point_goal(sim: Any, key: str, controller_cfg: dict[str, Any], start: np.ndarray, goal: np.ndarray,
                   yaw: float, tolerance_m: float, max_steps: int, episode_id: str) -> dict[str, Any]:
    """One point-goal episode; the goal is handed to the controller in the episode frame."""
    from revolt.registries import CONTROLLERS
    from revolt.scenes.episodes import Episode

    obs = sim.reset(Episode(episode_id, key, np.array([start[0], start[1], 0.0]), yaw, "chair", []))
    ctx = AgentContext(target="chair", camera=sim.camera, action_spec=sim.action_spec,
                       agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                       episode_id=episode_id, oracle=sim)
    c = CONTROLLERS.build(controller_cfg)
    c.reset(ctx)
    goal_ep = Pose2D(float(start[0]), float(start[1]), yaw).to_local(goal)
    prev = sim.agent_pose().xy
    length, steps, t_act = 0.0, 0, 0.0
    for _ in range(max_steps):
        t0 = time.process_time()
        a = c.act(obs, Pose2D.from_gps_compass(obs), goal_ep, tolerance_m)
        t_act += time.process_time() - t0
        if a == Action.STOP:
            break
        obs = sim.step(a)
        steps += 1
        cur = sim.agent_pose().xy
        length += float(np.linalg.norm(cur - prev))
        prev = cur
    dist = float(np.linalg.norm(sim.agent_pose().xy - goal))
    ok = c.status.value == "reached" and dist <= tolerance_m + 1e-6
    return {"success": ok, "status": c.status.value, "failure": getattr(c, "failure", ""), "steps": steps,
            "path_m": length, "final_distance_m": dist, "cpu_ms_per_step": 1000 * t_act / max(steps + 1, 1),
            "collisions": int(getattr(c, "collisions", 0))}


@benchmark("pointnav")
def bench_pointnav(cfg: DictConfig) -> dict[str, Any]:
    """Point-goal success and path-length ratio of the controllers in generated houses."""
    import revolt.controllers  # noqa: F401
    from revolt.planners.bench import _params, make_simulator
    from revolt.scenes.generator import generate_house

    p = _params(cfg, "pointnav", dict(houses=10, goals_per_house=5, controllers=["astar", "oracle"], min_m=1.0,
                                      max_m=8.0, tolerance_m=0.25, max_steps=500, seed=0, width=160, height=120))
    sim = make_simulator(cfg, p["width"], p["height"])
    rng = np.random.default_rng(p["seed"])
    episodes = []
    for h in range(p["houses"]):
        key = sim.add_house(generate_house("default", seed=7000 + 100 * p["seed"] + h), f"pointnav_{h}")
        _, nav, _ = sim.load_scene(key)
        for j, (s, t, gd, yaw) in enumerate(sample_point_goals(nav, rng, p["goals_per_house"], p["min_m"], p["max_m"])):
            episodes.append((key, f"{h}_{j}", s, t, gd, yaw))
    res: dict[str, Any] = {"episodes": len(episodes), "houses": p["houses"],
                           "geodesic_m_mean": round(float(np.mean([e[4] for e in episodes])), 2) if episodes else 0.0}
    for name in p["controllers"]:
        rows = []
        for key, eid, s, t, gd, yaw in episodes:
            r = run_point_goal(sim, key, {"type": name}, s, t, yaw, p["tolerance_m"], p["max_steps"], eid)
            r["ratio"] = r["path_m"] / gd if r["success"] else None
            rows.append(r)
        ok = [r for r in rows if r["success"]]
        ratios = [r["ratio"] for r in ok]
        res[name] = {
            "success_rate": round(len(ok) / max(len(rows), 1), 4),
            "path_ratio_mean": round(float(np.mean(ratios)), 4) if ratios else None,
            "path_ratio_median": round(float(np.median(ratios)), 4) if ratios else None,
            "path_ratio_p90": round(float(np.percentile(ratios, 90)), 4) if ratios else None,
            "steps_mean": round(float(np.mean([r["steps"] for r in rows])), 1) if rows else 0.0,
            "cpu_ms_per_step_median": round(float(np.median([r["cpu_ms_per_step"] for r in rows])), 2) if rows else 0.0,
            "collisions_mean": round(float(np.mean([r["collisions"] for r in rows])), 2) if rows else 0.0,
            "failures": dict(Counter(re.sub(r"\d+(\.\d+)?", "#", r["failure"] or r["status"])
                                     for r in rows if not r["success"])),
        }
        print(f"pointnav {name}: success {res[name]['success_rate']:.1%} over {len(rows)} goals, path ratio mean "
              f"{res[name]['path_ratio_mean']} (median {res[name]['path_ratio_median']}), "
              f"{res[name]['cpu_ms_per_step_median']} ms/step", flush=True)
    res["targets"] = {"success_rate": 0.95, "path_ratio": 1.3}
    sim.close()
    return res
