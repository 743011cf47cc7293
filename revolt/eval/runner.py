"""The evaluation runner behind ``revolt-eval`` (paper §IV-A protocol).

``run_from_config(cfg)`` evaluates ``cfg.agent`` on ObjectNav episodes and writes into the
run directory (``paths.output_dir``, Hydra's run dir):

* ``run.json`` — written first: the run's name, fingerprints, shard, selection size, config.
* ``episodes.jsonl`` — one line per finished episode, appended as it finishes.
* ``results.json`` — the summary (SR, SPL, SoftSPL, DTS, per category, counts, config).
* ``topdown/*.png``, ``videos/*.gif|mp4`` — pictures of the first ``eval.save_topdown`` /
  ``eval.save_video`` episodes of the selection.

Episode selection (deterministic): the episodes of ``episodes_path`` (or of the split, generated
on first use) in file order, restricted to ``categories``; invalid ones (no goal, or no view
point, for the category in its house) are counted and skipped; ``episodes=N`` then takes N of the
valid ones **round-robin over houses** (the first episode of every house, then the second, ...),
so a small N still covers many houses; ``eval.shard=i/n`` keeps every n-th of those (by index,
or by house in continuous mode). Every episode is run with its own seed derived from
``(seed, episode_id)``, so results do not depend on ``eval.workers``, on the shard, or on order.
See ``docs/evaluation.md``.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import multiprocessing as mp
import os
import queue
import random
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from revolt.eval.metrics import boundary_targets, episode_metrics, path_length
from revolt.eval.report import EPISODES_FILE, RESULTS_FILE, RUN_FILE, per_category, read_episodes, summarize
from revolt.types import Action, AgentContext, Pose2D, wrap_angle

log = logging.getLogger("revolt.eval")

MODES = ("independent", "continuous")
START_METHODS = ("spawn", "fork", "forkserver")

#: Config keys that do not change an episode's result: left out of the run fingerprint, so a
#: run can be resumed with other workers, another shard layout or more episodes.
MACHINERY_KEYS = (
    "paths", "hydra", "name", "task_name", "episodes",
    "eval.workers", "eval.progress", "eval.shard", "eval.save_topdown", "eval.save_video",
    "eval.start_method", "eval.video_format", "eval.topdown_resolution_m", "eval.retry_errors",
)


# -- small helpers ------------------------------------------------------------------------------
def episode_seed(seed: int, episode_id: str) -> int:
    """The seed of one episode: the first 4 bytes of ``sha256("{seed}:{episode_id}")``.

    Independent of the process, the worker count and the order episodes run in.
    """
    h = hashlib.sha256(f"{int(seed)}:{episode_id}".encode()).digest()
    return int.from_bytes(h[:4], "little")


def parse_shard(value: Any) -> tuple[int, int] | None:
    """``"i/n"`` (``0 <= i < n``) → ``(i, n)``; ``None``/``""`` → ``None``.

    Raises:
        ValueError: anything else, naming the config key ``eval.shard``.
    """
    if value is None or value == "":
        return None
    text = str(value).strip()
    try:
        i_s, n_s = text.split("/")
        i, n = int(i_s), int(n_s)
    except ValueError:
        raise ValueError(f"eval.shard={value!r}: expected 'i/n' with integers 0 <= i < n, e.g. eval.shard=0/4") from None
    if n < 1 or not 0 <= i < n:
        raise ValueError(f"eval.shard={value!r}: expected 0 <= i < n (shards are numbered from 0), e.g. eval.shard=0/{max(n, 1)}")
    return i, n


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """OpenCV and torch on one thread while episodes run (restored after).

    Per-episode results must not depend on the machine or on ``eval.workers``: OpenCV's precise
    distance transform (clearance maps of the planners) differs in the last float bit with its
    thread count, and torch's reductions may too; a clearance a hair over or under the agent
    radius changes a path, and the episode. One thread each makes every process compute the same.
    """
    import cv2

    old_cv = cv2.getNumThreads()
    torch = sys.modules.get("torch")
    old_torch = torch.get_num_threads() if torch is not None else None
    cv2.setNumThreads(1)
    if torch is not None:
        torch.set_num_threads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(old_cv)
        if torch is not None and old_torch is not None:
            torch.set_num_threads(old_torch)


def _seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % (2**32))
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)


def _json_float(v: Any) -> Any:
    """JSON has no inf/nan: non-finite floats are written as ``null``."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, (np.floating, np.integer)):
        return _json_float(v.item())
    if isinstance(v, dict):
        return {k: _json_float(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_float(x) for x in v]
    return v


def _get(cfg: Any, dotted: str, default: Any = None) -> Any:
    node = cfg
    for k in dotted.split("."):
        if node is None or not hasattr(node, "get"):
            return default
        node = node.get(k)
    return default if node is None else node


def _drop(d: dict[str, Any], dotted: str) -> None:
    keys = dotted.split(".")
    for k in keys[:-1]:
        d = d.get(k) if isinstance(d.get(k), dict) else None  # type: ignore[assignment]
        if d is None:
            return
    d.pop(keys[-1], None)


def config_fingerprint(cfg_dict: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """``(sha256 hex, the dict hashed)``: the config minus :data:`MACHINERY_KEYS`."""
    d = json.loads(json.dumps(cfg_dict, default=str))
    for k in MACHINERY_KEYS:
        _drop(d, k)
    text = json.dumps(d, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16], d


def _diff(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            out += _diff(a.get(k), b.get(k), f"{prefix}{k}.")
        return out
    return [] if a == b else [f"{prefix[:-1]}: {a!r} -> {b!r}"]


def run_name(cfg: Any) -> str:
    """The label of a run in reports: ``name`` if set, else the agent's type plus the
    command-line overrides that change results (Hydra's, where Hydra runs the job)."""
    if cfg.get("name"):
        return str(cfg.get("name"))
    base = str(_get(cfg, "agent.type", "agent"))
    try:
        from hydra.core.hydra_config import HydraConfig

        overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    except Exception:  # noqa: BLE001 - no Hydra context (API use, compose)
        overrides = []
    skip = ("agent=", "agent.type=", "paths.", "hydra.", "name=", "eval.workers=", "eval.progress=",
            "eval.shard=", "eval.save_", "eval.start_method=", "eval.video_format=", "eval.retry_errors=",
            "eval.topdown_resolution_m=")
    keep = [o for o in overrides if not o.lstrip("+~").startswith(skip)]
    return f"{base} ({', '.join(keep)})" if keep else base


# -- episode selection ---------------------------------------------------------------------------
@dataclass
class Selection:
    """The episodes a run evaluates.

    Args:
        episodes: the selected episodes in selection order (before sharding).
        indices: their positions in the selection (the records' ``index``).
        invalid: ids of skipped invalid episodes (no goal / no view point).
        source: the episode file.
        shard: ``(i, n)`` or ``None``.
        mine: positions (into ``episodes``) that belong to this shard.
    """

    episodes: list[Any]
    invalid: list[str]
    source: str
    shard: tuple[int, int] | None = None
    mine: list[int] = field(default_factory=list)

    def fingerprint(self) -> str:
        ids = [f"{Path(str(e.scene_id)).name}/{e.episode_id}" for e in self.episodes]
        return hashlib.sha256(json.dumps([self.source_name, ids]).encode()).hexdigest()[:16]

    @property
    def source_name(self) -> str:
        return Path(self.source).name


def _house_key(ep: Any) -> str:
    return str(ep.scene_id)


def _round_robin(episodes: Sequence[Any]) -> list[Any]:
    by_house: dict[str, list[Any]] = {}
    for e in episodes:
        by_house.setdefault(_house_key(e), []).append(e)
    out: list[Any] = []
    lists = list(by_house.values())
    for k in range(max((len(x) for x in lists), default=0)):
        out.extend(x[k] for x in lists if k < len(x))
    return out


def _episode_file(cfg: Any) -> tuple[Path, Path | None]:
    if cfg.get("episodes_path"):
        p = Path(str(cfg.get("episodes_path"))).expanduser()
        if not p.exists():
            raise FileNotFoundError(f"episodes_path={p}: no such episode file")
        hd = Path(str(cfg.get("houses_dir"))).expanduser() if cfg.get("houses_dir") else None
        if hd is not None and not hd.is_dir():
            raise FileNotFoundError(f"houses_dir={hd}: no such directory")
        return p, hd
    from revolt.scenes.dataset import SPLIT_SEEDS, ensure_split

    ds = cfg.get("dataset") or {}
    sim = cfg.get("simulator") or {}
    split = str(cfg.get("split"))
    data_dir = Path(str(_get(cfg, "paths.data_dir"))).expanduser()
    if split not in SPLIT_SEEDS and not (data_dir / split / "episodes.json.gz").is_file() and not ds.get("new_split"):
        existing = sorted(p.name for p in data_dir.glob("*") if (p / "episodes.json.gz").is_file()) if data_dir.is_dir() else []
        raise ValueError(
            f"split={split!r}: unknown split. Named splits: {', '.join(SPLIT_SEEDS)}"
            + (f"; generated under {data_dir}: {', '.join(existing)}" if existing else "")
            + f". To generate a new split of that name, add dataset.new_split=true (or run revolt-dataset split={split}); "
            "or give an episode file with episodes_path=FILE")
    path = ensure_split(
        data_dir, split, int(ds.get("houses", 20)), int(ds.get("episodes_per_house", 10)),
        grammar=ds.get("grammar") or sim.get("grammar", "default"),
        grid_resolution_m=float(sim.get("grid_resolution_m", 0.05)),
        agent_radius_m=float(sim.get("agent_radius_m", 0.18)),
        agent_height_m=float(sim.get("agent_height_m", 0.88)),
        camera_height_m=float(sim.get("camera_height_m", 0.88)),
    )
    return Path(path), None


def select_episodes(cfg: Any) -> Selection:
    """Load, validate, filter, select and shard the episodes of a run (module docstring)."""
    from revolt.scenes.episodes import load_episodes

    path, houses_dir = _episode_file(cfg)
    episodes = list(load_episodes(path, houses_dir=houses_dir) if houses_dir is not None else load_episodes(path))
    seen: set[str] = set()
    for e in episodes:
        if e.episode_id in seen:
            raise ValueError(f"{path}: episode_id {e.episode_id!r} appears twice; episode ids must be unique")
        seen.add(e.episode_id)
    cats = cfg.get("categories")
    if cats:
        cats = [str(c) for c in cats]
        present = sorted({e.object_category for e in episodes})
        unknown = [c for c in cats if c not in present]
        if unknown:
            raise ValueError(f"categories={cats}: {unknown} is the target of no episode in {path}; "
                             f"targets present: {', '.join(present)}")
        episodes = [e for e in episodes if e.object_category in cats]
    only = cfg.get("episode_ids")
    if only:
        only = [str(x) for x in only]
        unknown = [x for x in only if x not in seen]
        if unknown:
            raise ValueError(f"episode_ids: {unknown} not in {path} (e.g. {', '.join(sorted(seen)[:3])})")
        keep = set(only)
        episodes = [e for e in episodes if e.episode_id in keep]
    valid, invalid = [], []
    for e in episodes:
        (valid if e.goals and len(e.view_points) else invalid).append(e)
    if invalid:
        log.warning("%s: %d invalid episode(s) skipped (no goal / view point of the target in the house), e.g. %s",
                    path, len(invalid), invalid[0].episode_id)
    n = cfg.get("episodes", "all")
    chosen = _round_robin(valid)
    if str(n).lower() != "all":
        try:
            k = int(n)
        except (TypeError, ValueError):
            raise ValueError(f"episodes={n!r}: expected a number of episodes or 'all'") from None
        if k < 0:
            raise ValueError(f"episodes={n!r}: expected a number >= 0 or 'all'")
        chosen = chosen[:k]
    sel = Selection(chosen, [e.episode_id for e in invalid], str(path), parse_shard(_get(cfg, "eval.shard")))
    if sel.shard is None:
        sel.mine = list(range(len(chosen)))
    else:
        i, nsh = sel.shard
        if str(_get(cfg, "eval.mode", "independent")) == "continuous":
            houses: dict[str, int] = {}
            for e in chosen:
                houses.setdefault(_house_key(e), len(houses))
            sel.mine = [j for j, e in enumerate(chosen) if houses[_house_key(e)] % nsh == i]
        else:
            sel.mine = [j for j in range(len(chosen)) if j % nsh == i]
    return sel


# -- one episode ------------------------------------------------------------------------------
class FrameKeeper:
    """Keeps GPS/compass in the frame of the first episode of a house (continuous mode).

    The simulator gives GPS/compass in the *current* episode's start frame :math:`E_k`; in
    continuous mode the agent must keep the frame of the house's first episode :math:`E_0`:
    :math:`p_0 = E_0^{-1} E_k\\, p_k`, :math:`\\psi_0 = \\psi_k + \\theta_k - \\theta_0`.
    """

    def __init__(self) -> None:
        self.frame: Pose2D | None = None  # E_0, world
        self.current: Pose2D | None = None  # E_k, world

    def start(self, episode: Any, keep: bool) -> None:
        e = Pose2D(float(episode.start_position[0]), float(episode.start_position[1]), float(episode.start_yaw))
        self.current = e
        if not keep or self.frame is None:
            self.frame = e

    def convert(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        if self.frame is None or self.current is None or self.frame == self.current or "gps" not in obs:
            return obs
        world = self.current.to_parent(np.asarray(obs["gps"], dtype=np.float64)[:2])
        local = self.frame.to_local(world)
        out = dict(obs)
        out["gps"] = local.astype(np.float32)
        yaw = float(np.asarray(obs["compass"]).reshape(-1)[0]) + self.current.yaw - self.frame.yaw
        out["compass"] = np.array([wrap_angle(yaw)], dtype=np.float32)
        return out


class OracleView:
    """What the oracle components see as ``AgentContext.oracle``: the simulator (every attribute
    is the simulator's) plus ``episode``, the current episode (its goals and view points)."""

    def __init__(self, sim: Any, episode: Any) -> None:
        self._sim = sim
        self.episode = episode

    def __getattr__(self, name: str) -> Any:
        return getattr(self._sim, name)


@dataclass
class EpisodeOptions:
    max_steps: int = 500
    success_distance_m: float = 0.1
    topdown: bool = False
    video: bool = False
    out_dir: Path | None = None
    video_format: str = "gif"
    topdown_resolution_m: float = 0.05
    give_oracle: bool = False


class EpisodeRunner:
    """Drives one simulator and one agent through episodes; returns per-episode records.

    Args:
        sim: a :class:`revolt.core.Simulator`.
        agent: a :class:`revolt.core.Agent`.
        seed: the run's seed (episode seeds derive from it).
        mode: ``independent`` or ``continuous``.
        options: step budget, success distance, pictures, oracle access.
    """

    def __init__(self, sim: Any, agent: Any, seed: int, mode: str, options: EpisodeOptions) -> None:
        self.sim, self.agent, self.seed, self.mode, self.opt = sim, agent, int(seed), mode, options
        self.frames = FrameKeeper()
        self._boundary_cache: dict[tuple[str, tuple[int, ...]], np.ndarray | None] = {}

    # The boundary targets: navigable grid cells within 1 m of a goal object's footprint.
    def _boundary(self, episode: Any) -> np.ndarray | None:
        house = getattr(self.sim, "house", None)
        grid = getattr(self.sim, "navgrid", None)
        if house is None or grid is None:
            return None
        ids = tuple(sorted(int(g.object_id) for g in episode.goals))
        key = (str(getattr(house, "house_id", "")), ids)
        if key not in self._boundary_cache:
            objs = {o.id: o for o in house.objects}
            fps = [objs[i].footprint for i in ids if i in objs]
            if not fps:
                self._boundary_cache[key] = None
            else:
                cells = np.argwhere(np.asarray(grid.navigable))
                xy = np.asarray(grid.cell_to_world(cells), dtype=np.float64).reshape(-1, 2)
                pts = boundary_targets(fps, xy)
                self._boundary_cache[key] = pts if len(pts) else None
        return self._boundary_cache[key]

    def run(self, episode: Any, index: int, keep_memory: bool) -> dict[str, Any]:
        """Run one episode; never raises (an error becomes the record's ``error``/``traceback``)."""
        t0 = time.perf_counter()
        ep_seed = episode_seed(self.seed, episode.episode_id)
        rec: dict[str, Any] = {
            "index": index, "id": str(episode.episode_id), "house": Path(str(episode.scene_id)).stem,
            "scene_id": str(episode.scene_id), "target": episode.object_category, "seed": ep_seed,
            "success": 0.0, "spl": 0.0, "softspl": 0.0, "dts": None, "dts_boundary_1m": None,
            "steps": 0, "path_length": 0.0, "geodesic_distance": None, "stop_called": False,
            "mode": self.mode, "new_house": not keep_memory, "error": None, "traceback": None,
        }
        traj: list[tuple[float, float, float]] = []
        frames: list[dict[str, Any]] = []
        targets = np.asarray(episode.view_points, dtype=np.float64)
        try:
            _seed_everything(ep_seed)
            for obj in (self.sim, self.agent):
                if callable(getattr(obj, "seed", None)):
                    obj.seed(ep_seed)
            obs = self.sim.reset(episode)
            house = getattr(self.sim, "house", None)
            if house is not None and getattr(house, "house_id", None):
                rec["house"] = str(house.house_id)
            self.frames.start(episode, keep_memory)
            obs = self.frames.convert(obs) if self.mode == "continuous" else obs
            pose = self.sim.agent_pose()
            traj.append((pose.x, pose.y, pose.yaw))
            d0 = float(self.sim.geodesic_distance(pose.xy, targets))
            rec["geodesic_distance"] = d0
            if not math.isfinite(d0):
                raise RuntimeError(f"episode {episode.episode_id}: no view point reachable from the start "
                                   f"{pose.xy.tolist()} (episode file geodesic_distance {episode.geodesic_distance})")
            ctx = AgentContext(
                target=episode.object_category, camera=self.sim.camera, action_spec=self.sim.action_spec,
                agent_radius_m=float(getattr(self.sim, "agent_radius_m", 0.18)),
                success_distance_m=self.opt.success_distance_m, max_steps=self.opt.max_steps,
                semantic_labels=dict(self.sim.semantic_labels), episode_id=str(episode.episode_id),
                scene_id=str(episode.scene_id), oracle=OracleView(self.sim, episode) if self.opt.give_oracle else None,
            )
            self.agent.reset(ctx, new_house=not keep_memory)
            if self.opt.video:
                frames.append(self._frame(obs))
            stop = False
            while rec["steps"] < self.opt.max_steps:
                a = self.agent.act(obs)
                try:
                    action = Action(int(a))
                except (TypeError, ValueError):
                    raise ValueError(f"agent returned {a!r}, not an action; expected one of "
                                     f"{', '.join(f'{x.value} ({x.name})' for x in Action)}") from None
                rec["steps"] += 1
                if action == Action.STOP:
                    stop = True
                    break
                obs = self.sim.step(int(action))
                obs = self.frames.convert(obs) if self.mode == "continuous" else obs
                pose = self.sim.agent_pose()
                traj.append((pose.x, pose.y, pose.yaw))
                if self.opt.video:
                    frames.append(self._frame(obs))
            rec["stop_called"] = stop
            end = self.sim.agent_pose()
            d_t = float(self.sim.geodesic_distance(end.xy, targets))
            bnd = self._boundary(episode)
            d_b = float(self.sim.geodesic_distance(end.xy, bnd)) if bnd is not None else None
            rec["path_length"] = path_length(np.asarray(traj)[:, :2])
            rec.update(episode_metrics(stop_called=stop, distance_to_goal_m=d_t, start_distance_m=d0,
                                       path_length_m=rec["path_length"],
                                       success_distance_m=self.opt.success_distance_m, boundary_distance_m=d_b))
            sim_metrics = self.sim.episode_metrics()
            if sim_metrics:
                rec["sim_metrics"] = dict(sim_metrics)
        except Exception as e:  # noqa: BLE001 - an episode that breaks is recorded, the run goes on
            rec["error"] = f"{type(e).__name__}: {e}"
            rec["traceback"] = traceback.format_exc()
            rec["success"] = rec["spl"] = rec["softspl"] = 0.0
            log.error("episode %s failed: %s", episode.episode_id, rec["error"])
        if (self.opt.topdown or self.opt.video) and self.opt.out_dir is not None and traj:
            try:
                self._pictures(episode, rec, np.asarray(traj), frames)
            except Exception as e:  # noqa: BLE001 - a picture must not fail the episode
                log.error("episode %s: pictures failed: %s: %s", episode.episode_id, type(e).__name__, e)
                rec["picture_error"] = f"{type(e).__name__}: {e}"
        rec["wall_time_s"] = round(time.perf_counter() - t0, 4)
        return _json_float(rec)

    # -- pictures ------------------------------------------------------------------------------
    def _frame(self, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        pose = self.sim.agent_pose()
        graph = None
        try:
            graph = (self.agent.debug_state() or {}).get("graph")
        except Exception:  # noqa: BLE001 - debugging output only
            graph = None
        return {"rgb": obs.get("rgb"), "depth": obs.get("depth"), "pose": (pose.x, pose.y, pose.yaw), "graph": graph}

    def _pictures(self, episode: Any, rec: dict[str, Any], traj: np.ndarray, frames: list[dict[str, Any]]) -> None:
        from revolt.viz.trajectory import episode_topdown

        house = self.sim.house
        stem = f"{rec['index']:05d}_{rec['id']}".replace("/", "_")
        graph = None
        try:
            graph = (self.agent.debug_state() or {}).get("graph")
        except Exception:  # noqa: BLE001
            graph = None
        kw = dict(house=house, episode=episode, frame_pose=self.frames.frame, resolution_m=self.opt.topdown_resolution_m)
        if self.opt.topdown:
            from revolt.viz.trajectory import save_png

            img = episode_topdown(trajectory=traj, graph=graph, success=bool(rec["success"]), **kw)
            rec["topdown"] = str(save_png(self.opt.out_dir / "topdown" / f"{stem}.png", img))
        if self.opt.video and frames:
            from revolt.viz.video import write_episode_video

            rec["video"] = str(write_episode_video(
                self.opt.out_dir / "videos" / f"{stem}.{self.opt.video_format}", frames, **kw))


# -- workers ------------------------------------------------------------------------------------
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
        give_oracle=_wants_oracle(cfg),
    )


def _wants_oracle(cfg: dict[str, Any]) -> bool:
    """Only the oracle baselines see the simulator: ``agent=oracle`` or ``controller=oracle``."""
    from revolt.registries import AGENTS

    agent_type = str(_get(cfg, "agent.type", ""))
    if _get(cfg, "controller.type") == "oracle":
        return True
    try:
        return bool(getattr(AGENTS.get(agent_type), "uses_oracle", False))
    except KeyError:
        return False


def build_components(cfg: dict[str, Any]) -> tuple[Any, Any]:
    """``(simulator, agent)`` from a resolved config dict (plugins loaded first)."""
    from revolt.agents.base import build_agent
    from revolt.plugins import load_plugins
    from revolt.registries import SIMULATORS

    load_plugins()
    sim = SIMULATORS.build(cfg["simulator"])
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
            success_distance_m=float(cfg["eval"].get("success_distance_m", 0.1)), give_oracle=_wants_oracle(cfg))
        keep = mode == "continuous" and k > 0 and prev_ok
        rec = runner.run(ep, idx, keep_memory=keep)
        prev_ok = rec.get("error") is None
        if record:
            emit(rec)


def _worker_main(cfg: dict[str, Any], run_dir: str, tasks: Any, results: Any, wid: int, threads: int) -> None:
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


# -- the run -----------------------------------------------------------------------------------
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


def _resolve_cfg(cfg: DictConfig | dict[str, Any], run_dir: Path) -> dict[str, Any]:
    if isinstance(cfg, DictConfig):
        c = cfg.copy()
        OmegaConf.set_struct(c, False)
        if "paths" in c:
            c.paths.output_dir = str(run_dir)
        d = OmegaConf.to_container(c, resolve=True)
    else:
        d = json.loads(json.dumps(cfg, default=str))
        d.setdefault("paths", {})["output_dir"] = str(run_dir)
    d.pop("hydra", None)
    return d  # type: ignore[return-value]


def _run_dir(cfg: Any, run_dir: str | Path | None) -> Path:
    if run_dir is not None:
        return Path(run_dir)
    try:
        out = _get(cfg, "paths.output_dir")
    except Exception as e:  # noqa: BLE001 - ${hydra:...} outside a Hydra run
        raise ValueError("paths.output_dir cannot be resolved outside a Hydra run; pass run_dir= or set "
                         f"paths.output_dir=DIR ({type(e).__name__}: {e})") from None
    if not out:
        raise ValueError("paths.output_dir is not set; set paths.output_dir=DIR (or hydra.run.dir=DIR)")
    return Path(str(out))


def _check_types(cfg: dict[str, Any]) -> None:
    from revolt.plugins import load_plugins
    from revolt.registries import AGENTS, SIMULATORS

    load_plugins()
    for key, reg in (("agent", AGENTS), ("simulator", SIMULATORS)):
        t = _get(cfg, f"{key}.type")
        if t is None:
            raise ValueError(f"config key {key}.type is not set; registered {key}s: {', '.join(reg.names())}")
        reg.get(str(t))  # raises RegistryError with close matches and the registered names
    mode = str(_get(cfg, "eval.mode", "independent"))
    if mode not in MODES:
        raise ValueError(f"eval.mode={mode!r}: expected one of {', '.join(MODES)}")
    sm = str(_get(cfg, "eval.start_method", "spawn"))
    if sm not in START_METHODS:
        raise ValueError(f"eval.start_method={sm!r}: expected one of {', '.join(START_METHODS)}")
    vf = str(_get(cfg, "eval.video_format", "gif"))
    if vf not in ("gif", "mp4"):
        raise ValueError(f"eval.video_format={vf!r}: expected gif or mp4")
    w = int(_get(cfg, "eval.workers", 1))
    if w < 1:
        raise ValueError(f"eval.workers={w}: expected >= 1")


def _prepare_run_dir(run_dir: Path, meta: dict[str, Any], fp_cfg: dict[str, Any], sel: Selection,
                     retry_errors: bool) -> dict[str, dict[str, Any]]:
    """Check a resumed run is the same run; return the finished records to keep (rewritten clean)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    run_file, ep_file = run_dir / RUN_FILE, run_dir / EPISODES_FILE
    if run_file.exists():
        old = json.loads(run_file.read_text())
        if old.get("fingerprint") != meta["fingerprint"]:
            diff = _diff(old.get("fingerprint_config", {}), fp_cfg)
            raise ValueError(
                f"{run_dir} holds a run of another configuration ({'; '.join(diff[:8]) or 'fingerprint differs'}); "
                "resume with the same config, or give a new hydra.run.dir")
        old_shard = old.get("shard")
        if (old_shard or None) != (meta["shard"] or None):
            raise ValueError(f"{run_dir} holds shard {old_shard} of a sharded run; this run is shard {meta['shard']}: "
                             "give each shard its own run dir")
    ids = {e.episode_id for e in sel.episodes}
    kept: dict[str, dict[str, Any]] = {}
    for r in read_episodes(ep_file):
        if r["id"] in ids and not (retry_errors and r.get("error")):
            kept[r["id"]] = r
    if ep_file.exists():
        tmp = ep_file.with_suffix(".jsonl.tmp")
        tmp.write_text("".join(json.dumps(r) + "\n" for r in kept.values()))
        tmp.replace(ep_file)
    _write_json(run_file, meta)
    return kept


def _write_json(path: Path, obj: Any) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_json_float(obj), indent=2, default=str))
    tmp.replace(path)


class _Progress:
    def __init__(self, total: int, done: Iterable[dict[str, Any]], enabled: bool) -> None:
        self.n, self.s, self.spl = 0, 0.0, 0.0
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="episodes", unit="ep", dynamic_ncols=True, file=sys.stderr)
        for r in done:
            self.add(r, refresh=False)
        self._post()

    def add(self, r: dict[str, Any], refresh: bool = True) -> None:
        self.n += 1
        self.s += float(r.get("success") or 0.0)
        self.spl += float(r.get("spl") or 0.0)
        if self.bar is not None:
            self.bar.update(1)
            if refresh:
                self._post()

    def _post(self) -> None:
        if self.bar is not None and self.n:
            self.bar.set_postfix(SR=f"{self.s / self.n:.3f}", SPL=f"{self.spl / self.n:.3f}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_from_config(cfg: DictConfig | dict[str, Any], run_dir: str | Path | None = None) -> dict[str, Any]:
    """Evaluate ``cfg.agent`` on the selected episodes; write run.json, episodes.jsonl, results.json.

    Args:
        cfg: the composed ``eval`` config (Hydra's, or any mapping of the same shape).
        run_dir: where to write; default ``paths.output_dir`` (Hydra's run dir). Rerunning into a
            directory that holds an unfinished run of the same configuration resumes it.

    Returns:
        The ``results.json`` dict.

    Raises:
        RegistryError: unknown agent or simulator (with the registered names).
        ValueError: bad config values, or a run dir that holds another configuration's run.
    """
    out = _run_dir(cfg, run_dir)
    cdict = _resolve_cfg(cfg, out)
    _check_types(cdict)
    cdict.setdefault("eval", {})
    # Build once before anything slow: a bad component config fails now, with its own message.
    sim, agent = build_components(cdict)
    try:
        return _run(cfg, cdict, out, sim, agent)
    finally:
        sim.close()


def _run(cfg: Any, cdict: dict[str, Any], out: Path, sim: Any, agent: Any) -> dict[str, Any]:
    ev = cdict["eval"]
    mode = str(ev.get("mode", "independent"))
    workers = int(ev.get("workers", 1) or 1)
    sel = select_episodes(cdict)
    fp, fp_cfg = config_fingerprint(cdict)
    meta = {
        "name": run_name(cfg), "fingerprint": fp, "episode_set": sel.fingerprint(),
        "shard": None if sel.shard is None else {"index": sel.shard[0], "count": sel.shard[1]},
        "selected": len(sel.mine), "selected_total": len(sel.episodes), "invalid": len(sel.invalid),
        "invalid_episodes": sel.invalid, "episodes_file": sel.source, "mode": mode,
        "agent": _get(cdict, "agent.type"), "fingerprint_config": fp_cfg, "config": cdict,
    }
    done = _prepare_run_dir(out, meta, fp_cfg, sel, bool(ev.get("retry_errors", False)))
    units = _units(sel, set(done), mode)
    todo = sum(sum(u.record) for u in units)
    log.info("%s: %d episode(s) selected%s, %d already finished, %d to run, %d invalid skipped; run dir %s",
             meta["name"], len(sel.mine), f" (shard {sel.shard[0]}/{sel.shard[1]})" if sel.shard else "",
             len(sel.mine) - todo, todo, len(sel.invalid), out)
    t0 = time.perf_counter()
    prog = _Progress(len(sel.mine), done.values(), bool(ev.get("progress", True)))
    ep_file = out / EPISODES_FILE
    new: list[dict[str, Any]] = []

    with ep_file.open("a") as fh:
        def emit(rec: dict[str, Any]) -> None:
            fh.write(json.dumps(rec) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
            new.append(rec)
            prog.add(rec)

        try:
            if workers == 1 or len(units) <= 1:
                state = {"runner": EpisodeRunner(sim, agent, int(cdict.get("seed", 0) or 0), mode, EpisodeOptions())}
                with single_threaded():
                    for u in units:
                        _run_unit(state, cdict, out, u, emit)
            else:
                _run_pool(cdict, out, units, emit, min(workers, len(units)), str(ev.get("start_method", "spawn")))
        finally:
            prog.close()
    records = sorted(list(done.values()) + new, key=lambda r: (r["index"], r["id"]))
    results = summarize(records)
    results.update({
        "per_category": per_category(records), "invalid": len(sel.invalid), "invalid_episodes": sel.invalid,
        "name": meta["name"], "shard": meta["shard"], "fingerprint": fp, "episode_set": meta["episode_set"],
        "selected": len(sel.mine), "mode": mode, "agent": meta["agent"], "episodes_file": sel.source,
        "wall_time_s": round(time.perf_counter() - t0, 3), "episodes_run": len(new), "config": cdict,
    })
    results["episodes_per_minute"] = (60.0 * len(new) / results["wall_time_s"]) if new and results["wall_time_s"] > 0 else None
    _write_json(out / RESULTS_FILE, results)
    log.info("%s: SR %.3f  SPL %.3f  SoftSPL %.3f  DTS %.2f m over %d episode(s) (%d raised); wrote %s",
             meta["name"], results["sr"], results["spl"], results["softspl"], results["dts"],
             results["episodes"], results["failed_with_error"], out / RESULTS_FILE)
    return _json_float(results)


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
        p = ctx.Process(target=_worker_main, args=(cfg, str(run_dir), q, results, next_wid, threads), daemon=True)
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
                  "geodesic_distance": None, "stop_called": False, "error": f"RuntimeError: {why}",
                  "traceback": why, "wall_time_s": 0.0})
