"""The object layer: detected objects by category, and their data association across windows"""
from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from revolt.planners.graph_types import ObservedObject
from revolt.topograph.nodes import Node

if TYPE_CHECKING:
    from revolt.topograph.graph import TopoGraph

log = logging.getLogger(__name__)


class ObjectLayer:
    """The graph's objects: an observed object this close (floor plane) to a stored object of the
    same category is that object (positions and heights are running means, the score the largest
    seen); a new one joins the clique the planner put it in, else the stored clique nearest to it
    within ``object_attach_radius_m``, else a clique of its own.

    State: the object ids per category, in creation order.
    """

    def __init__(self, graph: TopoGraph, object_merge_radius_m: float = 0.75,
                 object_attach_radius_m: float = 1.0, position_smoothing: int = 10) -> None:
        self._g = graph
        self.object_merge_radius_m = float(object_merge_radius_m)
        self.object_attach_radius_m = float(object_attach_radius_m)
        self.position_smoothing = int(position_smoothing)
        self._by_cat: dict[str, list[int]] = {}

    def ids(self, category: str | None = None) -> list[int]:
        """Object node ids, of one category if given (e.g. the target, seen earlier)."""
        if category is None:
            return self._g.ids("object")
        return list(self._by_cat.get(category, ()))

    def categories(self) -> list[str]:
        """The categories with at least one object, in order of first sighting."""
        return [c for c, ids in self._by_cat.items() if ids]

    def added(self, nd: Node) -> None:
        """A new object node."""
        self._by_cat.setdefault(nd.category, []).append(nd.id)

    def associate(self, o: ObservedObject, qid: int | None, step: int) -> int:
        """Fuse an observed object into the stored object of its category nearby, else add
        it to clique ``qid`` (``None``: the nearest clique within ``object_attach_radius_m``,
        else a new clique at the object). Returns the object's id."""
        g = self._g
        nodes = g._nodes
        p = np.asarray(o.position, dtype=np.float64).reshape(-1)
        best, best_d = None, self.object_merge_radius_m
        for oid in self._by_cat.get(o.category, []):
            dd = float(np.linalg.norm(nodes[oid].position - p[:2]))
            if dd <= best_d:
                best, best_d = oid, dd
        if best is None:
            if qid is None:
                cids, C = g._clique_array()
                if cids:
                    d2 = (C[:, 0] - p[0]) ** 2 + (C[:, 1] - p[1]) ** 2
                    k = int(np.argmin(d2))
                    if d2[k] <= self.object_attach_radius_m ** 2:
                        qid = cids[k]
                if qid is None:
                    qid = g.add_clique(p[:2], step=step)
            return g.add_object(o.category, p, qid, step=step, score=float(o.score),
                                instance_id=int(o.instance_id), count=int(o.count))
        nd = nodes[best]
        k = min(nd.count, self.position_smoothing)
        w = max(int(o.count), 1)
        nd.position = nd.position + (p[:2] - nd.position) * w / (k + w)
        if p.size > 2:
            nd.height_m = nd.height_m + (float(p[2]) - nd.height_m) * w / (k + w)
        nd.count += w
        nd.score = max(nd.score, float(o.score))
        nd.last_step = step
        if nd.instance_id < 0:
            nd.instance_id = int(o.instance_id)
        return nd.id
