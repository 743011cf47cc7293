"""TopoGraph: online fusion of local graphs, the tree, governance, ω caching, ghosts."""
from __future__ import annotations

import math

import numpy as np
import pytest
from reasoner_helpers import TablePrior, clique, local_graph, square

from revolt.planners.graph_types import Clique
from revolt.topograph import NodeType, TopoGraph
from revolt.types import Pose2D

PRIOR_TABLE = {"sink": 0.7, "towel": 0.6, "counter": 0.1, "sofa": 0.2, "bed": 0.15}


def prior(**kw) -> TablePrior:
    return TablePrior(PRIOR_TABLE, **kw)


def test_root_is_birthplace_and_vertices_hang_from_the_vertex_they_were_found_from():
    g = TopoGraph()
    g.update(local_graph([[0.1, 0.0], [2.0, 0.0]], edges=[[0, 1]]), Pose2D(0.0, 0.0, 0.0), step=0)
    assert g.count(NodeType.VERTEX) == 2
    root = g.root
    assert np.allclose(g.node(root).position, [0.0, 0.0])  # the birthplace, not the local vertex
    assert g.node(root).n == 1  # born there
    (v1,) = [v for v in g.ids(NodeType.VERTEX) if v != root]
    assert g.node(v1).parent == root
    grey = g.grey_ghost(root, v1)
    assert grey is not None and grey.type is NodeType.GREY_GHOST
    assert np.allclose(grey.offset, [1.9, 0.0])  # the offset measured inside the window
    # the agent walks to v1: one arrival; a vertex found from there hangs from v1
    g.update(local_graph([[2.05, 0.0], [4.0, 0.0]], edges=[[0, 1]]), Pose2D(2.0, 0.0, 0.0), step=5)
    assert g.count(NodeType.VERTEX) == 3
    assert g.node(v1).n == 1
    (v2,) = [v for v in g.ids(NodeType.VERTEX) if v not in (root, v1)]
    assert g.node(v2).parent == v1
    assert g.ancestors(v2) == [v1, root]
    assert g.current_vertex == v1
    # staying inside v1's arrival radius does not count again
    g.update(local_graph([[2.0, 0.0]]), Pose2D(2.1, 0.0, 0.0), step=6)
    assert g.node(v1).n == 1
    g.mark_arrival(v1)  # the agent also reports reaching it: still one arrival for this stay
    assert g.node(v1).n == 1


def test_re_observed_vertices_cliques_and_objects_are_merged_not_duplicated():
    g = TopoGraph()
    first = local_graph(
        [[0.0, 0.0], [1.5, 0.0]], edges=[[0, 1]],
        cliques=[clique(1.0, 1.0, ("sink", 1.0, 1.1)), clique(4.0, 1.0)],
    )
    g.update(first, Pose2D(0.0, 0.0, 0.0), step=0)
    counts = {t: g.count(t) for t in NodeType}
    assert counts[NodeType.CLIQUE] == 2 and counts[NodeType.OBJECT] == 1
    # the same things seen again from another window, shifted by noise
    again = local_graph(
        [[0.15, 0.1], [1.7, -0.1]], edges=[[1, 0]],
        cliques=[clique(1.2, 0.9, ("sink", 1.25, 1.0)), clique(4.1, 1.2)],
        step=3,
    )
    g.update(again, Pose2D(0.0, 0.0, 0.0), step=3)
    assert {t: g.count(t) for t in NodeType} == counts
    (sink,) = g.objects("sink")
    assert g.node(sink).count == 2
    assert np.allclose(g.node(sink).position, [1.125, 1.05])  # running mean
    # a different category at the same place is another object; a far clique is new
    g.update(local_graph([[0.0, 0.0]], cliques=[clique(1.0, 1.0, ("towel", 1.0, 1.1)), clique(8.0, 8.0)]),
             Pose2D(0.0, 0.0, 0.0), step=4)
    assert g.count(NodeType.OBJECT) == 2
    assert g.count(NodeType.CLIQUE) == 3
    assert g.node(g.objects("towel")[0]).parent == g.node(sink).parent


