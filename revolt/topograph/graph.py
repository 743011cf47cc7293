"""The topological graph itself: the node store, its tree structure and building; the layers
that read and keep state on it are collaborators (:mod:`~revolt.topograph.objects`,
:mod:`~revolt.topograph.regions`, :mod:`~revolt.topograph.tree`, :mod:`~revolt.topograph.values`,
:mod:`~revolt.topograph.fusion`)."""
from __future__ import annotations

import logging
import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from revolt.planners.graph_types import Clique, ObservedObject
from revolt.planners.graph_types import LocalGraph
from revolt.topograph.fusion import LocalGraphFusion
from revolt.topograph.nodes import (
    Node,
    NodeType,
    TreeStats,
)
from revolt.topograph.objects import ObjectLayer
from revolt.topograph.regions import RegionLayer
from revolt.topograph.tree import ReasoningTree
from revolt.topograph.values import NodeValues
from revolt.types import Pose2D

log = logging.getLogger(__name__)


class TopoGraph:
    """The episode's multi-layer topological graph and its tree (paper §III-D).

    Typical use by an agent::

        graph = TopoGraph()
        graph.update(local_graph, pose, step)       # after every planner update
        node_id = reasoner.select(graph, pose.xy)   # every few steps
        node = graph.node(node_id)                  # .type, .position, .parent
        ...
        graph.mark_arrival(node_id)                 # the sub-goal was reached
        graph.mark_failure(node_id)                 # ... or could not be reached

    Args:
        vertex_merge_radius_m: a local vertex this close to a stored vertex is that vertex.
        clique_merge_radius_m: a local clique whose centroid is this close to a stored
            clique's centroid (or inside its hull, or whose hull holds the stored centroid)
            is that clique.
        object_merge_radius_m: an observed object this close (floor plane) to a stored
            object of the same category is that object.
        object_attach_radius_m: a new object the planner attached to no clique
            (``LocalGraph.objects``) joins the stored clique nearest to it within this
            distance (centroid), else gets a clique of its own.
        ghost_merge_radius_m: a local ghost this close to a stored black ghost is that ghost.
        governed_cliques: how many nearest cliques a vertex governs (paper: 3).
        govern_max_m: cliques farther than this (centroid distance) are never governed.
        arrival_radius_m: entering this radius of a vertex counts one arrival at it.
        ghost_reached_radius_m: a black ghost the agent comes this close to, facing into
            it (heading within 90 degrees of its direction, when the pose has a yaw), is
            explored: counted as an arrival and removed. A ghost the planner reports again
            within ``ghost_merge_radius_m`` of a removed one is not re-created.
        ghost_probe_m, ghost_cover_radius_m: a black ghost is covered (explored) when a
            stored vertex lies within ``ghost_cover_radius_m`` of the point
            ``ghost_probe_m`` beyond it along its direction.
        ghost_miss_updates: a black ghost inside the planner's current window (a current
            local vertex within ``ghost_cover_radius_m``) that the planner stopped
            reporting for this many updates is explored.
        position_smoothing: positions are running means over at most this many observations.

    A black ghost's ω (module docstring): the value :meth:`set_ghost_values` gave it (an agent's
    frontier value), else the value of the region it opens from, else the rollout.

    The graph is the node store and its tree; each layer is an object with its own state, and the
    graph's methods of the same names delegate to them:

    * :attr:`object_layer` (:class:`~revolt.topograph.objects.ObjectLayer`): objects by category,
      their association across windows;
    * :attr:`region_layer` (:class:`~revolt.topograph.regions.RegionLayer`): governing, the region
      sequences;
    * :attr:`tree` (:class:`~revolt.topograph.tree.ReasoningTree`): arrivals, tree statistics,
      path distances;
    * :attr:`values` (:class:`~revolt.topograph.values.NodeValues`): ω from the prior, and the one
      place an agent's frontier value (``value=``) enters (:meth:`NodeValues.value_frontiers`);
    * :attr:`fusion` (:class:`~revolt.topograph.fusion.LocalGraphFusion`): :meth:`update`.
    """

    def __init__(
        self,
        vertex_merge_radius_m: float = 0.5,
        clique_merge_radius_m: float = 0.75,
        object_merge_radius_m: float = 0.75,
        object_attach_radius_m: float = 1.0,
        ghost_merge_radius_m: float = 0.75,
        governed_cliques: int = 3,
        govern_max_m: float = 4.0,
        arrival_radius_m: float = 0.5,
        ghost_reached_radius_m: float = 0.75,
        ghost_probe_m: float = 1.0,
        ghost_cover_radius_m: float = 0.6,
        ghost_miss_updates: int = 3,
        position_smoothing: int = 10,
    ) -> None:
        for name, v in [
            ("vertex_merge_radius_m", vertex_merge_radius_m), ("clique_merge_radius_m", clique_merge_radius_m),
            ("object_merge_radius_m", object_merge_radius_m), ("object_attach_radius_m", object_attach_radius_m),
            ("ghost_merge_radius_m", ghost_merge_radius_m),
            ("govern_max_m", govern_max_m), ("arrival_radius_m", arrival_radius_m),
            ("ghost_reached_radius_m", ghost_reached_radius_m), ("ghost_probe_m", ghost_probe_m),
            ("ghost_cover_radius_m", ghost_cover_radius_m),
        ]:
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"TopoGraph: {name} must be a finite number >= 0 (metres); got {v!r}")
        for name, iv in [("governed_cliques", governed_cliques), ("ghost_miss_updates", ghost_miss_updates),
                         ("position_smoothing", position_smoothing)]:
            if not (isinstance(iv, int) and iv >= 1):
                raise ValueError(f"TopoGraph: {name} must be an integer >= 1; got {iv!r}")
        self._nodes: dict[int, Node] = {}
        self._by_type: dict[NodeType, dict[int, None]] = {t: {} for t in NodeType}  # ordered sets
        self._grey: dict[tuple[int, int], int] = {}
        self._next_id = 0
        self.root: int | None = None
        #: The vertex nearest to the agent at the last update (where it is "at").
        self.current_vertex: int | None = None
        self.step = 0
        self.updates = 0
        # change tracking
        self._version = 0  # bumps on any change of structure, values or arrivals
        self._vpos_cache: tuple[int, list[int], np.ndarray] | None = None
        self._cpos_cache: tuple[int, list[int], np.ndarray] | None = None
        self._vgeom_version = 0  # bumps when vertex positions or the vertex set change
        self._cgeom_version = 0  # the same for cliques
        self._edge_u: list[int] = []  # grey-ghost edges as dense vertex rows (creation order)
        self._edge_v: list[int] = []
        self._edge_len: list[float] = []
        self._edge_of: dict[int, int] = {}  # grey ghost id -> edge index
        self._vrow: dict[int, int] = {}  # vertex id -> dense row (vertices are never removed)
        self.position_smoothing = int(position_smoothing)
        # the layers, each with its own state
        self.values = NodeValues(self)
        self.object_layer = ObjectLayer(self, object_merge_radius_m, object_attach_radius_m, position_smoothing)
        self.region_layer = RegionLayer(self, governed_cliques, govern_max_m)
        self.tree = ReasoningTree(self, arrival_radius_m)
        self.fusion = LocalGraphFusion(
            self, vertex_merge_radius_m, clique_merge_radius_m, ghost_merge_radius_m, ghost_reached_radius_m,
            ghost_probe_m, ghost_cover_radius_m, ghost_miss_updates, position_smoothing)

    # ------------------------------------------------------------------ change tracking
    @property
    def version(self) -> int:
        """Bumps on any change of structure, values or arrivals (what caches are keyed on)."""
        return self._version

    def touch(self) -> None:
        """Something the reasoner reads changed (the layers call this)."""
        self._version += 1

    def vertices_moved(self) -> None:
        self._vgeom_version += 1

    def cliques_moved(self) -> None:
        self._cgeom_version += 1

    def _positions(self, node_type: NodeType, key: int, cache: tuple[int, list[int], np.ndarray] | None
                   ) -> tuple[int, list[int], np.ndarray]:
        """The ids and ``(n, 2)`` positions of one node type, recomputed when ``key`` (its geometry
        version) moved on from ``cache``'s."""
        if cache is None or cache[0] != key:
            ids = list(self._by_type[node_type])
            cache = (key, ids, np.array([self._nodes[i].position for i in ids]).reshape(-1, 2))
        return cache

    def _vertex_array(self) -> tuple[list[int], np.ndarray]:
        self._vpos_cache = self._positions(NodeType.VERTEX, self._vgeom_version, self._vpos_cache)
        return self._vpos_cache[1], self._vpos_cache[2]

    def _clique_array(self) -> tuple[list[int], np.ndarray]:
        self._cpos_cache = self._positions(NodeType.CLIQUE, self._cgeom_version, self._cpos_cache)
        return self._cpos_cache[1], self._cpos_cache[2]

    def edge_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The grey-ghost edges as dense vertex rows ``u``, ``v`` and lengths (metres)."""
        n = len(self._edge_u)
        return (np.fromiter(self._edge_u, dtype=np.int64, count=n), np.fromiter(self._edge_v, dtype=np.int64, count=n),
                np.fromiter(self._edge_len, dtype=np.float64, count=n))

    # ------------------------------------------------------------------ access
    def node(self, node_id: int) -> Node:
        """The node with id ``node_id`` (``KeyError`` naming it if unknown or removed)."""
        try:
            return self._nodes[int(node_id)]
        except KeyError:
            raise KeyError(f"TopoGraph has no node {node_id!r} (removed or never created)") from None

    def __contains__(self, node_id: object) -> bool:
        return isinstance(node_id, (int, np.integer)) and int(node_id) in self._nodes

    def __len__(self) -> int:
        return len(self._nodes)

    def __iter__(self) -> Iterator[Node]:
        return iter(self._nodes.values())

    def ids(self, *types: NodeType | str) -> list[int]:
        """Ids of the nodes of the given types (all nodes if none given), in creation order."""
        if not types:
            return list(self._nodes)
        out: list[int] = []
        for t in types:
            out.extend(self._by_type[NodeType(t)])
        return out

    def count(self, node_type: NodeType | str) -> int:
        return len(self._by_type[NodeType(node_type)])

    def objects(self, category: str | None = None) -> list[int]:
        """Object node ids, of one category if given (e.g. the target, seen earlier)."""
        return self.object_layer.ids(category)

    def grey_ghost(self, u: int, v: int) -> Node | None:
        """The grey ghost between vertices ``u`` and ``v``, if they are connected."""
        gid = self._grey.get((min(u, v), max(u, v)))
        return None if gid is None else self._nodes[gid]

    def neighbours(self, vertex_id: int) -> list[int]:
        """Vertices connected to ``vertex_id`` by a grey ghost."""
        out = []
        for (a, b) in self._grey:
            if a == vertex_id:
                out.append(b)
            elif b == vertex_id:
                out.append(a)
        return out

    def ancestors(self, node_id: int) -> list[int]:
        """Tree ancestors of a node, nearest first (the root last)."""
        out = []
        p = self.node(node_id).parent
        while p >= 0:
            out.append(p)
            p = self._nodes[p].parent
        return out

    def is_descendant(self, node_id: int, ancestor_id: int) -> bool:
        """``True`` if ``node_id`` is ``ancestor_id`` or lies in its subtree."""
        i = int(node_id)
        while i >= 0:
            if i == ancestor_id:
                return True
            i = self._nodes[i].parent
        return False

    def subtree(self, node_id: int) -> list[int]:
        """The closed subtree of a node (itself first, then its descendants, pre-order)."""
        out, stack = [], [int(node_id)]
        while stack:
            i = stack.pop()
            out.append(i)
            stack.extend(reversed(self._nodes[i].children))
        return out

    def depth(self, node_id: int) -> int:
        return len(self.ancestors(node_id))

    def nearest_vertex(self, xy: Sequence[float] | np.ndarray) -> int | None:
        """The stored vertex nearest to ``xy`` (``None`` if there are no vertices)."""
        ids, pos = self._vertex_array()
        if not ids:
            return None
        d = np.sum((pos - np.asarray(xy, dtype=np.float64)[:2]) ** 2, axis=1)
        return ids[int(np.argmin(d))]

    def anchor_vertex(self, node_id: int) -> int | None:
        """The vertex a node hangs from: itself for vertices, else the nearest vertex ancestor;
        for grey ghosts its first end."""
        nd = self.node(node_id)
        if nd.type is NodeType.GREY_GHOST:
            return nd.ends[0]
        i = nd.id
        while i >= 0 and self._nodes[i].type is not NodeType.VERTEX:
            i = self._nodes[i].parent
        return i if i >= 0 else None

    def as_clique(self, node_id: int) -> Clique:
        """A clique node as a planner :class:`~revolt.planners.graph_types.Clique` (for
        ``planner.next_best_view(clique, pose)``); an object node gives its clique."""
        nd = self.node(node_id)
        if nd.type is NodeType.OBJECT:
            nd = self._nodes[nd.parent]
        if nd.type is not NodeType.CLIQUE:
            raise ValueError(f"TopoGraph.as_clique: node {node_id} is a {nd.type.value}, not a clique or object")
        objs = [
            ObservedObject(
                category=o.category, position=np.array([o.position[0], o.position[1], o.height_m]),
                score=o.score, instance_id=o.instance_id, count=o.count,
            )
            for o in (self._nodes[c] for c in nd.children)
        ]
        hull = nd.hull if nd.hull is not None else nd.position[None, :].copy()
        return Clique(id=nd.id, hull=hull.copy(), centroid=nd.position.copy(), objects=objs, n_points=nd.n_points)

    # ------------------------------------------------------------------ building
    def _new_node(self, node_type: NodeType, xy: np.ndarray, parent: int, step: int, **kw: Any) -> Node:
        nid = self._next_id
        self._next_id += 1
        nd = Node(id=nid, type=node_type, position=np.array(xy, dtype=np.float64).reshape(2), parent=parent,
                  first_step=step, last_step=step, **kw)
        self._nodes[nid] = nd
        self._by_type[node_type][nid] = None
        if parent >= 0:
            self._nodes[parent].children.append(nid)
        if node_type is not NodeType.GREY_GHOST:
            self.values.invalidate([nid])
        self._version += 1
        return nd

    def add_vertex(self, xy: Sequence[float] | np.ndarray, parent: int | None = None, step: int | None = None,
                   clearance_m: float = 0.0) -> int:
        """Add a vertex; the first one is the root. ``parent`` defaults to the current vertex."""
        step = self.step if step is None else int(step)
        if self.root is None:
            nd = self._new_node(NodeType.VERTEX, np.asarray(xy), -1, step, clearance_m=float(clearance_m))
            self.root = nd.id
            self.current_vertex = nd.id
        else:
            p = self.current_vertex if parent is None else int(parent)
            if p is None or p not in self._nodes or self._nodes[p].type is not NodeType.VERTEX:
                raise ValueError(f"TopoGraph.add_vertex: parent {parent!r} is not a vertex of the graph")
            nd = self._new_node(NodeType.VERTEX, np.asarray(xy), p, step, clearance_m=float(clearance_m))
        self.region_layer.vertex_added(nd.id)
        self._vrow[nd.id] = len(self._vrow)
        nd.gov_xy = nd.position.copy()
        self._vgeom_version += 1
        return nd.id

    def add_clique(self, centroid: Sequence[float] | np.ndarray, hull: np.ndarray | None = None,
                   step: int | None = None, n_points: int = 0) -> int:
        """Add a clique; its parent is its nearest vertex (a root vertex must exist)."""
        step = self.step if step is None else int(step)
        c = np.asarray(centroid, dtype=np.float64).reshape(2)
        p = self.nearest_vertex(c)
        if p is None:
            raise ValueError("TopoGraph.add_clique: the graph has no vertex yet (add the root vertex first)")
        h = None if hull is None else np.asarray(hull, dtype=np.float64).reshape(-1, 2).copy()
        nd = self._new_node(NodeType.CLIQUE, c, p, step, hull=h, n_points=int(n_points))
        self.region_layer.clique_added(nd.id)
        nd.gov_xy = nd.position.copy()
        self._cgeom_version += 1
        return nd.id

    def add_object(self, category: str, position: Sequence[float] | np.ndarray, clique: int,
                   step: int | None = None, score: float = 1.0, instance_id: int = -1, count: int = 1) -> int:
        """Add an object to a clique (``position``: ``(2,)`` or ``(3,)`` metres)."""
        step = self.step if step is None else int(step)
        q = self.node(clique)
        if q.type is not NodeType.CLIQUE:
            raise ValueError(f"TopoGraph.add_object: node {clique} is a {q.type.value}, not a clique")
        p = np.asarray(position, dtype=np.float64).reshape(-1)
        nd = self._new_node(NodeType.OBJECT, p[:2], q.id, step, category=str(category), score=float(score),
                            height_m=float(p[2]) if p.size > 2 else 0.0, instance_id=int(instance_id),
                            count=int(count))
        self.object_layer.added(nd)
        self.region_layer.objects_changed(q.id)
        return nd.id

    def add_ghost(self, xy: Sequence[float] | np.ndarray, vertex: int | None = None,
                  direction: Sequence[float] | np.ndarray | None = None, step: int | None = None) -> int:
        """Add a black ghost leaving ``vertex`` (default: the vertex nearest to it)."""
        step = self.step if step is None else int(step)
        p = np.asarray(xy, dtype=np.float64).reshape(2)
        v = self.nearest_vertex(p) if vertex is None else int(vertex)
        if v is None or v not in self._nodes or self._nodes[v].type is not NodeType.VERTEX:
            raise ValueError(f"TopoGraph.add_ghost: vertex {vertex!r} is not a vertex (add a root vertex first)")
        d = np.zeros(2) if direction is None else np.asarray(direction, dtype=np.float64).reshape(2)
        nrm = float(np.linalg.norm(d))
        d = d / nrm if nrm > 0 else d
        nd = self._new_node(NodeType.BLACK_GHOST, p, v, step, direction=d)
        return nd.id

    def connect(self, u: int, v: int, offset: Sequence[float] | np.ndarray | None = None,
                step: int | None = None) -> int:
        """Add (or refresh) the grey ghost between vertices ``u`` and ``v``.

        ``offset`` is the measured position of ``v`` relative to ``u`` (default: from the
        stored positions); repeated measurements are averaged.
        """
        step = self.step if step is None else int(step)
        u, v = int(u), int(v)
        for x in (u, v):
            if self.node(x).type is not NodeType.VERTEX:
                raise ValueError(f"TopoGraph.connect: node {x} is not a vertex")
        if u == v:
            raise ValueError(f"TopoGraph.connect: cannot connect vertex {u} to itself")
        off = (self._nodes[v].position - self._nodes[u].position) if offset is None \
            else np.asarray(offset, dtype=np.float64).reshape(2)
        return self._connect(u, v, off, step)

    def _connect(self, u: int, v: int, off: np.ndarray, step: int) -> int:
        key = (u, v) if u < v else (v, u)
        if u > v:
            off = -off
        gid = self._grey.get(key)
        if gid is None:
            mid = 0.5 * (self._nodes[key[0]].position + self._nodes[key[1]].position)
            nd = self._new_node(NodeType.GREY_GHOST, mid, -1, step, ends=key, offset=off.copy())
            self._grey[key] = nd.id
            self._edge_of[nd.id] = len(self._edge_u)
            self._edge_u.append(self._vrow[key[0]])
            self._edge_v.append(self._vrow[key[1]])
            self._edge_len.append(max(math.hypot(off[0], off[1]), 1e-6))
            return nd.id
        g = self._nodes[gid]
        f = 1.0 / (min(g.count, self.position_smoothing) + 1)
        o = g.offset
        ox = o[0] + (float(off[0]) - o[0]) * f
        oy = o[1] + (float(off[1]) - o[1]) * f
        o[0], o[1] = ox, oy
        g.count += 1
        g.last_step = step
        self._edge_len[self._edge_of[gid]] = max(math.hypot(ox, oy), 1e-6)
        return gid

    def remove(self, node_id: int, explored: bool = True) -> None:
        """Remove a black ghost; its arrivals stay counted in its parent's ``N``.

        ``explored=True``: the direction was explored, so no new ghost is created within
        ``ghost_merge_radius_m`` of it; ``False``: it only went stale (e.g. its frontier moved).
        """
        nd = self.node(node_id)
        if nd.type is not NodeType.BLACK_GHOST:
            raise ValueError(f"TopoGraph.remove: only black ghosts are removed; node {node_id} is a {nd.type.value}")
        par = self._nodes[nd.parent]
        par.children.remove(nd.id)
        par.absorbed += nd.n + nd.absorbed
        if explored:
            self.fusion.explored(nd.position)
        del self._nodes[nd.id]
        del self._by_type[nd.type][nd.id]
        self.values.forget(nd.id)
        self._version += 1

    def _reparent(self, node_id: int, new_parent: int) -> None:
        nd = self._nodes[node_id]
        if nd.parent == new_parent:
            return
        if nd.parent >= 0:
            self._nodes[nd.parent].children.remove(node_id)
        nd.parent = new_parent
        self._nodes[new_parent].children.append(node_id)
        self._version += 1

    # ------------------------------------------------------------------ the layers' entry points
    def update(self, local: LocalGraph, pose: Pose2D | Sequence[float] | np.ndarray, step: int | None = None) -> None:
        """Fuse one planner local graph into the topological graph (:attr:`fusion`).

        Args:
            local: the planner's local graph (episode frame).
            pose: the agent's pose (:class:`~revolt.types.Pose2D` or ``(x, y[, yaw])``), episode frame.
            step: the episode step (default ``local.step``).
        """
        self.fusion.update(local, pose, step)

    def mark_arrival(self, node_id: int) -> None:
        """Count one arrival at a node (:meth:`ReasoningTree.mark_arrival <revolt.topograph.tree.ReasoningTree.mark_arrival>`)."""
        self.tree.mark_arrival(node_id)

    def mark_failure(self, node_id: int) -> None:
        """The agent could not reach this node (reasoners skip nodes that failed often)."""
        self.tree.mark_failure(node_id)

    def clear_arrivals(self) -> None:
        """Zero every arrival and failure count (e.g. a new episode in continuous mode)."""
        self.tree.clear_arrivals()

    def tree_stats(self, empty_value: float | None = None) -> TreeStats:
        """Subtree sums of ω, evidence counts and arrival totals ``N_i`` (:meth:`ReasoningTree.stats`)."""
        return self.tree.stats(empty_value)

    def path_distances(self, position_xy: Sequence[float] | np.ndarray, ids: Sequence[int],
                       mode: str = "euclidean") -> np.ndarray:
        """Distances (metres) from ``position_xy`` to nodes ``ids`` (:meth:`ReasoningTree.path_distances`)."""
        return self.tree.path_distances(position_xy, ids, mode)

    def refresh_values(self, prior: Any, target: str) -> None:
        """Recompute the ω of nodes whose objects (or region sequence) changed (:attr:`values`)."""
        self.values.refresh(prior, target)

    def omega(self, node_id: int) -> float | None:
        """The cached ω of a node (``None``: no evidence); call :meth:`refresh_values` first."""
        return self.values.omega(node_id)

    @property
    def valued(self) -> bool:
        """Whether :meth:`refresh_values` was called (a prior and target are set)."""
        return self.values.valued

    @property
    def ghost_values(self) -> dict[int, float]:
        """The per-ghost values set by :meth:`set_ghost_values` (an agent's frontier value)."""
        return self.values.ghost_values

    def set_ghost_values(self, values: dict[int, float]) -> None:
        """Give black ghosts their own ω (:meth:`NodeValues.set_ghost_values`)."""
        self.values.set_ghost_values(values)

    def region_sequence(self, node_id: int) -> list[tuple[str, ...]]:
        """The regions on the tree path from the root to a node's vertex, as category tuples."""
        return self.values.region_sequence(node_id)

    @property
    def prior_calls(self) -> int:
        """Prior calls made so far (object, objects, rollout), for tests and benchmarks."""
        return self.values.prior_calls

    @property
    def last_recomputed(self) -> list[int]:
        """Ids whose ω the last :meth:`refresh_values` recomputed."""
        return self.values.last_recomputed

    # ------------------------------------------------------------------ debug
    def debug_state(self) -> dict[str, Any]:
        """Arrays for an overlay: node positions by type, tree edges and grey-ghost edges."""
        out: dict[str, Any] = {}
        for t in NodeType:
            ids = self.ids(t)
            out[t.value] = {"ids": ids, "xy": np.array([self._nodes[i].position for i in ids]).reshape(-1, 2)}
        tree = [(self._nodes[nd.parent].position, nd.position) for nd in self._nodes.values() if nd.parent >= 0]
        out["tree_edges"] = np.array(tree).reshape(-1, 2, 2)
        grey = [(self._nodes[a].position, self._nodes[b].position) for (a, b) in self._grey]
        out["grey_edges"] = np.array(grey).reshape(-1, 2, 2)
        out["root"] = self.root
        out["current_vertex"] = self.current_vertex
        return out

    def __repr__(self) -> str:
        parts = ", ".join(f"{t.value}={len(self._by_type[t])}" for t in NodeType)
        return f"TopoGraph({parts}, updates={self.updates})"
