"""Held-out metrics of the relation priors (defined in ``docs/priors.md``).

Every metric is computed on house graphs the networks never saw (the test split) and,
where a counting version exists, also for the ``cooccurrence`` baseline (``*_baseline``).

* ``object_link_acc`` — balanced accuracy of :math:`\\sigma(\\mathbf{h}_u^\\top\\mathbf{h}_v) > 0.5`
  (node embeddings :math:`\\mathbf{h}^K` of the test graph) on every linked object pair
  vs. one sampled unlinked same-house pair per positive; baseline: the pair's categories
  are linked more often than the average same-house pair, :math:`K^+_{cc'}/K_{cc'} > K^+/K`.
* ``object_category_acc`` — the same task with the category embeddings,
  :math:`\\sigma(\\mathbf{z}_{c_u}^\\top\\mathbf{z}_{c_v}) > 0.5` (what the prior uses); same baseline.
* ``region_membership_acc`` — leave-one-category-out: for each test region and each
  category c it holds, the region embedding of its other objects scores c (positive) and
  every category it lacks (negatives) by :math:`\\sigma(\\mathbf{r}^\\top\\mathbf{z}_c) > 0.5`;
  balanced accuracy; baseline: naive-Bayes membership probability > 0.5.
* ``region_class_acc`` — top-1 label of :math:`\\hat{l}(\\mathbf{r}_v)` for each non-empty test
  region (all its objects); baseline: naive-Bayes label.
* ``rollout_acc`` — top-1 next-region label of the c-GraphRNN along BFS orders of each
  test house (every region as a start), scored at steps 2..n; baseline: the label that
  follows the attached regions' labels most often (door counts).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from revolt.priors.batching import collate, rollout_sequences
from revolt.priors.cooccurrence import CountTables
from revolt.priors.data import SceneGraphDataset
from revolt.priors.models import ObjectEmbedding, RegionEmbedding, RegionRollout


def balanced_accuracy(pos_pred: np.ndarray, neg_pred: np.ndarray) -> float:
    """(TPR + TNR) / 2 of boolean predictions on positives and negatives."""
    tpr = float(np.mean(pos_pred)) if pos_pred.size else float("nan")
    tnr = float(np.mean(~neg_pred)) if neg_pred.size else float("nan")
    return (tpr + tnr) / 2


def _link_pairs(ds: SceneGraphDataset, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Positive (linked) and negative (unlinked same-house) pairs, in global node ids."""
    pos, neg, offsets = [], [], []
    off = 0
    for g in ds.graphs:
        offsets.append(off)
        ei = g.edge_index
        if ei.shape[1]:
            keep = ei[0] < ei[1]
            p = ei[:, keep].T
            linked = set(map(tuple, ei.T.tolist()))
            for u, _v in p.tolist():
                cand = np.flatnonzero(g.region != g.region[u])
                cand = [w for w in cand.tolist() if (u, w) not in linked]
                if cand:
                    neg.append((u + off, int(rng.choice(cand)) + off))
            pos.extend((p + off).tolist())
        off += g.num_objects
    return np.asarray(pos, dtype=np.int64).reshape(-1, 2), np.asarray(neg, dtype=np.int64).reshape(-1, 2), offsets


