"""Training data of the scene-graph value (issue 26, item 2): partial scene graphs from **real
agent rollouts** on training houses, with ground-truth labels per frontier.

:func:`collect` runs real agents (``agent=frontier`` and the shipped ReVoLT-i by default, each
with its own detector — the realistic one, with its view-consistent errors — and verification)
through ObjectNav episodes of a split, exactly as ``revolt-eval`` would, and at every
``every``-th time the agent values its frontiers it records:

* the :class:`~revolt.priors.scene_graph.PartialSceneGraph` of the agent's memory (its occupancy
  grid, its tracks, the frontiers it is valuing, where it has been);
* per frontier, from the house (the simulator's ground truth, which the agent never sees):
  :func:`~revolt.priors.scene_graph.stub_labels` — the room it leads into (label, categories)
  and the subtree first reached through it, with the regions the robot has been in as
  ``entered``.

Recording does not change what the agent does: the frontier agent is given a recording value
of weight 0, ReVoLT's own value is wrapped and its output passed through unchanged.

The samples of a split are cached as ``<cache_dir>/scene_graph/<split>_<key>.npz`` (the key: a
digest of the request — split, houses, episodes, agents, ``every``, vocabulary — and of the
source of this module, :mod:`revolt.priors.scene_graph`, the agents and the scene generator).
Episodes run in ``workers`` processes, seeded as ``revolt-eval`` seeds them.
"""
from __future__ import annotations

import hashlib
import json
import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from revolt.priors.scene_graph import PartialSceneGraph, build_partial_graph, segment_regions, stub_labels
from revolt.types import Pose2D

log = logging.getLogger(__name__)

#: the agents whose rollouts are recorded by default (eval config overrides)
DEFAULT_AGENTS = {"agent=frontier": ["agent=frontier"], "agent=revolt": ["agent=revolt"]}


# ---------------------------------------------------------------------------------------------- recording
class RecordingValue:
    """A frontier value that records the scene graph and the labels at every ``every``-th call and
    returns ``inner``'s values (zeros without one)."""

    uses_oracle = True

    def __init__(self, inner: Any, recorder: "EpisodeRecorder") -> None:
        self.inner, self.rec = inner, recorder

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def bind(self, core: Any) -> None:
        if self.inner is not None:
            self.inner.bind(core)

    def reset(self, context: Any) -> None:
        if self.inner is not None:
            self.inner.reset(context)

    def seed(self, seed: int) -> None:
        if self.inner is not None:
            self.inner.seed(seed)

    def observe(self, pose: Pose2D) -> None:
        if self.inner is not None:
            self.inner.observe(pose)

    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        out = (np.asarray(self.inner.value(points_xy, directions_xy), dtype=np.float64) if self.inner is not None
               else np.zeros(len(points_xy)))
        self.rec.on_value(points_xy, directions_xy)
        return out

    def expected_cost_m(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> Any:
        f = getattr(self.inner, "expected_cost_m", None)
        return f(points_xy, directions_xy) if f is not None else None


class EpisodeRecorder:
    """Wraps an agent of the navigation core: tracks where it is (episode frame and the house's
    regions) and records the samples of one episode at a time."""

    def __init__(self, agent: Any, categories: Sequence[str], region_labels: Sequence[str], every: int) -> None:
        self.agent, self.categories, self.region_labels, self.every = agent, list(categories), list(region_labels), int(every)
        self.samples: list[tuple[PartialSceneGraph, dict[str, np.ndarray]]] = []
        _install(agent, self)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.agent, name)

    def seed(self, seed: int) -> None:
        self.agent.seed(seed)

    def reset(self, context: Any, new_house: bool = True) -> None:
        self.oracle = context.oracle
        if self.oracle is None or getattr(self.oracle, "house", None) is None:
            raise RuntimeError("recording needs AgentContext.oracle with the house (give_oracle)")
        self.house = self.oracle.house
        self.to_world: Pose2D | None = None
        self.entered: set[int] = set()
        self.visited: list[np.ndarray] = []
        self.calls = 0
        self.step = 0
        self.agent.reset(context, new_house)

    def act(self, obs: Any) -> int:
        pose = Pose2D.from_gps_compass(obs)
        world = self.oracle.agent_pose()
        if self.to_world is None:
            inv = Pose2D(0.0, 0.0, -pose.yaw).compose(Pose2D(-pose.x, -pose.y, 0.0))
            self.to_world = world.compose(inv)
        r = self.house.region_at(world.xy)
        if r is not None:
            self.entered.add(int(r.id))
        if not self.visited or float(np.hypot(*(self.visited[-1] - pose.xy))) > 0.25:
            self.visited.append(pose.xy.copy())
        self.pose = pose
        self.step += 1
        return self.agent.act(obs)

    def on_value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> None:
        self.calls += 1
        pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        if len(pts) == 0 or self.calls % self.every:
            return
        dirs = np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2)
        core = self.agent.core
        g = build_partial_graph(core.grid, core.objects, pts, dirs, self.pose.xy, np.array(self.visited),
                                self.categories, step=self.step)
        assert self.to_world is not None
        lab = stub_labels(self.house, self.to_world, pts, dirs, self.entered, self.categories, self.region_labels)
        self.samples.append((g, lab))


