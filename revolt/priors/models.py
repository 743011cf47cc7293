"""The three relation networks of ReVoLT (paper §III-A..C, eqs. 1–6) and their losses."""
from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn
from torch_geometric.nn import GCNConv, MessagePassing
from torch_geometric.utils import scatter


class WeightedSAGEConv(MessagePassing):
    r"""Edge-weighted mean-aggregator GraphSAGE layer (paper eq. 1).

    .. math::

        \mathbf{h}_v^{k} = \sigma\Big(\mathbf{W}^k \cdot
            \operatorname{mean}\big(\{\mathbf{h}_v^{k-1}\} \cup
            \{\omega_{u \to v}\, \mathbf{h}_u^{k-1} : u \in \mathcal{N}(v)\}\big)\Big)

    i.e. :math:`\mathbf{W}^k (\mathbf{h}_v + \sum_u \omega_{u\to v}\mathbf{h}_u) / (1 + |\mathcal{N}(v)|)`
    (plus a bias). PyG's ``SAGEConv`` takes no edge weights, hence this layer.
    :math:`\sigma` is applied by the caller (:class:`ObjectEmbedding`).

    Args:
        in_channels: size of :math:`\mathbf{h}^{k-1}`.
        out_channels: size of :math:`\mathbf{h}^{k}`.
        bias: learn an additive bias.

    Shapes:
        x ``(N, in)``, edge_index ``(2, E)`` (row 0 = source u, row 1 = target v),
        edge_weight ``(E,)`` or None (all 1) → ``(N, out)``.
    """

    def __init__(self, in_channels: int, out_channels: int, bias: bool = True) -> None:
        super().__init__(aggr="add")
        self.in_channels = in_channels
        self.out_channels = out_channels
        self.lin = nn.Linear(in_channels, out_channels, bias=bias)
        self.reset_parameters()

    def reset_parameters(self) -> None:
        super().reset_parameters()
        self.lin.reset_parameters()

    def forward(self, x: Tensor, edge_index: Tensor, edge_weight: Tensor | None = None) -> Tensor:
        n = x.size(0)
        if edge_weight is None:
            edge_weight = x.new_ones(edge_index.size(1))
        agg = self.propagate(edge_index, x=x, edge_weight=edge_weight, size=(n, n))
        deg = scatter(torch.ones_like(edge_weight), edge_index[1], dim=0, dim_size=n, reduce="sum")
        mean = (x + agg) / (1.0 + deg).unsqueeze(-1)
        return self.lin(mean)

    def message(self, x_j: Tensor, edge_weight: Tensor) -> Tensor:
        return edge_weight.unsqueeze(-1) * x_j

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.in_channels}, {self.out_channels})"


class ObjectEmbedding(nn.Module):
    r"""Unsupervised edge-weighted GraphSAGE over the object graph (paper §III-A).

    :math:`K` :class:`WeightedSAGEConv` layers, ReLU between them (none after the last), then
    the per-category mean :math:`\mathbf{z}_c = \operatorname{mean}\{\mathbf{h}^K_v : \mathcal{C}(v)=c\}`.

    Args:
        in_channels: size of the word features :math:`\mathbf{x}_v`.
        hidden_channels: size of the hidden layers.
        out_channels: embedding size (16 in the paper).
        num_layers: :math:`K`.
        dropout: dropout on hidden layers (training only).
    """

    def __init__(self, in_channels: int, hidden_channels: int = 32, out_channels: int = 16,
                 num_layers: int = 2, dropout: float = 0.0) -> None:
        super().__init__()
        if num_layers < 1:
            raise ValueError(f"model.object.layers must be ≥ 1, got {num_layers}")
        self.in_channels, self.hidden_channels, self.out_channels = in_channels, hidden_channels, out_channels
        self.num_layers, self.dropout = num_layers, dropout
        dims = [in_channels] + [hidden_channels] * (num_layers - 1) + [out_channels]
        self.convs = nn.ModuleList(WeightedSAGEConv(a, b) for a, b in zip(dims[:-1], dims[1:]))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        for c in self.convs:
            c.reset_parameters()

    def forward(self, x: Tensor, edge_index: Tensor, edge_weight: Tensor | None = None) -> Tensor:
        """Node embeddings :math:`\\mathbf{h}^K_v`, shape ``(N, out)``."""
        h = x
        for k, conv in enumerate(self.convs):
            h = conv(h, edge_index, edge_weight)
            if k < len(self.convs) - 1:
                h = F.relu(h)
                h = F.dropout(h, self.dropout, self.training)
        return h


