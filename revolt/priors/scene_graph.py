"""The agent's partial scene graph (issue 26): observed regions with their objects, the openings
between them, and one unexplored stub per frontier — what ``value=scene_graph`` reads.

Built from what any agent of the navigation core has, at the moment it values its frontiers:

* **Regions** of the known map, by a room segmentation of the occupancy grid
  (:func:`segment_regions`): the grid is pooled to ``coarse_m`` cells (a cell is free when at
  least half its fine cells are known free and none is occupied); the free space's distance to
  the nearest non-free cell (walls, furniture, and the *unknown*) is thresholded at
  ``core_m`` — narrower passages (doors, ≈ 0.9 m) fall below it — so each room keeps a *core*;
  the cores' connected components (≥ ``min_core_cells``) seed a watershed of the free space
  (scikit-image), which gives every free cell to one core. Two regions whose cells touch are
  joined by an **opening** (a door or a narrowing).
* **Objects**: the core's remembered tracks (not rejected), each in the region of the labelled
  cell nearest its position (within ``attach_m``).
* **Stubs**: one per frontier, attached to the region of its goal point, with its door test
  (:func:`revolt.priors.frontier_value.door_gap`), its distance to the robot and the categories
  glimpsed beyond it (``B_f``, as the frontier head sees them).

The graph is plain numpy (:class:`PartialSceneGraph`); :mod:`revolt.priors.scene_graph_model`
turns it into tensors. The labels of the training data (:func:`stub_labels`) come from the
ground-truth house: the room a frontier leads into (the ceiling agents' rule) and the
**subtree** first reached through it, :meth:`revolt.scenes.house.House.subtree` with the regions
the agent has been in.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage

from revolt.priors.frontier_value import door_gap, frontier_evidence

__all__ = ["Segmentation", "segment_regions", "PartialSceneGraph", "build_partial_graph", "beyond_region",
           "stub_labels", "SEGMENT_DEFAULTS"]

#: :func:`segment_regions`'s defaults (also the checkpoint's record of what it was trained with)
SEGMENT_DEFAULTS = {"coarse_m": 0.2, "core_m": 0.5, "min_core_cells": 4, "attach_m": 0.8}


@dataclass
class Segmentation:
    """Regions of the known map on a coarse grid.

    Attributes:
        labels: ``(H, W)`` int32, 0 = no region, ``1..n`` the regions.
        origin: world ``(x, y)`` of the coarse cell ``(0, 0)``'s corner (episode frame), metres.
        cell_m: coarse cell size, metres.
        n: number of regions.
        area_m2: ``(n,)`` region areas (free coarse cells), m².
        centroid: ``(n, 2)`` region centroids (episode frame), metres.
        edges: ``(E, 2)`` int, region pairs ``(a, b)``, ``a < b``, 0-based, that touch.
        nearest: ``(2, H, W)`` indices of the labelled cell nearest each cell; ``near_m`` its distance.
    """

    labels: np.ndarray
    origin: np.ndarray
    cell_m: float
    n: int
    area_m2: np.ndarray
    centroid: np.ndarray
    edges: np.ndarray
    nearest: np.ndarray | None = None
    near_m: np.ndarray | None = None

    def region_of(self, xy: np.ndarray, within_m: float) -> np.ndarray:
        """``(N,)`` 0-based region of each episode-frame point ``(N, 2)`` (the labelled cell nearest
        it, if within ``within_m``), ``-1`` for none."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.full(len(xy), -1, dtype=np.int64)
        if self.n == 0 or len(xy) == 0:
            return out
        h, w = self.labels.shape
        # world x -> column, world y -> row (the occupancy grid's convention)
        rc = np.floor((xy[:, ::-1] - self.origin[::-1]) / self.cell_m).astype(np.int64)
        inside = (rc[:, 0] >= 0) & (rc[:, 0] < h) & (rc[:, 1] >= 0) & (rc[:, 1] < w)
        r, c = rc[inside, 0], rc[inside, 1]
        assert self.nearest is not None and self.near_m is not None
        nr, nc = self.nearest[0, r, c], self.nearest[1, r, c]
        lab = self.labels[nr, nc].astype(np.int64) - 1
        lab[self.near_m[r, c] > within_m] = -1
        out[inside] = lab
        return out


