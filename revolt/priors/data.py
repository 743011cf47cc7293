"""Scene-graph datasets for the relation priors (paper §III-A..C).

A house (:class:`revolt.scenes.house.House`, ours or one parsed from a Matterport3D
``.house`` file by :mod:`revolt.priors.mp3d`) gives three graphs:

* the **object graph** :math:`\\mathcal{G}_o` — one node per object; objects in one region
  are fully connected; across two regions joined by a door only the object pair closest
  to a shared door is connected (one edge per region pair);
* the **region sub-graphs** :math:`\\mathcal{G}_r` — the objects of one region with the
  weighted spatial edges among them (the within-region part of :math:`\\mathcal{G}_o`);
* the **house graph** :math:`\\mathcal{G}_h` — one node per region (its label), one edge per
  pair of regions joined by at least one door.

Edge weight of an object pair :math:`(u, v)` (documented in ``docs/priors.md``):

.. math::

    \\omega_{u \\to v} = \\gamma^{h_{uv}} \\exp(-d_{uv} / \\lambda)

where :math:`h_{uv}` is the number of doors between them (0 in one region, 1 across a
door), :math:`d_{uv}` the planar distance in metres (through the door's centre for a
cross-region pair), :math:`\\lambda` = ``length_scale_m`` and :math:`\\gamma` = ``hop_decay``.
Weights lie in :math:`(0, 1]` and are symmetric.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import logging
import pickle
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from revolt.scenes.house import House, HouseFormatError

log = logging.getLogger(__name__)

#: Bumped whenever the graph construction changes (invalidates cached datasets).
BUILDER_VERSION = 1


@dataclass(frozen=True)
class GraphParams:
    """Edge-weight parameters of :math:`\\omega = \\gamma^h \\exp(-d/\\lambda)`.

    Args:
        length_scale_m: :math:`\\lambda`, metres.
        hop_decay: :math:`\\gamma` in (0, 1], factor per door crossed.
    """

    length_scale_m: float = 4.0
    hop_decay: float = 0.5

    def __post_init__(self) -> None:
        if not self.length_scale_m > 0:
            raise ValueError(f"graph.length_scale_m must be > 0, got {self.length_scale_m!r}")
        if not 0 < self.hop_decay <= 1:
            raise ValueError(f"graph.hop_decay must be in (0, 1], got {self.hop_decay!r}")

    def weight(self, distance_m: float | np.ndarray, hops: int | np.ndarray) -> Any:
        return (self.hop_decay ** np.asarray(hops)) * np.exp(-np.asarray(distance_m) / self.length_scale_m)


@dataclass
class HouseGraph:
    """The three graphs of one house, as compact arrays (vocabulary indices).

    Shapes:
        cat: ``(N,)`` category index of each object node.
        pos: ``(N, 2)`` object centre (world x, y), metres.
        region: ``(N,)`` local region index ``0..R-1`` of each object.
        region_label: ``(R,)`` label index of each region.
        edge_index: ``(2, E)`` directed object edges (both directions of every pair).
        edge_weight: ``(E,)`` :math:`\\omega` of each directed edge.
        edge_hops: ``(E,)`` doors crossed (0 within a region, 1 across a door).
        region_edges: ``(2, Er)`` undirected region pairs ``i < j`` joined by a door.
    """

    house_id: str
    cat: np.ndarray
    pos: np.ndarray
    region: np.ndarray
    region_label: np.ndarray
    edge_index: np.ndarray
    edge_weight: np.ndarray
    edge_hops: np.ndarray
    region_edges: np.ndarray
    region_ids: list[int] = field(default_factory=list)
    object_ids: list[int] = field(default_factory=list)

    @property
    def num_objects(self) -> int:
        return int(self.cat.shape[0])

    @property
    def num_regions(self) -> int:
        return int(self.region_label.shape[0])

    def region_neighbours(self) -> list[list[int]]:
        """Sorted neighbour lists of the house graph (computed once)."""
        nb = self.__dict__.get("_nb")
        if nb is None:
            acc: list[set[int]] = [set() for _ in range(self.num_regions)]
            for i, j in self.region_edges.T.tolist():
                acc[i].add(j)
                acc[j].add(i)
            nb = [sorted(x) for x in acc]
            self.__dict__["_nb"] = nb
        return nb


def _norm_name(s: str) -> str:
    return s.strip().lower()


def build_house_graph(
    house: House,
    categories: Sequence[str],
    region_labels: Sequence[str],
    params: GraphParams = GraphParams(),
    strict: bool = False,
) -> HouseGraph:
    """Build the object graph, region sub-graphs and house graph of one house.

    Objects whose category is not in ``categories`` and regions whose label is not in
    ``region_labels`` are left out (with their objects and doors), unless ``strict``, in
    which case they raise ``ValueError`` naming the house, the field and the value.

    Args:
        house: the house.
        categories: object vocabulary (index = position).
        region_labels: region-label vocabulary.
        params: edge-weight parameters.
        strict: raise on an out-of-vocabulary category or label instead of skipping it.

    Returns:
        The :class:`HouseGraph`.
    """
    cat_index = {c: i for i, c in enumerate(categories)}
    lab_index = {l: i for i, l in enumerate(region_labels)}
    regions = []
    for r in house.regions:
        if r.label not in lab_index:
            if strict:
                raise ValueError(
                    f"house {house.house_id}: region {r.id} has label {r.label!r}, not in the "
                    f"vocabulary ({', '.join(region_labels)})"
                )
            continue
        regions.append(r)
    local = {r.id: i for i, r in enumerate(regions)}
    objs = []
    for o in house.objects:
        if o.category not in cat_index:
            if strict:
                raise ValueError(
                    f"house {house.house_id}: object {o.id} has category {o.category!r}, not in "
                    f"the vocabulary ({', '.join(categories)})"
                )
            continue
        if o.region_id not in local:
            continue
        objs.append(o)
    n = len(objs)
    cat = np.array([cat_index[o.category] for o in objs], dtype=np.int64)
    pos = np.array([[o.center[0], o.center[1]] for o in objs], dtype=np.float64).reshape(n, 2)
    reg = np.array([local[o.region_id] for o in objs], dtype=np.int64)
    region_label = np.array([lab_index[r.label] for r in regions], dtype=np.int64)

    src: list[np.ndarray] = []
    dst: list[np.ndarray] = []
    wts: list[np.ndarray] = []
    hops: list[np.ndarray] = []
    members = [np.flatnonzero(reg == i) for i in range(len(regions))]
    for m in members:
        if m.size < 2:
            continue
        a, b = np.meshgrid(m, m, indexing="ij")
        mask = a != b
        a, b = a[mask], b[mask]
        d = np.linalg.norm(pos[a] - pos[b], axis=1)
        src.append(a)
        dst.append(b)
        wts.append(params.weight(d, 0))
        hops.append(np.zeros_like(a))

    # Door pairs: per region pair, the object pair (u in one, v in the other) closest to a
    # shared door, d = |p_u - door| + |door - p_v|; ties broken by the lower object index.
    doors_by_pair: dict[tuple[int, int], list[np.ndarray]] = {}
    for dr in house.doors:
        a_id, b_id = dr.regions
        if a_id not in local or b_id not in local or a_id == b_id:
            continue
        i, j = sorted((local[a_id], local[b_id]))
        doors_by_pair.setdefault((i, j), []).append(np.asarray(dr.position, dtype=np.float64))
    region_edges = np.array(sorted(doors_by_pair), dtype=np.int64).reshape(-1, 2).T
    for (i, j), door_xy in sorted(doors_by_pair.items()):
        mi, mj = members[i], members[j]
        if mi.size == 0 or mj.size == 0:
            continue
        best: tuple[float, int, int] | None = None
        for dxy in door_xy:
            di = np.linalg.norm(pos[mi] - dxy, axis=1)
            dj = np.linalg.norm(pos[mj] - dxy, axis=1)
            ki, kj = int(np.argmin(di)), int(np.argmin(dj))
            tot = float(di[ki] + dj[kj])
            if best is None or tot < best[0] - 1e-12:
                best = (tot, int(mi[ki]), int(mj[kj]))
        assert best is not None
        d, u, v = best
        w = float(params.weight(d, 1))
        src.append(np.array([u, v]))
        dst.append(np.array([v, u]))
        wts.append(np.array([w, w]))
        hops.append(np.array([1, 1]))
    if src:
        edge_index = np.stack([np.concatenate(src), np.concatenate(dst)]).astype(np.int64)
        edge_weight = np.concatenate(wts).astype(np.float32)
        edge_hops = np.concatenate(hops).astype(np.int64)
    else:
        edge_index = np.zeros((2, 0), dtype=np.int64)
        edge_weight = np.zeros(0, dtype=np.float32)
        edge_hops = np.zeros(0, dtype=np.int64)
    return HouseGraph(
        house_id=house.house_id,
        cat=cat,
        pos=pos.astype(np.float32),
        region=reg,
        region_label=region_label,
        edge_index=edge_index,
        edge_weight=edge_weight,
        edge_hops=edge_hops,
        region_edges=region_edges,
        region_ids=[r.id for r in regions],
        object_ids=[o.id for o in objs],
    )


# -- BFS sequences of the house graph (paper eq. 4) ----------------------------------
def bfs_order(neighbours: Sequence[Sequence[int]], start: int, rng: np.random.Generator | None = None) -> list[int]:
    """Breadth-first node order :math:`\\pi` of a house graph from ``start``.

    Neighbours are visited in ascending index order, or in a random order when ``rng`` is
    given (GraphRNN's randomised BFS). Nodes not reachable from ``start`` follow, each
    component again in BFS order from its lowest-index node.
    """
    n = len(neighbours)
    seen = [False] * n
    order: list[int] = []

    def run(s: int) -> None:
        queue = [s]
        seen[s] = True
        while queue:
            v = queue.pop(0)
            order.append(v)
            nb = list(neighbours[v])
            if rng is not None:
                rng.shuffle(nb)
            for u in nb:
                if not seen[u]:
                    seen[u] = True
                    queue.append(u)

    run(start)
    for s in range(n):
        if not seen[s]:
            run(s)
    return order


def bfs_adjacency(neighbours: Sequence[Sequence[int]], order: Sequence[int], n_max: int) -> np.ndarray:
    """Sequence :math:`S^\\pi = (A_1^\\pi, ..., A_n^\\pi)` padded to ``n_max``.

    Returns:
        ``(n_max, n_max)`` float array; row ``i`` is :math:`A_i^\\pi`: entry ``j < i`` is 1
        when the ``i``-th and ``j``-th regions of the order share a door. Rows and columns
        past ``len(order)`` are 0. Broadcast over the embedding it is the paper's
        :math:`n \\times n \\times 16` edge mask.
    """
    n = len(order)
    if n > n_max:
        raise ValueError(f"house graph has {n} regions, more than n_max={n_max}")
    rank = {v: i for i, v in enumerate(order)}
    a = np.zeros((n_max, n_max), dtype=np.float32)
    for i, v in enumerate(order):
        for u in neighbours[v]:
            j = rank[u]
            if j < i:
                a[i, j] = 1.0
    return a


# -- Datasets -----------------------------------------------------------------------
@dataclass
class SceneGraphDataset:
    """House graphs with their vocabularies."""

    graphs: list[HouseGraph]
    categories: list[str]
    region_labels: list[str]
    params: GraphParams = GraphParams()
    source: str = ""

    def __len__(self) -> int:
        return len(self.graphs)

    @property
    def max_regions(self) -> int:
        return max((g.num_regions for g in self.graphs), default=0)

    def digest(self) -> str:
        """SHA-256 (first 16 hex digits) of the graphs' arrays and vocabularies."""
        h = hashlib.sha256()
        h.update(json.dumps([self.categories, self.region_labels, BUILDER_VERSION,
                             self.params.length_scale_m, self.params.hop_decay]).encode())
        for g in self.graphs:
            for a in (g.cat, g.region, g.region_label, g.edge_index, g.region_edges):
                h.update(np.ascontiguousarray(a).tobytes())
            h.update(np.round(g.edge_weight.astype(np.float64), 6).tobytes())
        return h.hexdigest()[:16]

    @classmethod
    def from_houses(
        cls,
        houses: Iterable[House],
        categories: Sequence[str],
        region_labels: Sequence[str],
        params: GraphParams = GraphParams(),
        source: str = "",
        strict: bool = False,
    ) -> "SceneGraphDataset":
        graphs = [build_house_graph(h, categories, region_labels, params, strict) for h in houses]
        return cls(graphs, list(categories), list(region_labels), params, source)

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        with open(tmp, "wb") as f:
            pickle.dump({"builder_version": BUILDER_VERSION, "dataset": self}, f, protocol=pickle.HIGHEST_PROTOCOL)
        tmp.replace(path)
        return path

    @staticmethod
    def load(path: str | Path) -> "SceneGraphDataset":
        with open(path, "rb") as f:
            d = pickle.load(f)
        if not isinstance(d, dict) or d.get("builder_version") != BUILDER_VERSION:
            raise ValueError(f"{path}: cached scene-graph dataset of another builder version")
        return d["dataset"]


def vocabulary_from_houses(houses: Iterable[House]) -> tuple[list[str], list[str]]:
    """Sorted object categories and region labels that occur in ``houses``."""
    cats: set[str] = set()
    labs: set[str] = set()
    for h in houses:
        cats.update(o.category for o in h.objects)
        labs.update(r.label for r in h.regions)
    return sorted(cats), sorted(labs)


def load_houses_dir(path: str | Path) -> list[House]:
    """Every house in a directory (recursively): our ``*.json`` files and Matterport3D
    ``*.house`` files, sorted by path.

    Raises:
        FileNotFoundError: the directory does not exist.
        ValueError: it holds no house file.
        HouseFormatError: a file is malformed (the message names it).
    """
    from revolt.priors.mp3d import load_mp3d_house

    root = Path(path).expanduser()
    if not root.is_dir():
        raise FileNotFoundError(f"houses directory {root} does not exist (config key data.houses_dir / data.test_dir)")
    files = sorted(p for p in root.rglob("*") if p.is_file() and (p.suffix == ".house" or p.name.endswith(".json")))
    houses: list[House] = []
    for p in files:
        if p.suffix == ".house":
            houses.append(load_mp3d_house(p))
            continue
        try:
            head = p.read_text()[:4096]
        except (OSError, UnicodeDecodeError):
            continue
        if '"revolt-house"' not in head:
            continue  # an episodes file, a meta file, ...
        houses.append(House.load(p))
    if not houses:
        raise ValueError(f"houses directory {root} holds no house file (*.json of format revolt-house or *.house)")
    return houses


def split_houses(houses: Sequence[House], fractions: Sequence[float], seed: int) -> list[list[House]]:
    """Deterministic split of ``houses`` by a seeded permutation of their ids."""
    if abs(sum(fractions) - 1.0) > 1e-6 or any(f < 0 for f in fractions):
        raise ValueError(f"split fractions must be ≥ 0 and sum to 1, got {list(fractions)}")
    ids = sorted(range(len(houses)), key=lambda i: houses[i].house_id)
    rng = np.random.default_rng(seed)
    perm = [ids[i] for i in rng.permutation(len(ids))]
    out: list[list[House]] = []
    start = 0
    cum = list(itertools.accumulate(fractions))
    for k, c in enumerate(cum):
        end = len(perm) if k == len(cum) - 1 else int(round(c * len(perm)))
        out.append([houses[i] for i in perm[start:end]])
        start = end
    return out


__all__ = [
    "BUILDER_VERSION",
    "GraphParams",
    "HouseGraph",
    "HouseFormatError",
    "SceneGraphDataset",
    "bfs_adjacency",
    "bfs_order",
    "build_house_graph",
    "load_houses_dir",
    "split_houses",
    "vocabulary_from_houses",
]
