"""``NavGrid.multi_goal_path``'s early-terminated start search: the same distances and paths as
the full Dijkstra field from the start."""
from __future__ import annotations

import numpy as np
import pytest
from skimage.graph import MCP_Geometric

from revolt.scenes.dataset import toy_house
from revolt.scenes.navgrid import NavGrid


@pytest.fixture(scope="module")
def grid() -> NavGrid:
    return NavGrid(toy_house(3, 4.0))


def test_start_field_equals_full_field_at_targets(grid: NavGrid):
    rng = np.random.default_rng(0)
    for _ in range(5):
        start = grid.sample_navigable(rng, 1)[0]
        targets = grid.sample_navigable(rng, 7)
        s = grid.world_to_cell(start)
        tc = grid.world_to_cell(targets)
        g, mcp = grid._start_field(s, tc)
        full_mcp = MCP_Geometric(grid._costs, fully_connected=True)
        full, _ = full_mcp.find_costs([tuple(s)])
        np.testing.assert_array_equal(g, full[tc[:, 0], tc[:, 1]] * grid.resolution_m)
        for c in tc:  # tracebacks to the targets are the full search's too
            assert mcp.traceback(tuple(c)) == full_mcp.traceback(tuple(c))


def test_geodesic_unchanged_by_the_cache(grid: NavGrid):
    rng = np.random.default_rng(1)
    start = grid.sample_navigable(rng, 1)[0]
    targets = grid.sample_navigable(rng, 4)
    d1, p1 = grid.multi_goal_path(start, targets)
    d2, p2 = grid.multi_goal_path(start, targets)  # from the cache
    assert np.isfinite(d1) and d1 == d2
    np.testing.assert_array_equal(p1, p2)
    assert d1 >= float(np.min(np.linalg.norm(targets - start, axis=1))) - 1e-9
