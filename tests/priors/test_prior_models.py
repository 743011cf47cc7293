"""The three networks: aggregator maths, losses that learn, GraphRNN shapes."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from revolt.priors.batching import collate, membership_matrix, rollout_sequences, sample_negatives
from revolt.priors.data import SceneGraphDataset
from revolt.priors.models import (
    ObjectEmbedding,
    RegionEmbedding,
    RegionRollout,
    WeightedSAGEConv,
    category_means,
    object_loss,
    region_loss,
    rollout_loss,
)
from revolt.scenes.generator import generate_house
from revolt.scenes.grammar import load_grammar


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    """Tiny nets: one torch thread (restored afterwards) keeps these fast on a busy machine."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def test_weighted_mean_aggregator_by_hand():
    conv = WeightedSAGEConv(2, 2)
    with torch.no_grad():
        conv.lin.weight.copy_(torch.eye(2))
        conv.lin.bias.zero_()
    x = torch.tensor([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    # edges u -> v: 0 -> 2 (w 0.5), 1 -> 2 (w 2), 2 -> 0 (w 1)
    ei = torch.tensor([[0, 1, 2], [2, 2, 0]])
    w = torch.tensor([0.5, 2.0, 1.0])
    out = conv(x, ei, w)
    # node 2: mean({x2, 0.5 x0, 2 x1}) = ([1,1] + [.5,0] + [0,2]) / 3
    assert torch.allclose(out[2], torch.tensor([0.5, 1.0]))
    # node 0: mean({x0, 1 x2}) ; node 1 has no in-edge: itself
    assert torch.allclose(out[0], torch.tensor([1.0, 0.5]))
    assert torch.allclose(out[1], torch.tensor([0.0, 1.0]))
    # no weights = weight 1
    out1 = conv(x, ei)
    assert torch.allclose(out1[2], (x[2] + x[0] + x[1]) / 3)


@pytest.fixture(scope="module")
def tiny():
    g = load_grammar("default")
    houses = [generate_house(g, 900 + i) for i in range(4)]
    ds = SceneGraphDataset.from_houses(houses, list(g.all_categories), list(g.region_labels))
    return ds


def _steps(loss_fn, params, n=15, lr=0.02):
    opt = torch.optim.Adam(params, lr=lr)
    first = last = None
    for _ in range(n):
        loss = loss_fn()
        opt.zero_grad()
        loss.backward()
        opt.step()
        first = float(loss.detach()) if first is None else first
        last = float(loss.detach())
    return first, last


def test_object_loss_decreases(tiny):
    torch.manual_seed(0)
    c_n = len(tiny.categories)
    feats = torch.randn(c_n, 8)
    net = ObjectEmbedding(8, 16, 16, 2)
    b = collate(tiny.graphs)
    src, dst = b.edge_index
    neg, valid = sample_negatives(b, dst, 3, torch.Generator().manual_seed(0))
    assert bool(valid.any())
    # a sampled negative is never in the target's region
    assert bool((b.node_region[neg][valid] != b.node_region[dst].unsqueeze(1).expand_as(neg)[valid]).all())

    def loss():
        h = net(feats[b.cat], b.edge_index, b.edge_weight)
        z, present = category_means(h, b.cat, c_n)
        assert int(present.sum()) == len(set(b.cat.tolist()))
        return object_loss(h[src], h[dst], h[neg], b.edge_weight, valid, 3)

    first, last = _steps(loss, net.parameters())
    assert last < first


def test_region_loss_decreases(tiny):
    torch.manual_seed(0)
    c_n, l_n = len(tiny.categories), len(tiny.region_labels)
    z_c = torch.randn(c_n, 16)
    net = RegionEmbedding(16, 32, 16, l_n, 16)
    b = collate(tiny.graphs)
    ei, ew = b.within_region()
    member = membership_matrix(b, c_n)
    assert member.shape == (b.num_regions, c_n)

    def loss():
        r = net(z_c[b.cat], ei, ew, b.node_region, b.num_regions)
        assert r.shape == (b.num_regions, 16)
        return region_loss(r, z_c, member, net.classify(r), b.region_label, 1.0)[0]

    first, last = _steps(loss, net.parameters())
    assert last < first


def test_rollout_shapes_and_loss_decreases(tiny):
    torch.manual_seed(0)
    n_max, d, l_n = 12, 16, len(tiny.region_labels)
    emb = [np.random.default_rng(i).standard_normal((g.num_regions, d)).astype(np.float32)
           for i, g in enumerate(tiny.graphs)]
    x, adj, labels, lengths = rollout_sequences(tiny.graphs, emb, n_max)
    b = len(tiny.graphs)
    assert x.shape == (b, n_max, d) and adj.shape == (b, n_max, n_max) and labels.shape == (b, n_max)
    assert RegionRollout.edge_mask(adj, d).shape == (b, n_max, n_max, d)  # the n x n x 16 mask
    for k, g in enumerate(tiny.graphs):
        n = g.num_regions
        assert int(lengths[k]) == n
        assert sorted(labels[k, :n].tolist()) == sorted(g.region_label.tolist())
        assert (labels[k, n:] == -1).all() and adj[k, n:].abs().sum() == 0
        # a connected house graph: every region after the first opens from an earlier one
        assert bool((adj[k, 1:n].sum(-1) >= 1).all())
    r_l = torch.randn(l_n, d)
    for pooled in (False, True):
        net = RegionRollout(d, n_max, 32, l_n, pooled)
        out = net(x, adj)
        assert out.shape == (b, n_max, d)
        assert net.logits(out, r_l).shape == (b, n_max, l_n)
        steps = torch.arange(n_max).unsqueeze(0)
        mask = (steps >= 1) & (steps < lengths.unsqueeze(1))
        first, last = _steps(lambda: rollout_loss(net.logits(net(x, adj), r_l), labels, mask), net.parameters())
        assert last < first