@torch.no_grad()
def object_metrics(ds: SceneGraphDataset, net: ObjectEmbedding, feats: torch.Tensor, z_c: torch.Tensor,
                   tables: CountTables | None, seed: int = 0) -> dict[str, float]:
    """``object_link_acc`` (node embeddings), ``object_category_acc`` (category embeddings)
    and their counting baseline (the same for both: it only knows categories)."""
    rng = np.random.default_rng(seed)
    b = collate(ds.graphs)
    net.eval()
    h = net(feats[b.cat], b.edge_index, b.edge_weight)
    pos, neg, _ = _link_pairs(ds, rng)
    out: dict[str, float] = {}
    if not (pos.size and neg.size):
        return out
    hp = (h[pos[:, 0]] * h[pos[:, 1]]).sum(-1).numpy() > 0
    hn = (h[neg[:, 0]] * h[neg[:, 1]]).sum(-1).numpy() > 0
    out["object_link_acc"] = balanced_accuracy(hp, hn)
    cat = b.cat.numpy()
    zp = (z_c[cat[pos[:, 0]]] * z_c[cat[pos[:, 1]]]).sum(-1).numpy() > 0
    zn = (z_c[cat[neg[:, 0]]] * z_c[cat[neg[:, 1]]]).sum(-1).numpy() > 0
    out["object_category_acc"] = balanced_accuracy(zp, zn)
    if tables is not None:
        # Bayes decision for balanced classes: the pair's categories are linked more often
        # than same-house pairs are on average
        thr = tables.link_rate
        bp = tables.link[cat[pos[:, 0]], cat[pos[:, 1]]] > thr
        bn = tables.link[cat[neg[:, 0]], cat[neg[:, 1]]] > thr
        out["object_link_acc_baseline"] = out["object_category_acc_baseline"] = balanced_accuracy(bp, bn)
    return out


def region_inputs(cats_per_region: Sequence[np.ndarray], z_c: torch.Tensor, mean_weight: float
                  ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, int]:
    """GCN inputs for regions given only their category lists: complete graphs with the
    training mean edge weight (as at inference, where positions are unknown)."""
    xs, src, dst, bt = [], [], [], []
    off = 0
    for r, cats in enumerate(cats_per_region):
        m = len(cats)
        xs.append(np.asarray(cats, dtype=np.int64))
        if m >= 2:
            a, c = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
            k = a != c
            src.append(a[k] + off)
            dst.append(c[k] + off)
        bt.append(np.full(m, r, dtype=np.int64))
        off += m
    cat = torch.from_numpy(np.concatenate(xs)) if xs else torch.zeros(0, dtype=torch.long)
    ei = torch.from_numpy(np.stack([np.concatenate(src), np.concatenate(dst)])) if src else torch.zeros((2, 0), dtype=torch.long)
    ew = torch.full((ei.shape[1],), float(mean_weight))
    batch = torch.from_numpy(np.concatenate(bt)) if bt else torch.zeros(0, dtype=torch.long)
    return z_c[cat], ei, ew, batch, len(cats_per_region)


@torch.no_grad()
def region_metrics(ds: SceneGraphDataset, net: RegionEmbedding, z_c: torch.Tensor, tables: CountTables | None,
                   mean_weight: float, max_regions: int = 3000, seed: int = 0) -> dict[str, float]:
    net.eval()
    rng = np.random.default_rng(seed)
    c_n = z_c.shape[0]
    b = collate(ds.graphs)
    # classification on full regions with their real spatial edges
    ei, ew = b.within_region()
    r = net(z_c[b.cat], ei, ew, b.node_region, b.num_regions)
    nonempty = torch.bincount(b.node_region, minlength=b.num_regions) > 0
    pred = net.classify(r).argmax(-1)
    out: dict[str, float] = {}
    if bool(nonempty.any()):
        out["region_class_acc"] = float((pred[nonempty] == b.region_label[nonempty]).float().mean())
    # leave-one-category-out membership
    inputs, pos_cat, region_of = [], [], []
    regions = [(g, i) for g in ds.graphs for i in range(g.num_regions)]
    order = rng.permutation(len(regions))[:max_regions]
    for k in order.tolist():
        g, i = regions[k]
        cats = g.cat[g.region == i]
        uniq = np.unique(cats)
        if uniq.size < 2:
            continue
        for c in uniq.tolist():
            inputs.append(cats[cats != c])
            pos_cat.append(c)
            region_of.append(uniq)
    if tables is not None:
        labels_true, labels_nb = [], []
        for g in ds.graphs:
            for i in range(g.num_regions):
                cats = g.cat[g.region == i]
                if cats.size:
                    labels_true.append(int(g.region_label[i]))
                    labels_nb.append(int(np.argmax(tables.label_posterior(cats.tolist()))))
        if labels_true:
            out["region_class_acc_baseline"] = float(np.mean(np.asarray(labels_true) == np.asarray(labels_nb)))
    if inputs:
        x, e, w, bt, n = region_inputs(inputs, z_c, mean_weight)
        rr = net(x, e, w, bt, n)
        s = torch.sigmoid(rr @ z_c.T).numpy()  # (Q, C)
        pos_pred, neg_pred, pos_b, neg_b = [], [], [], []
        for q, (c, uniq) in enumerate(zip(pos_cat, region_of)):
            absent = np.ones(c_n, dtype=bool)
            absent[uniq] = False
            pos_pred.append(s[q, c] > 0.5)
            neg_pred.append(s[q, absent] > 0.5)
            if tables is not None:
                mb = tables.membership(inputs[q].tolist())
                pos_b.append(mb[c] > 0.5)
                neg_b.append(mb[absent] > 0.5)
        out["region_membership_acc"] = balanced_accuracy(np.asarray(pos_pred), np.concatenate(neg_pred))
        if tables is not None:
            out["region_membership_acc_baseline"] = balanced_accuracy(np.asarray(pos_b), np.concatenate(neg_b))
    return out


