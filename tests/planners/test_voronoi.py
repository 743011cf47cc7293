import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis.configuration import set_hypothesis_home_dir
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from revolt.planners.graph_types import LocalGraph, ObservedObject
from revolt.planners.voronoi import (
    build_local_graph,
    convex_hull,
    polygon_distance,
    thin_points,
)
from revolt.registries import PLANNERS
from revolt.types import AgentContext, Detection, Pose2D


def box_points(x0, y0, x1, y1, step=0.1):
    xs = np.arange(x0, x1 + 1e-9, step)
    ys = np.arange(y0, y1 + 1e-9, step)
    return np.array([(x, y) for x in xs for y in ys])


def wall(x0, x1, y, step=0.1):
    xs = np.arange(x0, x1 + 1e-9, step)
    return np.stack([xs, np.full_like(xs, y)], 1)


def test_two_boxes_make_two_cliques_with_their_objects():
    a, b = box_points(0, 0, 1, 1), box_points(3, 0, 4, 0.6)
    objs = [ObservedObject("chair", np.array([0.5, 0.5, 0.4])), ObservedObject("sofa", np.array([4.3, 0.3, 0.4])),
            ObservedObject("plant", np.array([2.0, 5.0, 0.4]))]
    g = build_local_graph(np.concatenate([a, b]), objects=objs, attach_m=0.5)
    assert len(g.cliques) == 2
    by_x = sorted(g.cliques, key=lambda c: c.centroid[0])
    assert np.allclose(by_x[0].centroid, [0.5, 0.5]) and np.allclose(by_x[1].centroid, [3.5, 0.3])
    assert by_x[0].n_points == len(a) and by_x[1].n_points == len(b)
    # the hulls are the boxes' corners (CCW)
    assert sorted(map(tuple, np.round(by_x[0].hull, 6))) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert [o.category for o in by_x[0].objects] == ["chair"]
    assert [o.category for o in by_x[1].objects] == ["sofa"]  # 0.3 m outside the hull: attached
    assert [o.category for o in g.objects] == ["chair", "sofa", "plant"]  # the plant is unattached


def test_noise_points_are_dropped():
    pts = np.concatenate([box_points(0, 0, 1, 1), [[5.0, 5.0], [8.0, -3.0]]])
    g = build_local_graph(pts)
    assert len(g.cliques) == 1 and g.cliques[0].n_points == len(pts) - 2


def test_vertices_between_two_walls_lie_on_the_mid_line():
    pts = np.concatenate([wall(0, 6, 1.0), wall(0, 6, -1.0)])
    g = build_local_graph(pts, radius_m=0.18, vertex_spacing_m=0.0)
    assert len(g.cliques) == 2
    assert len(g.vertices) > 10
    inner = (g.vertices[:, 0] > 0.2) & (g.vertices[:, 0] < 5.8)
    assert inner.sum() > 10
    assert np.abs(g.vertices[inner, 1]).max() < 0.05 + 1e-9
    assert (g.clearance >= 0.18).all()
    # clearance is the true distance to the nearest wall point
    d = np.linalg.norm(g.vertices[:, None] - pts[None], axis=2).min(1)
    assert np.allclose(g.clearance, d, atol=1e-6)
    # the mid-line is one connected chain of edges
    assert len(g.edges) >= inner.sum() - 1
    # a robot too wide for the gap gets no vertex between the walls
    g2 = build_local_graph(pts, radius_m=1.2, vertex_spacing_m=0.0)
    assert not ((np.abs(g2.vertices[:, 1]) < 1.0) & (g2.vertices[:, 0] > 0) & (g2.vertices[:, 0] < 6)).any()