def _install(agent: Any, rec: EpisodeRecorder) -> None:
    """Put a :class:`RecordingValue` where ``agent`` values its frontiers."""
    ex = agent.exploration
    if getattr(ex, "value", None) is not None:  # ReVoLT's ghost values
        ex.value = RecordingValue(ex.value, rec)
        return
    target = getattr(ex, "fallback", ex)
    target.provider = RecordingValue(getattr(target, "provider", None), rec)
    # weight 0 when there was no value: the frontier choice is unchanged
    if getattr(target.provider, "inner", None) is None:
        target.value_weight_m = 0.0


# ---------------------------------------------------------------------------------------------- the dataset
@dataclass
class SceneGraphSamples:
    """Concatenated samples. Per snapshot ``s``: regions ``region_ptr[s]:region_ptr[s+1]``, stubs
    ``stub_ptr``, edges ``edge_ptr`` (indices local to the snapshot)."""

    arrays: dict[str, np.ndarray]
    categories: list[str]
    region_labels: list[str]
    meta: dict[str, Any]

    @property
    def num_snapshots(self) -> int:
        return int(len(self.arrays["region_ptr"]) - 1)

    @property
    def num_stubs(self) -> int:
        return int(self.arrays["stub_ptr"][-1])

    def graph(self, s: int) -> PartialSceneGraph:
        a = self.arrays
        r0, r1 = a["region_ptr"][s], a["region_ptr"][s + 1]
        n0, n1 = a["stub_ptr"][s], a["stub_ptr"][s + 1]
        e0, e1 = a["edge_ptr"][s], a["edge_ptr"][s + 1]
        return PartialSceneGraph(
            region_cats=a["region_cats"][r0:r1], region_area=a["region_area"][r0:r1],
            region_visited=a["region_visited"][r0:r1], region_current=a["region_current"][r0:r1],
            region_stubs=a["region_stubs"][r0:r1], edges=a["edges"][e0:e1], stub_region=a["stub_region"][n0:n1],
            stub_door=a["stub_door"][n0:n1], stub_dist=a["stub_dist"][n0:n1], stub_around=a["stub_around"][n0:n1],
            stub_beyond=a["stub_beyond"][n0:n1], step=int(a["snap_step"][s]), known_m2=float(a["snap_known"][s]),
            region_centroid=a["region_centroid"][r0:r1], stub_xy=a["stub_xy"][n0:n1], stub_dir=a["stub_dir"][n0:n1],
            known_centroid=a["snap_known_centroid"][s], start_xy=a["snap_start"][s])

    def stub_slice(self, s: int) -> slice:
        return slice(int(self.arrays["stub_ptr"][s]), int(self.arrays["stub_ptr"][s + 1]))

    def select(self, snaps: np.ndarray) -> "SceneGraphSamples":
        """The samples of the snapshots ``snaps`` (in that order)."""
        parts: list[tuple[PartialSceneGraph, dict[str, np.ndarray], dict[str, Any]]] = []
        for s in np.asarray(snaps, dtype=np.int64):
            sl = self.stub_slice(int(s))
            lab = {k: self.arrays[k][sl] for k in LABEL_KEYS}
            info = {k: self.arrays[k][s] for k in SNAP_KEYS}
            parts.append((self.graph(int(s)), lab, info))
        return _concat(parts, self.categories, self.region_labels, dict(self.meta))


LABEL_KEYS = ("next_label", "next_holds", "subtree_holds", "subtree_dist", "subtree_size")
SNAP_KEYS = ("snap_house", "snap_episode", "snap_agent", "snap_target")


