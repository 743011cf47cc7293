"""The region layer: which cliques each vertex governs, and the region sequences behind nodes"""
from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from revolt.topograph.nodes import Node, NodeType

if TYPE_CHECKING:
    from revolt.topograph.graph import TopoGraph

log = logging.getLogger(__name__)


class RegionLayer:
    """Governing and regions (paper §III-D): each vertex governs its ``governed_cliques`` nearest
    cliques within ``govern_max_m``; a clique's tree parent is its nearest vertex; the regions on
    the tree path from the root to a vertex are the governed object sets of the path's vertices,
    where consecutive sets that share an object are one region and empty sets are skipped.

    State: the vertices and cliques changed since the last governance pass, the region sequence
    per vertex and the vertices whose sequence is stale. Stale ω (a vertex whose governed set
    changed, a ghost whose region sequence changed) is reported to the values layer.
    """

    GOVERN_DRIFT_M = 0.1  # a node that moved this far since the last governance pass is re-checked

    def __init__(self, graph: TopoGraph, governed_cliques: int = 3, govern_max_m: float = 4.0) -> None:
        self._g = graph
        self.governed_cliques = int(governed_cliques)
        self.govern_max_m = float(govern_max_m)
        self._changed_vertices: set[int] = set()
        self._changed_cliques: set[int] = set()
        self._seq: dict[int, tuple[frozenset[int], ...]] = {}
        self._seq_dirty: set[int] = set()

    # ------------------------------------------------------------------ change notices
    def vertex_added(self, vid: int) -> None:
        self._seq_dirty.add(vid)
        self._changed_vertices.add(vid)

    def clique_added(self, qid: int) -> None:
        self._changed_cliques.add(qid)

    def moved(self, nd: Node) -> None:
        """A vertex or clique moved; re-governed at the next pass once it drifted far enough."""
        g = nd.gov_xy
        if g is None or (nd.position[0] - g[0]) ** 2 + (nd.position[1] - g[1]) ** 2 > self.GOVERN_DRIFT_M ** 2:
            (self._changed_vertices if nd.type is NodeType.VERTEX else self._changed_cliques).add(nd.id)

    def objects_changed(self, clique_id: int) -> None:
        """A clique's object set changed: its ω and its governors' ω (and regions) are stale."""
        g = self._g
        g.values.invalidate([clique_id])
        for v in g._nodes[clique_id].governors:
            g.values.invalidate([v])
            self._mark_seq_dirty(v)
        g.touch()

    def invalidate_all(self) -> None:
        """Every region sequence is stale (a new prior vocabulary)."""
        self._seq_dirty.update(self._g._by_type[NodeType.VERTEX])

    def _mark_seq_dirty(self, vertex_id: int) -> None:
        nodes = self._g._nodes
        stack = [vertex_id]
        while stack:
            v = stack.pop()
            if v in self._seq_dirty and v != vertex_id:
                continue
            self._seq_dirty.add(v)
            stack.extend(c for c in nodes[v].children if nodes[c].type is NodeType.VERTEX)

    # ------------------------------------------------------------------ governing
    def vertex_objects(self, nd: Node) -> list[int]:
        """The objects of the cliques a vertex governs."""
        nodes = self._g._nodes
        out: list[int] = []
        for q in nd.governed:
            out.extend(nodes[q].children)
        return out

    def regovern(self) -> None:
        """Re-assign the governed cliques of vertices and the parents of cliques near changes.

        Only vertices and cliques that are new or moved more than ``GOVERN_DRIFT_M`` since
        their last pass (and the vertices near such cliques) are re-checked.
        """
        if not self._changed_vertices and not self._changed_cliques:
            return
        g = self._g
        nodes = g._nodes
        vids, V = g._vertex_array()
        cids, C = g._clique_array()
        changed_v = [v for v in self._changed_vertices if v in nodes]
        changed_c = [c for c in self._changed_cliques if c in nodes]
        if not vids or not cids:
            return  # keep the change marks until there is something to govern
        self._changed_vertices.clear()
        self._changed_cliques.clear()
        for i in changed_v + changed_c:
            nodes[i].gov_xy = nodes[i].position.copy()
        vidx = g._vrow
        cidx = {c: j for j, c in enumerate(cids)}
        redo = np.zeros(len(vids), dtype=bool)
        redo[[vidx[v] for v in changed_v]] = True
        if changed_c:
            cols = [cidx[c] for c in changed_c]
            Dc = np.sqrt(np.sum((V[:, None, :] - C[None, cols, :]) ** 2, axis=2))
            redo |= np.any(Dc <= self.govern_max_m, axis=1)
            for c in changed_c:
                for v in nodes[c].governors:
                    redo[vidx[v]] = True
        rows = np.nonzero(redo)[0]
        k = self.governed_cliques
        if len(rows):
            D = np.sqrt(np.sum((V[rows, None, :] - C[None, :, :]) ** 2, axis=2))  # (R, C)
            order = np.argsort(D, axis=1, kind="stable")[:, :k]
            ok = np.take_along_axis(D, order, axis=1) <= self.govern_max_m
            for r, i in enumerate(rows.tolist()):
                new = tuple(sorted(cids[j] for j, o in zip(order[r].tolist(), ok[r].tolist()) if o))
                nd = nodes[vids[i]]
                if new != nd.governed:
                    for q in set(nd.governed) - set(new):
                        nodes[q].governors.discard(nd.id)
                    for q in set(new) - set(nd.governed):
                        nodes[q].governors.add(nd.id)
                    nd.governed = new
                    g.values.invalidate([nd.id])
                    self._mark_seq_dirty(nd.id)
                    g.touch()
        # clique parents: nearest vertex, for changed cliques and cliques near changed vertices
        redo_c = np.zeros(len(cids), dtype=bool)
        redo_c[[cidx[c] for c in changed_c]] = True
        if changed_v:
            Dv = np.sqrt(np.sum((V[[vidx[v] for v in changed_v], None, :] - C[None, :, :]) ** 2, axis=2))
            redo_c |= np.any(Dv <= self.govern_max_m, axis=0)
        cols = np.nonzero(redo_c)[0]
        if len(cols):
            near = np.argmin(np.sum((C[cols, None, :] - V[None, :, :]) ** 2, axis=2), axis=1)
            for j, vi in zip(cols.tolist(), near.tolist()):
                g._reparent(cids[j], vids[vi])

    # ------------------------------------------------------------------ region sequences
    def sequence(self, node_id: int) -> tuple[frozenset[int], ...]:
        """The regions (object id sets) on the tree path from the root to a node's anchor vertex."""
        v = self._g.anchor_vertex(node_id)
        if v is None:
            return ()
        if v in self._seq_dirty:
            self.refresh_sequences()
        return self._seq.get(v, ())

    def refresh_sequences(self) -> None:
        """Recompute region sequences of stale vertices, top-down; the black ghosts under a vertex
        whose sequence changed are reported stale to the values layer."""
        if not self._seq_dirty:
            return
        g = self._g
        dirty = self._seq_dirty
        self._seq_dirty = set()
        if g.root is None:
            return
        nodes = g._nodes
        queue = [g.root]  # breadth-first over the vertex tree: parents before children
        for v in queue:
            nd = nodes[v]
            kids = [c for c in nd.children if nodes[c].type is NodeType.VERTEX]
            if v in dirty:
                base = self._seq.get(nd.parent, ()) if nd.parent >= 0 else ()
                objs = frozenset(self.vertex_objects(nd))
                if not objs:
                    seq = base
                elif base and base[-1] & objs:
                    seq = base[:-1] + (base[-1] | objs,)
                else:
                    seq = base + (objs,)
                if self._seq.get(v) != seq:
                    self._seq[v] = seq
                    dirty.update(kids)  # their base changed
                    g.values.invalidate(c for c in nd.children if nodes[c].type is NodeType.BLACK_GHOST)
            queue.extend(kids)
