"""The partial scene graph (issue 26): room segmentation of an occupancy grid, the graph an agent's
memory makes, the ground-truth stub labels, and the model's features and forward pass."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch

from revolt.planners.grid import OccupancyGrid
from revolt.priors.scene_graph import build_partial_graph, segment_regions, stub_labels
from revolt.scenes.house import Door, House, HouseObject, Region
from revolt.types import Pose2D


def _two_rooms(door: bool = True, furniture: bool = False) -> OccupancyGrid:
    """Two 4 m x 3 m rooms side by side (x in [0, 4] and [4.1, 8.1], y in [0, 3]), a 0.1 m wall
    between them with a 0.9 m door at y in [1.05, 1.95]; everything else unknown."""
    g = OccupancyGrid(resolution_m=0.05, size_m=12.0)
    g.reset((4.0, 1.5))

    def paint(x0, x1, y0, y1, v):
        r0, c0 = g.world_to_cell(np.array([x0, y0]))
        r1, c1 = g.world_to_cell(np.array([x1, y1]))
        g.logodds[r0:r1, c0:c1] = v
    paint(-0.1, 8.2, -0.1, 3.1, 3.0)      # walls all round ...
    paint(0.0, 4.0, 0.0, 3.0, -2.0)       # ... room A free
    paint(4.1, 8.1, 0.0, 3.0, -2.0)       # room B free
    if door:
        paint(4.0, 4.1, 1.05, 1.95, -2.0)  # the door
    if furniture:
        paint(1.0, 1.6, 1.0, 1.6, 3.0)     # a table in room A
    g._cache = {}
    g._version += 1
    return g


def test_segmentation_splits_rooms_at_the_door():
    seg = segment_regions(_two_rooms())
    assert seg.n == 2
    assert seg.edges.tolist() == [[0, 1]]
    assert np.allclose(sorted(seg.area_m2), [11.5, 12.5], atol=1.5)  # ~12 m2 each
    a, b = seg.region_of(np.array([[2.0, 1.5], [6.0, 1.5]]), 0.5)
    assert a >= 0 and b >= 0 and a != b
    # far from any region: none
    assert seg.region_of(np.array([[20.0, 20.0]]), 0.5).tolist() == [-1]


def test_segmentation_without_a_door_has_no_edge_and_furniture_does_not_split_a_room():
    seg = segment_regions(_two_rooms(door=False))
    assert seg.n == 2 and len(seg.edges) == 0
    seg = segment_regions(_two_rooms(furniture=True))
    assert seg.n == 2 and seg.edges.tolist() == [[0, 1]]


def test_empty_grid_has_no_region():
    g = OccupancyGrid(resolution_m=0.05, size_m=4.0)
    seg = segment_regions(g)
    assert seg.n == 0
    assert seg.region_of(np.zeros((1, 2)), 1.0).tolist() == [-1]


def test_partial_graph_of_a_memory():
    g = _two_rooms()
    cats = ["bed", "toilet", "sink"]
    objs = [SimpleNamespace(category="bed", position=np.array([1.0, 2.5]), rejected=False),
            SimpleNamespace(category="sink", position=np.array([7.0, 0.5]), rejected=False),
            SimpleNamespace(category="toilet", position=np.array([7.5, 0.5]), rejected=True),   # rejected: left out
            SimpleNamespace(category="lamp", position=np.array([1.0, 1.0]), rejected=False)]   # not in the vocabulary
    pts = np.array([[3.9, 1.5], [7.9, 2.5], [4.05, 1.5]])
    dirs = np.array([[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    pg = build_partial_graph(g, objs, pts, dirs, robot_xy=np.array([1.0, 1.5]),
                             visited_xy=np.array([[0.5, 0.5], [1.0, 1.5]]), categories=cats, step=7)
    assert pg.num_regions == 2 and pg.num_stubs == 3
    ra, rb, _ = pg.stub_region
    assert ra != rb
    assert pg.region_cats[ra].tolist() == [1.0, 0.0, 0.0]   # the bed is in room A
    assert pg.region_cats[rb].tolist() == [0.0, 0.0, 1.0]   # the sink in room B, the rejected toilet not
    assert pg.region_visited[ra] and pg.region_current[ra] and not pg.region_visited[rb]
    assert pg.stub_door.tolist() == [False, False, True]     # the third frontier is in the doorway
    assert np.isclose(pg.stub_dist[0], 2.9)
    assert pg.stub_beyond[1].tolist() == [False, False, False] and pg.stub_around[1].tolist() == [False, False, True]
    assert pg.seen_categories().tolist() == [True, False, True]
    assert pg.step == 7 and pg.known_m2 > 24


def _chain_house() -> House:
    # 0 | 1 | 2 along x, 1 m squares; a toilet in 2, a bed in 1
    sq = lambda x: [(x, 0.0), (x + 1, 0.0), (x + 1, 1.0), (x, 1.0)]  # noqa: E731
    regions = [Region(0, "hallway", sq(0)), Region(1, "bedroom", sq(1)), Region(2, "bathroom", sq(2))]
    doors = [Door(0, (1.0, 0.5), 0.9, "y", (0, 1)), Door(1, (2.0, 0.5), 0.9, "y", (1, 2))]
    objects = [HouseObject(1, "bed", (1.5, 0.5, 0.3), (0.5, 0.5, 0.5), 1),
               HouseObject(2, "toilet", (2.5, 0.7, 0.3), (0.3, 0.3, 0.4), 2)]
    return House("chain", regions, doors, [], objects, (0.0, 0.0, 3.0, 1.0))


def test_stub_labels_next_room_and_subtree():
    h = _chain_house()
    ident = Pose2D(0.0, 0.0, 0.0)
    cats, labs = ["bed", "toilet", "sink"], ["hallway", "bedroom", "bathroom"]
    lab = stub_labels(h, ident, np.array([[0.9, 0.5], [0.5, 0.9]]), np.array([[1.0, 0.0], [0.0, 1.0]]),
                      entered={0}, categories=cats, region_labels=labs)
    # the door frontier of the hallway leads into the bedroom; its subtree holds the bathroom too
    assert lab["next_label"].tolist()[0] == 1
    assert lab["next_holds"][0].tolist() == [True, False, False]
    assert lab["subtree_holds"][0].tolist() == [True, True, False]
    assert lab["subtree_size"][0] == 2
    assert np.isclose(lab["subtree_dist"][0, 1], np.hypot(2.5 - 0.9, 0.7 - 0.5), atol=1e-5)
    assert np.isinf(lab["subtree_dist"][0, 2])
    # the second points out of the house (y = 1.4 is outside): its own region, the hallway, entered;
    # its subtree is what is reachable from there through regions not entered: the whole house
    assert lab["next_label"][1] == 0 and lab["subtree_size"][1] == 3
    assert lab["subtree_holds"][1].tolist() == [True, True, False]
    # with the bedroom entered too, the hallway's subtree is the hallway alone
    lab = stub_labels(h, ident, np.array([[0.5, 0.9]]), np.array([[0.0, 1.0]]), entered={0, 1}, categories=cats,
                      region_labels=labs)
    assert lab["subtree_size"][0] == 1 and not lab["subtree_holds"][0].any()


def test_featurizer_and_net_shapes():
    import revolt.priors  # noqa: F401
    from revolt.priors.scene_graph_model import Featurizer, SceneGraphNet, to_batch
    from revolt.registries import PRIORS

    prior = PRIORS.build({"type": "revolt", "checkpoint": None})
    fz = Featurizer(prior)
    objs = [SimpleNamespace(category="bed", position=np.array([1.0, 2.5]), rejected=False)]
    pg = build_partial_graph(_two_rooms(), objs, np.array([[3.9, 1.5], [7.9, 2.5], [50.0, 50.0]]),
                             np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.array([1.0, 1.5]),
                             np.array([[1.0, 1.5]]), prior.categories)
    f = fz(pg)
    assert f["x"].shape == (5, fz.node_dim) and f["u"].shape == (fz.graph_dim,)
    assert f["x"][:2, 0].tolist() == [0.0, 0.0] and f["x"][2:, 0].tolist() == [1.0, 1.0, 1.0]
    # 1 opening (both ways) + 2 attached stubs (both ways); the stub far away is attached to nothing
    assert f["edge_index"].shape == (2, 6)
    assert f["stub_region"][2] == -1
    net = SceneGraphNet(fz.node_dim, fz.graph_dim, fz.C, fz.L, hidden=16, layers=3).eval()
    out = net(**to_batch([f, f]))
    assert out["subtree"].shape == (6, fz.C) and out["label"].shape == (6, fz.L)
    # a batch of two copies gives each copy the same outputs (no leakage across graphs)
    assert torch.allclose(out["subtree"][:3], out["subtree"][3:], atol=1e-5)


def test_the_value_is_the_models_subtree_probability_of_the_target():
    from revolt.priors.scene_graph_model import to_batch
    from revolt.types import AgentContext
    from revolt.values.scene_graph import SceneGraphValue

    v = SceneGraphValue()
    grid = _two_rooms()
    objs = [SimpleNamespace(category="bed", position=np.array([1.0, 2.5]), rejected=False),
            SimpleNamespace(category="toilet", position=np.array([9.0, 1.5]), rejected=False)]  # beyond frontier 2
    v.bind(SimpleNamespace(grid=grid, objects=objs))
    v.reset(AgentContext(target="toilet", camera=None))
    v.observe(Pose2D(1.0, 1.5, 0.0))
    pts, dirs = np.array([[3.9, 1.5], [7.9, 1.5]]), np.array([[0.0, 1.0], [1.0, 0.0]])
    p = v.value(pts, dirs)
    g = build_partial_graph(grid, objs, pts, dirs, np.array([1.0, 1.5]), np.array([[1.0, 1.5]]), v.fz.categories,
                            step=1, segment=v.segment)
    with torch.inference_mode():
        ref = torch.sigmoid(v.net(**to_batch([v.fz(g)]))["subtree"][:, v.fz.categories.index("toilet")]).numpy()
    assert p[0] == pytest.approx(float(ref[0]), abs=1e-6)
    assert p[1] == 1.0  # the target glimpsed beyond it
    c = v.expected_cost_m(pts, dirs)
    assert c.shape == (2,) and c[1] == 0.0 and c[0] >= 0.0
    with pytest.raises(KeyError, match="unicorn"):
        v.reset(AgentContext(target="unicorn", camera=None))
