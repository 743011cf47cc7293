"""One episode: seeding, the episode frame, the step loop, the record (see :mod:`revolt.eval.runner`)."""
from __future__ import annotations

import contextlib
import hashlib
import logging
import math
import random
import sys
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from revolt.eval.common import _json_float
from revolt.eval.metrics import boundary_distance, boundary_targets, episode_metrics, path_length
from revolt.eval.outcomes import nearest_object, outcome_of
from revolt.types import Action, AgentContext, Pose2D, wrap_angle

log = logging.getLogger("revolt.eval")

# The record fields that measure the machine, not the episode: two runs of the same episode differ only there.
TIMING_FIELDS = ("wall_time_s", "cpu_time_s")


def without_timing(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The records without their TIMING_FIELDS: what identical runs must agree on exactly."""
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in records]


def episode_seed(seed: int, episode_id: str) -> int:
    """The seed of one episode: the first 4 bytes of ``sha256("{seed}:{episode_id}")``.

    Independent of the process, the worker count and the order episodes run in.
    """
    h = hashlib.sha256(f"{int(seed)}:{episode_id}".encode()).digest()
    return int.from_bytes(h[:4], "little")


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


def agent_context(sim: Any, episode: Any, success_distance_m: float, max_steps: int,
                  give_oracle: bool = False) -> AgentContext:
    """What an agent is told at the start of ``episode`` in ``sim`` (after ``sim.reset(episode)``)."""
    return AgentContext(
        target=episode.object_category, camera=sim.camera, action_spec=sim.action_spec,
        agent_radius_m=float(getattr(sim, "agent_radius_m", 0.18)),
        success_distance_m=float(success_distance_m), max_steps=int(max_steps),
        semantic_labels=dict(sim.semantic_labels), episode_id=str(episode.episode_id),
        scene_id=str(episode.scene_id), oracle=OracleView(sim, episode) if give_oracle else None,
    )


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
    trajectory: bool = False
    visible: bool = False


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
        t0, c0 = time.perf_counter(), time.process_time()
        ep_seed = episode_seed(self.seed, episode.episode_id)
        rec: dict[str, Any] = {
            "index": index, "id": str(episode.episode_id), "house": Path(str(episode.scene_id)).stem,
            "scene_id": str(episode.scene_id), "target": episode.object_category, "seed": ep_seed,
            "success": 0.0, "spl": 0.0, "softspl": 0.0, "dts": None, "dts_boundary_1m": None,
            "steps": 0, "path_length": 0.0, "geodesic_distance": None, "stop_called": False,
            "mode": self.mode, "new_house": not keep_memory, "outcome": None, "error": None, "traceback": None,
        }
        traj: list[tuple[float, float, float]] = []
        actions: list[int] = []
        visible: list[list[list[Any]]] = []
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
            ctx = agent_context(self.sim, episode, self.opt.success_distance_m, self.opt.max_steps,
                                self.opt.give_oracle)
            self.agent.reset(ctx, new_house=not keep_memory)
            if self.opt.video:
                frames.append(self._frame(obs))
            if self.opt.visible:
                visible.append(self._visible(obs))
            stop = False
            while rec["steps"] < self.opt.max_steps:
                a = self.agent.act(obs)
                try:
                    action = Action(int(a))
                except (TypeError, ValueError):
                    raise ValueError(f"agent returned {a!r}, not an action; expected one of "
                                     f"{', '.join(f'{x.value} ({x.name})' for x in Action)}") from None
                rec["steps"] += 1
                actions.append(int(action))
                if action == Action.STOP:
                    stop = True
                    break
                obs = self.sim.step(int(action))
                obs = self.frames.convert(obs) if self.mode == "continuous" else obs
                pose = self.sim.agent_pose()
                traj.append((pose.x, pose.y, pose.yaw))
                if self.opt.video:
                    frames.append(self._frame(obs))
                if self.opt.visible:
                    visible.append(self._visible(obs))
            rec["stop_called"] = stop
            end = self.sim.agent_pose()
            d_t = float(self.sim.geodesic_distance(end.xy, targets))
            bnd = self._boundary(episode)
            d_b = boundary_distance(self.sim.navgrid, self.sim.geodesic_distance, end.xy, bnd) \
                if bnd is not None else None
            rec["path_length"] = path_length(np.asarray(traj)[:, :2])
            rec.update(episode_metrics(stop_called=stop, distance_to_goal_m=d_t, start_distance_m=d0,
                                       path_length_m=rec["path_length"],
                                       success_distance_m=self.opt.success_distance_m, boundary_distance_m=d_b))
            rec["outcome"] = outcome_of(rec)  # success | wrong_stop | out_of_steps (revolt.eval.outcomes)
            if stop:  # the object stopped at, from the ground truth: for analysis only
                where = nearest_object(getattr(self.sim, "house", None), end.xy)
                if where is not None:
                    rec["stop_object"] = where
            sim_metrics = self.sim.episode_metrics()
            if sim_metrics:
                rec["sim_metrics"] = dict(sim_metrics)
            agent_metrics = self.agent.episode_metrics() if callable(getattr(self.agent, "episode_metrics", None)) else None
            if agent_metrics:  # e.g. the reasoner's branch statistics (revolt.core.Agent.episode_metrics)
                rec["agent_metrics"] = {str(k): float(v) for k, v in agent_metrics.items()}
        except Exception as e:  # noqa: BLE001 - an episode that breaks is recorded, the run goes on
            rec["error"] = f"{type(e).__name__}: {e}"
            rec["traceback"] = traceback.format_exc()
            rec["success"] = rec["spl"] = rec["softspl"] = 0.0
            rec["outcome"] = "error"
            rec.pop("stop_object", None)
            log.error("episode %s failed: %s", episode.episode_id, rec["error"])
        if (self.opt.topdown or self.opt.video) and self.opt.out_dir is not None and traj:
            try:
                self._pictures(episode, rec, np.asarray(traj), frames)
            except Exception as e:  # noqa: BLE001 - a picture must not fail the episode
                log.error("episode %s: pictures failed: %s: %s", episode.episode_id, type(e).__name__, e)
                rec["picture_error"] = f"{type(e).__name__}: {e}"
        rec["wall_time_s"] = round(time.perf_counter() - t0, 4)
        rec["cpu_time_s"] = round(time.process_time() - c0, 4)  # this process's CPU (all its threads)
        if self.opt.trajectory:
            rec["trajectory"] = self._trajectory(episode, rec, traj, actions, visible)
        return _json_float(rec)

    # -- saved trajectories (revolt.eval.trajectories) ----------------------------------------------
    def _visible(self, obs: dict[str, Any]) -> list[list[Any]]:
        sem = obs.get("semantic")
        if sem is None:
            return []
        ids, counts = np.unique(np.asarray(sem), return_counts=True)
        labels = self.sim.semantic_labels
        return [[int(i), labels[int(i)], int(c)] for i, c in zip(ids, counts) if int(i) in labels]

    def _trajectory(self, episode: Any, rec: dict[str, Any], traj: list[tuple[float, float, float]],
                    actions: list[int], visible: list[list[list[Any]]]) -> dict[str, Any]:
        poses = [[float(x), float(y), float(t)] for x, y, t in traj]  # full precision: re-scoring is exact
        if actions and actions[-1] == int(Action.STOP) and poses:
            poses.append(list(poses[-1]))  # STOP does not move: the final pose repeats
        out: dict[str, Any] = {"index": rec["index"], "id": rec["id"], "scene_id": rec["scene_id"],
                               "target": rec["target"], "poses": poses, "actions": actions,
                               "error": rec.get("error")}
        if self.opt.visible:
            out["visible"] = visible
        return out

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

            title = (f"{rec['id']}: find {rec['target']} - {'success' if rec['success'] else 'failure'}, "
                     f"{rec['steps']} steps, SPL {float(rec['spl'] or 0.0):.2f}")
            img = episode_topdown(trajectory=traj, graph=graph, success=bool(rec["success"]), title=title, **kw)
            rec["topdown"] = str(save_png(self.opt.out_dir / "topdown" / f"{stem}.png", img))
        if self.opt.video and frames:
            from revolt.viz.video import write_episode_video

            rec["video"] = str(write_episode_video(
                self.opt.out_dir / "videos" / f"{stem}.{self.opt.video_format}", frames, **kw))

