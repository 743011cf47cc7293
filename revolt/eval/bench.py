"""``revolt-bench only=[eval]``: episodes per minute of the frontier agent with 1 and 2 workers.

Parameters (``cfg.eval`` of the bench config, e.g. ``+eval.episodes=16``; all optional)::

    eval: {episodes: 16, workers: [1, 2], agent: frontier, width: 160, height: 120,
           houses: null, episodes_per_house: 2, split: bench_eval, start_method: spawn}

The episodes come from a split generated once under ``paths.data_dir`` (not timed; ``houses``
defaults to enough houses for ``episodes``). Each
measurement is a full :func:`revolt.eval.runner.run_from_config` into a fresh temporary run
dir: worker start-up (``spawn``: every worker imports the component kinds) is counted, since
a user pays it too; ``episode_s_mean`` is the mean per-episode wall time inside the workers.
The 2-worker figure is measured with every CPU the process may use (``revolt-bench`` pins
itself to one core for the per-core figures; that pin is lifted for this measurement and
restored after).
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from revolt.bench import benchmark


def _compose_eval(overrides: list[str]) -> DictConfig:
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    if GlobalHydra.instance().is_initialized():  # inside revolt-bench's own Hydra app
        return compose("eval", overrides=overrides)
    with initialize_config_module("revolt.conf", version_base="1.3"):
        return compose("eval", overrides=overrides)


@benchmark("eval")
def bench_eval(cfg: DictConfig) -> dict[str, Any]:
    """Episodes per minute of ``agent`` (default ``frontier``) at 160×120 for each worker count."""
    p = cfg.get("eval", {}) or {}
    p = OmegaConf.to_container(p, resolve=True) if OmegaConf.is_config(p) else dict(p)
    n = int(p.get("episodes", 16))
    workers = [int(w) for w in p.get("workers", [1, 2])]
    agent = str(p.get("agent", "frontier"))
    width, height = int(p.get("width", 160)), int(p.get("height", 120))
    eph = int(p.get("episodes_per_house", 2))
    houses = int(p.get("houses") or -(-n // eph))  # enough houses for n episodes
    data_dir = str(cfg.paths.data_dir) if "paths" in cfg else tempfile.mkdtemp(prefix="revolt-bench-data-")
    base = [
        f"agent={agent}", f"simulator.width={width}", f"simulator.height={height}",
        f"paths.data_dir={data_dir}", f"split={p.get('split', 'bench_eval')}", "dataset.new_split=true",
        f"dataset.houses={houses}", f"dataset.episodes_per_house={eph}",
        f"episodes={n}", "eval.progress=false", f"eval.start_method={p.get('start_method', 'spawn')}",
    ]
    from revolt.eval.report import read_episodes
    from revolt.eval.runner import run_from_config

    from revolt.eval.runner import _episode_file

    warm = OmegaConf.to_container(_compose_eval(base + ["paths.output_dir=unused"]), resolve=True)
    _episode_file(warm)  # generate the split now, outside the timings
    out: dict[str, Any] = {"agent": agent, "resolution": f"{width}x{height}", "episodes": n, "runs": {}}
    pinned = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    for k in workers:
        if pinned is not None and k > 1:
            try:
                os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
            except OSError:
                pass
        cores = len(os.sched_getaffinity(0)) if pinned is not None else None
        try:
            with tempfile.TemporaryDirectory(prefix="revolt-bench-eval-") as tmp:
                run_dir = Path(tmp) / "run"
                ecfg = _compose_eval(base + [f"eval.workers={k}"])
                t0 = time.perf_counter()
                res = run_from_config(ecfg, run_dir=run_dir)
                wall = time.perf_counter() - t0
                recs = read_episodes(run_dir / "episodes.jsonl")
        finally:
            if pinned is not None:
                os.sched_setaffinity(0, pinned)
        steps = sum(int(r.get("steps") or 0) for r in recs)
        ep_s = [float(r["wall_time_s"]) for r in recs if r.get("wall_time_s") is not None]
        out["runs"][f"workers_{k}"] = {
            "workers": k, "cores": cores, "episodes": len(recs), "wall_s": round(wall, 2),
            "episodes_per_minute": round(60.0 * len(recs) / wall, 2) if wall > 0 else None,
            "episode_s_mean": round(sum(ep_s) / len(ep_s), 3) if ep_s else None,
            "steps_per_s_per_worker": round(steps / sum(ep_s), 1) if ep_s and sum(ep_s) > 0 else None,
            "sr": res["sr"], "spl": res["spl"], "failed_with_error": res["failed_with_error"],
        }
    return out
