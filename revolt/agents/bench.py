"""Benchmark ``agent``: per-step decision time of the ReVoLT agent (rendering excluded)."""
from __future__ import annotations

import tempfile
import time
from typing import Any

import numpy as np
from omegaconf import DictConfig

from revolt.bench import benchmark


@benchmark("agent")
def bench_agent(cfg: DictConfig) -> dict[str, Any]:
    """Time ``agent.act(obs)`` only (the simulator's ``step`` is outside the timer; wall clock and
    the thread's CPU time, with numpy/torch on one thread as in an evaluation worker) for the
    full ReVoLT agent (semantic detector, shipped priors, UCT, Voronoi planner, A* controller)
    over a few val episodes.

    Parameters (``agent.*`` on the command line, e.g. ``+agent.episodes=8``): ``episodes`` (4),
    ``houses`` (4), ``data_dir`` (a temporary folder).
    """
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    from revolt.agents.base import build_agent
    from revolt.plugins import load_plugins
    from revolt.registries import SIMULATORS
    from revolt.scenes.dataset import ensure_split
    from revolt.scenes.episodes import load_episodes
    from revolt.types import Action, AgentContext

    p = dict(cfg.get("agent", {}) or {})
    n_eps, houses = int(p.get("episodes", 4)), int(p.get("houses", 4))
    load_plugins()
    GlobalHydra.instance().clear()
    with initialize_config_module("revolt.conf", version_base="1.3"):
        ecfg = compose("eval", ["agent=revolt"])
    GlobalHydra.instance().clear()
    data_dir = p.get("data_dir") or tempfile.mkdtemp(prefix="revolt-bench-agent-")
    episodes = load_episodes(ensure_split(data_dir, "val", houses, max(1, -(-n_eps // houses))))[:n_eps]
    sim = SIMULATORS.build(ecfg.simulator)
    agent = build_agent(ecfg)
    times: list[float] = []
    cpu: list[float] = []
    for ep in episodes:
        obs = sim.reset(ep)
        agent.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                                 agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                                 episode_id=ep.episode_id, scene_id=ep.scene_id))
        for _ in range(500):
            t0, c0 = time.perf_counter(), time.thread_time()
            a = agent.act(obs)
            times.append(time.perf_counter() - t0)
            cpu.append(time.thread_time() - c0)
            if a == Action.STOP:
                break
            obs = sim.step(a)
    sim.close()
    ms = np.asarray(times) * 1e3
    cpu_ms = np.asarray(cpu) * 1e3
    return {
        "episodes": len(episodes),
        "steps": int(len(ms)),
        "decision_ms_median": round(float(np.median(ms)), 2),
        "decision_ms_p90": round(float(np.percentile(ms, 90)), 2),
        "decision_ms_mean": round(float(ms.mean()), 2),
        # thread CPU time: what the step costs on one core, whatever else runs on the machine
        "decision_cpu_ms_median": round(float(np.median(cpu_ms)), 2),
        "decision_cpu_ms_p90": round(float(np.percentile(cpu_ms, 90)), 2),
        "target_ms_median": 10.0,
    }
