"""The reasoning tree: arrivals at nodes, tree statistics (n_i, N_i, value sums) and path distances"""
from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from revolt.topograph.nodes import TYPE_CODE, NodeType, TreeStats

if TYPE_CHECKING:
    from revolt.topograph.graph import TopoGraph

log = logging.getLogger(__name__)


class ReasoningTree:
    """What the reasoner reads off the graph's tree: arrival counts ``n_i`` (with their rules,
    :meth:`mark_arrival`), subtree sums of ω and ``N_i`` (:meth:`stats`), and path distances.

    State: where the agent is (the vertex whose arrival radius it is inside, the clique of the
    last explicit arrival) and the cached statistics of the graph's last version.
    """

    def __init__(self, graph: TopoGraph, arrival_radius_m: float = 0.5) -> None:
        self._g = graph
        self.arrival_radius_m = float(arrival_radius_m)
        self._at_vertex: int | None = None  # vertex whose arrival radius the agent is inside
        self._last_arrival_clique: int | None = None
        self._stats_cache: tuple[tuple[int, float | None], TreeStats] | None = None

    # ------------------------------------------------------------------ arrivals
    def born_at(self, vertex_id: int) -> None:
        """The agent starts at this vertex (the root): one arrival."""
        self._g._nodes[vertex_id].n = 1
        self._at_vertex = vertex_id

    def mark_arrival(self, node_id: int) -> None:
        """Count one arrival at a node (the agent reached it as a sub-goal).

        * a vertex the agent is already at (counted on entering its arrival radius by
          :meth:`auto_arrival`, or by the previous explicit arrival) is not counted twice;
        * an object also counts one arrival at its clique, unless the previous explicit
          arrival was in the same clique (one visit viewing several objects of a clique is
          one clique arrival);
        * a black ghost is explored: counted, then removed (its count stays in ``N`` of its parent).
        """
        g = self._g
        nd = g.node(node_id)
        if nd.type is NodeType.GREY_GHOST:
            raise ValueError(f"TopoGraph.mark_arrival: node {node_id} is a grey ghost, never a sub-goal")
        g.touch()
        if nd.type is NodeType.VERTEX:
            if self._at_vertex != nd.id:
                nd.n += 1
                self._at_vertex = nd.id
            self._last_arrival_clique = None
        elif nd.type is NodeType.CLIQUE:
            nd.n += 1
            self._at_vertex = None
            self._last_arrival_clique = nd.id
        elif nd.type is NodeType.OBJECT:
            nd.n += 1
            self._at_vertex = None
            if self._last_arrival_clique != nd.parent:
                g._nodes[nd.parent].n += 1
            self._last_arrival_clique = nd.parent
        else:  # black ghost
            nd.n += 1
            self._at_vertex = None
            self._last_arrival_clique = None
            g.remove(nd.id)

    def mark_failure(self, node_id: int) -> None:
        """The agent could not reach this node (reasoners skip nodes that failed often)."""
        self._g.node(node_id).failures += 1
        self._g.touch()

    def clear_arrivals(self) -> None:
        """Zero every arrival and failure count (e.g. a new episode in continuous mode)."""
        for nd in self._g._nodes.values():
            nd.n = nd.absorbed = nd.failures = 0
        self._at_vertex = None
        self._last_arrival_clique = None
        self._g.touch()

    def auto_arrival(self, xy: np.ndarray) -> None:
        """Entering a vertex's arrival radius counts one arrival there (once per entry)."""
        g = self._g
        v = g.nearest_vertex(xy)
        if v is None or float(np.linalg.norm(g._nodes[v].position - xy)) > self.arrival_radius_m:
            self._at_vertex = None
            return
        if v != self._at_vertex:
            g._nodes[v].n += 1
            self._at_vertex = v
            g.touch()

    # ------------------------------------------------------------------ tree statistics
    def stats(self, empty_value: float | None = None) -> TreeStats:
        """Subtree sums of ω, evidence counts and arrival totals ``N_i`` for every tree node.

        Args:
            empty_value: ω given to nodes without evidence (cliques/vertices with no
                objects); ``None`` leaves them out of the sums and counts.
        """
        g = self._g
        key = (g.version, empty_value)
        if self._stats_cache is not None and self._stats_cache[0] == key:
            return self._stats_cache[1]
        order: list[int] = []
        par: list[int] = []
        S: list[float] = []
        K: list[int] = []
        N: list[int] = []
        own: list[float] = []
        nn: list[int] = []
        fail: list[int] = []
        code: list[int] = []
        xy: list[np.ndarray] = []
        nan = float("nan")
        omega = g.values.cached()
        codes = TYPE_CODE
        if g.root is not None:
            stack = [(g.root, -1)]
            nodes = g._nodes
            while stack:
                i, pk = stack.pop()
                k = len(order)
                nd = nodes[i]
                order.append(i)
                par.append(pk)
                w = omega.get(i)
                if w is None and empty_value is not None:
                    w = float(empty_value)
                if w is None:
                    S.append(0.0)
                    K.append(0)
                    own.append(nan)
                else:
                    S.append(w)
                    K.append(1)
                    own.append(w)
                nn.append(nd.n)
                N.append(nd.n + nd.absorbed)
                fail.append(nd.failures)
                code.append(codes[nd.type])
                xy.append(nd.position)
                for c in nd.children:
                    stack.append((c, k))
        for k in range(len(order) - 1, 0, -1):
            p = par[k]
            S[p] += S[k]
            K[p] += K[k]
            N[p] += N[k]
        stats = TreeStats(
            index={i: k for k, i in enumerate(order)}, ids=np.array(order, dtype=np.int64),
            value_sum=np.array(S, dtype=np.float64), evidence=np.array(K, dtype=np.int64),
            arrivals=np.array(N, dtype=np.int64), own_value=np.array(own, dtype=np.float64),
            n=np.array(nn, dtype=np.int64), failures=np.array(fail, dtype=np.int64),
            type_code=np.array(code, dtype=np.int64), xy=np.array(xy, dtype=np.float64).reshape(-1, 2),
        )
        self._stats_cache = (key, stats)
        return stats

    # ------------------------------------------------------------------ distances
    def path_distances(self, position_xy: Sequence[float] | np.ndarray, ids: Sequence[int],
                       mode: str = "euclidean") -> np.ndarray:
        """Distances (metres) from ``position_xy`` to nodes ``ids``.

        ``mode="euclidean"``: straight line. ``mode="graph"``: from the agent to its nearest
        vertex, the shortest path over grey-ghost edges (lengths of the measured offsets)
        to the node's anchor vertex, then straight to the node; never shorter than the
        straight line, and the straight line where the graph does not connect them.
        """
        g = self._g
        pos = np.asarray(position_xy, dtype=np.float64).reshape(-1)[:2]
        ids = list(ids)
        if not ids:
            return np.zeros(0)
        P = np.array([g._nodes[i].position for i in ids])
        eu = np.sqrt(np.sum((P - pos) ** 2, axis=1))
        if mode == "euclidean":
            return eu
        if mode != "graph":
            raise ValueError(f"distance mode must be 'euclidean' or 'graph'; got {mode!r}")
        vids, V = g._vertex_array()
        u, v, w = g.edge_arrays()
        if not vids or not len(u):
            return eu
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        nv = len(vids)
        m = coo_matrix((w, (u, v)), shape=(nv, nv)).tocsr()
        d0 = np.sqrt(np.sum((V - pos) ** 2, axis=1))
        s = int(np.argmin(d0))
        D = dijkstra(m, directed=False, indices=s)
        anchors = [g.anchor_vertex(i) for i in ids]
        rows = np.array([g._vrow[a] if a is not None else s for a in anchors])
        A = V[rows]
        route = d0[s] + D[rows] + np.sqrt(np.sum((P - A) ** 2, axis=1))
        ok = np.isfinite(route) & np.array([a is not None for a in anchors])
        return np.where(ok, np.maximum(eu, np.where(ok, route, 0.0)), eu)

