"""The values layer: node values ω from the prior, cached per node, and each black ghost's value
from the agent's frontier value (``value=``) — the one place a value model plugs into the graph."""
from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from revolt.topograph.nodes import Node, NodeType

if TYPE_CHECKING:
    from revolt.topograph.graph import TopoGraph

log = logging.getLogger(__name__)


def position_key(xy: Any) -> tuple[int, int]:
    """A point rounded to the millimetre: how a black ghost is matched to the frontier it stands at."""
    return int(round(float(xy[0]) * 1000)), int(round(float(xy[1]) * 1000))


class NodeValues:
    """ω of every node (the module docstring of :mod:`revolt.topograph`), with its own cache.

    State: the prior and target the values were computed for, the cached ω per node, the nodes
    whose ω is stale, memos of prior calls, and the per-ghost values an agent's frontier value set
    (:meth:`set_ghost_values`, :meth:`value_frontiers`). The graph tells it which nodes changed
    (:meth:`invalidate`, :meth:`forget`); the region layer gives the region sequences.
    """

    def __init__(self, graph: TopoGraph) -> None:
        self._g = graph
        self.prior: Any = None
        self.target: str | None = None
        self._vocab: frozenset[str] = frozenset()
        self._omega: dict[int, float | None] = {}
        self._dirty: set[int] = set()
        self._ghost_pf: dict[int, float] = {}
        self._memo_object: dict[str, float] = {}
        self._memo_objects: dict[tuple[str, ...], float] = {}
        self._memo_rollout: dict[tuple[tuple[str, ...], ...], float] = {}
        self._warned: set[str] = set()
        #: Prior calls made so far (object, objects, rollout), for tests and benchmarks.
        self.prior_calls = 0
        #: Ids whose ω the last :meth:`refresh` recomputed.
        self.last_recomputed: list[int] = []

    # ------------------------------------------------------------------ change notices
    def invalidate(self, ids: Iterable[int]) -> None:
        """These nodes' ω are stale (recomputed at the next :meth:`refresh`)."""
        self._dirty.update(ids)

    def forget(self, node_id: int) -> None:
        """A node left the graph."""
        self._omega.pop(node_id, None)
        self._dirty.discard(node_id)

    # ------------------------------------------------------------------ ω
    @property
    def valued(self) -> bool:
        """Whether :meth:`refresh` was called (a prior and target are set)."""
        return self.prior is not None

    def refresh(self, prior: Any, target: str) -> None:
        """Recompute the ω of nodes whose objects (or region sequence) changed.

        A new prior object or target invalidates every cached value.
        """
        g = self._g
        g.region_layer.regovern()  # graphs built with add_* between updates
        if prior is not self.prior or str(target) != self.target:
            prior.check_target(target)
            self.prior, self.target = prior, str(target)
            self._vocab = frozenset(prior.categories)
            self._memo_object.clear()
            self._memo_objects.clear()
            self._memo_rollout.clear()
            self._dirty.update(i for i, nd in g._nodes.items() if nd.type is not NodeType.GREY_GHOST)
            g.region_layer.invalidate_all()
        g.region_layer.refresh_sequences()  # ghosts whose region sequence changed become stale
        self.last_recomputed = []
        if not self._dirty:
            return
        for nid in sorted(self._dirty):
            nd = g._nodes.get(nid)
            if nd is None or nd.type is NodeType.GREY_GHOST:
                continue
            self.last_recomputed.append(nid)
            w = self._compute(nd)
            if self._omega.get(nid, "unset") != w:
                self._omega[nid] = w
                g.touch()
        self._dirty.clear()

    def omega(self, node_id: int) -> float | None:
        """The cached ω of a node (``None``: no evidence); :meth:`refresh` first."""
        nid = int(node_id)
        if nid in self._dirty or nid not in self._omega:
            if self.prior is None:
                raise RuntimeError("TopoGraph.omega: call refresh_values(prior, target) first")
            self.refresh(self.prior, self.target)
        return self._omega.get(nid)

    def cached(self) -> dict[int, float | None]:
        """The cached ω by node id (what the tree statistics sum; stale entries included)."""
        return self._omega

    # ------------------------------------------------------------------ the agent's frontier value
    @property
    def ghost_values(self) -> dict[int, float]:
        """The per-ghost values set by :meth:`set_ghost_values` (an agent's frontier value)."""
        return self._ghost_pf

    def set_ghost_values(self, values: dict[int, float]) -> None:
        """Give black ghosts their own ω (the caller's per-frontier value :math:`P_f`).

        ``values`` maps ghost ids to values in ``[0, 1]`` and replaces the previous mapping
        (ghosts left out fall back to the region value, then the rollout); a ghost whose value
        changed is re-valued at the next :meth:`refresh`.
        """
        nodes = self._g._nodes
        old = self._ghost_pf
        new: dict[int, float] = {}
        for gid, v in values.items():
            nd = nodes.get(int(gid))
            if nd is None or nd.type is not NodeType.BLACK_GHOST:
                raise ValueError(f"TopoGraph.set_ghost_values: node {gid} is not a black ghost of the graph")
            v = float(v)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"TopoGraph.set_ghost_values: the value of ghost {gid} must be in [0, 1]; got {v!r}")
            new[int(gid)] = v
        for gid in set(old) | set(new):
            if old.get(gid) != new.get(gid) and gid in nodes:
                self._dirty.add(gid)
        self._ghost_pf = new

    def value_frontiers(self, value: Any, points: np.ndarray, directions: np.ndarray) -> dict[int, float]:
        """Each black ghost standing at one of the frontier ``points`` ``(F, 2)`` (to the millimetre)
        takes that frontier's :math:`P_f` from ``value`` (a :mod:`revolt.values` frontier value:
        ``value.value(points, directions)``); the other ghosts fall back to their region value. This is
        where an agent's ``value=`` enters the graph. Returns the values set."""
        gids = self._g.ids(NodeType.BLACK_GHOST)
        values: dict[int, float] = {}
        xy = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if gids and len(xy):
            dirs = np.asarray(directions, dtype=np.float64).reshape(-1, 2)
            p = np.asarray(value.value(xy, dirs), dtype=np.float64).reshape(-1)
            if p.shape != (len(xy),):
                raise ValueError(f"{type(value).__name__}.value: expected {len(xy)} values (one per frontier), "
                                 f"got shape {p.shape}")
            p = np.clip(np.where(np.isfinite(p), p, 0.0), 0.0, 1.0)
            by_key = {position_key(q): float(v) for q, v in zip(xy, p)}
            nodes = self._g._nodes
            for gid in gids:
                v = by_key.get(position_key(nodes[gid].position))
                if v is not None:
                    values[gid] = v
        self.set_ghost_values(values)
        return values

    # ------------------------------------------------------------------ computing ω
    def known(self, categories: Iterable[str]) -> tuple[str, ...]:
        """The prior-vocabulary categories among ``categories``, sorted (others warned once)."""
        out = []
        for c in categories:
            if c in self._vocab:
                out.append(c)
            elif c not in self._warned:
                self._warned.add(c)
                log.warning("object category %r is not in the prior's vocabulary; it carries no value", c)
        return tuple(sorted(out))

    def region_sequence(self, node_id: int) -> list[tuple[str, ...]]:
        """The regions met on the tree path from the root to a node's vertex, as category
        tuples (prior-vocabulary categories, sorted); what a ghost's rollout is conditioned on."""
        nodes = self._g._nodes
        return [self.known(nodes[o].category for o in region if o in nodes)
                for region in self._g.region_layer.sequence(node_id)]

    def _set_value(self, cats: tuple[str, ...]) -> float | None:
        if not cats:
            return None
        v = self._memo_objects.get(cats)
        if v is None:
            v = float(self.prior.objects_value(list(cats), self.target))
            self.prior_calls += 1
            self._memo_objects[cats] = v
        return v

    def _compute(self, nd: Node) -> float | None:
        nodes = self._g._nodes
        if nd.type is NodeType.OBJECT:
            if nd.category not in self._vocab:
                self.known([nd.category])
                return None
            v = self._memo_object.get(nd.category)
            if v is None:
                v = float(self.prior.object_value(nd.category, self.target))
                self.prior_calls += 1
                self._memo_object[nd.category] = v
            return v
        if nd.type is NodeType.CLIQUE:
            return self._set_value(self.known(nodes[o].category for o in nd.children))
        if nd.type is NodeType.VERTEX:
            return self._set_value(self.known(nodes[o].category
                                              for o in self._g.region_layer.vertex_objects(nd)))
        if nd.type is NodeType.BLACK_GHOST:
            pf = self._ghost_pf.get(nd.id)  # the agent's frontier value, when it has one
            if pf is not None:
                return pf
            seq = self.region_sequence(nd.id)
            here = self._set_value(seq[-1]) if seq and seq[-1] else None  # the region it opens from
            if here is not None:
                return here
            key = tuple(r for r in seq if r)  # no objects there: the rollout of the tree path's regions
            v = self._memo_rollout.get(key)
            if v is None:
                v = float(self.prior.rollout_value([list(r) for r in key], self.target))
                self.prior_calls += 1
                self._memo_rollout[key] = v
            return v
        return None
