"""The topological graph's layers as collaborators: each keeps its own state, and a frontier value
plugs in at one place (``graph.values.value_frontiers``)."""
from __future__ import annotations

import numpy as np
import pytest
from reasoner_helpers import TablePrior, clique, local_graph

from revolt.topograph import (
    LocalGraphFusion,
    NodeType,
    NodeValues,
    ObjectLayer,
    ReasoningTree,
    RegionLayer,
    TopoGraph,
)
from revolt.types import Pose2D


class FixedValue:
    """A frontier value in the :mod:`revolt.values` sense: ``value(points, directions)`` gives
    one P_f per frontier; here P_f = 0.1 + 0.2 * x (x the frontier's x in metres), so a wrong
    pairing of ghosts and frontiers shows."""

    def __init__(self) -> None:
        self.calls = 0

    def value(self, points: np.ndarray, directions: np.ndarray) -> np.ndarray:
        self.calls += 1
        assert points.shape == directions.shape == (len(points), 2)
        return 0.1 + 0.2 * points[:, 0]


def two_room_graph() -> TopoGraph:
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0], [2.0, 0.0]], edges=[[0, 1]],
                         cliques=[clique(0.5, 1.0, ("sink", 0.5, 1.1)), clique(2.5, 1.0, ("sofa", 2.5, 1.1))],
                         ghosts=[(3.0, 0.0, 1, 1.0, 0.0), (0.0, 2.0, 0, 0.0, 1.0)]),
             Pose2D(0.0, 0.0, 0.0), step=0)
    return g


def test_the_graph_is_made_of_layer_objects_sharing_one_node_store():
    g = two_room_graph()
    assert isinstance(g.object_layer, ObjectLayer) and isinstance(g.region_layer, RegionLayer)
    assert isinstance(g.tree, ReasoningTree) and isinstance(g.values, NodeValues)
    assert isinstance(g.fusion, LocalGraphFusion)
    # the object layer's own index, the graph's objects() reads it
    (sink,) = g.object_layer.ids("sink")
    assert g.node(sink).category == "sink" and g.objects("sink") == [sink]
    assert g.object_layer.categories() == ["sink", "sofa"]
    # the region layer: the root vertex governs both cliques; its region holds both objects
    root = g.root
    assert len(g.node(root).governed) == 2
    assert sorted(g.region_layer.vertex_objects(g.node(root))) == sorted(g.objects())
    # two graphs never share layer state
    h = TopoGraph()
    assert h.object_layer.ids("sink") == [] and h.values.ghost_values == {}


def test_value_frontiers_gives_each_ghost_the_value_of_the_frontier_it_stands_at():
    g = two_room_graph()
    east, north = g.ids(NodeType.BLACK_GHOST)
    v = FixedValue()
    # frontiers listed in the other order than the ghosts, plus one no ghost stands at
    pts = np.array([[0.0, 2.0], [7.0, 7.0], [3.0, 0.0]])
    dirs = np.array([[0.0, 1.0], [1.0, 0.0], [1.0, 0.0]])
    got = g.values.value_frontiers(v, pts, dirs)
    assert v.calls == 1
    assert got == {east: pytest.approx(0.7), north: pytest.approx(0.1)}
    g.refresh_values(TablePrior({"sink": 0.7, "sofa": 0.2}), "toilet")
    assert g.omega(east) == pytest.approx(0.7) and g.omega(north) == pytest.approx(0.1)
    # a frontier value out of [0, 1] or not finite is clipped (nan: no evidence, 0)
    bad = FixedValue()
    bad.value = lambda p, d: np.array([np.nan, 5.0, -1.0])  # type: ignore[method-assign]
    got = g.values.value_frontiers(bad, pts, dirs)
    assert got == {north: 0.0, east: 0.0}
    # a ghost no frontier stands at falls back to its region's value (sink + sofa here)
    g.values.value_frontiers(v, pts[:1], dirs[:1])
    assert g.ghost_values == {north: pytest.approx(0.1)}
    assert g.omega(east) == pytest.approx(TablePrior({"sink": 0.7, "sofa": 0.2}).objects_value(
        ["sink", "sofa"], "toilet"))
    # one value per frontier, else a one-line error naming the value
    short = FixedValue()
    short.value = lambda p, d: np.zeros(len(p) + 1)  # type: ignore[method-assign]
    with pytest.raises(ValueError, match=r"FixedValue\.value: expected 3 values"):
        g.values.value_frontiers(short, pts, dirs)


def test_no_ghosts_or_no_frontiers_never_call_the_value():
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0]]), Pose2D(0.0, 0.0, 0.0))
    v = FixedValue()
    assert g.values.value_frontiers(v, np.array([[1.0, 1.0]]), np.array([[1.0, 0.0]])) == {}
    g2 = two_room_graph()
    assert g2.values.value_frontiers(v, np.zeros((0, 2)), np.zeros((0, 2))) == {}
    assert v.calls == 0


def test_the_tree_owns_the_arrival_state_and_the_statistics_follow_it():
    g = two_room_graph()
    root = g.root
    (v1,) = [i for i in g.ids(NodeType.VERTEX) if i != root]
    st = g.tree.stats()
    assert st.arrivals[st.index[root]] == 1  # born there
    g.tree.mark_arrival(v1)
    g.mark_arrival(v1)  # already there: the tree remembers, once
    st = g.tree_stats()
    assert g.node(v1).n == 1 and st.arrivals[st.index[root]] == 2
    east = g.ids(NodeType.BLACK_GHOST)[0]
    g.mark_arrival(east)  # a ghost reached is explored: removed, its arrival absorbed by its vertex
    assert east not in g and g.tree_stats().arrivals[g.tree_stats().index[root]] == 3
    g.clear_arrivals()
    assert int(g.tree_stats().arrivals.sum()) == 0


def test_a_removed_explored_ghost_is_remembered_by_fusion_not_re_created():
    g = two_room_graph()
    east = g.ids(NodeType.BLACK_GHOST)[0]
    g.remove(east)  # explored
    g.update(local_graph([[2.0, 0.0]], ghosts=[(3.1, 0.0, 0, 1.0, 0.0)]), Pose2D(0.2, 0.0, 0.0), step=1)
    assert all(np.linalg.norm(g.node(i).position - [3.1, 0.0]) > 0.5 for i in g.ids(NodeType.BLACK_GHOST))
