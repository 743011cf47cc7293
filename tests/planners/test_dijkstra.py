"""The compiled grid Dijkstra / A*: bit for bit scikit-image's MCP_Geometric distances, exact group stops."""
from __future__ import annotations

import numpy as np
import pytest
from skimage.graph import MCP_Geometric

from revolt.planners import dijkstra
from revolt.planners.dijkstra import grid_distances, grid_path


def random_grid(rng, h=None, w=None, costs=(1.0, 1.5), wall=0.25):
    h = int(rng.integers(4, 70)) if h is None else h
    w = int(rng.integers(4, 70)) if w is None else w
    cost = np.where(rng.random((h, w)) < 0.5, costs[0], costs[1]).astype(np.float64)
    cost[rng.random((h, w)) < wall] = np.inf
    s = (int(rng.integers(h)), int(rng.integers(w)))
    cost[s] = 1.0
    return cost, s


def mcp_field(cost, s):
    return MCP_Geometric(cost, fully_connected=True).find_costs([s])[0]


@pytest.mark.parametrize("costs", [(1.0, 1.5), (1.0, 1.0), (0.0, 2.0), (0.3, 7.25)])
def test_full_field_is_scikit_image_bit_for_bit(costs):
    # (0.0, ...) has zero-cost cells: the heap search; the others the bucket search
    rng = np.random.default_rng(0)
    for _ in range(25):
        cost, s = random_grid(rng, costs=costs)
        ref = mcp_field(cost, s)
        got = grid_distances(cost, s)
        assert np.array_equal(ref, got)


def test_each_target_settled_exactly():
    rng = np.random.default_rng(1)
    for _ in range(25):
        cost, s = random_grid(rng)
        ref = mcp_field(cost, s)
        t = np.stack([rng.integers(0, cost.shape[0], 30), rng.integers(0, cost.shape[1], 30)], 1)
        got = grid_distances(cost, s, t)
        assert np.array_equal(ref[t[:, 0], t[:, 1]], got[t[:, 0], t[:, 1]])


def test_group_minima_and_the_cells_that_attain_them_are_exact():
    rng = np.random.default_rng(2)
    stopped_early = 0
    for _ in range(40):
        cost, s = random_grid(rng, 60, 60, wall=0.1)
        ref = mcp_field(cost, s)
        k = 40
        t = np.stack([rng.integers(0, 60, k), rng.integers(0, 60, k)], 1)
        g = rng.integers(0, 4, k)
        got = grid_distances(cost, s, t, g)
        for lab in np.unique(g):
            rv, gv = ref[t[g == lab, 0], t[g == lab, 1]], got[t[g == lab, 0], t[g == lab, 1]]
            if not np.isfinite(rv).any():
                assert not np.isfinite(gv).any()
                continue
            assert gv.min() == rv.min()
            # every cell at the minimum (ties included) is settled: argmin picks the same cell
            assert np.array_equal(np.flatnonzero(gv == gv.min()), np.flatnonzero(rv == rv.min()))
            assert int(np.argmin(gv)) == int(np.argmin(rv))
        fin = np.isfinite(got)
        assert np.array_equal(got[fin], ref[fin])  # what is settled is final
        stopped_early += int(fin.sum() < np.isfinite(ref).sum())
    assert stopped_early > 20  # the group stop does stop the search


def test_start_outside_and_unreachable_targets():
    cost = np.ones((5, 5))
    with pytest.raises(ValueError, match="outside"):
        grid_distances(cost, (5, 0))
    cost[:, 2] = np.inf
    got = grid_distances(cost, (0, 0), np.array([[4, 4], [0, 2]]))
    assert np.isinf(got[4, 4]) and np.isinf(got[0, 2])


def test_without_numba_scikit_image_is_used(monkeypatch):
    rng = np.random.default_rng(3)
    cost, s = random_grid(rng, 30, 30)
    t = np.array([[1, 1], [20, 25], [29, 0]])
    want = grid_distances(cost, s, t)
    monkeypatch.setattr(dijkstra, "_search", None)
    got = grid_distances(cost, s, t)
    assert np.array_equal(want[t[:, 0], t[:, 1]], got[t[:, 0], t[:, 1]])
    assert np.array_equal(grid_distances(cost, s), mcp_field(cost, s))


def path_cost(cost, p):
    c = 0.0
    for a, b in zip(p[:-1], p[1:]):
        step = np.sqrt(2.0) if (a != b).all() else 1.0
        c += step * 0.5 * (cost[tuple(a)] + cost[tuple(b)])
    return c


def test_astar_path_has_the_least_cost_to_the_nearest_goal():
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(150):
        cost, s = random_grid(rng, costs=(1.0, 2.5))
        h, w = cost.shape
        gc = np.array([rng.integers(h), rng.integers(w)])
        rr, cc = np.mgrid[0:h, 0:w]
        goals = np.argwhere(np.hypot(rr - gc[0], cc - gc[1]) <= 3)
        cum, _ = MCP_Geometric(cost, fully_connected=True).find_costs([s], [tuple(g) for g in goals.tolist()])
        best = cum[goals[:, 0], goals[:, 1]].min()
        p = grid_path(cost, s, goals)
        if not np.isfinite(best):
            assert p is None
            continue
        found += 1
        assert tuple(p[0]) == s and (p[-1] == goals).all(1).any()
        assert (np.abs(np.diff(p, axis=0)).max(1) == 1).all()  # 8-connected steps
        assert np.isfinite(cost[p[:, 0], p[:, 1]]).all()
        assert path_cost(cost, p) == pytest.approx(best, rel=1e-12)
    assert found > 50


def test_path_field_reads_are_the_full_field_in_any_order():
    from revolt.planners.dijkstra import PathField

    rng = np.random.default_rng(5)
    for _ in range(15):
        cost, s = random_grid(rng, 50, 60, wall=0.15)
        ref = mcp_field(cost, s)
        f = PathField(cost, s, scale=0.05)
        n_total = int(np.isfinite(ref).sum())
        near = np.argwhere(np.isfinite(ref) & (ref <= np.nanmin(np.where(np.isfinite(ref), ref, np.nan)) + 3))
        assert np.array_equal(f[near[:, 0], near[:, 1]], ref[near[:, 0], near[:, 1]] * 0.05)
        assert f.settled < n_total or n_total < 20  # a near read does not search everything
        for _ in range(5):
            r, c = int(rng.integers(50)), int(rng.integers(60))
            assert f[r, c] == ref[r, c] * 0.05
            win = f[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3]
            assert np.array_equal(win, ref[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3] * 0.05)
        rows = rng.integers(0, 50, 100)
        cols = rng.integers(0, 60, 100)
        assert np.array_equal(f[rows, cols], ref[rows, cols] * 0.05)
        with pytest.raises(IndexError):
            f[np.array([50]), np.array([0])]