def _concat(parts: list[tuple[PartialSceneGraph, dict[str, np.ndarray], dict[str, Any]]], categories: list[str],
            region_labels: list[str], meta: dict[str, Any]) -> SceneGraphSamples:
    n_c = len(categories)
    cat = lambda xs, shape, dt: np.concatenate(xs).astype(dt) if xs else np.zeros(shape, dt)  # noqa: E731
    g = [p[0] for p in parts]
    arrays: dict[str, np.ndarray] = {
        "region_ptr": np.concatenate([[0], np.cumsum([x.num_regions for x in g])]).astype(np.int64),
        "stub_ptr": np.concatenate([[0], np.cumsum([x.num_stubs for x in g])]).astype(np.int64),
        "edge_ptr": np.concatenate([[0], np.cumsum([len(x.edges) for x in g])]).astype(np.int64),
        "region_cats": cat([x.region_cats for x in g], (0, n_c), np.float32),
        "region_area": cat([x.region_area for x in g], (0,), np.float32),
        "region_visited": cat([x.region_visited for x in g], (0,), bool),
        "region_current": cat([x.region_current for x in g], (0,), bool),
        "region_stubs": cat([x.region_stubs for x in g], (0,), np.float32),
        "edges": cat([x.edges.reshape(-1, 2) for x in g], (0, 2), np.int64),
        "stub_region": cat([x.stub_region for x in g], (0,), np.int64),
        "stub_door": cat([x.stub_door for x in g], (0,), bool),
        "stub_dist": cat([x.stub_dist for x in g], (0,), np.float32),
        "stub_around": cat([x.stub_around for x in g], (0, n_c), bool),
        "stub_beyond": cat([x.stub_beyond for x in g], (0, n_c), bool),
        "region_centroid": cat([x.region_centroid.reshape(-1, 2) for x in g], (0, 2), np.float32),
        "stub_xy": cat([x.stub_xy.reshape(-1, 2) for x in g], (0, 2), np.float32),
        "stub_dir": cat([x.stub_dir.reshape(-1, 2) for x in g], (0, 2), np.float32),
        "snap_known_centroid": np.array([x.known_centroid for x in g], np.float32).reshape(-1, 2),
        "snap_start": np.array([x.start_xy for x in g], np.float32).reshape(-1, 2),
        "snap_step": np.array([x.step for x in g], np.int64),
        "snap_known": np.array([x.known_m2 for x in g], np.float64),
    }
    for k, shape, dt in (("next_label", (0,), np.int64), ("next_holds", (0, n_c), bool),
                         ("subtree_holds", (0, n_c), bool), ("subtree_dist", (0, n_c), np.float32),
                         ("subtree_size", (0,), np.int64)):
        arrays[k] = cat([p[1][k] for p in parts], shape, dt)
    for k in ("snap_house", "snap_episode", "snap_agent", "snap_target"):
        arrays[k] = np.array([str(p[2][k]) for p in parts], dtype=str)
    return SceneGraphSamples(arrays, list(categories), list(region_labels), meta)


