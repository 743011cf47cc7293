"""The scene-graph value model (issue 26, item 2): the paper's priors read on the agent's whole
partial scene graph (:mod:`revolt.priors.scene_graph`), trained for what the reasoner uses.

**Inputs** (:class:`Featurizer`), from the paper's trained relation nets (the shipped
``prior=revolt`` checkpoint, frozen) and the graph:

* a **region node** per observed region: its categories (multi-hot), its object count, area,
  whether the robot has been in it / is in it, its frontiers; the paper's GCN region embedding
  :math:`\\mathbf{r}(O)` of its objects and that net's label distribution :math:`p(l \\mid O)`;
* a **stub node** per frontier: door gap, distance to the robot, the categories glimpsed beyond
  it, the c-GraphRNN rollout's next-region distribution :math:`p(l' \\mid O_{region})` from
  its region, and where it lies in the known map (how far it faces away from the centroid of the
  known cells and of its region, its distance from them and from the start);
* **graph features**: every category seen, the best :math:`p(l \\mid O_r)` over the regions of
  each label (which room kinds have been seen — a house has its required rooms), the number of
  regions, the known area and the step.

**Network** (:class:`SceneGraphNet`, torch-geometric): node encoder → GraphSAGE → GCN →
GraphSAGE message passing over region–region openings and stub–region attachments (residual,
ReLU) → per stub, ``[h_stub, h_its region, mean of the region nodes, encoded graph features]``
→ MLP → four heads over the ``C`` categories / ``L`` labels:

* ``subtree``: :math:`P(c \\text{ in the subtree first reached through } f)` (sigmoid, BCE);
* ``next``: :math:`P(c \\text{ in the room } f \\text{ leads into})` (sigmoid, BCE);
* ``label``: that room's label (softmax, cross-entropy);
* ``dist``: :math:`\\log(1 + d)`, ``d`` the straight-line metres from ``f`` to the nearest ``c``
  in the subtree, where there is one (smooth L1) — the expected extra cost.

Checkpoint: format ``revolt-scene-graph`` v1 (vocabulary, hparams, state, the segmentation's
parameters, the priors checkpoint's data hash it was trained with, meta and metrics).
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from revolt.priors.checkpoint import CheckpointError, CheckpointNotFound
from revolt.priors.scene_graph import SEGMENT_DEFAULTS, PartialSceneGraph

FORMAT = "revolt-scene-graph"
FORMAT_VERSION = 1
SHIPPED_NAME = "scene_graph.pt"

__all__ = ["Featurizer", "SceneGraphNet", "save_model", "load_model", "shipped_model_path", "FORMAT", "FORMAT_VERSION"]


class Featurizer:
    """Node, edge and graph features of a :class:`PartialSceneGraph` (module docstring).

    Args:
        prior: the frozen ``prior=revolt`` (:class:`revolt.priors.revolt_prior.RevoltPrior`);
            its vocabulary must be the graph's.
    """

    def __init__(self, prior: Any) -> None:
        self.prior = prior
        self.categories = list(prior.categories)
        self.labels = list(prior.region_labels)
        self.C, self.L = len(self.categories), len(self.labels)
        self.d = int(prior.z.shape[1])
        self._memo: dict[Any, Any] = {}

    @property
    def region_dim(self) -> int:
        return self.C + 5 + self.d + self.L

    @property
    def stub_dim(self) -> int:
        return 2 + self.C + self.L + 5

    @property
    def node_dim(self) -> int:
        return 1 + self.region_dim + self.stub_dim

    @property
    def graph_dim(self) -> int:
        return self.C + self.L + 3

    def _region(self, key: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        hit = self._memo.get(key)
        if hit is None:
            if len(self._memo) > 50_000:
                self._memo.clear()
            r, _, lab = self.prior._region(key)
            nxt = self.prior._next((key,))
            hit = self._memo[key] = (r, lab, nxt)
        return hit

    @staticmethod
    def _geometry(g: PartialSceneGraph, j: int, reg: int) -> np.ndarray:
        """Where a frontier lies in the known map: how much it faces away from the known part's
        centroid, its distance from there and from the start, and the same against its region."""
        p = np.asarray(g.stub_xy[j], dtype=np.float64)
        d = np.asarray(g.stub_dir[j], dtype=np.float64)

        def facing(c: np.ndarray) -> tuple[float, float]:
            v = p - np.asarray(c, dtype=np.float64)
            n = float(np.hypot(*v))
            return (float(v @ d) / n if n > 1e-6 else 0.0), n

        out_known, d_known = facing(g.known_centroid)
        out_reg, d_reg = facing(g.region_centroid[reg]) if reg >= 0 and len(g.region_centroid) > reg else (0.0, 0.0)
        d_start = float(np.hypot(*(p - np.asarray(g.start_xy, dtype=np.float64))))
        return np.array([out_known, min(d_known / 10.0, 3.0), min(d_start / 10.0, 3.0), out_reg,
                         min(d_reg / 5.0, 3.0)], np.float32)

    def __call__(self, g: PartialSceneGraph) -> dict[str, np.ndarray]:
        """``x`` ``(R + N, node_dim)`` (regions first), ``edge_index`` ``(2, E)``, ``stub_region``
        ``(N,)`` (-1: none), ``u`` ``(graph_dim,)``."""
        n_r, n_s, C, L = g.num_regions, g.num_stubs, self.C, self.L
        x = np.zeros((n_r + n_s, self.node_dim), np.float32)
        keys = [tuple(np.flatnonzero(g.region_cats[i] > 0).tolist()) for i in range(n_r)]
        best_label = np.zeros(L, np.float32)
        o = 1
        for i, k in enumerate(keys):
            r, lab, _ = self._region(k)
            x[i, o:o + C] = g.region_cats[i] > 0
            x[i, o + C:o + C + 5] = (np.log1p(g.region_cats[i].sum()), np.log1p(g.region_area[i]) / 3.0,
                                     g.region_visited[i], g.region_current[i], np.log1p(g.region_stubs[i]))
            x[i, o + C + 5:o + C + 5 + self.d] = r
            x[i, o + C + 5 + self.d:o + self.region_dim] = lab
            if k:  # an empty region says nothing about which labels were seen
                best_label = np.maximum(best_label, lab).astype(np.float32)
        s0 = 1 + self.region_dim
        for j in range(n_s):
            row = n_r + j
            x[row, 0] = 1.0
            x[row, s0] = g.stub_door[j]
            x[row, s0 + 1] = min(float(g.stub_dist[j]) / 10.0, 3.0)
            x[row, s0 + 2:s0 + 2 + C] = g.stub_beyond[j]
            reg = int(g.stub_region[j])
            x[row, s0 + 2 + C:s0 + 2 + C + L] = self._region(keys[reg] if reg >= 0 else ())[2]
            x[row, s0 + 2 + C + L:s0 + self.stub_dim] = self._geometry(g, j, reg)
        src, dst = [], []
        for a, b in np.asarray(g.edges, dtype=np.int64).reshape(-1, 2):
            src += [a, b]
            dst += [b, a]
        for j, reg in enumerate(np.asarray(g.stub_region, dtype=np.int64)):
            if reg >= 0:
                src += [n_r + j, int(reg)]
                dst += [int(reg), n_r + j]
        u = np.concatenate([g.seen_categories().astype(np.float32), best_label,
                            np.array([n_r / 10.0, np.log1p(g.known_m2) / 5.0, min(g.step / 500.0, 2.0)], np.float32)])
        return {"x": x, "edge_index": np.array([src, dst], dtype=np.int64).reshape(2, -1),
                "stub_region": np.asarray(g.stub_region, dtype=np.int64), "u": u, "num_regions": n_r}


class SceneGraphNet(nn.Module):
    """The network of the module docstring. ``forward`` takes a PyG batch (``x``, ``edge_index``,
    ``batch``, ``u`` ``(B, graph_dim)``, ``is_stub`` ``(nodes,)`` bool, ``stub_region_node``
    ``(stubs,)`` global node index of each stub's region or -1) and returns the heads' logits of
    the stub nodes, in node order."""

    def __init__(self, node_dim: int, graph_dim: int, num_categories: int, num_labels: int, hidden: int = 96,
                 layers: int = 3, dropout: float = 0.1) -> None:
        super().__init__()
        from torch_geometric.nn import GCNConv, SAGEConv

        self.hp = {"node_dim": int(node_dim), "graph_dim": int(graph_dim), "num_categories": int(num_categories),
                   "num_labels": int(num_labels), "hidden": int(hidden), "layers": int(layers), "dropout": float(dropout)}
        h = int(hidden)
        self.enc = nn.Sequential(nn.Linear(node_dim, h), nn.ReLU())
        self.convs = nn.ModuleList([(GCNConv(h, h) if i % 2 else SAGEConv(h, h)) for i in range(int(layers))])
        self.genc = nn.Sequential(nn.Linear(graph_dim, h), nn.ReLU())
        self.mlp = nn.Sequential(nn.Linear(4 * h, 2 * h), nn.ReLU(), nn.Dropout(dropout), nn.Linear(2 * h, h), nn.ReLU())
        c, lab = int(num_categories), int(num_labels)
        self.subtree, self.next = nn.Linear(h, c), nn.Linear(h, c)
        self.label, self.dist = nn.Linear(h, lab), nn.Linear(h, c)

    def forward(self, x: torch.Tensor, edge_index: torch.Tensor, batch: torch.Tensor, u: torch.Tensor,
                is_stub: torch.Tensor, stub_region_node: torch.Tensor) -> dict[str, torch.Tensor]:
        from torch_geometric.utils import scatter

        h = self.enc(x)
        for conv in self.convs:
            h = torch.relu(conv(h, edge_index)) + h
        n_graphs = u.shape[0]
        reg = (~is_stub).float().unsqueeze(1)
        pooled = scatter(h * reg, batch, 0, dim_size=n_graphs, reduce="sum") / scatter(
            reg, batch, 0, dim_size=n_graphs, reduce="sum").clamp(min=1.0)
        hs = h[is_stub]
        sb = batch[is_stub]
        hr = torch.where((stub_region_node >= 0).unsqueeze(1), h[stub_region_node.clamp(min=0)], torch.zeros_like(hs))
        z = self.mlp(torch.cat([hs, hr, pooled[sb], self.genc(u)[sb]], 1))
        return {"subtree": self.subtree(z), "next": self.next(z), "label": self.label(z), "dist": self.dist(z)}


def to_batch(feats: Sequence[dict[str, np.ndarray]]) -> dict[str, torch.Tensor]:
    """Concatenate :class:`Featurizer` outputs into one batch (the ``forward`` arguments)."""
    xs, eis, bs, us, stub_nodes = [], [], [], [], []
    off = 0
    for i, f in enumerate(feats):
        n = len(f["x"])
        xs.append(f["x"])
        eis.append(f["edge_index"] + off)
        bs.append(np.full(n, i, np.int64))
        us.append(f["u"])
        sr = f["stub_region"]
        stub_nodes.append(np.where(sr >= 0, sr + off, -1))
        off += n
    x = torch.from_numpy(np.concatenate(xs)) if xs else torch.zeros((0, 1))
    return {"x": x, "edge_index": torch.from_numpy(np.concatenate(eis, 1) if eis else np.zeros((2, 0), np.int64)),
            "batch": torch.from_numpy(np.concatenate(bs)), "u": torch.from_numpy(np.stack(us)),
            "is_stub": x[:, 0] > 0.5, "stub_region_node": torch.from_numpy(np.concatenate(stub_nodes))}


def shipped_model_path() -> Path:
    return Path(str(resources.files("revolt") / "assets" / "priors" / SHIPPED_NAME))


def save_model(net: SceneGraphNet, categories: Sequence[str], region_labels: Sequence[str], path: str | os.PathLike[str],
               segment: dict[str, float], prior_hash: str, meta: dict[str, Any] | None = None) -> Path:
    ckpt = {"format": FORMAT, "format_version": FORMAT_VERSION, "categories": list(categories),
            "region_labels": list(region_labels), "hparams": dict(net.hp),
            "state": {k: v.detach().clone() for k, v in net.state_dict().items()},
            "segment": {k: float(v) for k, v in segment.items()}, "prior_hash": str(prior_hash), "meta": dict(meta or {})}
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_suffix(p.suffix + ".tmp")
    torch.save(ckpt, tmp)
    tmp.replace(p)
    return p


def load_model(path: str | os.PathLike[str] | None = None, field: str = "value.checkpoint") -> tuple[SceneGraphNet, dict[str, Any]]:
    """Load and check a scene-graph checkpoint (``None`` = the shipped one); the net in eval mode."""
    p = shipped_model_path() if path is None or str(path) in ("", "shipped", "None", "null") else Path(path).expanduser()
    if not p.is_file():
        raise CheckpointNotFound("the scene-graph checkpoint file does not exist (revolt-train task=scene_graph writes one)",
                                 file=str(p), field=field, value=str(path))
    try:
        ckpt = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - torch raises many kinds on a bad file
        raise CheckpointError(f"not a readable scene-graph checkpoint ({type(e).__name__}: {e})", file=str(p),
                              field=field, value=str(path)) from e
    if not isinstance(ckpt, dict) or ckpt.get("format") != FORMAT:
        got = ckpt.get("format") if isinstance(ckpt, dict) else type(ckpt).__name__
        raise CheckpointError(f"must be {FORMAT!r}", file=str(p), field="format", value=got)
    if ckpt.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"this revolt reads version {FORMAT_VERSION}", file=str(p), field="format_version",
                              value=ckpt.get("format_version"))
    for key in ("categories", "region_labels", "hparams", "state", "segment"):
        if key not in ckpt:
            raise CheckpointError("missing", file=str(p), field=key)
    net = SceneGraphNet(**ckpt["hparams"])
    try:
        net.load_state_dict(ckpt["state"])
    except RuntimeError as e:
        raise CheckpointError(f"does not fit hparams ({str(e).splitlines()[0]})", file=str(p), field="state") from e
    net.eval()
    ckpt["path"] = str(p)
    ckpt.setdefault("segment", dict(SEGMENT_DEFAULTS))
    return net, ckpt
