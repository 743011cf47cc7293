"""Episodes in worker processes: units of work, building components, the worker pool."""
from __future__ import annotations

import multiprocessing as mp
import os
import queue
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from revolt.eval.common import _get
from revolt.eval.episode import EpisodeOptions, EpisodeRunner
from revolt.eval.selection import Selection, _house_key


@dataclass
class Unit:
    """What one worker task runs: one episode (independent) or one house's episodes (continuous).

    ``record`` is False for episodes already finished in an earlier run of a continuous house:
    they are replayed to rebuild the agent's memory, and their records are not written again.
    """

    episodes: list[Any]
    indices: list[int]
    record: list[bool]


def _options(cfg: dict[str, Any], run_dir: Path, index: int) -> EpisodeOptions:
    ev = cfg.get("eval", {})
    return EpisodeOptions(
        max_steps=int(ev.get("max_steps", 500)), success_distance_m=float(ev.get("success_distance_m", 0.1)),
        topdown=index < int(ev.get("save_topdown", 0) or 0), video=index < int(ev.get("save_video", 0) or 0),
        out_dir=run_dir, video_format=str(ev.get("video_format", "gif") or "gif"),
        topdown_resolution_m=float(ev.get("topdown_resolution_m", 0.05) or 0.05),
        give_oracle=wants_oracle(cfg), trajectory=bool(ev.get("save_trajectories", False)),
        visible=bool(ev.get("save_trajectories", False)) and bool(ev.get("save_detections", False)),
    )


def wants_oracle(cfg: dict[str, Any]) -> bool:
    """Only the oracle baselines see the simulator: ``agent=oracle``, ``controller=oracle``, or an
    agent whose value (the ``value`` group, or the agent's ``default_value`` when it is ``null``)
    reads ground truth (``uses_oracle``: the ceiling values)."""
    from revolt.agents.base import agent_parameters
    from revolt.registries import AGENTS, VALUES
    from revolt.values import value_type

    agent_type = str(_get(cfg, "agent.type", ""))
    if _get(cfg, "controller.type") == "oracle":
        return True
    try:
        cls = AGENTS.get(agent_type)
    except KeyError:
        return False
    if getattr(cls, "uses_oracle", False):
        return True
    if "value" not in agent_parameters(cls):
        return False
    chosen = cfg.get("value") if hasattr(cfg, "get") else None
    vtype = value_type(chosen, getattr(cls, "default_value", None))
    try:
        return vtype is not None and bool(getattr(VALUES.get(vtype), "uses_oracle", False))
    except KeyError:
        return False


