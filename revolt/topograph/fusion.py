"""Fusing the planner's local graphs into the topological graph: data association of vertices,
cliques and ghosts across windows, and the black ghosts' exploration tests"""
from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from revolt.planners.graph_types import LocalGraph
from revolt.topograph.nodes import (
    Node,
    NodeType,
    _ccw_hull,
    _inside_convex,
    _pose_xy_yaw,
    _sqdist,
)
from revolt.types import Pose2D

if TYPE_CHECKING:
    from revolt.topograph.graph import TopoGraph

log = logging.getLogger(__name__)


class LocalGraphFusion:
    """Fuses one planner :class:`~revolt.planners.graph_types.LocalGraph` after another into the
    graph (:meth:`update`). Objects are the object layer's to associate, governing the region
    layer's and arrivals the tree's; this class associates vertices, cliques and black ghosts
    and decides when a ghost is explored.

    State: the positions of explored (removed) black ghosts, so that a frontier reported again
    there is not re-created. The radii are :class:`~revolt.topograph.TopoGraph`'s arguments.
    """

    HULL_SLACK_M = 0.05  # a re-observed hull reaching out less than this leaves the stored hull as is

    def __init__(self, graph: TopoGraph, vertex_merge_radius_m: float, clique_merge_radius_m: float,
                 ghost_merge_radius_m: float, ghost_reached_radius_m: float, ghost_probe_m: float,
                 ghost_cover_radius_m: float, ghost_miss_updates: int, position_smoothing: int) -> None:
        self._g = graph
        self.vertex_merge_radius_m = float(vertex_merge_radius_m)
        self.clique_merge_radius_m = float(clique_merge_radius_m)
        self.ghost_merge_radius_m = float(ghost_merge_radius_m)
        self.ghost_reached_radius_m = float(ghost_reached_radius_m)
        self.ghost_probe_m = float(ghost_probe_m)
        self.ghost_cover_radius_m = float(ghost_cover_radius_m)
        self.ghost_miss_updates = int(ghost_miss_updates)
        self.position_smoothing = int(position_smoothing)
        self._explored: list[np.ndarray] = []

    def explored(self, xy: np.ndarray) -> None:
        """A black ghost at ``xy`` was explored."""
        self._explored.append(np.asarray(xy, dtype=np.float64).copy())

    # ------------------------------------------------------------------ online update
    def update(self, local: LocalGraph, pose: Pose2D | Sequence[float] | np.ndarray, step: int | None = None) -> None:
        """Fuse one planner local graph (the contract of :meth:`TopoGraph.update`)."""
        g = self._g
        self.check(local)
        xy, yaw = _pose_xy_yaw(pose)
        g.step = int(local.step if step is None else step)
        g.updates += 1
        if g.root is None:
            g.tree.born_at(g.add_vertex(xy, step=g.step))
        g.current_vertex = g.nearest_vertex(xy)
        vmap = self._associate_vertices(local)
        P = np.asarray(local.vertices, dtype=np.float64).reshape(-1, 2)
        done: set[tuple[int, int]] = set()
        for a, b in np.asarray(local.edges, dtype=np.int64).reshape(-1, 2).tolist():
            u, v = vmap[a], vmap[b]
            if u != v and (u, v) not in done:
                done.add((u, v))
                done.add((v, u))
                g._connect(u, v, P[b] - P[a], g.step)
        self._associate_cliques(local)
        seen_ghosts = self._associate_ghosts(local, vmap)
        g.region_layer.regovern()
        self._prune_ghosts(local, xy, yaw, seen_ghosts)
        g.tree.auto_arrival(xy)
        g.current_vertex = g.nearest_vertex(xy)
        g.touch()  # positions moved: tree_stats carries them

    @staticmethod
    def check(local: LocalGraph) -> None:
        """A one-line error naming the field and value of a malformed local graph."""
        if not isinstance(local, LocalGraph):
            raise TypeError("TopoGraph.update: expected a revolt.planners.graph_types.LocalGraph, "
                            f"got {type(local).__name__}")
        v = np.asarray(local.vertices)
        if v.size and (v.ndim != 2 or v.shape[1] != 2):
            raise ValueError(f"LocalGraph.vertices: expected shape (N, 2) in metres, got {v.shape}")
        if v.size and not np.all(np.isfinite(v)):
            raise ValueError("LocalGraph.vertices: non-finite coordinates")
        n = len(v) if v.size else 0
        e = np.asarray(local.edges)
        if e.size:
            if e.ndim != 2 or e.shape[1] != 2:
                raise ValueError(f"LocalGraph.edges: expected shape (E, 2) vertex index pairs, got {e.shape}")
            if e.min() < 0 or e.max() >= n:
                raise ValueError(f"LocalGraph.edges: vertex index out of range [0, {n}); "
                                 f"got min {e.min()}, max {e.max()}")
        for k, c in enumerate(local.cliques):
            cen = np.asarray(c.centroid, dtype=np.float64).reshape(-1)
            if cen.size != 2 or not np.all(np.isfinite(cen)):
                raise ValueError(f"LocalGraph.cliques[{k}].centroid: expected (2,) finite metres, got {c.centroid!r}")
            for j, o in enumerate(c.objects):
                p = np.asarray(o.position, dtype=np.float64).reshape(-1)
                if p.size < 2 or not np.all(np.isfinite(p[:2])):
                    raise ValueError(f"LocalGraph.cliques[{k}].objects[{j}].position: expected (3,) metres, "
                                     f"got {o.position!r}")
        for j, o in enumerate(getattr(local, "objects", None) or ()):
            p = np.asarray(o.position, dtype=np.float64).reshape(-1)
            if p.size < 2 or not np.all(np.isfinite(p[:2])):
                raise ValueError(f"LocalGraph.objects[{j}].position: expected (3,) metres, got {o.position!r}")
        for k, gh in enumerate(local.ghosts):
            p = np.asarray(gh.position, dtype=np.float64).reshape(-1)
            if p.size != 2 or not np.all(np.isfinite(p)):
                raise ValueError(f"LocalGraph.ghosts[{k}].position: expected (2,) finite metres, got {gh.position!r}")
            if gh.vertex >= n:
                raise ValueError(f"LocalGraph.ghosts[{k}].vertex: index {gh.vertex} out of range [-1, {n})")

    def _smooth(self, nd: Node, xy: np.ndarray) -> None:
        f = 1.0 / (min(nd.count, self.position_smoothing) + 1)
        p = nd.position
        p[0] += (float(xy[0]) - p[0]) * f
        p[1] += (float(xy[1]) - p[1]) * f
        nd.count += 1

    # ------------------------------------------------------------------ vertices
    def _associate_vertices(self, local: LocalGraph) -> list[int]:
        g = self._g
        P = np.asarray(local.vertices, dtype=np.float64).reshape(-1, 2)
        n = len(P)
        clear = np.zeros(n)
        c_in = np.asarray(local.clearance, dtype=np.float64).reshape(-1)[:n]
        clear[: len(c_in)] = c_in
        ids, G = g._vertex_array()
        vmap: list[int] = [-1] * n
        r2 = self.vertex_merge_radius_m ** 2
        moved = False
        if n and ids:
            d2 = _sqdist(P, G)
            j = np.argmin(d2, axis=1)
            ok = d2[np.arange(n), j] <= r2
            m = np.nonzero(ok)[0]
            if len(m):
                # one smoothing step per stored vertex, towards the mean of its local matches
                uniq, inv = np.unique(j[m], return_inverse=True)
                cnt = np.bincount(inv).astype(np.float64)
                mean = np.stack([np.bincount(inv, P[m, 0]), np.bincount(inv, P[m, 1])], 1) / cnt[:, None]
                cmax = np.zeros(len(uniq))
                np.maximum.at(cmax, inv, clear[m])
                nodes, step, root = g._nodes, g.step, g.root
                for u, xy, c in zip(uniq.tolist(), mean.tolist(), cmax.tolist()):
                    nd = nodes[ids[u]]
                    if nd.id != root:
                        self._smooth(nd, xy)
                        moved = True
                        g.region_layer.moved(nd)
                    else:
                        nd.count += 1
                    if c > nd.clearance_m:
                        nd.clearance_m = c
                    nd.last_step = step
                for i, u in zip(m.tolist(), j[m].tolist()):
                    vmap[i] = ids[u]
        new_pos: list[np.ndarray] = []
        new_ids: list[int] = []
        for i in range(n):
            if vmap[i] >= 0:
                continue
            c = float(clear[i])
            if new_pos:
                d2n = np.sum((np.array(new_pos) - P[i]) ** 2, axis=1)
                k = int(np.argmin(d2n))
                if d2n[k] <= r2:
                    vmap[i] = new_ids[k]
                    g._nodes[new_ids[k]].clearance_m = max(g._nodes[new_ids[k]].clearance_m, c)
                    continue
            vid = g.add_vertex(P[i], parent=g.current_vertex, step=g.step, clearance_m=c)
            vmap[i] = vid
            new_pos.append(P[i])
            new_ids.append(vid)
        if moved:
            g.vertices_moved()
        return vmap

    # ------------------------------------------------------------------ cliques
    def _associate_cliques(self, local: LocalGraph) -> None:
        g = self._g
        for c in local.cliques:
            cen = np.asarray(c.centroid, dtype=np.float64).reshape(2)
            hull = None if c.hull is None or len(c.hull) == 0 else np.asarray(c.hull, dtype=np.float64).reshape(-1, 2)
            qid = self._match_clique(cen, hull)
            if qid is None:
                qid = g.add_clique(cen, hull=hull, step=g.step, n_points=int(c.n_points))
            else:
                q = g._nodes[qid]
                self._smooth(q, cen)
                q.n_points = max(q.n_points, int(c.n_points))
                q.last_step = g.step
                # grow the hull only where the new one reaches out past noise level
                if hull is not None and (q.hull is None
                                         or not np.all(_inside_convex(q.hull, hull, self.HULL_SLACK_M))):
                    pts = hull if q.hull is None else np.vstack([q.hull, hull])
                    merged = _ccw_hull(pts)
                    if merged is not None:
                        q.hull = merged
                g.region_layer.moved(q)
                g.cliques_moved()
            for o in c.objects:
                g.object_layer.associate(o, qid, g.step)
        # objects of the window the planner attached to no clique
        attached = {id(o) for c in local.cliques for o in c.objects}
        for o in getattr(local, "objects", None) or ():
            if id(o) not in attached:
                g.object_layer.associate(o, None, g.step)

    def _match_clique(self, cen: np.ndarray, hull: np.ndarray | None) -> int | None:
        g = self._g
        ids, C = g._clique_array()
        if not ids:
            return None
        d = np.sqrt(np.sum((C - cen) ** 2, axis=1))
        k = int(np.argmin(d))
        if d[k] <= self.clique_merge_radius_m:
            return ids[k]
        # centroid inside a stored hull, or a stored centroid inside the new hull
        near = np.nonzero(d <= g.region_layer.govern_max_m + self.clique_merge_radius_m)[0]
        best, best_d = None, math.inf
        for k in near:
            q = g._nodes[ids[k]]
            if (_inside_convex(q.hull, cen[None])[0] or (hull is not None and _inside_convex(hull, C[k][None])[0])) \
                    and d[k] < best_d:
                best, best_d = ids[k], d[k]
        return best

    # ------------------------------------------------------------------ black ghosts
    def _associate_ghosts(self, local: LocalGraph, vmap: list[int]) -> set[int]:
        g = self._g
        nodes = g._nodes
        seen: set[int] = set()
        ghosts = g.ids(NodeType.BLACK_GHOST)
        G = np.array([nodes[i].position for i in ghosts]).reshape(-1, 2)
        for lg in local.ghosts:
            p = np.asarray(lg.position, dtype=np.float64).reshape(2)
            d = np.asarray(lg.direction, dtype=np.float64).reshape(2)
            nrm = float(np.linalg.norm(d))
            d = d / nrm if nrm > 0 else d
            if len(G):
                dd = np.sqrt(np.sum((G - p) ** 2, axis=1))
                k = int(np.argmin(dd))
                if dd[k] <= self.ghost_merge_radius_m and ghosts[k] in nodes:
                    gh = nodes[ghosts[k]]
                    gh.position = p.copy()  # the frontier is where the observed area ends now
                    gh.direction = d
                    gh.last_step = g.step
                    gh.count += 1
                    gh.misses = 0
                    seen.add(gh.id)
                    continue
            if self._explored_at(p) or self._covered(p, d)[0]:
                continue
            v = vmap[lg.vertex] if 0 <= lg.vertex < len(vmap) else g.nearest_vertex(p)
            gid = g.add_ghost(p, vertex=v, direction=d, step=g.step)
            seen.add(gid)
            ghosts.append(gid)
            G = np.vstack([G, p[None]])
        return seen

    def _explored_at(self, p: np.ndarray) -> bool:
        if self._explored:
            E = np.array(self._explored)
            if np.min(np.sum((E - p) ** 2, axis=1)) <= self.ghost_merge_radius_m ** 2:
                return True
        return False

    def _covered(self, p: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Which ghosts ``p (G, 2)`` with directions ``d (G, 2)`` have a stored vertex near
        their probe point (the area beyond them is observed)."""
        p, d = np.atleast_2d(p), np.atleast_2d(d)
        ids, V = self._g._vertex_array()
        if not ids or not len(p):
            return np.zeros(len(p), dtype=bool)
        probe = p + d * self.ghost_probe_m
        d2 = np.min(np.sum((probe[:, None, :] - V[None, :, :]) ** 2, axis=2), axis=1)
        return (d2 <= self.ghost_cover_radius_m ** 2) & np.any(d != 0, axis=1)

    def _prune_ghosts(self, local: LocalGraph, agent_xy: np.ndarray, yaw: float | None, seen: set[int]) -> None:
        g = self._g
        nodes = g._nodes
        ghosts = g.ids(NodeType.BLACK_GHOST)
        if not ghosts:
            return
        L = np.asarray(local.vertices, dtype=np.float64).reshape(-1, 2)
        P = np.array([nodes[i].position for i in ghosts])
        Dir = np.array([nodes[i].direction if nodes[i].direction is not None else np.zeros(2) for i in ghosts])
        near = np.sum((P - agent_xy) ** 2, axis=1) <= self.ghost_reached_radius_m ** 2
        if yaw is not None:  # reached only when facing into the unknown (then it is seen)
            heading = np.array([math.cos(yaw), math.sin(yaw)])
            near &= (Dir @ heading >= 0.0) | ~np.any(Dir != 0, axis=1)
        covered = self._covered(P, Dir)
        in_window = np.zeros(len(ghosts), dtype=bool)
        if len(L):
            in_window = np.min(np.sum((P[:, None, :] - L[None, :, :]) ** 2, axis=2), axis=1) \
                <= self.ghost_cover_radius_m ** 2
        for k, gid in enumerate(ghosts):
            gh = nodes[gid]
            if near[k]:
                gh.n += 1
                g.remove(gid)
            elif covered[k]:
                g.remove(gid)
            elif gid not in seen and in_window[k]:
                gh.misses += 1
                if gh.misses >= self.ghost_miss_updates:
                    g.remove(gid)
