"""Occupancy grid with frontiers (the design card's alternative to the Voronoi graph).

:class:`OccupancyGrid` accumulates depth frames into a log-odds grid in the episode
frame; :class:`GridPlanner` (``planner=grid``) turns it into the same
:class:`~revolt.planners.graph_types.LocalGraph` as ``planner=voronoi``: frontier
clusters are the ghosts, free cells sampled on a lattice are the vertices, obstacle
blobs are the cliques. The frontier baseline agent and the ``astar`` controller reuse
:class:`OccupancyGrid` directly (its public attributes and methods are the API).

Log-odds update of cell :math:`c` per frame (one vote per cell and frame):

.. math::
    L_c \\leftarrow \\operatorname{clip}\\big(L_c + l_{hit}[c \\in H] - l_{free}[c \\in F],\\;
    L_{min}, L_{max}\\big)

with :math:`H` the cells holding an obstacle point and :math:`F` the cells inside the
frame's observed-free polygon (:meth:`revolt.planners.mapper.MapperStep.scan_polygon`),
less :math:`H`. Inside the frame's blind radius (where low obstacles are below the
field of view) free evidence only turns *unknown* cells free and never erodes an
obstacle seen earlier. States: occupied :math:`L \\ge \\tau_{occ}`, free
:math:`L \\le -\\tau_{free}`, unknown otherwise.

Cells: ``(row, col)`` with ``row = floor((y - y0) / r)``, ``col = floor((x - x0) / r)``,
``(x0, y0)`` = :attr:`OccupancyGrid.origin` (as :class:`revolt.scenes.navgrid.NavGrid`).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from revolt.core import Planner
from revolt.planners.dijkstra import PathField, grid_distances, grid_path
from revolt.planners.graph_types import Clique, Ghost, LocalGraph
from revolt.planners.mapper import Mapper, MapperStep, ObjectWindow
from revolt.planners.voronoi import attach_objects, convex_hull
from revolt.registries import PLANNERS
from revolt.types import AgentContext, Detection, Observations, Pose2D

UNKNOWN, FREE, OCCUPIED = 0, 1, 2


def exact_edt(free: np.ndarray, resolution_m: float) -> np.ndarray:
    """``(rows, cols)`` float32 metres from each cell centre to the nearest cell centre where
    ``free`` is False (1e6 where there is none), exactly :math:`r\\sqrt{k}`, ``k`` the integer
    squared cell distance: OpenCV's precise distance transform (within about 1e-6 of it, by
    an amount that depends on the array's extent) recovers ``k`` by rounding its square."""
    src = np.ascontiguousarray(free, dtype=np.uint8)
    if src.all():
        return np.full(src.shape, 1e6, np.float32)
    d = cv2.distanceTransform(src, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    k = np.rint(np.square(d, dtype=np.float64))
    return (np.sqrt(k) * resolution_m).astype(np.float32)


@dataclass
class Frontier:
    """A cluster of frontier cells (free cells next to unknown ones).

    Args:
        position: ``(2,)`` the cluster's frontier cell nearest to its centroid (episode frame).
        centroid: ``(2,)`` mean of the cluster's cells.
        cells: ``(K, 2)`` episode-frame centres of its cells.
        direction: ``(2,)`` unit vector from the free side into the unknown.
        size: ``K``.
    """

    position: np.ndarray
    centroid: np.ndarray
    cells: np.ndarray
    direction: np.ndarray
    size: int


class OccupancyGrid:
    """Log-odds occupancy grid in the episode frame, growing or rolling.

    Args:
        resolution_m: cell edge ``r``, metres.
        size_m: initial (growing) or fixed (rolling) side length, metres.
        rolling: keep a fixed ``size_m`` window, re-centred on the robot when it gets within
            ``size_m / 4`` of an edge (the controller's local map); else grow to fit what is seen.
        hit_logodds: :math:`l_{hit}`.
        free_logodds: :math:`l_{free}`.
        min_logodds: :math:`L_{min}`.
        max_logodds: :math:`L_{max}`.
        occupied_threshold: :math:`\\tau_{occ}`.
        free_threshold: :math:`\\tau_{free}`.

    Attributes:
        logodds: ``(rows, cols)`` float32 log-odds.
        origin: ``(2,)`` episode-frame corner of cell ``(0, 0)``, metres.
    """

    def __init__(
        self,
        resolution_m: float = 0.05,
        size_m: float = 16.0,
        rolling: bool = False,
        hit_logodds: float = 1.0,
        free_logodds: float = 0.4,
        min_logodds: float = -2.0,
        max_logodds: float = 4.0,
        occupied_threshold: float = 0.5,
        free_threshold: float = 0.1,
    ) -> None:
        if not resolution_m > 0 or not size_m > 0:
            raise ValueError(f"OccupancyGrid: resolution_m and size_m must be > 0, got {resolution_m!r}, {size_m!r}")
        self.resolution_m = float(resolution_m)
        self.size_m = float(size_m)
        self.rolling = bool(rolling)
        self.hit_logodds = float(hit_logodds)
        self.free_logodds = float(free_logodds)
        self.min_logodds = float(min_logodds)
        self.max_logodds = float(max_logodds)
        self.occupied_threshold = float(occupied_threshold)
        self.free_threshold = float(free_threshold)
        self.reset()

    def reset(self, center_xy: Sequence[float] = (0.0, 0.0)) -> None:
        """Forget everything; an all-unknown grid of ``size_m`` centred on ``center_xy``."""
        n = int(math.ceil(self.size_m / self.resolution_m))
        self.logodds = np.zeros((n, n), np.float32)
        self.origin = self._snap(np.asarray(center_xy, dtype=np.float64) - n * self.resolution_m / 2)
        self._version = 0
        self._cache: dict[Any, Any] = {}
        self._near: np.ndarray | None = None  # clearance_near(): kept across changes, updated in boxes
        self._near_boxes: list[tuple[int, int, int, int]] = []

    def _snap(self, xy: np.ndarray) -> np.ndarray:
        return np.floor(np.asarray(xy, dtype=np.float64) / self.resolution_m) * self.resolution_m

    # -- coordinates -------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.logodds.shape  # type: ignore[return-value]

    def world_to_cell(self, xy: Any) -> np.ndarray:
        """Episode-frame ``(..., 2)`` metres → ``(..., 2)`` int ``(row, col)``."""
        q = (np.asarray(xy, dtype=np.float64) - self.origin) / self.resolution_m
        return np.stack([np.floor(q[..., 1]), np.floor(q[..., 0])], -1).astype(np.int64)

    def cell_to_world(self, rc: Any) -> np.ndarray:
        """``(..., 2)`` ``(row, col)`` → episode-frame cell centres ``(..., 2)``, metres."""
        rc = np.asarray(rc, dtype=np.float64)
        return np.stack([self.origin[0] + (rc[..., 1] + 0.5) * self.resolution_m,
                         self.origin[1] + (rc[..., 0] + 0.5) * self.resolution_m], -1)

    def in_grid(self, rc: np.ndarray) -> np.ndarray:
        rc = np.asarray(rc)
        return (rc[..., 0] >= 0) & (rc[..., 0] < self.shape[0]) & (rc[..., 1] >= 0) & (rc[..., 1] < self.shape[1])

    # -- extent ------------------------------------------------------------------------
    def _shift(self, new_origin: np.ndarray, new_shape: tuple[int, int]) -> None:
        new = np.zeros(new_shape, np.float32)
        off = np.round((self.origin - new_origin) / self.resolution_m).astype(np.int64)  # (dx, dy) cells
        h, w = self.shape
        r0, c0 = off[1], off[0]
        sr0, sc0 = max(0, -r0), max(0, -c0)
        dr0, dc0 = max(0, r0), max(0, c0)
        nh = min(h - sr0, new_shape[0] - dr0)
        nw = min(w - sc0, new_shape[1] - dc0)
        if nh > 0 and nw > 0:
            new[dr0:dr0 + nh, dc0:dc0 + nw] = self.logodds[sr0:sr0 + nh, sc0:sc0 + nw]
        self.logodds = new
        self.origin = new_origin
        self._version += 1
        self._cache = {}
        self._near = None

    def ensure_contains(self, lo: Sequence[float], hi: Sequence[float], pad_m: float = 2.0) -> None:
        """Grow (never shrink) so the box ``lo``–``hi`` (episode metres) fits with ``pad_m`` to spare.

        A rolling grid instead re-centres on the box centre when the box leaves its inner half.
        """
        lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
        r = self.resolution_m
        top = self.origin + np.array([self.shape[1], self.shape[0]]) * r
        if self.rolling:
            margin = self.size_m / 4
            if (lo - margin < self.origin).any() or (hi + margin > top).any():
                c = (lo + hi) / 2
                self._shift(self._snap(c - self.shape[1] * r / 2), self.shape)
            return
        if (lo >= self.origin).all() and (hi <= top).all():
            return
        new_lo = self._snap(np.minimum(self.origin, lo - pad_m))
        new_hi = np.maximum(top, hi + pad_m)
        n = np.ceil((new_hi - new_lo) / r).astype(np.int64)
        self._shift(new_lo, (int(n[1]), int(n[0])))

    # -- integration ---------------------------------------------------------------------
    def integrate(self, step: MapperStep, robot_radius_m: float = 0.0) -> None:
        """Add one mapper step (obstacle points + observed-free scan polygon).

        Args:
            step: the frame's :class:`MapperStep` (episode frame).
            robot_radius_m: cells within this of the robot are marked free (it stands there).
        """
        poly = step.scan_polygon(shrink_m=self.resolution_m)
        pts = poly
        if len(step.obstacles):
            pts = np.concatenate([poly, step.obstacles[:, :2]], 0)
        self.ensure_contains(pts.min(0), pts.max(0))
        r = self.resolution_m
        h, w = self.shape
        # bounding box of this frame's footprint (work on a sub-window only)
        c_lo = np.clip(np.floor((pts.min(0) - self.origin) / r).astype(np.int64) - 1, 0, [w - 1, h - 1])
        c_hi = np.clip(np.ceil((pts.max(0) - self.origin) / r).astype(np.int64) + 1, 0, [w - 1, h - 1])
        sub = (slice(c_lo[1], c_hi[1] + 1), slice(c_lo[0], c_hi[0] + 1))
        sh = (c_hi[1] - c_lo[1] + 1, c_hi[0] - c_lo[0] + 1)
        sub_origin = self.origin + c_lo * r
        free = np.zeros(sh, np.uint8)
        p = (poly - sub_origin) / r - 0.5
        cv2.fillPoly(free, [np.round(p * 16).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=4)
        hit = np.zeros(sh, bool)
        if len(step.obstacles):
            rc = self.world_to_cell(step.obstacles[:, :2]) - np.array([c_lo[1], c_lo[0]])
            inb = (rc[:, 0] >= 0) & (rc[:, 0] < sh[0]) & (rc[:, 1] >= 0) & (rc[:, 1] < sh[1])
            hit[rc[inb, 0], rc[inb, 1]] = True
        L = self.logodds[sub]
        freem = (free > 0) & ~hit
        blind = np.zeros(sh, np.uint8)
        if step.blind_m > 0 and math.isfinite(step.blind_m):
            cc = (np.array([step.pose.x, step.pose.y]) - sub_origin) / r - 0.5
            cv2.circle(blind, (int(round(cc[0] * 16)), int(round(cc[1] * 16))),
                       int(round(step.blind_m / r * 16)), 1, -1, lineType=cv2.LINE_8, shift=4)
        elif not math.isfinite(step.blind_m):
            blind[:] = 1
        bl = blind > 0
        far = freem & ~bl
        near = freem & bl & (np.abs(L) < 1e-6)
        L[far] -= self.free_logodds
        L[near] = -self.free_logodds
        L[hit] += self.hit_logodds
        np.clip(L, self.min_logodds, self.max_logodds, out=L)
        self._changed(int(c_lo[1]), int(c_hi[1]) + 1, int(c_lo[0]), int(c_hi[0]) + 1)
        if robot_radius_m > 0:
            self.clear_disk(step.pose.xy, robot_radius_m)
        self._version += 1
        self._cache = {}

    def clear_disk(self, xy: Sequence[float], radius_m: float) -> None:
        """Mark cells within ``radius_m`` of ``xy`` free (where the robot's body is)."""
        self._paint_disk(xy, radius_m, -self.free_logodds * 2)

    def mark_occupied(self, xy: np.ndarray, radius_m: float = 0.0) -> None:
        """Mark cells at ``(M, 2)`` episode points (and within ``radius_m``) occupied."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if len(xy) == 0:
            return
        self.ensure_contains(xy.min(0) - radius_m, xy.max(0) + radius_m)
        for q in xy:
            self._paint_disk(q, radius_m, self.max_logodds)

    def forget(self, xy: np.ndarray, radius_m: float = 0.0) -> None:
        """Turn cells at ``(M, 2)`` episode points (and within ``radius_m``) back to unknown."""
        for q in np.asarray(xy, dtype=np.float64).reshape(-1, 2):
            self._paint_disk(q, radius_m, 0.0)

    def _paint_disk(self, xy: Sequence[float], radius_m: float, value: float) -> None:
        r = self.resolution_m
        c = (np.asarray(xy, dtype=np.float64) - self.origin) / r - 0.5
        mask = np.zeros(self.shape, np.uint8)
        cv2.circle(mask, (int(round(c[0] * 16)), int(round(c[1] * 16))), max(int(round(radius_m / r * 16)), 0),
                   1, -1, lineType=cv2.LINE_8, shift=4)
        self.logodds[mask > 0] = value
        k = int(math.ceil(radius_m / r)) + 2  # the disk's box (cells), with a cell to spare
        cr, cc = int(math.floor(c[1] + 0.5)), int(math.floor(c[0] + 0.5))
        self._changed(cr - k, cr + k + 1, cc - k, cc + k + 1)
        self._version += 1
        self._cache = {}

    def _changed(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Cells ``[r0, r1) x [c0, c1)`` (clipped) may have changed state: :meth:`clearance_near`
        updates around them."""
        if self._near is not None:
            self._near_boxes.append((r0, r1, c0, c1))

    # -- derived maps --------------------------------------------------------------------
    def states(self) -> np.ndarray:
        """``(rows, cols)`` int8: ``UNKNOWN`` 0, ``FREE`` 1, ``OCCUPIED`` 2."""
        if "states" not in self._cache:
            s = np.zeros(self.shape, np.int8)
            s[self.logodds <= -self.free_threshold] = FREE
            s[self.logodds >= self.occupied_threshold] = OCCUPIED
            self._cache["states"] = s
        return self._cache["states"]

    @property
    def occupied(self) -> np.ndarray:
        return self.states() == OCCUPIED

    @property
    def free(self) -> np.ndarray:
        return self.states() == FREE

    @property
    def unknown(self) -> np.ndarray:
        return self.states() == UNKNOWN

    def clearance(self) -> np.ndarray:
        """``(rows, cols)`` float32 metres from each cell centre to the nearest occupied
        cell centre (``inf``-like large where none is in the grid): the exact Euclidean
        distance :math:`r\\sqrt{k}` with :math:`k = \\Delta_{row}^2 + \\Delta_{col}^2` an integer
        (:func:`exact_edt`), so the value of a cell does not depend on how much of the grid
        was searched (:meth:`clearance_near` relies on it)."""
        if "clearance" not in self._cache:
            self._cache["clearance"] = exact_edt(self.logodds < self.occupied_threshold, self.resolution_m)
        return self._cache["clearance"]

    #: :meth:`clearance_near` is exact below this many metres (and at least this above).
    NEAR_CLEARANCE_M = 0.5

    def clearance_near(self, below_m: float | None = None) -> np.ndarray:
        """:meth:`clearance` where it is below :attr:`NEAR_CLEARANCE_M` (bit for bit), and a value
        of at least :attr:`NEAR_CLEARANCE_M` elsewhere: what a test ``clearance < x`` (or ``> x``)
        with ``x`` below that needs. Kept across map changes and recomputed only around the cells
        that changed (a box grown by that distance, over a box grown by twice it: a cell nearer
        than it to an obstacle has that obstacle inside), not over the whole grid each step.

        ``below_m``: the largest threshold the caller compares with; at or above
        :attr:`NEAR_CLEARANCE_M` the exact :meth:`clearance` is returned."""
        cap = self.NEAR_CLEARANCE_M
        if below_m is not None and below_m >= cap:
            return self.clearance()
        if self._near is None:
            self._near = self.clearance().copy()
            self._near_boxes = []
            return self._near
        if self._near_boxes:
            r = self.resolution_m
            m = int(math.ceil(cap / r)) + 1
            H, W = self.shape
            occ_thr = self.occupied_threshold
            b = np.asarray(self._near_boxes)
            boxes = self._near_boxes
            union = (int(b[:, 0].min()), int(b[:, 1].max()), int(b[:, 2].min()), int(b[:, 3].max()))
            if (union[1] - union[0]) * (union[3] - union[2]) <= int(((b[:, 1] - b[:, 0]) * (b[:, 3] - b[:, 2])).sum()):
                boxes = [union]  # successive frames overlap: one pass over their union
            for r0, r1, c0, c1 in boxes:
                u = (max(r0 - m, 0), min(r1 + m, H), max(c0 - m, 0), min(c1 + m, W))
                e = (max(r0 - 2 * m, 0), min(r1 + 2 * m, H), max(c0 - 2 * m, 0), min(c1 + 2 * m, W))
                if u[0] >= u[1] or u[2] >= u[3]:
                    continue
                d = exact_edt(self.logodds[e[0]:e[1], e[2]:e[3]] < occ_thr, r)
                self._near[u[0]:u[1], u[2]:u[3]] = d[u[0] - e[0]:u[1] - e[0], u[2] - e[2]:u[3] - e[2]]
            self._near_boxes = []
        return self._near

    def traversable(self, radius_m: float, unknown_ok: bool = True) -> np.ndarray:
        """``(rows, cols)`` bool: clearance > ``radius_m`` and free (or unknown, if allowed)."""
        key = ("trav", round(radius_m, 6), unknown_ok)
        if key not in self._cache:
            t = self.clearance_near(radius_m) > radius_m
            t &= (self.states() != OCCUPIED) if unknown_ok else self.free
            self._cache[key] = t
        return self._cache[key]

    def frontiers(self, min_size: int = 5, radius_m: float = 0.0) -> list[Frontier]:
        """Clusters (8-connected) of free cells with an unknown 4-neighbour.

        Args:
            min_size: clusters with fewer cells are dropped.
            radius_m: keep only frontier cells with at least this clearance (reachable
                by a robot of that radius); 0 keeps all.

        Returns:
            Frontiers, largest first.
        """
        st = self.states()
        unk = (st == UNKNOWN).astype(np.uint8)
        cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
        near_unk = cv2.dilate(unk, cross) > 0
        fr = (st == FREE) & near_unk
        if radius_m > 0:
            fr &= self.clearance_near(radius_m) > radius_m
        if not fr.any():
            return []
        n, lab, stats, _ = cv2.connectedComponentsWithStats(fr.astype(np.uint8), connectivity=8)
        out: list[Frontier] = []
        u = unk.astype(np.int8)
        up = np.zeros_like(u)
        dn = np.zeros_like(u)
        lf = np.zeros_like(u)
        rt = np.zeros_like(u)
        up[:-1] = u[1:]
        dn[1:] = u[:-1]
        rt[:, :-1] = u[:, 1:]
        lf[:, 1:] = u[:, :-1]
        gx = (rt - lf).astype(np.float64)  # +x (cols) towards unknown
        gy = (up - dn).astype(np.float64)  # +y (rows)
        for k in range(1, n):
            if stats[k, cv2.CC_STAT_AREA] < min_size:
                continue
            x0, y0 = stats[k, cv2.CC_STAT_LEFT], stats[k, cv2.CC_STAT_TOP]
            w, h = stats[k, cv2.CC_STAT_WIDTH], stats[k, cv2.CC_STAT_HEIGHT]
            rr, cc = np.nonzero(lab[y0:y0 + h, x0:x0 + w] == k)
            rr, cc = rr + y0, cc + x0
            cells = self.cell_to_world(np.stack([rr, cc], 1))
            cen = cells.mean(0)
            pos = cells[int(np.argmin(np.linalg.norm(cells - cen, axis=1)))]
            d = np.array([gx[rr, cc].sum(), gy[rr, cc].sum()])
            nd = float(np.linalg.norm(d))
            out.append(Frontier(position=pos, centroid=cen, cells=cells,
                                direction=d / nd if nd > 0 else np.zeros(2), size=len(rr)))
        out.sort(key=lambda f: -f.size)
        return out

    def obstacle_blobs(self, min_cells: int = 4, close_m: float = 0.1) -> list[np.ndarray]:
        """Occupied connected components (after a morphological closing of ``close_m``)
        as ``(K, 2)`` episode-frame cell centres each."""
        occ = self.occupied.astype(np.uint8)
        k = max(int(round(close_m / self.resolution_m)) * 2 + 1, 1)
        if k > 1:
            occ = cv2.morphologyEx(occ, cv2.MORPH_CLOSE, np.ones((k, k), np.uint8))
        n, lab, stats, _ = cv2.connectedComponentsWithStats(occ, connectivity=8)
        out = []
        for i in range(1, n):
            if stats[i, cv2.CC_STAT_AREA] >= min_cells:
                x0, y0 = stats[i, cv2.CC_STAT_LEFT], stats[i, cv2.CC_STAT_TOP]
                w, h = stats[i, cv2.CC_STAT_WIDTH], stats[i, cv2.CC_STAT_HEIGHT]
                rr, cc = np.nonzero(lab[y0:y0 + h, x0:x0 + w] == i)
                out.append(self.cell_to_world(np.stack([rr + y0, cc + x0], 1)))
        return out

    # -- path distances --------------------------------------------------------------------
    def path_distances(self, start_xy: Sequence[float], radius_m: float, unknown_cost: float = 1.0,
                       margin_m: float = 1.5, targets: np.ndarray | None = None,
                       groups: np.ndarray | None = None) -> np.ndarray:
        """``(rows, cols)`` path distance in metres from ``start_xy`` (episode frame) to every
        cell, 8-connected (diagonal steps cost √2 cells): free cells cost 1 per metre, unknown
        ones ``unknown_cost`` (>= 1; a map from depth is sparse, so paths may cross unseen
        floor), cells whose clearance is at most ``radius_m`` and occupied cells are impassable
        (``inf``); the start cell is always passable. Only the bounding box of the mapped cells
        and the start, grown by ``margin_m``, is searched (everything outside is ``inf``);
        ``inf`` everywhere when the start is outside the grid.

        ``targets``: ``(K, 2)`` int ``(row, col)`` cells the caller will read (out-of-grid rows
        are ignored). The search then stops once every target cell inside the searched box is
        settled (Dijkstra: their distances are final, equal to the full search's bit for bit)
        and only the target cells hold distances; every other cell is ``inf``. ``None``: the
        full field. ``groups``: ``(K,)`` labels of the targets (the cells of one frontier
        cluster share one) when only each group's nearest cells are read: the search then
        stops once every group's minimum is settled, and a target cell farther than its group's
        minimum may read ``inf`` (:func:`revolt.planners.dijkstra.grid_distances`; each group's
        minimum, and which cells attain it, are those of the full search). The search is the
        compiled one of :mod:`revolt.planners.dijkstra` (bit for bit scikit-image's
        ``MCP_Geometric``)."""
        out = np.full(self.shape, np.inf)
        box = self._search_box(start_xy, radius_m, unknown_cost, margin_m)
        if box is None:
            return out
        (r0, r1, c0, c1), cost, start = box
        if targets is None:
            out[r0:r1, c0:c1] = grid_distances(cost, start) * self.resolution_m
            return out
        t = np.asarray(targets, dtype=np.int64).reshape(-1, 2)
        lab = np.arange(len(t)) if groups is None else np.asarray(groups).reshape(-1)
        if len(lab) != len(t):
            raise ValueError(f"path_distances: {len(lab)} group labels for {len(t)} targets")
        inb = (t[:, 0] >= r0) & (t[:, 0] < r1) & (t[:, 1] >= c0) & (t[:, 1] < c1)
        t, lab = t[inb], lab[inb]
        if len(t) == 0:
            return out
        local = t - np.array([r0, c0])
        cum = grid_distances(cost, start, local, lab)
        out[t[:, 0], t[:, 1]] = cum[local[:, 0], local[:, 1]] * self.resolution_m
        return out

    def _search_box(self, start_xy: Sequence[float], radius_m: float, unknown_cost: float,
                    margin_m: float) -> tuple[tuple[int, int, int, int], np.ndarray, tuple[int, int]] | None:
        """``((r0, r1, c0, c1), cost, start)`` of :meth:`path_distances`' search (the box, its
        cell costs, the start cell in it); ``None`` when the start is outside the grid."""
        s = self.world_to_cell(np.asarray(start_xy, dtype=np.float64))
        if not self.in_grid(s):
            return None
        unknown = self.unknown
        rows, cols = np.nonzero(~unknown)
        m = int(math.ceil(margin_m / self.resolution_m))
        r0 = max(min(int(rows.min()) if len(rows) else s[0], s[0]) - m, 0)
        r1 = min(max(int(rows.max()) if len(rows) else s[0], s[0]) + m + 1, self.shape[0])
        c0 = max(min(int(cols.min()) if len(cols) else s[1], s[1]) - m, 0)
        c1 = min(max(int(cols.max()) if len(cols) else s[1], s[1]) + m + 1, self.shape[1])
        trav = self.traversable(radius_m, unknown_ok=True)[r0:r1, c0:c1]
        cost = np.where(trav, 1.0, np.inf)
        cost[trav & unknown[r0:r1, c0:c1]] = float(unknown_cost)
        cost[s[0] - r0, s[1] - c0] = 1.0
        return (r0, r1, c0, c1), cost, (int(s[0] - r0), int(s[1] - c0))

    def path_field(self, start_xy: Sequence[float], radius_m: float, unknown_cost: float = 1.0,
                   margin_m: float = 1.5) -> "GridPathField":
        """:meth:`path_distances`' full field (metres), searched only as far as it is read
        (:class:`GridPathField`): every value read is the full field's, bit for bit."""
        box = self._search_box(start_xy, radius_m, unknown_cost, margin_m)
        if box is None:
            return GridPathField(self.shape, None, (0, 0, 0, 0))
        b, cost, start = box
        return GridPathField(self.shape, PathField(cost, start, self.resolution_m), b)

    # -- planning ------------------------------------------------------------------------
    def plan(
        self,
        start_xy: Sequence[float],
        goal_xy: Sequence[float],
        radius_m: float,
        goal_tolerance_m: float = 0.0,
        unknown_ok: bool = True,
        unknown_cost: float = 1.0,
        proximity_m: float = 0.0,
        proximity_cost: float = 0.0,
        escape_m: float = 0.0,
        escape_cost: float = 3.0,
    ) -> np.ndarray | None:
        """Shortest 8-connected path on the traversable cells (A* with an octile heuristic,
        :func:`revolt.planners.dijkstra.grid_path`), stopping at the first goal cell.

        Cell cost: 1 on free cells, ``unknown_cost`` on unknown cells, plus
        ``proximity_cost · (1 - c / proximity_m)`` where the clearance ``c`` is below
        ``proximity_m`` (keeps paths off walls), ∞ where not traversable.

        Args:
            start_xy: episode-frame start, metres (its own cell is always passable).
            goal_xy: episode-frame goal, metres; clipped into the grid.
            radius_m: inflation radius (the agent radius), metres.
            goal_tolerance_m: any traversable cell within this of the goal is a goal cell;
                if none is, the traversable cells nearest to the goal are.
            unknown_ok: let paths cross unknown cells (optimistic planning).
            unknown_cost: cost factor of an unknown cell.
            proximity_m: clearance below which the proximity cost applies, metres.
            proximity_cost: extra cost factor at zero clearance.
            escape_m: cells within this of the start that are inside the inflation but not
                occupied are passable at ``escape_cost`` (a robot standing in a tight spot can
                still leave it), metres.
            escape_cost: cost factor of those cells.

        Returns:
            ``(N, 2)`` episode-frame cell centres from start to goal, or ``None`` if no
            goal cell is reachable.
        """
        trav = self.traversable(radius_m, unknown_ok)
        cost = np.where(trav, 1.0, np.inf)
        if unknown_ok and unknown_cost != 1.0:
            cost[self.unknown & trav] = unknown_cost
        if proximity_m > 0 and proximity_cost > 0:
            c = self.clearance_near(proximity_m)
            pen = np.clip(1.0 - c / proximity_m, 0.0, 1.0) * proximity_cost
            cost = cost + pen
        s = self.world_to_cell(start_xy)
        if not self.in_grid(s):
            return None
        cost[s[0], s[1]] = 1.0
        if escape_m > 0:
            k = int(math.ceil(escape_m / self.resolution_m))
            r0, r1 = max(s[0] - k, 0), min(s[0] + k + 1, self.shape[0])
            c0, c1 = max(s[1] - k, 0), min(s[1] + k + 1, self.shape[1])
            rr, cc = np.mgrid[r0:r1, c0:c1]
            near = (np.hypot(rr - s[0], cc - s[1]) * self.resolution_m <= escape_m) & ~self.occupied[r0:r1, c0:c1]
            sub = cost[r0:r1, c0:c1]
            sub[near & ~np.isfinite(sub)] = escape_cost
        g = np.asarray(goal_xy, dtype=np.float64)
        top = self.origin + np.array([self.shape[1], self.shape[0]]) * self.resolution_m
        g = np.clip(g, self.origin + self.resolution_m / 2, top - self.resolution_m / 2)
        goal_cells = self._goal_cells(g, trav, goal_tolerance_m, s)
        if goal_cells is None:
            return None
        path = grid_path(cost, (int(s[0]), int(s[1])), goal_cells)
        if path is None:
            return None
        return self.cell_to_world(path)

    def _goal_cells(self, g: np.ndarray, trav: np.ndarray, tol_m: float, start: np.ndarray) -> np.ndarray | None:
        r = self.resolution_m
        gc = self.world_to_cell(g)
        for rad in (tol_m, tol_m + 0.3, tol_m + 1.0):
            k = int(math.ceil(rad / r)) + 1
            r0, r1 = max(gc[0] - k, 0), min(gc[0] + k + 1, self.shape[0])
            c0, c1 = max(gc[1] - k, 0), min(gc[1] + k + 1, self.shape[1])
            rr, cc = np.mgrid[r0:r1, c0:c1]
            cells = np.stack([rr.ravel(), cc.ravel()], 1)
            ok = trav[cells[:, 0], cells[:, 1]] | ((cells == start).all(1))
            d = np.linalg.norm(self.cell_to_world(cells) - g, axis=1)
            if ok.any() and d[ok].min() <= max(rad, r):
                if rad <= tol_m:
                    return cells[ok & (d <= max(rad, r))]
                return cells[ok & (d <= d[ok].min() + r)]
        return None


class GridPathField:
    """The path distances (metres) of :meth:`OccupancyGrid.path_field`, indexed like the
    ``(rows, cols)`` array :meth:`OccupancyGrid.path_distances` returns (``field[rows, cols]``
    with integer arrays, ``field[r0:r1, c0:c1]``, ``field[r, c]``; ``inf`` outside the searched
    box), each read running the search (:class:`revolt.planners.dijkstra.PathField`) only as far
    as it needs."""

    def __init__(self, shape: tuple[int, int], field: PathField | None, box: tuple[int, int, int, int]) -> None:
        self.shape = tuple(shape)
        self.field = field
        self.box = box

    def __getitem__(self, key: Any) -> Any:
        if not (isinstance(key, tuple) and len(key) == 2):
            raise TypeError(f"GridPathField: index with (rows, cols), got {key!r}")
        r0, r1, c0, c1 = self.box
        a, b = key
        if isinstance(a, slice) and isinstance(b, slice):
            ra, rb, _ = a.indices(self.shape[0])
            ca, cb, _ = b.indices(self.shape[1])
            out = np.full((max(rb - ra, 0), max(cb - ca, 0)), np.inf)
            ia, ib, ja, jb = max(ra, r0), min(rb, r1), max(ca, c0), min(cb, c1)
            if self.field is not None and ia < ib and ja < jb:
                out[ia - ra:ib - ra, ja - ca:jb - ca] = self.field[ia - r0:ib - r0, ja - c0:jb - c0]
            return out
        rows, cols = np.broadcast_arrays(np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64))
        out = np.full(rows.shape, np.inf)
        if self.field is not None and rows.size:
            inb = (rows >= r0) & (rows < r1) & (cols >= c0) & (cols < c1)
            if inb.any():
                out[inb] = self.field[rows[inb] - r0, cols[inb] - c0]
        return float(out) if out.ndim == 0 else out


# -- the planner ------------------------------------------------------------------------------
@PLANNERS.register("grid")
class GridPlanner(Planner):
    """Accumulated occupancy grid + frontiers, as a :class:`LocalGraph`.

    ghosts = frontier clusters (position on the frontier, direction into the unknown);
    vertices = free cells on a ``vertex_spacing_m`` lattice with clearance ≥ the agent
    radius, edges = 8-neighbour lattice links whose straight segment stays traversable;
    cliques = occupied blobs with their convex hulls and the detected objects near them.

    Args:
        resolution_m: grid cell, metres.
        size_m: initial grid side (it grows), metres.
        voxel_m: 3D voxel of the per-frame down-sampling, metres.
        stride: depth pixels used every ``stride`` in each direction.
        obstacle_min_z_m: obstacle height band, lower end, metres.
        obstacle_max_z_m: obstacle height band, upper end, metres.
        radius_m: agent radius for clearance; ``None`` = the agent's radius.
        vertex_spacing_m: lattice spacing of the vertices, metres.
        min_frontier_cells: smallest frontier cluster kept.
        attach_m: object-to-blob attachment distance, metres.
        object_window_steps: steps over which detections are fused into objects.
    """

    def __init__(
        self,
        resolution_m: float = 0.05,
        size_m: float = 16.0,
        voxel_m: float = 0.05,
        stride: int = 2,
        obstacle_min_z_m: float = 0.1,
        obstacle_max_z_m: float = 0.98,
        radius_m: float | None = None,
        vertex_spacing_m: float = 0.5,
        min_frontier_cells: int = 5,
        attach_m: float = 0.5,
        object_window_steps: int = 500,
    ) -> None:
        self.grid = OccupancyGrid(resolution_m=resolution_m, size_m=size_m, rolling=False)
        self.mapper = Mapper(1, voxel_m, obstacle_min_z_m, obstacle_max_z_m, stride=stride)
        self.objects = ObjectWindow(object_window_steps)
        self._radius = radius_m
        self.radius_m = 0.18 if radius_m is None else float(radius_m)
        if not vertex_spacing_m > 0:
            raise ValueError(f"planner grid: vertex_spacing_m must be > 0, got {vertex_spacing_m!r}")
        self.vertex_spacing_m = float(vertex_spacing_m)
        self.min_frontier_cells = int(min_frontier_cells)
        self.attach_m = float(attach_m)
        self.graph = LocalGraph()
        self.frontier_list: list[Frontier] = []
        self.steps = 0

    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        if self._radius is None:
            self.radius_m = float(context.agent_radius_m)
        self.grid.reset()
        self.mapper.reset(context.camera)
        self.objects.reset()
        self.graph = LocalGraph()
        self.frontier_list = []
        self.steps = 0

    def integrate(
        self, obs: Observations, pose: Pose2D, detections: Sequence[Detection] = (), pitch_rad: float = 0.0
    ) -> MapperStep:
        """Add a frame to :attr:`grid` (and its detections to the object window) without
        building the graph (cheap). See :meth:`revolt.core.Planner.integrate`."""
        st = self.mapper.integrate(obs["depth"], pose, pitch_rad)
        self.grid.integrate(st, robot_radius_m=self.radius_m)
        self.objects.add(detections, pose)
        self.steps += 1
        return st

    def frontiers(self) -> list[Frontier]:
        """Current frontier clusters reachable by the agent's body (clearance ≥ radius)."""
        self.frontier_list = self.grid.frontiers(self.min_frontier_cells, radius_m=self.radius_m)
        return self.frontier_list

    def update(
        self, obs: Observations, pose: Pose2D, detections: Sequence[Detection] = (), pitch_rad: float = 0.0
    ) -> LocalGraph:
        """Integrate one frame and return the grid's :class:`LocalGraph`."""
        self.integrate(obs, pose, detections, pitch_rad)
        self.graph = self.build_graph()
        return self.graph

    def build_graph(self) -> LocalGraph:
        """The :class:`LocalGraph` of the current grid (see the class docstring)."""
        g = self.grid
        objects = self.objects.fused()
        graph = LocalGraph(step=max(self.steps - 1, 0), objects=objects)
        trav = g.traversable(self.radius_m, unknown_ok=False)
        k = max(int(round(self.vertex_spacing_m / g.resolution_m)), 1)
        h, w = g.shape
        # lattice anchored in the episode frame so vertices do not move when the grid grows
        off = (-np.round(g.origin / g.resolution_m).astype(np.int64)) % k  # (dx, dy)
        rows = np.arange(off[1], h, k)
        cols = np.arange(off[0], w, k)
        rr, cc = np.meshgrid(rows, cols, indexing="ij")
        okm = trav[rr, cc]
        idx = -np.ones(okm.shape, np.int64)
        idx[okm] = np.arange(int(okm.sum()))
        graph.vertices = g.cell_to_world(np.stack([rr[okm], cc[okm]], 1))
        graph.clearance = g.clearance()[rr[okm], cc[okm]].astype(np.float64)
        edges = []
        nh, nw = idx.shape
        for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
            if dc >= 0:
                ia, ib = idx[: nh - dr, : nw - dc], idx[dr:, dc:]
            else:
                ia, ib = idx[: nh - dr, -dc:], idx[dr:, : nw + dc]
            m = (ia >= 0) & (ib >= 0)
            edges.append(np.stack([ia[m], ib[m]], 1))
        e = np.concatenate(edges, 0) if edges else np.zeros((0, 2), np.int64)
        if len(e):
            # the straight segment must stay traversable (sample at half-cell steps)
            pa, pb = graph.vertices[e[:, 0]], graph.vertices[e[:, 1]]
            n = int(math.ceil(self.vertex_spacing_m * math.sqrt(2) / (g.resolution_m / 2))) + 1
            good = np.ones(len(e), bool)
            for t in np.linspace(0, 1, n):
                rc = g.world_to_cell(pa + t * (pb - pa))
                good &= trav[rc[:, 0], rc[:, 1]]
            e = e[good]
        graph.edges = e.astype(np.int64).reshape(-1, 2)
        # ghosts = frontiers
        fr = self.frontiers()
        for f in fr:
            vi = -1
            if len(graph.vertices):
                d = np.linalg.norm(graph.vertices - f.position, axis=1)
                vi = int(np.argmin(d))
            graph.ghosts.append(Ghost(position=f.position, vertex=vi, direction=f.direction))
        # cliques = obstacle blobs
        for blob in g.obstacle_blobs():
            graph.cliques.append(Clique(id=len(graph.cliques), hull=convex_hull(blob), centroid=blob.mean(0),
                                        n_points=len(blob), points=blob))
        attach_objects(graph.cliques, objects, self.attach_m)
        return graph


__all__ = ["FREE", "OCCUPIED", "UNKNOWN", "Frontier", "GridPlanner", "OccupancyGrid"]
