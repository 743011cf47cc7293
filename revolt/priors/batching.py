"""Collating :class:`~revolt.priors.data.HouseGraph` lists into torch tensors."""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from torch import Tensor

from revolt.priors.data import HouseGraph, bfs_adjacency, bfs_order


@dataclass
class GraphBatch:
    """Disjoint union of house graphs.

    Shapes:
        cat ``(N,)``; edge_index ``(2, E)`` (global node ids); edge_weight, edge_hops ``(E,)``;
        node_house ``(N,)``; node_region ``(N,)`` (global region ids); house_ptr ``(H+1,)``;
        region_label ``(R,)``; region_house ``(R,)``; region_ptr ``(H+1,)``.
    """

    cat: Tensor
    edge_index: Tensor
    edge_weight: Tensor
    edge_hops: Tensor
    node_house: Tensor
    node_region: Tensor
    house_ptr: Tensor
    region_label: Tensor
    region_house: Tensor
    region_ptr: Tensor

    @property
    def num_nodes(self) -> int:
        return int(self.cat.numel())

    @property
    def num_regions(self) -> int:
        return int(self.region_label.numel())

    def within_region(self) -> tuple[Tensor, Tensor]:
        """Edges of the region sub-graphs (``hops == 0``): ``(edge_index, edge_weight)``."""
        m = self.edge_hops == 0
        return self.edge_index[:, m], self.edge_weight[m]


def collate(graphs: Sequence[HouseGraph]) -> GraphBatch:
    cats, eis, ews, ehs, nh, nr, rl, rh = [], [], [], [], [], [], [], []
    hp, rp = [0], [0]
    n_off = r_off = 0
    for h, g in enumerate(graphs):
        n, r = g.num_objects, g.num_regions
        cats.append(g.cat)
        eis.append(g.edge_index + n_off)
        ews.append(g.edge_weight)
        ehs.append(g.edge_hops)
        nh.append(np.full(n, h, dtype=np.int64))
        nr.append(g.region + r_off)
        rl.append(g.region_label)
        rh.append(np.full(r, h, dtype=np.int64))
        n_off += n
        r_off += r
        hp.append(n_off)
        rp.append(r_off)

    def cat_(xs: list[np.ndarray], dtype: torch.dtype, shape: tuple[int, ...] = (0,)) -> Tensor:
        if not xs:
            return torch.zeros(shape, dtype=dtype)
        return torch.from_numpy(np.concatenate(xs, axis=-1 if xs[0].ndim == 2 else 0)).to(dtype)

    return GraphBatch(
        cat=cat_(cats, torch.long),
        edge_index=cat_(eis, torch.long, (2, 0)) if eis else torch.zeros((2, 0), dtype=torch.long),
        edge_weight=cat_(ews, torch.float32),
        edge_hops=cat_(ehs, torch.long),
        node_house=cat_(nh, torch.long),
        node_region=cat_(nr, torch.long),
        house_ptr=torch.tensor(hp, dtype=torch.long),
        region_label=cat_(rl, torch.long),
        region_house=cat_(rh, torch.long),
        region_ptr=torch.tensor(rp, dtype=torch.long),
    )


def sample_negatives(batch: GraphBatch, dst: Tensor, num: int, generator: torch.Generator | None = None) -> tuple[Tensor, Tensor]:
    """:math:`u_n \\sim P_n(v)`: ``num`` nodes per target ``v``, uniform over ``v``'s house.

    A sample is valid when it is not linked to ``v`` (another region, and not ``v``'s
    door partner) — objects of one region are all linked.

    Returns:
        ``(neg (E, num) node ids, valid (E, num) bool)``.
    """
    h = batch.node_house[dst]
    start = batch.house_ptr[h]
    size = batch.house_ptr[h + 1] - start
    u = torch.rand((dst.numel(), num), generator=generator)
    neg = start.unsqueeze(1) + (u * size.unsqueeze(1).float()).long().clamp(max=(size - 1).clamp(min=0).unsqueeze(1))
    valid = batch.node_region[neg] != batch.node_region[dst].unsqueeze(1)
    door = batch.edge_hops == 1
    if bool(door.any()):
        n = batch.num_nodes
        keys = batch.edge_index[1, door] * n + batch.edge_index[0, door]
        q = dst.unsqueeze(1) * n + neg
        valid &= ~torch.isin(q, keys)
    return neg, valid


def membership_matrix(batch: GraphBatch, num_categories: int) -> Tensor:
    """``(R, C)`` bool: category ``c`` occurs in region ``v``."""
    m = torch.zeros(batch.num_regions, num_categories, dtype=torch.bool)
    if batch.num_nodes:
        m[batch.node_region, batch.cat] = True
    return m


def rollout_sequences(
    graphs: Sequence[HouseGraph],
    region_emb: Sequence[np.ndarray],
    n_max: int,
    rng: np.random.Generator | None = None,
    starts: Sequence[int] | None = None,
) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """BFS sequences of house graphs for :class:`~revolt.priors.models.RegionRollout`.

    Args:
        graphs: houses.
        region_emb: per house, ``(R, d)`` region embeddings (local region order).
        n_max: padded size :math:`n`; longer orders are cut to their first ``n_max`` regions.
        rng: random start region and randomised BFS when given (training).
        starts: explicit start region per house (else 0, or random with ``rng``).

    Returns:
        ``x (B, n, d)``, ``adj (B, n, n)``, ``labels (B, n)`` (-1 = padding), ``lengths (B,)``.
    """
    b = len(graphs)
    d = region_emb[0].shape[1] if b else 16
    x = np.zeros((b, n_max, d), dtype=np.float32)
    adj = np.zeros((b, n_max, n_max), dtype=np.float32)
    labels = np.full((b, n_max), -1, dtype=np.int64)
    lengths = np.zeros(b, dtype=np.int64)
    for k, g in enumerate(graphs):
        nb = g.region_neighbours()
        r = g.num_regions
        if r == 0:
            continue
        if starts is not None:
            s = int(starts[k])
        elif rng is not None:
            s = int(rng.integers(r))
        else:
            s = 0
        order = bfs_order(nb, s, rng)[:n_max]
        keep = set(order)
        nb_cut = [[u for u in nb[v] if u in keep] if v in keep else [] for v in range(r)]
        adj[k] = bfs_adjacency(nb_cut, order, n_max)
        x[k, : len(order)] = region_emb[k][order]
        labels[k, : len(order)] = g.region_label[order]
        lengths[k] = len(order)
    return torch.from_numpy(x), torch.from_numpy(adj), torch.from_numpy(labels), torch.from_numpy(lengths)


__all__ = ["GraphBatch", "collate", "membership_matrix", "rollout_sequences", "sample_negatives"]