def test_corridor_end_is_a_ghost():
    pts = np.concatenate([wall(0, 6, 1.0), wall(0, 6, -1.0)])

    def observed(q):  # the robot has seen x in [-0.5, 4] only
        return (q[:, 0] > -0.5) & (q[:, 0] < 4.0) & (np.abs(q[:, 1]) < 1.0)

    g = build_local_graph(pts, free_fn=observed, vertex_spacing_m=0.5)
    assert len(g.vertices) > 0 and (g.vertices[:, 0] < 4.0).all()
    far = [gh for gh in g.ghosts if gh.position[0] > 3.0]
    assert far, [gh.position for gh in g.ghosts]
    gh = far[0]
    assert gh.direction[0] > 0.9 and abs(gh.position[1]) < 0.1
    assert 0 <= gh.vertex < len(g.vertices)


def test_edges_never_cross_a_wall():
    # two rooms separated by a wall without a door: no edge crosses y = 0
    pts = np.concatenate([wall(-3, 3, 0.0), wall(-3, 3, 2.0), wall(-3, 3, -2.0)])
    g = build_local_graph(pts, vertex_spacing_m=0.0)
    ya, yb = g.vertices[g.edges[:, 0], 1], g.vertices[g.edges[:, 1], 1]
    crossing = (ya * yb < 0) & (np.minimum(np.abs(g.vertices[g.edges[:, 0], 0]), np.abs(g.vertices[g.edges[:, 1], 0])) < 2.9)
    assert not crossing.any()


def test_thin_points_keeps_the_best_and_maps_the_rest():
    xy = np.array([[0.0, 0.0], [0.1, 0.0], [1.0, 0.0], [1.05, 0.0]])
    keep, group = thin_points(xy, 0.3, np.array([1.0, 2.0, 0.5, 0.1]))
    assert sorted(keep.tolist()) == [1, 2]
    assert xy[keep][group].tolist() == [[0.1, 0.0], [0.1, 0.0], [1.0, 0.0], [1.0, 0.0]]


def test_polygon_distance_and_hull_degenerate():
    sq = convex_hull(box_points(0, 0, 1, 1, 0.5))
    assert polygon_distance(sq, np.array([[0.5, 0.5], [2.0, 0.5], [2.0, 2.0]])) == pytest.approx([0, 1, math.sqrt(2)])
    seg = convex_hull(np.array([[0, 0], [1, 1], [2, 2], [0.5, 0.5]]))
    assert sorted(map(tuple, seg)) == [(0, 0), (2, 2)]
    assert convex_hull(np.array([[1.0, 1.0], [1.0, 1.0]])).shape == (1, 2)


# hypothesis caches under its home directory (default ./.hypothesis): keep it out of the repo
set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "revolt-hypothesis")
finite = st.floats(-20, 20, allow_nan=False, allow_infinity=False, width=32)


@settings(max_examples=150, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    pts=st.one_of(
        arrays(np.float64, st.tuples(st.integers(0, 40), st.just(2)), elements=finite),
        # collinear points
        st.builds(lambda t, a, b: np.stack([t, a * t + b], 1),
                  arrays(np.float64, st.integers(0, 30), elements=finite), finite, finite),
        # many copies of few points (coincident generators)
        st.builds(lambda p, k: np.repeat(p, k, axis=0),
                  arrays(np.float64, st.tuples(st.integers(1, 4), st.just(2)), elements=finite), st.integers(1, 6)),
    ),
    radius=st.floats(0.0, 2.0),
    eps=st.floats(0.01, 3.0),
    min_samples=st.integers(1, 6),
)
def test_degenerate_point_sets_never_raise(pts, radius, eps, min_samples):
    g = build_local_graph(pts, radius_m=radius, eps_m=eps, min_samples=min_samples,
                          objects=[ObservedObject("chair", np.zeros(3))])
    assert isinstance(g, LocalGraph)
    assert g.vertices.shape[1:] == (2,) and len(g.clearance) == len(g.vertices)
    assert (g.clearance >= radius - 1e-9).all()
    if len(g.edges):
        assert g.edges.min() >= 0 and g.edges.max() < len(g.vertices)
    for gh in g.ghosts:
        assert -1 <= gh.vertex < len(g.vertices)
    assert sum(c.n_points for c in g.cliques) <= len(pts)