def test_clique_whose_centroid_lies_in_a_stored_hull_is_merged_and_hulls_grow():
    g = TopoGraph(clique_merge_radius_m=0.5)
    big = Clique(id=0, hull=square(2.0, 2.0, 1.0), centroid=np.array([2.0, 2.0]), n_points=80)
    g.update(local_graph([[0.0, 0.0]], cliques=[big]), Pose2D(0.0, 0.0, 0.0))
    part = Clique(id=0, hull=square(2.8, 2.0, 0.6), centroid=np.array([2.8, 2.0]), n_points=30)
    g.update(local_graph([[0.0, 0.0]], cliques=[part]), Pose2D(0.0, 0.0, 0.0))
    assert g.count(NodeType.CLIQUE) == 1
    (q,) = g.ids(NodeType.CLIQUE)
    hull = g.node(q).hull
    assert hull[:, 0].max() == pytest.approx(3.4)  # the union of both hulls
    assert hull[:, 0].min() == pytest.approx(1.0)


def test_each_vertex_governs_its_three_nearest_cliques():
    g = TopoGraph(govern_max_m=10.0)
    cliques = [clique(float(d), 0.0, (c, float(d), 0.0)) for d, c in
               zip([1, 2, 3, 4, 5], ["sink", "towel", "counter", "sofa", "bed"])]
    g.update(local_graph([[0.0, 0.0]], cliques=cliques), Pose2D(0.0, 0.0, 0.0))
    root = g.node(g.root)
    by_cat = {g.node(g.node(q).children[0]).category: q for q in g.ids(NodeType.CLIQUE)}
    assert set(root.governed) == {by_cat["sink"], by_cat["towel"], by_cat["counter"]}
    p = prior()
    g.refresh_values(p, "toilet")
    assert g.omega(g.root) == pytest.approx(np.mean([0.7, 0.6, 0.1]))  # region value of governed objects
    assert g.omega(by_cat["bed"]) == pytest.approx(0.15)  # a clique: its own objects
    assert g.omega(g.objects("bed")[0]) == pytest.approx(0.15)  # an object: object value
    # govern_max_m bounds governance
    g2 = TopoGraph(govern_max_m=2.5)
    g2.update(local_graph([[0.0, 0.0]], cliques=cliques), Pose2D(0.0, 0.0, 0.0))
    assert len(g2.node(g2.root).governed) == 2


def test_cliques_hang_from_their_nearest_vertex_and_move_to_a_nearer_one():
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0]], cliques=[clique(3.0, 0.0, ("sink", 3.0, 0.0))]), Pose2D(0.0, 0.0, 0.0))
    (q,) = g.ids(NodeType.CLIQUE)
    assert g.node(q).parent == g.root
    g.update(local_graph([[0.0, 0.0], [2.5, 0.5]], edges=[[0, 1]]), Pose2D(0.0, 0.0, 0.0))
    v = g.nearest_vertex([2.5, 0.5])
    assert v != g.root and g.node(q).parent == v
    assert g.node(g.objects("sink")[0]).parent == q
    assert q in g.node(v).children and q not in g.node(g.root).children