def category_means(h: Tensor, cat: Tensor, num_categories: int) -> tuple[Tensor, Tensor]:
    """:math:`\\mathbf{z}_c` = mean of ``h`` over nodes of category ``c``; returns ``(z, present)``."""
    z = scatter(h, cat, dim=0, dim_size=num_categories, reduce="mean")
    cnt = scatter(torch.ones_like(cat, dtype=h.dtype), cat, dim=0, dim_size=num_categories, reduce="sum")
    return z, cnt > 0


def object_loss(z_src: Tensor, z_dst: Tensor, z_neg: Tensor, weight: Tensor, neg_mask: Tensor,
                num_negatives: int) -> Tensor:
    r"""Edge-weighted negative-sampling loss (paper eq. 2), averaged over positive edges.

    .. math::

        \mathcal{L} = -\log\sigma(\omega_{u\to v}\mathbf{z}_v^\top\mathbf{z}_u)
            - Q\,\mathbb{E}_{u_n\sim P_n(v)}\log\sigma(-\omega_{u\to v}\mathbf{z}_v^\top\mathbf{z}_{u_n})

    Shapes:
        z_src, z_dst ``(E, d)``; z_neg ``(E, M, d)`` (M sampled negatives per edge);
        weight ``(E,)``; neg_mask ``(E, M)`` bool (valid negatives). ``num_negatives`` = Q.
    """
    pos = F.logsigmoid(weight * (z_src * z_dst).sum(-1))
    neg_logit = weight.unsqueeze(-1) * (z_dst.unsqueeze(1) * z_neg).sum(-1)
    neg_l = F.logsigmoid(-neg_logit) * neg_mask
    neg = neg_l.sum(-1) / neg_mask.sum(-1).clamp(min=1)
    return -(pos + num_negatives * neg).mean()


class RegionEmbedding(nn.Module):
    r"""GCN region embedding with membership and label heads (paper §III-B, eq. 3).

    .. math::

        \mathbf{r}_v = \mathbf{W}_2\,\operatorname{meanpool}_{u \in v}
            \operatorname{ReLU}\big(\mathrm{GCN}(\mathbf{z}_{\mathcal{C}(u)}, \omega)\big) + \mathbf{b}_2,
        \qquad \hat{l}(\mathbf{r}_v) = \mathrm{MLP}(\mathbf{r}_v)

    The GCN layer is PyG's ``GCNConv`` (symmetric normalisation with self loops, edge
    weights :math:`\omega`). An empty region pools to 0, so :math:`\mathbf{r} = \mathbf{b}_2`.

    Args:
        in_channels: size of :math:`\mathbf{z}_c` (16).
        hidden_channels: GCN output size.
        out_channels: size of :math:`\mathbf{r}_v` (16, the shared embedding space).
        num_labels: number of region labels.
        mlp_hidden: hidden size of the label MLP :math:`\hat{l}`.
    """

    def __init__(self, in_channels: int = 16, hidden_channels: int = 64, out_channels: int = 16,
                 num_labels: int = 1, mlp_hidden: int = 32) -> None:
        super().__init__()
        self.in_channels, self.hidden_channels, self.out_channels = in_channels, hidden_channels, out_channels
        self.num_labels, self.mlp_hidden = num_labels, mlp_hidden
        self.conv = GCNConv(in_channels, hidden_channels, add_self_loops=True, normalize=True)
        self.out = nn.Linear(hidden_channels, out_channels)
        self.classifier = nn.Sequential(nn.Linear(out_channels, mlp_hidden), nn.ReLU(), nn.Linear(mlp_hidden, num_labels))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        self.conv.reset_parameters()
        self.out.reset_parameters()
        for m in self.classifier:
            if isinstance(m, nn.Linear):
                m.reset_parameters()

    def forward(self, z: Tensor, edge_index: Tensor, edge_weight: Tensor | None, batch: Tensor,
                num_regions: int) -> Tensor:
        """Region embeddings :math:`\\mathbf{r}_v`, shape ``(num_regions, out)``.

        Args:
            z: ``(N, in)`` node features (the category embeddings of the objects).
            edge_index, edge_weight: within-region object edges.
            batch: ``(N,)`` region index of each node.
            num_regions: number of regions (some may be empty).
        """
        h = F.relu(self.conv(z, edge_index, edge_weight))
        pooled = scatter(h, batch, dim=0, dim_size=num_regions, reduce="mean")
        return self.out(pooled)

    def classify(self, r: Tensor) -> Tensor:
        """Label logits :math:`\\hat{l}(\\mathbf{r})`, shape ``(R, num_labels)``."""
        return self.classifier(r)