def _pool(mask: np.ndarray, k: int, how: str) -> np.ndarray:
    h, w = mask.shape
    hh, ww = -(-h // k) * k, -(-w // k) * k
    pad = np.zeros((hh, ww), dtype=np.float32)
    pad[:h, :w] = mask
    blocks = pad.reshape(hh // k, k, ww // k, k)
    return blocks.mean(axis=(1, 3)) if how == "mean" else blocks.max(axis=(1, 3))


def segment_regions(grid: Any, coarse_m: float = 0.2, core_m: float = 0.5, min_core_cells: int = 4) -> Segmentation:
    """The room segmentation of the module docstring, of ``grid``
    (:class:`revolt.planners.grid.OccupancyGrid`: ``free``, ``occupied``, ``origin``,
    ``resolution_m``)."""
    from skimage.segmentation import watershed

    free, occ = np.asarray(grid.free), np.asarray(grid.occupied)
    res = float(grid.resolution_m)
    k = max(1, int(round(coarse_m / res)))
    cell = k * res
    known = free | occ
    rows, cols = np.nonzero(known)
    if len(rows) == 0:
        z = np.zeros((1, 1), np.int32)
        return Segmentation(z, np.asarray(grid.origin, dtype=np.float64).copy(), cell, 0, np.zeros(0), np.zeros((0, 2)),
                            np.zeros((0, 2), np.int64), np.zeros((2, 1, 1), np.int64), np.zeros((1, 1)))
    # crop to the known part (aligned to the pooling blocks), one coarse cell of margin
    r0 = max(0, (rows.min() // k - 1) * k)
    c0 = max(0, (cols.min() // k - 1) * k)
    r1, c1 = rows.max() + 1 + k, cols.max() + 1 + k
    f = _pool(free[r0:r1, c0:c1], k, "mean") >= 0.5
    f &= _pool(occ[r0:r1, c0:c1], k, "max") == 0
    origin = np.asarray(grid.origin, dtype=np.float64) + np.array([c0, r0], dtype=np.float64) * res
    dist = ndimage.distance_transform_edt(f) * cell
    cores, n_cores = ndimage.label(dist > core_m, structure=np.ones((3, 3)))
    if n_cores:
        sizes = np.bincount(cores.ravel(), minlength=n_cores + 1)
        keep = sizes >= int(min_core_cells)
        keep[0] = False
        remap = np.zeros(n_cores + 1, np.int32)
        remap[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
        cores = remap[cores]
        n = int(keep.sum())
    else:
        n = 0
    if n == 0:  # no room-sized free space yet: the whole free space is one region
        labels = ndimage.label(f, structure=np.ones((3, 3)))[0].astype(np.int32)
        n = int(labels.max())
        if n > 1:  # keep the largest component only
            sizes = np.bincount(labels.ravel())
            sizes[0] = 0
            labels = (labels == int(np.argmax(sizes))).astype(np.int32)
            n = 1
    else:
        labels = watershed(-dist, markers=cores, mask=f, connectivity=2).astype(np.int32)
    area = np.bincount(labels.ravel(), minlength=n + 1)[1:].astype(np.float64) * cell * cell
    rr, cc = np.indices(labels.shape)
    cnt = np.maximum(np.bincount(labels.ravel(), minlength=n + 1)[1:], 1)
    cx = np.bincount(labels.ravel(), weights=cc.ravel() + 0.5, minlength=n + 1)[1:] / cnt
    cy = np.bincount(labels.ravel(), weights=rr.ravel() + 0.5, minlength=n + 1)[1:] / cnt
    centroid = origin[None, :] + np.stack([cx, cy], axis=1) * cell
    pairs = []
    for a, b in ((labels[:, :-1], labels[:, 1:]), (labels[:-1, :], labels[1:, :]),
                 (labels[:-1, :-1], labels[1:, 1:]), (labels[:-1, 1:], labels[1:, :-1])):
        m = (a > 0) & (b > 0) & (a != b)
        if m.any():
            pairs.append(np.stack([np.minimum(a[m], b[m]), np.maximum(a[m], b[m])], axis=1))
    edges = (np.unique(np.concatenate(pairs), axis=0) - 1).astype(np.int64) if pairs else np.zeros((0, 2), np.int64)
    if n:
        near_m, nearest = ndimage.distance_transform_edt(labels == 0, return_indices=True)
        near_m = near_m * cell
    else:
        nearest, near_m = np.zeros((2,) + labels.shape, np.int64), np.full(labels.shape, np.inf)
    return Segmentation(labels, origin, cell, n, area, centroid, edges, nearest, near_m)


@dataclass
class PartialSceneGraph:
    """The agent's partial scene graph at one decision (module docstring); ``C`` categories.

    Attributes:
        region_cats: ``(R, C)`` float32, objects of each category in each region.
        region_area: ``(R,)`` m². region_visited: ``(R,)`` the robot has been in it.
        region_current: ``(R,)`` the robot is in it. region_stubs: ``(R,)`` frontiers on it.
        edges: ``(E, 2)`` region pairs joined by an opening.
        stub_region: ``(N,)`` each frontier's region (-1: none).
        stub_door: ``(N,)`` door gap. stub_dist: ``(N,)`` straight-line distance to the robot, metres.
        stub_around, stub_beyond: ``(N, C)`` bool, ``A_f`` and ``B_f`` (the frontier head's evidence).
        step: the episode step. known_m2: the known area, m².
        region_centroid: ``(R, 2)``; stub_xy, stub_dir: ``(N, 2)`` the frontiers' points and
            directions; known_centroid: ``(2,)`` the centroid of the known cells; start_xy: ``(2,)``
            where the episode started (all episode frame, metres).
    """

    region_cats: np.ndarray
    region_area: np.ndarray
    region_visited: np.ndarray
    region_current: np.ndarray
    region_stubs: np.ndarray
    edges: np.ndarray
    stub_region: np.ndarray
    stub_door: np.ndarray
    stub_dist: np.ndarray
    stub_around: np.ndarray
    stub_beyond: np.ndarray
    step: int = 0
    known_m2: float = 0.0
    region_centroid: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    stub_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    stub_dir: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    known_centroid: np.ndarray = field(default_factory=lambda: np.zeros(2, np.float32))
    start_xy: np.ndarray = field(default_factory=lambda: np.zeros(2, np.float32))

    @property
    def num_regions(self) -> int:
        return int(len(self.region_area))

    @property
    def num_stubs(self) -> int:
        return int(len(self.stub_region))

    def seen_categories(self) -> np.ndarray:
        """``(C,)`` bool: categories detected anywhere (regions and glimpses)."""
        return (self.region_cats.sum(0) > 0) | self.stub_beyond.any(0) | self.stub_around.any(0)


def build_partial_graph(grid: Any, objects: Sequence[Any], points_xy: np.ndarray, directions_xy: np.ndarray,
                        robot_xy: np.ndarray, visited_xy: np.ndarray, categories: Sequence[str], step: int = 0,
                        door_width_m: float = 1.4, around_radius_m: float = 3.0, beyond_radius_m: float = 3.0,
                        segment: dict[str, float] | None = None, seg: Segmentation | None = None) -> PartialSceneGraph:
    """The :class:`PartialSceneGraph` of an agent's memory.

    Args:
        grid: the occupancy grid. objects: the core's tracks (``category``, ``position``, ``rejected``).
        points_xy, directions_xy: ``(N, 2)`` the frontiers (the value contract's arguments).
        robot_xy: ``(2,)`` the robot now. visited_xy: ``(M, 2)`` where it has been this episode.
        categories: the vocabulary (``C``); objects of other categories are left out.
        segment: :func:`segment_regions`'s keys and ``attach_m`` (default :data:`SEGMENT_DEFAULTS`).
        seg: a segmentation of this grid already computed (reused).
    """
    opts = {**SEGMENT_DEFAULTS, **(segment or {})}
    if seg is None:
        seg = segment_regions(grid, opts["coarse_m"], opts["core_m"], int(opts["min_core_cells"]))
    attach = float(opts["attach_m"])
    cidx = {c: i for i, c in enumerate(categories)}
    n_c, n_r = len(categories), seg.n
    pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    dirs = np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2)
    objs = [(o.category, np.asarray(o.position, dtype=np.float64)[:2]) for o in objects
            if o.category in cidx and not getattr(o, "rejected", False)]
    region_cats = np.zeros((n_r, n_c), np.float32)
    if objs and n_r:
        where = seg.region_of(np.array([p for _, p in objs]), attach)
        for (cat, _), r in zip(objs, where):
            if r >= 0:
                region_cats[r, cidx[cat]] += 1.0
    visited = np.zeros(n_r, bool)
    current = np.zeros(n_r, bool)
    if n_r:
        v = seg.region_of(np.asarray(visited_xy, dtype=np.float64).reshape(-1, 2), attach)
        visited[v[v >= 0]] = True
        cur = seg.region_of(np.asarray(robot_xy, dtype=np.float64).reshape(1, 2), attach)[0]
        if cur >= 0:
            current[cur] = True
            visited[cur] = True
    stub_region = seg.region_of(pts, attach) if len(pts) else np.zeros(0, np.int64)
    region_stubs = np.bincount(stub_region[stub_region >= 0], minlength=n_r).astype(np.float32) if n_r else np.zeros(0)
    occ = np.asarray(grid.occupied)
    doors = np.array([door_gap(occ, grid.world_to_cell, grid.resolution_m, p, d, door_width_m)
                      for p, d in zip(pts, dirs)], dtype=bool)
    around = np.zeros((len(pts), n_c), bool)
    beyond = np.zeros((len(pts), n_c), bool)
    for i, (p, d) in enumerate(zip(pts, dirs)):
        a, b = frontier_evidence(p, d, objs, around_radius_m, beyond_radius_m)
        around[i, [cidx[c] for c in a]] = True
        beyond[i, [cidx[c] for c in b]] = True
    known_cells = np.argwhere(np.asarray(grid.free) | occ)
    known = float(len(known_cells)) * float(grid.resolution_m) ** 2
    known_c = (np.asarray(grid.cell_to_world(known_cells.mean(0)), dtype=np.float64) if len(known_cells)
               else np.asarray(robot_xy, dtype=np.float64)[:2])
    vis = np.asarray(visited_xy, dtype=np.float64).reshape(-1, 2)
    start = vis[0] if len(vis) else np.asarray(robot_xy, dtype=np.float64)[:2]
    return PartialSceneGraph(
        region_cats=region_cats, region_area=seg.area_m2.astype(np.float32), region_visited=visited,
        region_current=current, region_stubs=region_stubs, edges=seg.edges.astype(np.int64),
        stub_region=stub_region.astype(np.int64), stub_door=doors,
        stub_dist=np.linalg.norm(pts - np.asarray(robot_xy, dtype=np.float64)[None, :2], axis=1).astype(np.float32),
        stub_around=around, stub_beyond=beyond, step=int(step), known_m2=known,
        region_centroid=seg.centroid.astype(np.float32).reshape(-1, 2), stub_xy=pts.astype(np.float32),
        stub_dir=dirs.astype(np.float32), known_centroid=known_c.astype(np.float32), start_xy=start.astype(np.float32))


def beyond_region(house: Any, to_world: Any, point: np.ndarray, direction: np.ndarray, lookahead_m: float = 0.5) -> Any:
    """The ground-truth region a frontier at ``point`` (episode frame) facing ``direction`` leads
    into: the region holding ``point + k lookahead_m direction`` for k = 1, 0.5, 2 (the first that
    lies in one), else the one holding ``point``; ``None`` outside every region."""
    d = np.asarray(direction, dtype=np.float64)
    steps = (1.0, 0.5, 2.0) if np.linalg.norm(d) > 0 else ()
    p = np.asarray(point, dtype=np.float64)
    for k in steps:
        r = house.region_at(to_world.to_parent(p + k * lookahead_m * d))
        if r is not None:
            return r
    return house.region_at(to_world.to_parent(p))


def stub_labels(house: Any, to_world: Any, points_xy: np.ndarray, directions_xy: np.ndarray, entered: set[int],
                categories: Sequence[str], region_labels: Sequence[str], lookahead_m: float = 0.5) -> dict[str, np.ndarray]:
    """Ground truth per frontier: ``next_label`` (index into ``region_labels``, -1 none),
    ``next_holds`` / ``subtree_holds`` ``(N, C)`` bool, ``subtree_dist`` ``(N, C)`` straight-line
    metres from the frontier to the nearest instance in the subtree (``inf`` none) and
    ``subtree_size`` (regions)."""
    cidx = {c: i for i, c in enumerate(categories)}
    lidx = {lab: i for i, lab in enumerate(region_labels)}
    n, n_c = len(points_xy), len(categories)
    by_region: dict[int, list[tuple[int, np.ndarray]]] = {}
    for o in house.objects:
        if o.category in cidx:
            by_region.setdefault(int(o.region_id), []).append((cidx[o.category], np.asarray(o.center[:2], dtype=np.float64)))
    out = {"next_label": np.full(n, -1, np.int64), "next_holds": np.zeros((n, n_c), bool),
           "subtree_holds": np.zeros((n, n_c), bool), "subtree_dist": np.full((n, n_c), np.inf, np.float32),
           "subtree_size": np.zeros(n, np.int64)}
    for i, (p, d) in enumerate(zip(np.asarray(points_xy, dtype=np.float64).reshape(-1, 2),
                                   np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2))):
        r = beyond_region(house, to_world, p, d, lookahead_m)
        if r is None:
            continue
        out["next_label"][i] = lidx.get(r.label, -1)
        for c, _ in by_region.get(int(r.id), ()):
            out["next_holds"][i, c] = True
        sub = house.subtree(int(r.id), entered)
        out["subtree_size"][i] = len(sub)
        pw = np.asarray(to_world.to_parent(p), dtype=np.float64)
        for rid in sub:
            for c, xy in by_region.get(rid, ()):
                out["subtree_holds"][i, c] = True
                dd = float(np.hypot(*(xy - pw)))
                if dd < out["subtree_dist"][i, c]:
                    out["subtree_dist"][i, c] = dd
    return out