def test_values_are_cached_and_recomputed_only_when_objects_change():
    g = TopoGraph(govern_max_m=3.0)
    g.update(local_graph([[0.0, 0.0], [6.0, 0.0]], edges=[[0, 1]],
                         cliques=[clique(1.0, 0.0, ("sink", 1.0, 0.0)), clique(7.0, 0.0, ("sofa", 7.0, 0.0))],
                         ghosts=[(8.0, 0.0, 1, 1.0, 0.0)]),
             Pose2D(0.0, 0.0, 0.0))
    p = prior()
    g.refresh_values(p, "toilet")
    first = len(p.calls)
    assert first > 0
    values = {i: g.omega(i) for i in g.ids(NodeType.VERTEX, NodeType.CLIQUE, NodeType.OBJECT, NodeType.BLACK_GHOST)}
    g.refresh_values(p, "toilet")
    assert g.last_recomputed == []
    g.update(local_graph([[0.0, 0.0]]), Pose2D(0.0, 0.0, 0.0))  # nothing new
    g.refresh_values(p, "toilet")
    assert g.last_recomputed == []
    assert len(p.calls) == first  # nothing recomputed
    # a new object in the far clique changes that clique, its governor and the ghost beyond it
    q_far = g.node(g.objects("sofa")[0]).parent
    v_far = g.nearest_vertex([6.0, 0.0])
    (ghost,) = g.ids(NodeType.BLACK_GHOST)
    g.update(local_graph([[6.0, 0.0]], cliques=[clique(7.0, 0.0, ("counter", 7.1, 0.2))]), Pose2D(6.0, 0.0, 0.0))
    g.refresh_values(p, "toilet")
    (counter,) = g.objects("counter")
    assert sorted(g.last_recomputed) == sorted([q_far, v_far, ghost, counter])
    new_calls = p.calls[first:]
    assert ("objects", ("counter", "sofa")) in new_calls
    assert ("object", "counter") in new_calls
    assert all(c[0] != "objects" or c[1] != ("sink",) for c in new_calls)  # the near clique was left alone
    assert g.omega(q_far) == pytest.approx(np.mean([0.2, 0.1]))
    for i, w in values.items():
        if i not in (q_far, g.nearest_vertex([6.0, 0.0])) and g.node(i).type is not NodeType.BLACK_GHOST:
            assert g.omega(i) == w
    # another prior (or target) invalidates everything
    p2 = prior()
    g.refresh_values(p2, "toilet")
    assert ("objects", ("sink",)) in p2.calls


def test_black_ghost_value_is_the_value_of_the_region_it_opens_from():
    p = prior(rollouts={("counter",): 0.05, ("sink",): 0.9})
    g = TopoGraph(govern_max_m=2.0)
    g.update(local_graph([[0.0, 0.0], [5.0, 0.0]], edges=[[0, 1]],
                         cliques=[clique(1.0, 0.0, ("sink", 1.0, 0.0))]), Pose2D(0.0, 0.0, 0.0))
    g.update(local_graph([[5.0, 0.0], [9.0, 0.0]], edges=[[0, 1]],
                         cliques=[clique(6.0, 0.0, ("counter", 6.0, 0.0))],
                         ghosts=[(10.0, 0.0, 1, 1.0, 0.0)]), Pose2D(5.0, 0.0, 0.0))
    (ghost,) = g.ids(NodeType.BLACK_GHOST)
    far = g.node(ghost).parent
    assert g.ancestors(ghost) == [far, g.nearest_vertex([5.0, 0.0]), g.root]
    g.refresh_values(p, "toilet")
    # regions along the path: root's (sink), then (counter) around x = 5; x = 9 governs nothing
    assert g.region_sequence(ghost) == [("sink",), ("counter",)]
    # the value of the objects of the last region (the one the ghost opens from), no rollout
    assert g.omega(ghost) == pytest.approx(PRIOR_TABLE["counter"])
    assert not any(c[0] == "rollout" for c in p.calls)


def test_a_ghost_whose_region_has_no_objects_takes_the_rollout_and_a_set_value_wins():
    p = prior(rollouts={("counter",): 0.05, ("sink",): 0.9})
    g = TopoGraph(govern_max_m=2.0)
    g.update(local_graph([[0.0, 0.0]], ghosts=[(1.0, 0.0, 0, 1.0, 0.0)]), Pose2D(0.0, 0.0, 0.0))
    g.refresh_values(p, "toilet")
    (ghost,) = g.ids(NodeType.BLACK_GHOST)
    assert g.omega(ghost) == pytest.approx(0.4)  # the rollout of the (empty) path: the prior's default
    g.set_ghost_values({ghost: 0.7})  # an agent's frontier value
    assert g.omega(ghost) == pytest.approx(0.7)
    with pytest.raises(TypeError, match="ghost_value"):  # the mode flag is gone (value= picks the source)
        TopoGraph(ghost_value="region")


def test_a_ghost_removed_as_stale_does_not_block_new_ghosts_there():
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0]], ghosts=[(2.0, 0.0, 0, 1.0, 0.0), (0.0, 2.0, 0, 0.0, 1.0)]),
             Pose2D(0.0, 0.0, 0.0))
    east, north = g.ids(NodeType.BLACK_GHOST)
    g.remove(east, explored=False)
    g.remove(north)
    g.update(local_graph([[0.0, 0.0]], ghosts=[(2.1, 0.0, 0, 1.0, 0.0), (0.0, 2.1, 0, 0.0, 1.0)]),
             Pose2D(0.0, 0.0, 0.0))
    (again,) = g.ids(NodeType.BLACK_GHOST)
    assert np.allclose(g.node(again).position, [2.1, 0.0])