def region_loss(r: Tensor, z_cat: Tensor, member: Tensor, logits: Tensor, labels: Tensor,
                num_negatives: float, cat_present: Tensor | None = None) -> tuple[Tensor, Tensor, Tensor]:
    r"""Membership + classification loss (paper eq. 3).

    .. math::

        \mathcal{L} = -\log\sigma(\mathbf{r}_v^\top\mathbf{z}_u)
          - Q\,\mathbb{E}_{u_n\sim P_n(v)}\log\sigma(-\mathbf{r}_v^\top\mathbf{z}_{u_n})
          - \tfrac{1}{n}\textstyle\sum_i l_v\log\hat{l}(\mathbf{r}_v)

    The expectation over :math:`P_n(v)` (categories not in region v) is taken exactly, over
    all of them; the positive term averages the categories present.

    Shapes:
        r ``(R, d)``; z_cat ``(C, d)``; member ``(R, C)`` bool (category c in region v);
        logits ``(R, L)``; labels ``(R,)``; cat_present ``(C,)`` bool (categories to use).

    Returns:
        ``(total, membership, classification)``.
    """
    s = r @ z_cat.T
    m = member.float()
    valid = torch.ones_like(m) if cat_present is None else cat_present.float().unsqueeze(0).expand_as(m)
    pos_w, neg_w = m * valid, (1 - m) * valid
    pos = -(F.logsigmoid(s) * pos_w).sum(-1) / pos_w.sum(-1).clamp(min=1)
    neg = -(F.logsigmoid(-s) * neg_w).sum(-1) / neg_w.sum(-1).clamp(min=1)
    has_pos = (pos_w.sum(-1) > 0).float()
    memb = ((pos * has_pos).sum() / has_pos.sum().clamp(min=1)) + num_negatives * neg.mean()
    cls = F.cross_entropy(logits, labels)
    return memb + cls, memb, cls