def compose_eval(overrides: Sequence[str]) -> dict[str, Any]:
    """The resolved ``revolt-eval`` config of ``overrides`` (``conf/eval.yaml``), composed outside a
    Hydra run (no run dir): what a tool that drives agents itself builds them from."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    GlobalHydra.instance().clear()
    with initialize_config_module("revolt.conf", version_base="1.3"):
        cfg = compose("eval", ["paths.output_dir=null", *overrides])
    GlobalHydra.instance().clear()
    out = OmegaConf.to_container(cfg, resolve=True)
    assert isinstance(out, dict)
    return out


def build_components(cfg: dict[str, Any]) -> tuple[Any, Any]:
    """``(simulator, agent)`` from a resolved config dict (plugins loaded first)."""
    from revolt.agents.base import build_agent
    from revolt.plugins import load_plugins
    from revolt.registries import SIMULATORS

    from revolt.simulators.faults import wrap_faults

    load_plugins()
    sim_cfg = dict(cfg["simulator"])
    faults = sim_cfg.pop("faults", None)
    sim = wrap_faults(SIMULATORS.build(sim_cfg), faults)
    try:
        agent = build_agent(cfg)
    except BaseException:
        sim.close()
        raise
    return sim, agent


def _run_unit(runner_state: dict[str, Any], cfg: dict[str, Any], run_dir: Path, unit: Unit,
              emit: Callable[[dict[str, Any]], None]) -> None:
    runner: EpisodeRunner = runner_state["runner"]
    mode = str(cfg["eval"].get("mode", "independent"))
    prev_ok = False
    for k, (ep, idx, record) in enumerate(zip(unit.episodes, unit.indices, unit.record)):
        runner.opt = _options(cfg, run_dir, idx) if record else EpisodeOptions(
            max_steps=int(cfg["eval"].get("max_steps", 500)),
            success_distance_m=float(cfg["eval"].get("success_distance_m", 0.1)), give_oracle=wants_oracle(cfg))
        keep = mode == "continuous" and k > 0 and prev_ok
        rec = runner.run(ep, idx, keep_memory=keep)
        prev_ok = rec.get("error") is None
        if record:
            emit(rec)


def exit_with_parent(parent_pid: int, poll_s: float = 1.0) -> None:
    """Make this (worker) process exit when its parent dies, by any signal.

    Linux: ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` — the kernel kills the worker the moment the
    parent thread dies. Everywhere (and in case the parent died before the prctl call): a daemon
    thread that polls ``os.getppid()`` and exits the process once the parent is gone.
    """
    import signal
    import threading

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover - no libc: the watch below still runs
            pass
    if os.getppid() != parent_pid:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="revolt-parent-watch", daemon=True).start()


def _worker_main(cfg: dict[str, Any], run_dir: str, tasks: Any, results: Any, wid: int, threads: int,
                 parent_pid: int | None = None) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's: it stops the workers
    if parent_pid is not None:
        exit_with_parent(parent_pid)
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(var, str(threads))
    try:
        sim, agent = build_components(cfg)
        import cv2

        cv2.setNumThreads(1)  # see single_threaded()
        if "torch" in sys.modules:
            sys.modules["torch"].set_num_threads(1)
        state = {"runner": EpisodeRunner(sim, agent, int(cfg.get("seed", 0) or 0),
                                         str(cfg["eval"].get("mode", "independent")), EpisodeOptions())}
    except BaseException as e:  # noqa: BLE001 - reported to the parent, which stops the run
        results.put(("fatal", wid, f"{type(e).__name__}: {e}", traceback.format_exc()))
        return
    results.put(("ready", wid, None, None))
    while True:
        item = tasks.get()
        if item is None:
            break
        uid, unit = item
        _run_unit(state, cfg, Path(run_dir), unit, lambda r: results.put(("record", wid, uid, r)))
        results.put(("done", wid, uid, None))
    try:
        sim.close()
    except Exception:  # noqa: BLE001
        pass


def _units(sel: Selection, done: set[str], mode: str) -> list[Unit]:
    if mode == "independent":
        return [Unit([sel.episodes[j]], [j], [True]) for j in sel.mine if sel.episodes[j].episode_id not in done]
    houses: dict[str, list[int]] = {}
    for j in sel.mine:  # selection order within a house keeps the file order
        houses.setdefault(_house_key(sel.episodes[j]), []).append(j)
    units = []
    for js in houses.values():
        flags = [sel.episodes[j].episode_id not in done for j in js]
        if not any(flags):
            continue
        last = max(i for i, f in enumerate(flags) if f)  # replay finished ones only up to the last new one
        units.append(Unit([sel.episodes[j] for j in js[: last + 1]], js[: last + 1], flags[: last + 1]))
    return units


def _run_pool(cfg: dict[str, Any], run_dir: Path, units: list[Unit], emit: Callable[[dict[str, Any]], None],
              workers: int, start_method: str) -> None:
    """Run units in ``workers`` processes, handing each idle worker the next unit.

    The parent always knows which unit a worker holds: a worker that dies has that unit's
    unfinished episodes recorded as failed, and is replaced while work remains.
    """
    ctx = mp.get_context(start_method)
    results = ctx.Queue()
    threads = 1  # one thread per worker (see single_threaded()); parallelism comes from the workers
    procs: dict[int, Any] = {}
    inbox: dict[int, Any] = {}
    holding: dict[int, int | None] = {}
    emitted: dict[int, set[int]] = {uid: set() for uid in range(len(units))}
    pending = list(range(len(units)))[::-1]  # pop() gives unit 0 first
    finished: set[int] = set()
    ready: set[int] = set()
    early_deaths = 0
    next_wid = 0

    def spawn() -> None:
        nonlocal next_wid
        q = ctx.Queue()
        p = ctx.Process(target=_worker_main, args=(cfg, str(run_dir), q, results, next_wid, threads, os.getpid()),
                        daemon=True)
        p.start()
        procs[next_wid], inbox[next_wid], holding[next_wid] = p, q, None
        next_wid += 1

    def give(wid: int) -> None:
        if pending:
            uid = pending.pop()
            holding[wid] = uid
            inbox[wid].put((uid, units[uid]))
        else:
            holding[wid] = None
            inbox[wid].put(None)

    for _ in range(workers):
        spawn()
    try:
        while len(finished) < len(units):
            try:
                kind, wid, uid, payload = results.get(timeout=0.5)
            except queue.Empty:
                for wid, p in list(procs.items()):
                    if p.is_alive():
                        continue
                    uid = holding.pop(wid, None)
                    del procs[wid], inbox[wid]
                    if wid not in ready:
                        early_deaths += 1
                        if early_deaths >= 2:
                            raise RuntimeError(
                                f"eval worker processes die at start-up (exit code {p.exitcode}); with "
                                f"eval.start_method={start_method} the main module is imported again in every "
                                "worker, so a script calling run_from_config must guard it with "
                                "`if __name__ == '__main__':`")
                    if uid is not None and uid not in finished:
                        _fail_rest(units[uid], emitted[uid], f"worker process died (exit code {p.exitcode})", emit)
                        finished.add(uid)
                    if pending:
                        spawn()
                continue
            if kind == "fatal":
                raise RuntimeError(f"worker {wid} could not build the simulator/agent: {uid}\n{payload}")
            if kind == "ready":
                ready.add(wid)
                give(wid)
            elif kind == "record":
                emitted[uid].add(int(payload["index"]))
                emit(payload)
            elif kind == "done":
                finished.add(uid)
                give(wid)
        for wid in procs:
            if holding.get(wid) is not None:
                inbox[wid].put(None)
        for p in procs.values():
            p.join(timeout=30)
    finally:
        for p in procs.values():
            if p.is_alive():
                p.terminate()
                p.join(timeout=5)


def _fail_rest(unit: Unit, emitted: set[int], why: str, emit: Callable[[dict[str, Any]], None]) -> None:
    for ep, idx, record in zip(unit.episodes, unit.indices, unit.record):
        if record and idx not in emitted:
            emit({"index": idx, "id": str(ep.episode_id), "house": Path(str(ep.scene_id)).stem,
                  "scene_id": str(ep.scene_id), "target": ep.object_category, "success": 0.0, "spl": 0.0,
                  "softspl": 0.0, "dts": None, "dts_boundary_1m": None, "steps": 0, "path_length": 0.0,
                  "geodesic_distance": None, "stop_called": False, "outcome": "error",
                  "error": f"RuntimeError: {why}",
                  "traceback": why, "wall_time_s": 0.0, "cpu_time_s": 0.0})