def test_non_finite_points_are_ignored():
    pts = np.concatenate([box_points(0, 0, 1, 1), [[np.nan, 0.0], [np.inf, 1.0]]])
    assert len(build_local_graph(pts).cliques) == 1
    assert build_local_graph(np.zeros((0, 2))).empty


# -- the planner on synthetic depth ------------------------------------------------------------
ROOM = [(-3, 3, 0, 3, 3.1, 2.6), (-3, -3.1, 0, 3, -3, 2.6), (-3.1, -3, 0, -3, 3, 2.6),
        (3, -3, 0, 3.1, -0.5, 2.6), (3, 0.5, 0, 3.1, 3, 2.6),  # a 1 m door in the east wall
        (1, 1, 0, 2, 2, 0.8)]  # a table-high box


def spin(planner, render, camera, pose_xy=(-1.0, 0.0), steps=30, detections=()):
    g = None
    for i in range(steps):
        pose = Pose2D(pose_xy[0], pose_xy[1], i * 2 * math.pi / steps)
        g = planner.update({"depth": render(camera, pose, ROOM)}, pose, detections if i == 0 else [])
    return g, pose


def test_planner_in_a_room(camera, render):
    pl = PLANNERS.build({"type": "voronoi"})
    pl.reset(AgentContext(target="chair", camera=camera, agent_radius_m=0.18))
    det = Detection("table", 1.0, (0, 0, 1, 1), position=np.array([2.5, 1.5, 0.8]))  # base frame of (-1, 0, yaw 0)
    g, pose = spin(pl, render, camera, detections=[det])
    assert len(g.vertices) >= 5 and len(g.cliques) >= 2
    # every vertex keeps the radius off the true boxes, to within the scatter's voxel error
    assert (g.clearance >= 0.18).all()
    true_clear = np.min([polygon_distance(np.array([[b[0], b[1]], [b[3], b[1]], [b[3], b[4]], [b[0], b[4]]]), g.vertices)
                         for b in ROOM], axis=0)
    assert (true_clear >= 0.18 - 0.1 / math.sqrt(2)).all()
    # and is in the room or beyond the door (the observed area)
    assert ((np.abs(g.vertices) < 3.0).all(1) | ((g.vertices[:, 0] > 3.0) & (np.abs(g.vertices[:, 1]) < 1.5))).all()
    # the table's clique holds the table (seen 2.5 m ahead-left of the robot at (-1, 0))
    holders = [c for c in g.cliques if any(o.category == "table" for o in c.objects)]
    assert len(holders) == 1 and np.linalg.norm(holders[0].centroid - [1.3, 1.3]) < 0.8
    # the door leads to an unexplored ghost pointing east
    east = [gh for gh in g.ghosts if gh.position[0] > 2.5 and abs(gh.position[1]) < 0.6]
    assert east and east[0].direction[0] > 0.7
    # a sub-goal is the node's position relative to the robot
    sg = pl.subgoal(east[0], pose)
    assert np.allclose(pose.to_parent(sg), east[0].position)
    assert np.allclose(pl.subgoal(0, pose), pose.to_local(g.vertices[0]))
    # next best view: a free vertex facing the clique, a new direction each call
    c = holders[0]
    v1 = pl.next_best_view(c, pose)
    v2 = pl.next_best_view(c, pose)
    for v in (v1, v2):
        to_c = c.centroid - np.array([v.x, v.y])
        assert abs(math.atan2(to_c[1], to_c[0]) - v.yaw) < 1e-6
        assert 0.5 - 1e-6 <= polygon_distance(c.hull, np.array([[v.x, v.y]]))[0] <= 2.0 + 1e-6
    assert np.hypot(v1.x - v2.x, v1.y - v2.y) > 0.3
    # reset forgets the window
    pl.reset(AgentContext(target="chair", camera=camera))
    assert len(pl.mapper.window) == 0 and pl.graph.empty


def test_planner_bad_config():
    with pytest.raises(ValueError, match="eps_m"):
        PLANNERS.build({"type": "voronoi", "eps_m": 0})