class RegionRollout(nn.Module):
    r"""Conditional GraphRNN over BFS-ordered house graphs (paper §III-C, eqs. 4–6).

    At step :math:`i` the edge mask row :math:`\{S_i^\pi\}^{3D}` (the adjacency vector
    :math:`A_i^\pi` padded to :math:`n` and repeated over the 16 embedding channels) is
    multiplied element-wise with the embedding matrix :math:`X^\pi` of the regions before
    :math:`i`; the flattened :math:`n \times 16` product is the *attachment* input
    :math:`\mathbf{s}_i` ("which already-seen regions the new region opens from, and what they
    are"); with ``pooled`` it also carries the mean embedding of the attached regions,
    :math:`\mathbf{a}_i = \sum_j A_{ij}\mathbf{x}_j / \sum_j A_{ij}` (slot-free, so the same
    parent is seen the same way at every BFS position). With :math:`\mathbf{h}_0 = 0`:

    .. math::

        \hat{\mathbf{x}}_i = f_{out}([\mathbf{h}_{i-1}; \mathbf{s}_i]), \qquad
        \mathbf{h}_i = \mathrm{GRU}([\mathbf{s}_i; \mathbf{x}_i], \mathbf{h}_{i-1})

    and the label distribution of region :math:`i` is
    :math:`\operatorname{softmax}_j(\hat{\mathbf{x}}_i^\top \bar{\mathbf{r}}_j + b_j)` over the
    label embeddings (eq. 6), with :math:`\bar{\mathbf{r}}_j = \mathbf{r}_j / \|\mathbf{r}_j\|`
    and a learned per-label bias :math:`b_j` (the label frequency). Both depart from eq. 6's
    plain :math:`\hat{\mathbf{x}}^\top\mathbf{r}_j`: a label whose mean embedding lies inside the
    convex hull of the others could never win a plain dot product (see ``docs/priors.md``).

    Args:
        embed_dim: region-embedding size (16).
        n_max: the padded sequence size :math:`n` (largest house graph).
        hidden: GRU hidden size.
        num_labels: number of region labels (size of :math:`b`).
        pooled: append :math:`\mathbf{a}_i` to :math:`\mathbf{s}_i`.
    """

    def __init__(self, embed_dim: int = 16, n_max: int = 16, hidden: int = 64, num_labels: int = 1,
                 pooled: bool = False) -> None:
        super().__init__()
        self.embed_dim, self.n_max, self.hidden, self.num_labels = embed_dim, n_max, hidden, num_labels
        self.pooled = bool(pooled)
        extra = embed_dim if self.pooled else 0
        self.gru = nn.GRUCell(n_max * embed_dim + embed_dim + extra, hidden)
        self.head = nn.Sequential(nn.Linear(hidden + n_max * embed_dim + extra, hidden), nn.ReLU(),
                                  nn.Linear(hidden, embed_dim))
        self.label_bias = nn.Parameter(torch.zeros(num_labels))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        self.gru.reset_parameters()
        for m in self.head:
            if isinstance(m, nn.Linear):
                m.reset_parameters()
        with torch.no_grad():
            self.label_bias.zero_()

    def logits(self, pred: Tensor, r_labels: Tensor) -> Tensor:
        """:math:`\\hat{\\mathbf{x}}^\\top \\bar{\\mathbf{r}}_j + b_j`: ``(..., d)``, ``(L, d)`` → ``(..., L)``."""
        return pred @ F.normalize(r_labels, dim=-1).T + self.label_bias

    @staticmethod
    def edge_mask(adj: Tensor, embed_dim: int) -> Tensor:
        """:math:`\\{S^\\pi\\}^{3D}`: ``(B, n, n)`` → ``(B, n, n, embed_dim)``."""
        return adj.unsqueeze(-1).expand(*adj.shape, embed_dim)

    def forward(self, x: Tensor, adj: Tensor) -> Tensor:
        """Predicted embeddings :math:`\\hat{\\mathbf{x}}_i` of every step.

        Shapes:
            x ``(B, n, d)`` region embeddings in BFS order (0-padded);
            adj ``(B, n, n)`` padded :math:`S^\\pi` (row i = :math:`A_i^\\pi`) → ``(B, n, d)``.
        """
        b, n, d = x.shape
        masked = self.edge_mask(adj, d) * x.unsqueeze(1)  # (B, n, n, d): row i = A_i ⊙ X
        s = masked.reshape(b, n, n * d)
        if self.pooled:  # mean embedding of the attached regions (slot-free)
            a = masked.sum(2) / adj.sum(-1, keepdim=True).clamp(min=1)
            s = torch.cat([s, a], -1)
        h = x.new_zeros(b, self.hidden)
        preds = []
        for i in range(n):
            preds.append(self.head(torch.cat([h, s[:, i]], -1)))
            h = self.gru(torch.cat([s[:, i], x[:, i]], -1), h)
        return torch.stack(preds, 1)


def rollout_loss(logits: Tensor, labels: Tensor, mask: Tensor) -> Tensor:
    r"""Eq. 6: :math:`-\frac{1}{n}\sum_i l_i \log\operatorname{softmax}_j(\text{logit}_{ij})` with
    :math:`\text{logit}_{ij}` = :meth:`RegionRollout.logits` of the predicted embeddings.

    Shapes:
        logits ``(B, n, L)``; labels ``(B, n)``; mask ``(B, n)`` bool (steps scored).
    """
    logp = F.log_softmax(logits, dim=-1)
    nll = -logp.gather(-1, labels.clamp(min=0).unsqueeze(-1)).squeeze(-1)
    m = mask.float()
    return (nll * m).sum() / m.sum().clamp(min=1)


__all__ = [
    "WeightedSAGEConv",
    "ObjectEmbedding",
    "RegionEmbedding",
    "RegionRollout",
    "category_means",
    "object_loss",
    "region_loss",
    "rollout_loss",
]
