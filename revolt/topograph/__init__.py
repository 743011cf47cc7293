"""``revolt.topograph``: the multi-layer topological graph the reasoner works on (paper §III-D, §III-F, Fig. 5).

The planner hands over a :class:`~revolt.planners.graph_types.LocalGraph` of its
recent window at every update; :class:`TopoGraph` fuses these windows into one
posterior graph of the episode with five node types:

* **vertex**: an observed navigable position (Voronoi vertex). The first vertex is the
  birthplace and roots the tree.
* **clique**: a cluster of obstacle points (a convex hull) with the objects inside it.
* **object**: a detected object, attached to the clique it was first seen in.
* **black ghost**: an unexplored direction leaving a vertex (a frontier); removed once
  it is explored (the agent gets there, or the observed area covers it).
* **grey ghost**: an edge between two vertices; stores their relative offset (as the
  planner measured it inside one window) and is never a sub-goal.

Data association across windows is by position: a local vertex / clique / ghost is the
stored one of its type nearest to it within a merge radius, else a new node; an object
is the stored object of the same category within a radius.

The tree (rooted at the birthplace vertex):

* a new vertex's parent is the vertex the agent is at when the vertex is discovered
  (the stored vertex nearest to the agent; the tree records where each place was
  reached from);
* a clique's parent is its nearest vertex (re-parented when a nearer vertex appears);
* an object's parent is its clique; a black ghost's parent is the vertex it leaves from.

Each vertex *governs* its three nearest cliques (a Voronoi vertex is equidistant from
the three obstacle clusters of its Delaunay triangle).

Node values ω (the inductive bias of the prior, in ``[0, 1]``):

.. math::

    \\omega_o = \\mathrm{object\\_value}(c_o, t), \\qquad
    \\omega_q = \\mathrm{objects\\_value}(\\{c_o : o \\in q\\}, t), \\qquad
    \\omega_v = \\mathrm{objects\\_value}(\\{c_o : o \\in q,\\ q \\in \\mathrm{gov}(v)\\}, t),

    \\omega_g = P_g \\text{ (set)}, \\text{ else } \\mathrm{objects\\_value}(R_k, t), \\text{ else }
        \\mathrm{rollout\\_value}((R_1, \\dots, R_k), t)

for objects ``o`` (category ``c_o``), cliques ``q``, vertices ``v`` and black ghosts
``g``; ``t`` is the target and ``R_1..R_k`` the regions (object sets) met along the
tree path from the root to the ghost's vertex: the governed object sets of the path's
vertices, where consecutive sets that share an object are one region and empty sets
are skipped. A black ghost's ω is the value the caller set for it with
:meth:`TopoGraph.set_ghost_values` (an agent's frontier value, ``value=``: the :math:`P_f` of
the ghost's own frontier), else the value of the last region (the one it opens from), else
(that region has no objects) the rollout; a graph nobody sets ghost values on is the paper-literal
one (``agent=revolt value=none``). A clique or vertex with no (known-category) object has no evidence:
``ω = None``. Values are cached per node and recomputed only when the node's objects
(for ghosts: the region sequence) change, or when the prior or target changes.

Per-node arrival counts ``n_i`` are kept (see :meth:`TopoGraph.mark_arrival`), with
subtree totals ``N_i`` computed by :meth:`TopoGraph.tree_stats`.

All positions are episode-frame metres (:mod:`revolt.types`).

The graph's layers are objects with their own state (:class:`TopoGraph` is the node store and
its tree, and delegates to them): :mod:`~revolt.topograph.objects` (:class:`ObjectLayer`: objects by
category and their association), :mod:`~revolt.topograph.regions` (:class:`RegionLayer`: governing,
region sequences), :mod:`~revolt.topograph.tree` (:class:`ReasoningTree`: arrivals, tree statistics,
path distances), :mod:`~revolt.topograph.values` (:class:`NodeValues`: ω, and the one place an
agent's frontier value plugs in: :meth:`NodeValues.value_frontiers`) and
:mod:`~revolt.topograph.fusion` (:class:`LocalGraphFusion`: fusing local graphs).
:mod:`~revolt.topograph.nodes` has the node types, nodes and tree statistics.
"""
from revolt.topograph.fusion import LocalGraphFusion
from revolt.topograph.graph import TopoGraph
from revolt.topograph.nodes import (
    LEVEL1_TYPES,
    TYPE_CODE,
    Node,
    NodeType,
    TreeStats,
)
from revolt.topograph.objects import ObjectLayer
from revolt.topograph.regions import RegionLayer
from revolt.topograph.tree import ReasoningTree
from revolt.topograph.values import NodeValues

__all__ = ["LEVEL1_TYPES", "TYPE_CODE", "LocalGraphFusion", "Node", "NodeType", "NodeValues", "ObjectLayer",
           "ReasoningTree", "RegionLayer", "TopoGraph", "TreeStats"]