def test_regions_sharing_an_object_are_one_region():
    g = TopoGraph(govern_max_m=2.0)
    g.update(local_graph([[0.0, 0.0], [1.5, 0.0]], edges=[[0, 1]],
                         cliques=[clique(0.75, 1.0, ("sink", 0.75, 1.0)), clique(2.5, 0.0, ("towel", 2.5, 0.0))],
                         ghosts=[(3.0, -1.0, 1, 0.0, -1.0)]), Pose2D(0.0, 0.0, 0.0))
    g.update(local_graph([[1.5, 0.0]]), Pose2D(1.5, 0.0, 0.0))
    (ghost,) = g.ids(NodeType.BLACK_GHOST)
    g.refresh_values(prior(), "toilet")
    assert g.region_sequence(ghost) == [("sink", "towel")]


def test_black_ghosts_are_removed_once_explored():
    g = TopoGraph(ghost_miss_updates=2)
    g.update(local_graph([[0.0, 0.0], [2.0, 0.0]], edges=[[0, 1]],
                         ghosts=[(3.0, 0.0, 1, 1.0, 0.0), (0.0, 3.0, 0, 0.0, 1.0), (-3.0, 0.0, 0, -1.0, 0.0),
                                 (0.0, -3.0, 0, 0.0, -1.0)]),
             Pose2D(0.0, 0.0, 0.0))
    assert g.count(NodeType.BLACK_GHOST) == 4
    east, north, west, south = g.ids(NodeType.BLACK_GHOST)
    root = g.root
    # 1. the agent reaches a ghost as a sub-goal: counted, removed, the count stays in N
    g.mark_arrival(south)
    assert south not in g
    assert g.tree_stats().arrivals[g.tree_stats().index[root]] == 2  # born + the ghost
    # 2. the agent walks onto a ghost facing away from the unknown: kept; facing into it: removed
    g.update(local_graph([[2.0, 0.0]], ghosts=[(3.0, 0.0, 0, 1.0, 0.0)]), Pose2D(2.6, 0.0, math.pi))
    assert east in g
    g.update(local_graph([[2.0, 0.0]], ghosts=[(3.0, 0.0, 0, 1.0, 0.0)]), Pose2D(2.6, 0.0, 0.0))
    assert east not in g
    # the planner reporting it again does not bring it back
    g.update(local_graph([[2.0, 0.0]], ghosts=[(3.1, 0.0, 0, 1.0, 0.0)]), Pose2D(2.0, 0.0, 0.0))
    assert g.count(NodeType.BLACK_GHOST) == 2
    # 3. the observed area covers it: a vertex appears beyond it
    g.update(local_graph([[0.0, 2.5], [0.0, 4.0]], edges=[[0, 1]], ghosts=[(0.0, 5.0, 1, 0.0, 1.0)]),
             Pose2D(2.0, 0.0, 0.0))
    assert north not in g
    assert g.count(NodeType.BLACK_GHOST) == 2  # west + the new one at (0, 5)
    # 4. inside the planner's window but no longer reported, for ghost_miss_updates updates
    for _ in range(2):
        assert west in g
        g.update(local_graph([[-3.2, 0.0]]), Pose2D(-2.0, 0.0, math.pi / 2))
    assert west not in g


def test_failures_and_clearing_arrivals():
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0], [3.0, 0.0]], edges=[[0, 1]]), Pose2D(0.0, 0.0, 0.0))
    v = g.nearest_vertex([3.0, 0.0])
    g.mark_failure(v)
    g.mark_arrival(v)
    assert g.node(v).failures == 1 and g.node(v).n == 1
    g.clear_arrivals()
    assert all(nd.n == 0 and nd.failures == 0 for nd in g)


