"""Geometric grid Dijkstra: path lengths over an 8-connected cost grid, with an early stop.

The same search as scikit-image's ``MCP_Geometric(costs, fully_connected=True).find_costs``
(which the planners used before; it stays the fallback when numba does not import), compiled
with numba:

.. math::
    D(s) = 0, \\qquad
    D(v) = \\min_{u \\in N_8(v)} D(u) + \\tfrac{\\ell_{uv}}{2}\\,(c_u + c_v),

with :math:`\\ell_{uv} = 1` for an axis step and :math:`\\sqrt 2` for a diagonal one, and cells
of cost ``inf`` or below 0 never entered. Every floating-point operation is the one
scikit-image performs, in its order (``(ℓ · 0.5) · (c_u + c_v)`` added to the popped node's
final distance), so the distances are bit for bit equal to its (``tests/planners/test_dijkstra.py``):
a node's distance is the minimum of those sums over its settled neighbours, whatever the order
the queue breaks ties in.

Two things make it cheaper than scikit-image's search for the agents' queries:

* the target test is one array look-up per settled node (scikit-image scans its list of end
  cells at every pop: thousands of frontier cells made that the agents' largest cost);
* **groups**: targets come in groups (the cells of one frontier cluster) of which the caller
  reads only the nearest; the search stops once every group has a settled cell and the queue
  holds nothing at or below the largest of those group minima. Every cell whose distance is at
  most that value is then settled — so each group's minimum and every cell attaining it are
  exact — and the cells not settled read ``inf``.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

try:  # pragma: no cover - exercised when numba is installed (a core dependency)
    import numba as _numba
except Exception:  # numba missing or broken: scikit-image's search is used
    _numba = None

#: Whether the compiled search is available (else :func:`grid_distances` uses scikit-image).
COMPILED = _numba is not None

_DR = np.array([-1, -1, -1, 0, 0, 1, 1, 1], np.int64)
_DC = np.array([-1, 0, 1, -1, 1, -1, 0, 1], np.int64)
_HALF_LEN = np.array([math.sqrt(2.0) * 0.5, 0.5, math.sqrt(2.0) * 0.5, 0.5, 0.5,
                      math.sqrt(2.0) * 0.5, 0.5, math.sqrt(2.0) * 0.5], np.float64)


def _heap_pop_py(hval, hidx, pos, size):  # pragma: no cover - compiled
    """Remove the root of the binary min-heap ``hval``/``hidx`` (``size`` entries, ``pos`` the
    slot of each item) and restore the heap order; returns the new size."""
    size -= 1
    if size > 0:
        xv = hval[size]
        xi = hidx[size]
        i = 0
        while True:
            c = 2 * i + 1
            if c >= size:
                break
            if c + 1 < size and hval[c + 1] < hval[c]:
                c += 1
            if hval[c] < xv:
                hval[i] = hval[c]
                hidx[i] = hidx[c]
                pos[hidx[i]] = i
                i = c
            else:
                break
        hval[i] = xv
        hidx[i] = xi
        pos[xi] = i
    return size


def _heap_sift_up_py(hval, hidx, pos, i, key, item):  # pragma: no cover - compiled
    """Put ``item`` with ``key`` at slot ``i`` (a new last slot, or its own slot after a decrease)
    and move it up to its place."""
    while i > 0:
        par = (i - 1) // 2
        if hval[par] > key:
            hval[i] = hval[par]
            hidx[i] = hidx[par]
            pos[hidx[i]] = i
            i = par
        else:
            break
    hval[i] = key
    hidx[i] = item
    pos[item] = i


if _numba is not None:
    _heap_pop = _numba.njit(cache=True, nogil=True, inline="always")(_heap_pop_py)
    _heap_sift_up = _numba.njit(cache=True, nogil=True, inline="always")(_heap_sift_up_py)


def _search_py(cost, sr, sc, group, n_groups, cum, dr, dc, half_len):  # pragma: no cover - compiled
    """Dijkstra from ``(sr, sc)`` over ``cost`` into ``cum`` (filled with ``inf`` by the caller).

    ``group``: ``(H, W)`` int32, the target group of each cell (-1: none); ``n_groups`` > 0
    stops the search as the module docstring says, 0 searches everything reachable.
    Returns the number of settled cells.
    """
    H, W = cost.shape
    N = H * W
    # indexed binary min-heap with decrease-key: hval/hidx the heap, pos the heap slot of a
    # cell (-1: never queued, -2: settled)
    hval = np.empty(N, np.float64)
    hidx = np.empty(N, np.int64)
    pos = np.full(N, -1, np.int64)
    gmin = np.full(max(n_groups, 1), np.inf)
    remaining = n_groups
    last = np.inf
    s = sr * W + sc
    hval[0] = 0.0
    hidx[0] = s
    pos[s] = 0
    size = 1
    settled = 0
    while size > 0:
        v = hval[0]
        u = hidx[0]
        if n_groups > 0 and remaining == 0 and v > last:
            break
        size = _heap_pop(hval, hidx, pos, size)
        pos[u] = -2
        ur = u // W
        uc = u - ur * W
        cum[ur, uc] = v
        settled += 1
        if n_groups > 0:
            g = group[ur, uc]
            if g >= 0 and gmin[g] == np.inf:
                gmin[g] = v
                remaining -= 1
                if remaining == 0:
                    last = v
        cu = cost[ur, uc]
        for k in range(8):
            r = ur + dr[k]
            c2 = uc + dc[k]
            if r < 0 or r >= H or c2 < 0 or c2 >= W:
                continue
            w = r * W + c2
            p = pos[w]
            if p == -2:
                continue
            cw = cost[r, c2]
            if cw < 0 or cw == np.inf:
                continue
            nv = v + half_len[k] * (cu + cw)
            if nv == np.inf:
                continue
            if p == -1:
                i = size
                size += 1
            elif nv < hval[p]:
                i = p
            else:
                continue
            _heap_sift_up(hval, hidx, pos, i, nv, w)
    return settled


def _search_buckets_py(cost, sr, sc, group, n_groups, cum, dr, dc, half_len, delta, n_buckets):  # pragma: no cover
    """:func:`_search_py` with a bucket queue (Dial's algorithm) instead of the heap.

    ``delta`` is a bucket's width, a little below the smallest step cost: a settled cell can
    then only put cells into later buckets, so every cell of the bucket being emptied has its
    final distance already (the same minimum over its neighbours as the heap's, so the same
    floats). ``n_buckets`` > the largest step cost / ``delta`` + 1 (a ring of buckets).
    """
    H, W = cost.shape
    N = H * W
    inv = 1.0 / delta
    tent = np.full(N, np.inf)
    done = np.zeros(N, np.bool_)
    head = np.full(n_buckets, -1, np.int64)
    cap = 8 * N + 1
    enode = np.empty(cap, np.int64)
    enext = np.empty(cap, np.int64)
    gmin = np.full(max(n_groups, 1), np.inf)
    remaining = n_groups
    s = sr * W + sc
    tent[s] = 0.0
    enode[0] = s
    enext[0] = -1
    head[0] = 0
    used = 1
    live = 1
    k = 0
    settled = 0
    while live > 0:
        b = k % n_buckets
        while head[b] != -1:
            e = head[b]
            head[b] = enext[e]
            live -= 1
            u = enode[e]
            if done[u]:
                continue
            v = tent[u]
            if int(v * inv) != k:  # queued again later with a smaller value, or stale
                continue
            done[u] = True
            ur = u // W
            uc = u - ur * W
            cum[ur, uc] = v
            settled += 1
            if n_groups > 0:
                g = group[ur, uc]
                if g >= 0 and gmin[g] == np.inf:
                    gmin[g] = v
                    remaining -= 1
            cu = cost[ur, uc]
            for j in range(8):
                r = ur + dr[j]
                c2 = uc + dc[j]
                if r < 0 or r >= H or c2 < 0 or c2 >= W:
                    continue
                w = r * W + c2
                if done[w]:
                    continue
                cw = cost[r, c2]
                if cw < 0 or cw == np.inf:
                    continue
                nv = v + half_len[j] * (cu + cw)
                if nv < tent[w]:
                    tent[w] = nv
                    kb = int(nv * inv) % n_buckets
                    enode[used] = w
                    enext[used] = head[kb]
                    head[kb] = used
                    used += 1
                    live += 1
        if n_groups > 0 and remaining == 0:
            break  # every cell up to the largest group minimum (in this bucket or before) is settled
        k += 1
    return settled


def _astar_py(cost, sr, sc, goal, gr, gc, radius, hmul, dr, dc, half_len, pred):  # pragma: no cover - compiled
    """A* from ``(sr, sc)`` to the nearest cell where ``goal`` is True, on the geometric costs
    of :func:`_search_py`. Heuristic: ``hmul`` (the smallest cell cost) times the octile
    distance to ``(gr, gc)`` less ``radius`` (the largest octile distance from there to a goal
    cell), at least 0: consistent, and 0 on every goal cell, so the first goal cell taken off
    the queue is one of least path cost. ``pred`` (``(H, W)`` int8, filled with -1) gets each
    reached cell's step from its predecessor. Returns the goal cell's flat index and its cost
    (-1, inf when none is reachable)."""
    H, W = cost.shape
    N = H * W
    hval = np.empty(N, np.float64)
    hidx = np.empty(N, np.int64)
    pos = np.full(N, -1, np.int64)
    g = np.full(N, np.inf)
    s = sr * W + sc
    g[s] = 0.0
    hval[0] = 0.0
    hidx[0] = s
    pos[s] = 0
    size = 1
    r2 = math.sqrt(2.0) - 2.0
    while size > 0:
        u = hidx[0]
        size = _heap_pop(hval, hidx, pos, size)
        pos[u] = -2
        ur = u // W
        uc = u - ur * W
        if goal[ur, uc]:
            return u, g[u]
        gu = g[u]
        cu = cost[ur, uc]
        for k in range(8):
            r = ur + dr[k]
            c2 = uc + dc[k]
            if r < 0 or r >= H or c2 < 0 or c2 >= W:
                continue
            w = r * W + c2
            p = pos[w]
            if p == -2:
                continue
            cw = cost[r, c2]
            if cw < 0 or cw == np.inf:
                continue
            nv = gu + half_len[k] * (cu + cw)
            if nv >= g[w]:
                continue
            g[w] = nv
            pred[r, c2] = k
            a = abs(r - gr)
            b = abs(c2 - gc)
            octile = (a + b) + r2 * min(a, b)
            h = hmul * (octile - radius)
            f = nv + (h if h > 0.0 else 0.0)
            i = size if p == -1 else p
            if p == -1:
                size += 1
            _heap_sift_up(hval, hidx, pos, i, f, w)
    return -1, np.inf


def _resume_py(cost, cum, hval, hidx, pos, state, qmark, qid, tr, tc, dr, dc, half_len):  # pragma: no cover
    """Continue the heap search of a :class:`PathField` until the cells ``(tr, tc)`` are all
    settled (or nothing is left to settle). ``state`` = ``[heap size, settled count]``;
    ``qmark``/``qid`` stamp this query's cells. Returns how many of them stay unsettled."""
    H, W = cost.shape
    remaining = 0
    for k in range(tr.shape[0]):
        w = tr[k] * W + tc[k]
        if pos[w] != -2 and qmark[w] != qid:
            qmark[w] = qid
            remaining += 1
    size = state[0]
    while remaining > 0 and size > 0:
        v = hval[0]
        u = hidx[0]
        size = _heap_pop(hval, hidx, pos, size)
        pos[u] = -2
        ur = u // W
        uc = u - ur * W
        cum[ur, uc] = v
        state[1] += 1
        if qmark[u] == qid:
            remaining -= 1
        cu = cost[ur, uc]
        for k in range(8):
            r = ur + dr[k]
            c2 = uc + dc[k]
            if r < 0 or r >= H or c2 < 0 or c2 >= W:
                continue
            w = r * W + c2
            p = pos[w]
            if p == -2:
                continue
            cw = cost[r, c2]
            if cw < 0 or cw == np.inf:
                continue
            nv = v + half_len[k] * (cu + cw)
            if nv == np.inf:
                continue
            if p == -1:
                i = size
                size += 1
            elif nv < hval[p]:
                i = p
            else:
                continue
            _heap_sift_up(hval, hidx, pos, i, nv, w)
    state[0] = size
    return remaining


_search = _numba.njit(cache=True, nogil=True)(_search_py) if _numba is not None else None
_astar = _numba.njit(cache=True, nogil=True)(_astar_py) if _numba is not None else None
_resume = _numba.njit(cache=True, nogil=True)(_resume_py) if _numba is not None else None
_search_buckets = (_numba.njit(cache=True, nogil=True)(_search_buckets_py) if _numba is not None else None)


def _run(cost, sr, sc, group, n_groups, cum):
    """The bucket search where every step costs > 0 (the agents' grids), else the heap."""
    fin = cost[np.isfinite(cost) & (cost >= 0)]
    lo = float(fin.min()) if fin.size else 0.0
    if lo > 0:
        hi = float(fin.max())
        delta = lo * (1.0 - 1e-6)  # a step costs at least lo (half of two cells, unit length)
        n_buckets = int(math.ceil(hi * math.sqrt(2.0) / delta)) + 2
        return _search_buckets(cost, sr, sc, group, n_groups, cum, _DR, _DC, _HALF_LEN, delta, n_buckets)
    return _search(cost, sr, sc, group, n_groups, cum, _DR, _DC, _HALF_LEN)


def grid_distances(cost: np.ndarray, start: tuple[int, int], targets: np.ndarray | None = None,
                   groups: np.ndarray | None = None) -> np.ndarray:
    """Cumulative geometric path cost from ``start`` to the cells of ``cost`` (see the module docstring).

    Args:
        cost: ``(H, W)`` float cost per unit length of each cell; ``inf`` (or < 0) is impassable.
        start: ``(row, col)`` start cell, inside the grid (its own cost is used as given).
        targets: ``(K, 2)`` int ``(row, col)`` cells the caller will read, inside the grid;
            ``None``: every reachable cell.
        groups: ``(K,)`` int group label of each target (default: each target its own group).

    Returns:
        ``(H, W)`` float64: the distance of every settled cell, ``inf`` elsewhere. Without
        targets every reachable cell is settled; with them at least every cell whose distance
        is at most the largest group minimum (so each target group's minimum is exact).
    """
    cost = np.ascontiguousarray(cost, dtype=np.float64)
    H, W = cost.shape
    sr, sc = int(start[0]), int(start[1])
    if not (0 <= sr < H and 0 <= sc < W):
        raise ValueError(f"grid_distances: start {start} outside the {H}x{W} grid")
    t = None if targets is None else np.asarray(targets, dtype=np.int64).reshape(-1, 2)
    if _search is None:
        return _skimage_distances(cost, (sr, sc), t)
    cum = np.full((H, W), np.inf)
    if t is None:
        _run(cost, sr, sc, np.full((1, 1), -1, np.int32), 0, cum)
        return cum
    if len(t) == 0:
        return cum
    if groups is None:
        lab = np.arange(len(t), dtype=np.int64)
    else:
        lab = np.asarray(groups).reshape(-1)
        if len(lab) != len(t):
            raise ValueError(f"grid_distances: {len(lab)} group labels for {len(t)} targets")
    # unreachable targets (impassable cells) would keep the search running to the end without
    # changing anything: left out; a cell in several groups counts for the one written last
    c = cost[t[:, 0], t[:, 1]]
    ok = (np.isfinite(c) & (c >= 0)) | ((t[:, 0] == sr) & (t[:, 1] == sc))
    if not ok.any():
        return cum
    t, lab = t[ok], lab[ok]
    group = np.full((H, W), -1, np.int64)
    group[t[:, 0], t[:, 1]] = lab
    _, compact = np.unique(group[t[:, 0], t[:, 1]], return_inverse=True)
    group = np.full((H, W), -1, np.int32)
    group[t[:, 0], t[:, 1]] = compact.reshape(-1)
    n = int(compact.max()) + 1
    _run(cost, sr, sc, group, n, cum)
    return cum


def _skimage_distances(cost: np.ndarray, start: tuple[int, int], targets: np.ndarray | None) -> np.ndarray:
    """The same distances with scikit-image (every target settled: no group stop)."""
    from skimage.graph import MCP_Geometric

    mcp = MCP_Geometric(cost, fully_connected=True)
    if targets is None:
        return mcp.find_costs([start])[0]
    ok = np.isfinite(cost[targets[:, 0], targets[:, 1]]) & (cost[targets[:, 0], targets[:, 1]] >= 0)
    ends = np.unique(targets[ok], axis=0)
    if len(ends) == 0:
        return np.full(cost.shape, np.inf)
    cum, _ = mcp.find_costs([start], [tuple(c) for c in ends.tolist()], find_all_ends=True)
    out = np.full(cost.shape, np.inf)
    out[ends[:, 0], ends[:, 1]] = cum[ends[:, 0], ends[:, 1]]
    return out


def grid_path(cost: np.ndarray, start: tuple[int, int], goal_cells: np.ndarray) -> np.ndarray | None:
    """Least-cost 8-connected path from ``start`` to the nearest of ``goal_cells`` on the
    geometric costs of :func:`grid_distances` (A*; see ``_astar_py``).

    Among paths of equal cost the one returned may differ from scikit-image's
    ``MCP_Geometric`` traceback (its queue breaks ties in another order); the cost is the same.

    Args:
        cost: ``(H, W)`` float cost per unit length; ``inf`` (or < 0) is impassable.
        start: ``(row, col)`` inside the grid.
        goal_cells: ``(K, 2)`` int cells inside the grid.

    Returns:
        ``(N, 2)`` int64 cells from ``start`` to the goal cell reached, or ``None`` if none is
        reachable.
    """
    cost = np.ascontiguousarray(cost, dtype=np.float64)
    H, W = cost.shape
    gcells = np.asarray(goal_cells, dtype=np.int64).reshape(-1, 2)
    if len(gcells) == 0:
        return None
    sr, sc = int(start[0]), int(start[1])
    if _astar is None:
        from skimage.graph import MCP_Geometric

        mcp = MCP_Geometric(cost, fully_connected=True)
        cum, _ = mcp.find_costs([(sr, sc)], [tuple(c) for c in gcells.tolist()], find_all_ends=False)
        reached = gcells[np.isfinite(cum[gcells[:, 0], gcells[:, 1]])]
        if len(reached) == 0:
            return None
        end = reached[int(np.argmin(cum[reached[:, 0], reached[:, 1]]))]
        return np.asarray(mcp.traceback(tuple(end)), dtype=np.int64)
    goal = np.zeros((H, W), np.bool_)
    goal[gcells[:, 0], gcells[:, 1]] = True
    centre = np.rint(gcells.mean(0)).astype(np.int64)
    a = np.abs(gcells - centre)
    radius = float(((a[:, 0] + a[:, 1]) + (math.sqrt(2.0) - 2.0) * np.minimum(a[:, 0], a[:, 1])).max())
    fin = cost[np.isfinite(cost) & (cost >= 0)]
    hmul = float(fin.min()) if fin.size else 0.0
    pred = np.full((H, W), -1, np.int8)
    end, _ = _astar(cost, sr, sc, goal, int(centre[0]), int(centre[1]), radius, max(hmul, 0.0),
                    _DR, _DC, _HALF_LEN, pred)
    if end < 0:
        return None
    cells = []
    r, c = divmod(int(end), W)
    while (r, c) != (sr, sc):
        cells.append((r, c))
        k = int(pred[r, c])
        r, c = r - int(_DR[k]), c - int(_DC[k])
    cells.append((sr, sc))
    return np.asarray(cells[::-1], dtype=np.int64)


class PathField:
    """The distances of :func:`grid_distances` from one start, computed only as far as they are read.

    Reading cells (``field[rows, cols]``, ``field[r0:r1, c0:c1]``, ``field[r, c]``) continues
    one Dijkstra search until those cells are settled, and returns their distances (``inf``
    where unreachable). Settled distances are final, so every value read is the full search's,
    bit for bit, whatever was read before; only as much of the grid is searched as the farthest
    cell read needs. Without numba the full field is computed at once.

    Args:
        cost: ``(H, W)`` float cost per unit length; ``inf`` (or < 0) is impassable.
        start: ``(row, col)`` inside the grid.
        scale: every value read is multiplied by this (the grid's cell size, for metres).
    """

    def __init__(self, cost: np.ndarray, start: tuple[int, int], scale: float = 1.0) -> None:
        self.cost = np.ascontiguousarray(cost, dtype=np.float64)
        H, W = self.cost.shape
        sr, sc = int(start[0]), int(start[1])
        if not (0 <= sr < H and 0 <= sc < W):
            raise ValueError(f"PathField: start {start} outside the {H}x{W} grid")
        self.scale = float(scale)
        self.shape = (H, W)
        self.cum = np.full((H, W), np.inf)
        if _resume is None:
            self.cum = _skimage_distances(self.cost, (sr, sc), None)
            self._done = True
            return
        N = H * W
        self._hval = np.empty(N, np.float64)
        self._hidx = np.empty(N, np.int64)
        self._pos = np.full(N, -1, np.int64)
        self._qmark = np.zeros(N, np.int64)
        self._qid = 0
        self._hval[0], self._hidx[0], self._pos[sr * W + sc] = 0.0, sr * W + sc, 0
        self._state = np.array([1, 0], np.int64)  # heap size, settled cells
        self._done = False

    @property
    def settled(self) -> int:
        """How many cells the search has settled so far."""
        return int(np.isfinite(self.cum).sum()) if self._done else int(self._state[1])

    def _settle(self, rows: np.ndarray, cols: np.ndarray) -> None:
        if self._done or self._state[0] == 0:
            return
        self._qid += 1
        _resume(self.cost, self.cum, self._hval, self._hidx, self._pos, self._state, self._qmark, self._qid,
                np.ascontiguousarray(rows, dtype=np.int64).reshape(-1),
                np.ascontiguousarray(cols, dtype=np.int64).reshape(-1), _DR, _DC, _HALF_LEN)

    def __getitem__(self, key: Any) -> Any:
        if not (isinstance(key, tuple) and len(key) == 2):
            raise TypeError(f"PathField: index with (rows, cols), got {key!r}")
        a, b = key
        if isinstance(a, slice) and isinstance(b, slice):
            r = np.arange(*a.indices(self.shape[0]))
            c = np.arange(*b.indices(self.shape[1]))
            rr, cc = np.meshgrid(r, c, indexing="ij")
            self._settle(rr, cc)
            return self.cum[a, b] * self.scale
        ra, cb = np.asarray(a), np.asarray(b)
        if ra.dtype.kind not in "iu" or cb.dtype.kind not in "iu":
            raise TypeError(f"PathField: rows and cols must be integers or slices, got {key!r}")
        ra, cb = np.broadcast_arrays(ra, cb)
        if ra.size and (ra.min() < 0 or cb.min() < 0 or ra.max() >= self.shape[0] or cb.max() >= self.shape[1]):
            raise IndexError(f"PathField: index outside the {self.shape[0]}x{self.shape[1]} grid")
        self._settle(ra, cb)
        out = self.cum[ra, cb] * self.scale
        return float(out) if out.ndim == 0 else out