def save_samples(ds: SceneGraphSamples, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(tmp, **ds.arrays)
    tmp.replace(path)
    path.with_suffix(".json").write_text(json.dumps(
        {"categories": ds.categories, "region_labels": ds.region_labels, "meta": ds.meta}, indent=1))
    return path


def load_samples(path: Path) -> SceneGraphSamples:
    info = json.loads(path.with_suffix(".json").read_text())
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    return SceneGraphSamples(arrays, info["categories"], info["region_labels"], info["meta"])


# ---------------------------------------------------------------------------------------------- collection
#: bumped when the recorded samples change meaning (the cache key holds it)
SAMPLES_VERSION = 3


def _source_digest() -> str:
    """Digest of the graph builder and labeller (:mod:`revolt.priors.scene_graph`) and
    :data:`SAMPLES_VERSION`. Changes to the agents do not invalidate the cache (they change the
    trajectories, not what a sample means); ``force=True`` records again."""
    import inspect

    import revolt.priors.scene_graph as m

    return hashlib.sha256(inspect.getsource(m).encode() + str(SAMPLES_VERSION).encode()).hexdigest()[:16]


def _compose(overrides: Sequence[str]) -> dict[str, Any]:
    from revolt.eval.pool import compose_eval

    return compose_eval(overrides)


def _run_jobs(job: dict[str, Any]) -> list[tuple[PartialSceneGraph, dict[str, np.ndarray], dict[str, Any]]]:
    """One worker's share: ``job`` = {overrides, agent, episode ids, categories, labels, every}."""
    from revolt.eval.episode import EpisodeOptions, EpisodeRunner, single_threaded
    from revolt.eval.pool import build_components
    from revolt.eval.selection import select_episodes

    cfg = _compose(job["overrides"])
    sel = select_episodes(cfg)
    want = set(job["episodes"])
    eps = [e for e in sel.episodes if str(e.episode_id) in want]
    sim, agent = build_components(cfg)
    rec = EpisodeRecorder(agent, job["categories"], job["labels"], job["every"])
    runner = EpisodeRunner(sim, rec, int(cfg.get("seed", 0) or 0), "independent",
                           EpisodeOptions(max_steps=int(cfg["eval"]["max_steps"]), give_oracle=True))
    out: list[tuple[PartialSceneGraph, dict[str, np.ndarray], dict[str, Any]]] = []
    try:
        with single_threaded():
            for i, ep in enumerate(eps):
                rec.samples = []
                r = runner.run(ep, i, False)
                if r.get("error"):
                    raise RuntimeError(f"episode {ep.episode_id} ({job['agent']}): {r['error']}\n{r.get('traceback')}")
                for g, lab in rec.samples:
                    out.append((g, lab, {"snap_house": r["house"], "snap_episode": r["id"], "snap_agent": job["agent"],
                                         "snap_target": r["target"]}))
    finally:
        sim.close()
    return out


def cache_path(split: str, houses: int, episodes_per_house: int, episodes: int, categories: Sequence[str],
               region_labels: Sequence[str], cache_dir: str | Path, agents: dict[str, Sequence[str]] | None = None,
               every: int = 3, episode_stride: int = 1) -> tuple[Path, dict[str, Any]]:
    """``(cache file, request)`` of :func:`collect`'s arguments."""
    req = {"split": split, "houses": houses, "episodes_per_house": episodes_per_house, "episodes": episodes,
           "stride": episode_stride, "agents": {k: list(v) for k, v in dict(agents or DEFAULT_AGENTS).items()},
           "every": every, "categories": list(categories), "labels": list(region_labels), "source": _source_digest()}
    key = hashlib.sha256(json.dumps(req, sort_keys=True).encode()).hexdigest()[:16]
    return Path(cache_dir).expanduser() / "scene_graph" / f"{split}_{key}.npz", req


def collect(split: str, houses: int, episodes_per_house: int, episodes: int, categories: Sequence[str],
            region_labels: Sequence[str], cache_dir: str | Path, agents: dict[str, Sequence[str]] | None = None,
            every: int = 3, workers: int = 2, root_overrides: Sequence[str] = (), new_split: bool = True,
            episode_stride: int = 1, force: bool = False) -> Path:
    """Record the samples of ``episodes`` episodes of ``split`` per agent (cached; module docstring).

    Args:
        split, houses, episodes_per_house: the eval split (``dataset.new_split`` for a new name).
        episodes: episodes per agent (the first of the split, every ``episode_stride``-th).
        agents: name → eval overrides (default :data:`DEFAULT_AGENTS`); the episodes are split between them.
        root_overrides: further eval overrides for every agent (e.g. ``paths.root_dir=...``: where
            the split lives; not part of the cache key).
        force: record again even if the cache holds the samples.
    """
    import multiprocessing as mp

    agents = dict(agents or DEFAULT_AGENTS)
    base = [f"split={split}", f"dataset.houses={houses}", f"dataset.episodes_per_house={episodes_per_house}",
            "episodes=all", "eval.workers=1", *(["dataset.new_split=true"] if new_split else []), *root_overrides]
    path, req = cache_path(split, houses, episodes_per_house, episodes, categories, region_labels, cache_dir, agents,
                           every, episode_stride)
    if path.is_file() and not force:
        return path
    from revolt.eval.selection import select_episodes

    sel = select_episodes(_compose(base + ["agent=frontier"]))  # generates the split on first use
    ids = [str(e.episode_id) for e in sel.episodes][::max(1, episode_stride)]
    jobs = []
    names = sorted(agents)
    for a_i, name in enumerate(names):
        mine = ids[a_i::len(names)][:episodes] if len(names) > 1 else ids[:episodes]
        for w in range(max(1, workers)):
            part = mine[w::max(1, workers)]
            if part:
                jobs.append({"overrides": base + list(agents[name]), "agent": name, "episodes": part,
                             "categories": list(categories), "labels": list(region_labels), "every": int(every)})
    t0 = time.perf_counter()
    if workers > 1:
        with mp.get_context("spawn").Pool(workers) as pool:
            results = pool.map(_run_jobs, jobs, chunksize=1)
    else:
        results = [_run_jobs(j) for j in jobs]
    parts = [p for r in results for p in r]
    ds = _concat(parts, list(categories), list(region_labels), {"request": req, "seconds": time.perf_counter() - t0})
    log.info("scene-graph samples of %s: %d snapshots, %d frontiers in %.0f s -> %s", split, ds.num_snapshots,
             ds.num_stubs, time.perf_counter() - t0, path)
    return save_samples(ds, path)
