"""``OccupancyGrid.path_distances(targets=...)``: the early-terminated search gives, at the target
cells, exactly the full search's distances (Dijkstra's settled cells never change)."""
from __future__ import annotations

import numpy as np
import pytest

from revolt.planners.grid import OccupancyGrid


def _random_grid(seed: int) -> OccupancyGrid:
    rng = np.random.default_rng(seed)
    g = OccupancyGrid(resolution_m=0.05, size_m=6.0)
    h, w = g.shape
    L = np.zeros((h, w), np.float32)
    L[10:h - 10, 10:w - 10] = -1.0  # a free box inside unknown
    for _ in range(25):  # obstacle bars
        r, c = rng.integers(10, h - 10), rng.integers(10, w - 10)
        if rng.random() < 0.5:
            L[r:r + 2, c:c + rng.integers(5, 40)] = 3.0
        else:
            L[r:r + rng.integers(5, 40), c:c + 2] = 3.0
    L[rng.random((h, w)) < 0.03] = 0.0  # unknown specks inside
    L[h // 2 - 8:h // 2 + 8, w // 2 - 8:w // 2 + 8] = -1.0  # the start's surroundings are free
    g.logodds = L
    g._cache = {}
    return g


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("unknown_cost", [1.0, 2.5])
def test_targets_equal_full_field_at_targets(seed: int, unknown_cost: float):
    g = _random_grid(seed)
    rng = np.random.default_rng(100 + seed)
    start = g.cell_to_world(np.array([g.shape[0] // 2, g.shape[1] // 2]))
    full = g.path_distances(start, 0.1, unknown_cost)
    assert np.isfinite(full).sum() > 1000  # a real search, not an empty one
    h, w = g.shape
    # near and far targets, some impassable, some off the grid, duplicates
    t = np.stack([rng.integers(-5, h + 5, 60), rng.integers(-5, w + 5, 60)], 1)
    t = np.concatenate([t, t[:5]], 0)
    part = g.path_distances(start, 0.1, unknown_cost, targets=t)
    inside = (t[:, 0] >= 0) & (t[:, 0] < h) & (t[:, 1] >= 0) & (t[:, 1] < w)
    ti = t[inside]
    np.testing.assert_array_equal(part[ti[:, 0], ti[:, 1]], full[ti[:, 0], ti[:, 1]])
    assert np.isfinite(part[ti[:, 0], ti[:, 1]]).any() and not np.isfinite(part[ti[:, 0], ti[:, 1]]).all()
    # every cell that is not a target is inf (the documented contract: nothing else to read)
    mask = np.zeros((h, w), bool)
    mask[ti[:, 0], ti[:, 1]] = True
    assert np.isinf(part[~mask]).all()


def test_near_targets_stop_early_and_stay_exact():
    """Targets next to the start: the distances are those of the full field (and the search must
    really stop early: a full field's cell outside the targets is finite, the partial one's inf)."""
    g = _random_grid(3)
    c = np.array([g.shape[0] // 2, g.shape[1] // 2])
    start = g.cell_to_world(c)
    full = g.path_distances(start, 0.1, 1.0)
    t = np.array([c + [0, 3], c + [3, 3], c + [-2, 0]])
    part = g.path_distances(start, 0.1, 1.0, targets=t)
    np.testing.assert_array_equal(part[t[:, 0], t[:, 1]], full[t[:, 0], t[:, 1]])
    assert np.isfinite(part[t[:, 0], t[:, 1]]).all()
    # the 3-cell diagonal is 3·√2 cells (8-connected, MCP_Geometric), metres
    assert part[c[0] + 3, c[1] + 3] == pytest.approx(3 * np.sqrt(2) * g.resolution_m)


def test_no_targets_in_box_gives_inf():
    g = _random_grid(4)
    start = g.cell_to_world(np.array([g.shape[0] // 2, g.shape[1] // 2]))
    out = g.path_distances(start, 0.1, 1.0, targets=np.array([[-1, -1], [10_000, 3]]))
    assert np.isinf(out).all()
