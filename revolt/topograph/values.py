"""Node values ω from the prior, cached per node, and the region sequences behind black ghosts"""
from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import Any

from revolt.topograph.nodes import (
    Node,
    NodeType,
)

log = logging.getLogger(__name__)


class ValuesMixin:
    """Node values ω from the prior, cached per node, and the region sequences behind black ghosts
    (a part of :class:`revolt.topograph.TopoGraph`)."""

    # ------------------------------------------------------------------ values ω
    def refresh_values(self, prior: Any, target: str) -> None:
        """Recompute the ω of nodes whose objects (or region sequence) changed.

        A new prior object or target invalidates every cached value.
        """
        self._regovern()  # graphs built with add_* between updates
        if prior is not self._prior or str(target) != self._target:
            prior.check_target(target)
            self._prior, self._target = prior, str(target)
            self._vocab = frozenset(prior.categories)
            self._memo_object.clear()
            self._memo_objects.clear()
            self._memo_rollout.clear()
            self._dirty.update(i for i, nd in self._nodes.items() if nd.type is not NodeType.GREY_GHOST)
            self._seq_dirty.update(self._by_type[NodeType.VERTEX])
        if self._seq_dirty:
            self._refresh_sequences()
        self.last_recomputed = []
        if not self._dirty:
            return
        for nid in sorted(self._dirty):
            nd = self._nodes.get(nid)
            if nd is None or nd.type is NodeType.GREY_GHOST:
                continue
            self.last_recomputed.append(nid)
            w = self._compute_omega(nd)
            if self._omega.get(nid, "unset") != w:
                self._omega[nid] = w
                self._version += 1
        self._dirty.clear()

    # ------------------------------------------------------------------ per-frontier ω of black ghosts
    @property
    def ghost_values(self) -> dict[int, float]:
        """The per-ghost values set by :meth:`set_ghost_values` (an agent's frontier value)."""
        d = self.__dict__.get("_ghost_pf")
        if d is None:
            d = self.__dict__["_ghost_pf"] = {}
        return d

    def set_ghost_values(self, values: dict[int, float]) -> None:
        """Give black ghosts their own ω (the caller's per-frontier value :math:`P_f`, e.g. an
        agent's ``value``: :class:`revolt.values.prior.PriorFrontierValue`).

        ``values`` maps ghost ids to values in ``[0, 1]`` and replaces the previous mapping
        (ghosts left out fall back to the region value, then the rollout); a ghost whose value
        changed is re-valued at the next :meth:`refresh_values`.
        """
        old = self.ghost_values
        new: dict[int, float] = {}
        for gid, v in values.items():
            nd = self._nodes.get(int(gid))
            if nd is None or nd.type is not NodeType.BLACK_GHOST:
                raise ValueError(f"TopoGraph.set_ghost_values: node {gid} is not a black ghost of the graph")
            v = float(v)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"TopoGraph.set_ghost_values: the value of ghost {gid} must be in [0, 1]; got {v!r}")
            new[int(gid)] = v
        for gid in set(old) | set(new):
            if old.get(gid) != new.get(gid) and gid in self._nodes:
                self._dirty.add(gid)
        self.__dict__["_ghost_pf"] = new

    @property
    def valued(self) -> bool:
        """Whether :meth:`refresh_values` was called (a prior and target are set)."""
        return self._prior is not None

    def omega(self, node_id: int) -> float | None:
        """The cached ω of a node (``None``: no evidence); call :meth:`refresh_values` first."""
        nid = int(node_id)
        if nid in self._dirty or nid not in self._omega:
            if self._prior is None:
                raise RuntimeError("TopoGraph.omega: call refresh_values(prior, target) first")
            self.refresh_values(self._prior, self._target)
        return self._omega.get(nid)

    def _known(self, categories: Iterable[str]) -> tuple[str, ...]:
        out = []
        for c in categories:
            if c in self._vocab:
                out.append(c)
            elif c not in self._warned:
                self._warned.add(c)
                log.warning("object category %r is not in the prior's vocabulary; it carries no value", c)
        return tuple(sorted(out))

    def _set_value(self, cats: tuple[str, ...]) -> float | None:
        if not cats:
            return None
        v = self._memo_objects.get(cats)
        if v is None:
            v = float(self._prior.objects_value(list(cats), self._target))
            self.prior_calls += 1
            self._memo_objects[cats] = v
        return v

    def _vertex_objects(self, nd: Node) -> list[int]:
        out: list[int] = []
        for q in nd.governed:
            out.extend(self._nodes[q].children)
        return out

    def _compute_omega(self, nd: Node) -> float | None:
        if nd.type is NodeType.OBJECT:
            if nd.category not in self._vocab:
                self._known([nd.category])
                return None
            v = self._memo_object.get(nd.category)
            if v is None:
                v = float(self._prior.object_value(nd.category, self._target))
                self.prior_calls += 1
                self._memo_object[nd.category] = v
            return v
        if nd.type is NodeType.CLIQUE:
            return self._set_value(self._known(self._nodes[o].category for o in nd.children))
        if nd.type is NodeType.VERTEX:
            return self._set_value(self._known(self._nodes[o].category for o in self._vertex_objects(nd)))
        if nd.type is NodeType.BLACK_GHOST:
            pf = self.ghost_values.get(nd.id)  # the agent's frontier value, when it has one
            if pf is not None:
                return pf
            seq = self.region_sequence(nd.id)
            here = self._set_value(seq[-1]) if seq and seq[-1] else None  # the region it opens from
            if here is not None:
                return here
            key = tuple(r for r in seq if r)  # no objects there: the rollout of the tree path's regions
            v = self._memo_rollout.get(key)
            if v is None:
                v = float(self._prior.rollout_value([list(r) for r in key], self._target))
                self.prior_calls += 1
                self._memo_rollout[key] = v
            return v
        return None

    def region_sequence(self, node_id: int) -> list[tuple[str, ...]]:
        """The regions met on the tree path from the root to a node's vertex, as category
        tuples (prior-vocabulary categories, sorted); what a ghost's rollout is conditioned on."""
        v = self.anchor_vertex(node_id)
        if v is None:
            return []
        if v in self._seq_dirty:
            self._refresh_sequences()
        seq = self._seq.get(v, ())
        return [self._known(self._nodes[o].category for o in region if o in self._nodes) for region in seq]

    def _refresh_sequences(self) -> None:
        """Recompute region sequences of stale vertices, top-down; stale ghosts get re-valued."""
        dirty = self._seq_dirty
        self._seq_dirty = set()
        if self.root is None:
            return
        nodes = self._nodes
        queue = [self.root]  # breadth-first over the vertex tree: parents before children
        for v in queue:
            nd = nodes[v]
            kids = [c for c in nd.children if nodes[c].type is NodeType.VERTEX]
            if v in dirty:
                base = self._seq.get(nd.parent, ()) if nd.parent >= 0 else ()
                objs = frozenset(self._vertex_objects(nd))
                if not objs:
                    seq = base
                elif base and base[-1] & objs:
                    seq = base[:-1] + (base[-1] | objs,)
                else:
                    seq = base + (objs,)
                if self._seq.get(v) != seq:
                    self._seq[v] = seq
                    dirty.update(kids)  # their base changed
                    for c in nd.children:
                        if nodes[c].type is NodeType.BLACK_GHOST:
                            self._dirty.add(c)
            queue.extend(kids)
