"""Scene graphs of a hand-made house: exact edges, weights, BFS sequences."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.priors.data import (
    GraphParams,
    SceneGraphDataset,
    bfs_adjacency,
    bfs_order,
    build_house_graph,
    load_houses_dir,
    split_houses,
)
from revolt.scenes.house import Door, House, HouseObject, Region

CATS = ["toilet", "sink", "bed", "chair"]
LABELS = ["bathroom", "bedroom", "hallway"]


def hand_house() -> House:
    """bathroom [0,4]x[0,4] | bedroom [4,8]x[0,4] (door at (4, 2)) | hallway [8,10]x[0,4]
    (door at (8, 1), no objects). A lamp (not in CATS) is dropped."""
    regions = [
        Region(0, "bathroom", [(0, 0), (4, 0), (4, 4), (0, 4)]),
        Region(1, "bedroom", [(4, 0), (8, 0), (8, 4), (4, 4)]),
        Region(2, "hallway", [(8, 0), (10, 0), (10, 4), (8, 4)]),
    ]
    doors = [Door(0, (4.0, 2.0), 0.9, "y", (0, 1)), Door(1, (8.0, 1.0), 0.9, "y", (1, 2))]
    objects = [
        HouseObject(1, "toilet", (1.0, 1.0, 0.4), (0.4, 0.7, 0.8), 0),
        HouseObject(2, "sink", (3.0, 2.0, 0.85), (0.5, 0.4, 0.2), 0),
        HouseObject(3, "bed", (6.0, 2.0, 0.3), (1.6, 2.0, 0.5), 1),
        HouseObject(4, "lamp", (7.0, 3.0, 0.8), (0.3, 0.3, 1.5), 1),
        HouseObject(5, "chair", (5.0, 1.0, 0.5), (0.5, 0.5, 0.9), 1),
    ]
    return House("hand", regions, doors, [], objects, (0.0, 0.0, 10.0, 4.0))


def test_object_graph_exact_edges_and_weights():
    p = GraphParams(length_scale_m=4.0, hop_decay=0.5)
    g = build_house_graph(hand_house(), CATS, LABELS, p)
    assert g.object_ids == [1, 2, 3, 5]  # the lamp is out of the vocabulary
    assert g.cat.tolist() == [0, 1, 2, 3]
    assert g.region.tolist() == [0, 0, 1, 1]
    assert g.region_label.tolist() == [0, 1, 2]
    edges = {(int(u), int(v)): (float(w), int(h)) for (u, v), w, h in zip(g.edge_index.T, g.edge_weight, g.edge_hops)}
    # within regions: fully connected, w = exp(-d / 4)
    w01 = math.exp(-math.sqrt(5) / 4)  # toilet (1,1) - sink (3,2)
    w23 = math.exp(-math.sqrt(2) / 4)  # bed (6,2) - chair (5,1)
    # across the door (4,2): sink (1 m) and chair (sqrt 2 m) are closest; d = 1 + sqrt 2, one hop
    w13 = 0.5 * math.exp(-(1 + math.sqrt(2)) / 4)
    expected = {(0, 1): (w01, 0), (1, 0): (w01, 0), (2, 3): (w23, 0), (3, 2): (w23, 0),
                (1, 3): (w13, 1), (3, 1): (w13, 1)}
    assert set(edges) == set(expected)
    for k, (w, h) in expected.items():
        assert edges[k][0] == pytest.approx(w, rel=1e-6)
        assert edges[k][1] == h
    # house graph: both doors, although the hallway has no object
    assert g.region_edges.T.tolist() == [[0, 1], [1, 2]]
    assert g.region_neighbours() == [[1], [0, 2], [1]]


def test_strict_vocabulary_names_the_value():
    with pytest.raises(ValueError, match="'lamp'"):
        build_house_graph(hand_house(), CATS, LABELS, strict=True)


def test_bad_graph_params():
    with pytest.raises(ValueError, match="hop_decay"):
        GraphParams(hop_decay=0.0)


def test_bfs_order_and_padded_adjacency():
    #   0 - 1 - 2
    #       |
    #       3 - 4
    nb = [[1], [0, 2, 3], [1], [1, 4], [3]]
    order = bfs_order(nb, 0)
    assert order == [0, 1, 2, 3, 4]
    assert bfs_order(nb, 4) == [4, 3, 1, 0, 2]
    a = bfs_adjacency(nb, order, n_max=7)
    assert a.shape == (7, 7)
    want = np.zeros((7, 7))
    want[1, 0] = want[2, 1] = want[3, 1] = want[4, 3] = 1
    assert np.array_equal(a, want)
    assert np.all(np.triu(a) == 0)  # A_i only looks back
    with pytest.raises(ValueError, match="n_max"):
        bfs_adjacency(nb, order, n_max=3)
    # randomised BFS is still a BFS of the same nodes
    rng = np.random.default_rng(0)
    assert sorted(bfs_order(nb, 1, rng)) == [0, 1, 2, 3, 4]


def test_dataset_digest_save_load(tmp_path):
    ds = SceneGraphDataset.from_houses([hand_house()], CATS, LABELS)
    path = ds.save(tmp_path / "ds.pkl")
    back = SceneGraphDataset.load(path)
    assert back.digest() == ds.digest()
    assert back.max_regions == 3


def test_houses_dir_and_split(tmp_path):
    h = hand_house()
    for i in range(5):
        h.house_id = f"h{i}"
        h.save(tmp_path / f"h{i}.json")
    (tmp_path / "notes.json").write_text('{"not": "a house"}')
    houses = load_houses_dir(tmp_path)
    assert [x.house_id for x in houses] == [f"h{i}" for i in range(5)]
    parts = split_houses(houses, [0.6, 0.2, 0.2], seed=0)
    assert [len(p) for p in parts] == [3, 1, 1]
    assert sorted(x.house_id for p in parts for x in p) == [f"h{i}" for i in range(5)]
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="no house file"):
        load_houses_dir(empty)
    with pytest.raises(FileNotFoundError, match="data.houses_dir"):
        load_houses_dir(tmp_path / "missing")