def test_object_arrivals_count_one_clique_visit():
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0]], cliques=[clique(2.0, 0.0, ("sink", 2.0, 0.2), ("towel", 2.0, -0.2))]),
             Pose2D(0.0, 0.0, 0.0))
    sink, towel = g.objects("sink")[0], g.objects("towel")[0]
    q = g.node(sink).parent
    g.mark_arrival(sink)
    g.mark_arrival(towel)
    assert (g.node(sink).n, g.node(towel).n, g.node(q).n) == (1, 1, 1)
    g.mark_arrival(g.root)
    g.mark_arrival(sink)
    assert g.node(q).n == 2
    st = g.tree_stats()
    assert st.arrivals[st.index[q]] == 2 + 2 + 1


def test_graph_distance_follows_the_grey_ghost_edges():
    g = TopoGraph()
    # a U-shaped corridor around a wall between (0, 0) and (0, 2)
    pts = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
    g.update(local_graph(pts, edges=[[0, 1], [1, 2], [2, 3]]), Pose2D(0.0, 0.0, 0.0))
    far = g.nearest_vertex([0.0, 2.0])
    eu = g.path_distances([0.0, 0.0], [far], "euclidean")[0]
    gd = g.path_distances([0.0, 0.0], [far], "graph")[0]
    assert eu == pytest.approx(2.0)
    assert gd == pytest.approx(6.0)
    with pytest.raises(ValueError, match="distance mode"):
        g.path_distances([0.0, 0.0], [far], "manhattan")


def test_as_clique_gives_a_planner_clique():
    g = TopoGraph()
    g.update(local_graph([[0.0, 0.0]], cliques=[clique(2.0, 0.0, ("sink", 2.0, 0.1))]), Pose2D(0.0, 0.0, 0.0))
    sink = g.objects("sink")[0]
    c = g.as_clique(sink)
    assert isinstance(c, Clique) and c.id == g.node(sink).parent
    assert [o.category for o in c.objects] == ["sink"]
    assert c.objects[0].position.shape == (3,)
    with pytest.raises(ValueError, match="not a clique"):
        g.as_clique(g.root)


def test_bad_input_fails_with_the_field_and_value():
    g = TopoGraph()
    with pytest.raises(ValueError, match=r"LocalGraph.edges: vertex index out of range"):
        g.update(local_graph([[0.0, 0.0]], edges=[[0, 3]]), Pose2D(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"LocalGraph.vertices"):
        lg = local_graph([[0.0, 0.0]])
        lg.vertices = np.zeros((2, 3))
        g.update(lg, Pose2D(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="vertex_merge_radius_m"):
        TopoGraph(vertex_merge_radius_m=-1.0)
    with pytest.raises(KeyError, match="no node 99"):
        g.node(99)
    with pytest.raises(KeyError, match="Unknown target category 'piano'"):
        g.refresh_values(prior(), "piano")


def test_objects_attached_to_no_clique_join_the_nearest_clique_or_get_their_own():
    from revolt.planners.graph_types import ObservedObject

    g = TopoGraph(object_attach_radius_m=1.0)
    c = clique(2.0, 0.0, ("sink", 2.0, 0.0))
    near = ObservedObject(category="towel", position=np.array([2.6, 0.5, 1.2]))
    far = ObservedObject(category="picture", position=np.array([0.0, 4.0, 1.5]))
    lg = local_graph([[0.0, 0.0]], cliques=[c])
    lg.objects = [c.objects[0], near, far]  # the window's objects: a clique's are a subset
    g.update(lg, Pose2D(0.0, 0.0, 0.0))
    assert g.count(NodeType.OBJECT) == 3
    assert g.node(g.objects("sink")[0]).count == 1  # not fused twice
    assert g.node(g.objects("towel")[0]).parent == g.node(g.objects("sink")[0]).parent
    (pic,) = g.objects("picture")
    q = g.node(pic).parent
    assert g.node(q).type is NodeType.CLIQUE and g.node(q).children == [pic]
    assert np.allclose(g.node(q).position, [0.0, 4.0])
    assert g.node(pic).height_m == pytest.approx(1.5)
    g.update(lg, Pose2D(0.0, 0.0, 0.0))  # seen again: merged
    assert g.count(NodeType.OBJECT) == 3 and g.count(NodeType.CLIQUE) == 2