@torch.no_grad()
def region_embeddings(ds: SceneGraphDataset, net: RegionEmbedding, z_c: torch.Tensor) -> list[np.ndarray]:
    """Per house, ``(R, d)`` region embeddings from all the region's objects."""
    net.eval()
    out = []
    for g in ds.graphs:
        b = collate([g])
        ei, ew = b.within_region()
        out.append(net(z_c[b.cat], ei, ew, b.node_region, b.num_regions).numpy())
    return out


@torch.no_grad()
def rollout_metrics(ds: SceneGraphDataset, net: RegionRollout, region_net: RegionEmbedding, z_c: torch.Tensor,
                    r_l: torch.Tensor, tables: CountTables | None, max_houses: int = 2000) -> dict[str, float]:
    net.eval()
    graphs = [g for g in ds.graphs if g.num_regions >= 2][:max_houses]
    if not graphs:
        return {}
    emb = region_embeddings(SceneGraphDataset(graphs, ds.categories, ds.region_labels, ds.params), region_net, z_c)
    gs, es, starts = [], [], []
    for g, e in zip(graphs, emb):
        for s in range(g.num_regions):
            gs.append(g)
            es.append(e)
            starts.append(s)
    x, adj, labels, lengths = rollout_sequences(gs, es, net.n_max, starts=starts)
    pred = net.logits(net(x, adj), r_l)  # (B, n, L)
    arg = pred.argmax(-1)
    steps = torch.arange(net.n_max).unsqueeze(0)
    mask = (steps >= 1) & (steps < lengths.unsqueeze(1))
    out = {"rollout_acc": float((arg[mask] == labels[mask]).float().mean())}
    if tables is not None:
        lab = labels.numpy()
        a = adj.numpy()
        correct, total = 0, 0
        for k in range(lab.shape[0]):
            for i in range(1, int(lengths[k])):
                att = np.flatnonzero(a[k, i, :i])
                p = tables.trans[lab[k, att]].sum(0) if att.size else np.exp(tables.log_p_label)
                correct += int(int(np.argmax(p)) == int(lab[k, i]))
                total += 1
        out["rollout_acc_baseline"] = correct / max(total, 1)
    return out


def summarize(metrics: dict[str, Any]) -> str:
    keys = sorted(k for k in metrics if not k.endswith("_baseline"))
    rows = []
    for k in keys:
        v = metrics[k]
        b = metrics.get(k + "_baseline")
        if isinstance(v, float):
            rows.append(f"{k:28s} {v:.3f}" + (f"   (cooccurrence {b:.3f})" if isinstance(b, float) else ""))
    return "\n".join(rows)


__all__ = ["balanced_accuracy", "object_metrics", "region_metrics", "region_embeddings", "rollout_metrics", "summarize"]
