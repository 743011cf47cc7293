"""The frontier-value head (issue 15, item 3): ω trained for what it is used for.

A small two-output MLP on the evidence ``E_f = (A_f, B_f, g_f)`` of a frontier
(:mod:`revolt.priors.frontier_value`; input ``[A_f multi-hot, B_f multi-hot, g_f]``, ``2C + 1``):

.. math::
    \\mathbf{h} = \\mathrm{ReLU}(W_2\\,\\mathrm{ReLU}(W_1 \\mathbf{x}_f + b_1) + b_2), \\qquad
    P(c \\text{ beyond } f \\mid E_f) = \\sigma(\\mathbf{w}_c^\\top \\mathbf{h} + a_c), \\qquad
    p(l \\mid E_f) = \\mathrm{softmax}(U \\mathbf{h} + \\mathbf{u})_l

trained on simulated partial observations of training houses (:mod:`revolt.priors.frontier_data`)
with binary cross-entropy on "the room ``f`` leads into holds ``c``" (every category ``c``) plus
cross-entropy on that room's label. The first output is used directly as :math:`P_f`
(:class:`HeadFrontierValue`, ``agent=semantic_frontier value=head``); a target among ``B_f``
gives :math:`P_f = 1` as in :class:`~revolt.values.prior.PriorFrontierValue`.

Why a torch MLP and not a calibrated scikit-learn model: the outputs are ``C`` dependent binary
labels plus an ``L``-way label, one network shares one hidden layer among them and is trained in
seconds; log-loss training of a sigmoid output is calibrated where the data are (measured: the
Brier score in ``docs/priors.md``), and a one-vs-rest scikit-learn stack would be ``C``
separate calibrated models and a new dependency.

The checkpoint (``revolt/assets/priors/frontier_head.pt``, format ``revolt-frontier-head``) is
its own file; the relation priors' checkpoint is not touched. :func:`load_head` checks format,
version, vocabulary and every parameter's shape (a mismatch is a
:class:`~revolt.priors.checkpoint.CheckpointError` naming file, field and value).
"""
from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from revolt.errors import ConfigError
from revolt.priors.checkpoint import CheckpointError, CheckpointNotFound
from revolt.priors.frontier_data import FrontierSamples

FORMAT = "revolt-frontier-head"
FORMAT_VERSION = 1
SHIPPED_NAME = "frontier_head.pt"

__all__ = ["FORMAT", "FORMAT_VERSION", "SHIPPED_NAME", "FrontierHead", "shipped_head_path", "save_head",
           "load_head", "train_head", "HeadFrontierValue", "binary_metrics"]


class FrontierHead(nn.Module):
    """The MLP of the module docstring: ``(N, 2C + 1)`` → ``(N, C)`` target logits, ``(N, L)`` label logits."""

    def __init__(self, num_categories: int, num_labels: int, hidden: int = 64) -> None:
        super().__init__()
        self.num_categories, self.num_labels, self.hidden = int(num_categories), int(num_labels), int(hidden)
        self.body = nn.Sequential(nn.Linear(2 * self.num_categories + 1, self.hidden), nn.ReLU(),
                                  nn.Linear(self.hidden, self.hidden), nn.ReLU())
        self.target = nn.Linear(self.hidden, self.num_categories)
        self.label = nn.Linear(self.hidden, self.num_labels)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        h = self.body(x)
        return self.target(h), self.label(h)

    def hparams(self) -> dict[str, int]:
        return {"num_categories": self.num_categories, "num_labels": self.num_labels, "hidden": self.hidden}

    @torch.no_grad()
    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(P(c beyond), p(l))`` as float64 arrays, ``(N, C)`` and ``(N, L)``."""
        t, lab = self(torch.as_tensor(np.asarray(x, dtype=np.float32)))
        return torch.sigmoid(t).double().numpy(), torch.softmax(lab, -1).double().numpy()


def _expected_shapes(hp: dict[str, Any]) -> dict[str, tuple[int, ...]]:
    c, n_lab, h = int(hp["num_categories"]), int(hp["num_labels"]), int(hp["hidden"])
    return {"body.0.weight": (h, 2 * c + 1), "body.0.bias": (h,), "body.2.weight": (h, h), "body.2.bias": (h,),
            "target.weight": (c, h), "target.bias": (c,), "label.weight": (n_lab, h), "label.bias": (n_lab,)}


def shipped_head_path() -> Path:
    """The head checkpoint shipped in the package (``revolt/assets/priors/frontier_head.pt``)."""
    return Path(str(resources.files("revolt") / "assets" / "priors" / SHIPPED_NAME))


def save_head(net: FrontierHead, categories: Sequence[str], region_labels: Sequence[str], path: str | os.PathLike[str],
              evidence: dict[str, float], meta: dict[str, Any] | None = None) -> Path:
    """Write the head checkpoint (atomic)."""
    if len(categories) != net.num_categories or len(region_labels) != net.num_labels:
        raise ValueError("vocabulary sizes do not match the net")
    ckpt = {"format": FORMAT, "format_version": FORMAT_VERSION, "categories": list(categories),
            "region_labels": list(region_labels), "hparams": net.hparams(),
            "state": {k: v.detach().clone() for k, v in net.state_dict().items()},
            "evidence": {k: float(v) for k, v in evidence.items()}, "meta": dict(meta or {})}
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_suffix(p.suffix + ".tmp")
    torch.save(ckpt, tmp)
    tmp.replace(p)
    return p


def load_head(path: str | os.PathLike[str] | None = None) -> tuple[FrontierHead, dict[str, Any]]:
    """Load and check a head checkpoint (``None`` / ``"shipped"`` = the packaged one).

    Returns:
        ``(net in eval mode, checkpoint dict)`` (``categories``, ``region_labels``, ``evidence``, ``meta``).

    Raises:
        CheckpointNotFound: no such file. CheckpointError: not a head checkpoint, another version,
            or a parameter whose shape does not fit ``hparams`` / the vocabulary.
    """
    field = "value.checkpoint"
    p = shipped_head_path() if path is None or str(path) in ("", "shipped", "None", "null") else Path(path).expanduser()
    if not p.is_file():
        raise CheckpointNotFound("the frontier-head checkpoint file does not exist", file=str(p), field=field,
                                 value=str(path))
    try:
        ckpt = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - torch raises many kinds on a bad file
        raise CheckpointError(f"not a readable frontier-head checkpoint ({type(e).__name__}: {e})", file=str(p),
                              field=field, value=str(path)) from e
    if not isinstance(ckpt, dict) or ckpt.get("format") != FORMAT:
        got = ckpt.get("format") if isinstance(ckpt, dict) else type(ckpt).__name__
        raise CheckpointError(f"must be {FORMAT!r}", file=str(p), field="format", value=got)
    if ckpt.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"this revolt reads version {FORMAT_VERSION} (retrain with revolt-train task=frontier_head)",
                              file=str(p), field="format_version", value=ckpt.get("format_version"))
    for key in ("categories", "region_labels", "hparams", "state", "evidence"):
        if key not in ckpt:
            raise CheckpointError("missing", file=str(p), field=key)
    hp = dict(ckpt["hparams"])
    for key in ("num_categories", "num_labels", "hidden"):
        if key not in hp:
            raise CheckpointError("missing hyper-parameter", file=str(p), field=f"hparams.{key}")
    for key, vocab in (("num_categories", "categories"), ("num_labels", "region_labels")):
        if int(hp[key]) != len(ckpt[vocab]):
            raise CheckpointError(f"must equal len({vocab}) = {len(ckpt[vocab])}", file=str(p), field=f"hparams.{key}",
                                  value=hp[key])
    state = dict(ckpt["state"])
    want = _expected_shapes(hp)
    for k, sh in want.items():
        if k not in state:
            raise CheckpointError("missing parameter", file=str(p), field=f"state.{k}")
        got = tuple(int(x) for x in getattr(state[k], "shape", ()))
        if got != sh:
            raise CheckpointError(f"must have shape {sh} for this architecture ({hp})", file=str(p),
                                  field=f"state.{k}", value=got)
    extra = sorted(set(state) - set(want))
    if extra:
        raise CheckpointError(f"parameters of another architecture: {extra}", file=str(p), field="state")
    net = FrontierHead(**{k: int(hp[k]) for k in ("num_categories", "num_labels", "hidden")})
    net.load_state_dict(state)
    net.eval()
    ckpt["path"] = str(p)
    return net, ckpt


def train_head(train: FrontierSamples, val: FrontierSamples, hidden: int = 64, epochs: int = 60, lr: float = 0.005,
               batch: int = 256, patience: int = 6, label_weight: float = 1.0, seed: int = 0,
               max_seconds: float | None = None, log: Callable[[str], None] | None = None
               ) -> tuple[FrontierHead, list[dict[str, float]]]:
    """Fit a :class:`FrontierHead` (Adam; early stopping on the val loss, best weights kept).

    Returns:
        ``(net in eval mode, per-epoch [{epoch, train_loss, val_loss}])``.
    """
    if not len(train) or not len(val):
        raise ConfigError("no frontier samples to train on", field="frontier.houses", value=(len(train), len(val)))
    torch.manual_seed(int(seed))
    net = FrontierHead(len(train.categories), len(train.region_labels), hidden)
    opt = torch.optim.Adam(net.parameters(), lr=float(lr))
    xt, yt, lt = (torch.as_tensor(train.features()), torch.as_tensor(train.holds, dtype=torch.float32),
                  torch.as_tensor(train.label))
    xv, yv, lv = (torch.as_tensor(val.features()), torch.as_tensor(val.holds, dtype=torch.float32),
                  torch.as_tensor(val.label))
    bce, ce = nn.BCEWithLogitsLoss(), nn.CrossEntropyLoss()

    def loss_of(x: torch.Tensor, y: torch.Tensor, lab: torch.Tensor) -> torch.Tensor:
        t, lg = net(x)
        return bce(t, y) + float(label_weight) * ce(lg, lab)

    gen = torch.Generator().manual_seed(int(seed))
    best, best_state, bad, history = math.inf, None, 0, []
    t0 = time.monotonic()
    for ep in range(int(epochs)):
        net.train()
        perm = torch.randperm(len(xt), generator=gen)
        tot = 0.0
        for i in range(0, len(perm), int(batch)):
            ix = perm[i:i + int(batch)]
            opt.zero_grad()
            loss = loss_of(xt[ix], yt[ix], lt[ix])
            loss.backward()
            opt.step()
            tot += float(loss.detach()) * len(ix)
        net.eval()
        with torch.no_grad():
            vl = float(loss_of(xv, yv, lv))
        history.append({"epoch": ep, "train_loss": tot / len(xt), "val_loss": vl})
        if log:
            log(f"frontier head epoch {ep}: train {tot / len(xt):.4f} val {vl:.4f}")
        if vl < best - 1e-5:
            best, bad = vl, 0
            best_state = {k: v.detach().clone() for k, v in net.state_dict().items()}
        else:
            bad += 1
            if bad >= int(patience):
                break
        if max_seconds is not None and time.monotonic() - t0 > float(max_seconds):
            break
    if best_state is not None:
        net.load_state_dict(best_state)
    net.eval()
    return net, history


def binary_metrics(p: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Accuracy at 0.5, ROC AUC (rank statistic, ties averaged) and Brier score of scores ``p`` for labels ``y``."""
    p = np.asarray(p, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=bool).ravel()
    out = {"n": float(len(p)), "positive_rate": float(y.mean()) if len(y) else float("nan"),
           "accuracy": float(((p >= 0.5) == y).mean()) if len(y) else float("nan"),
           "brier": float(((p - y) ** 2).mean()) if len(y) else float("nan")}
    n1, n0 = int(y.sum()), int((~y).sum())
    if n1 and n0:
        order = np.argsort(p, kind="mergesort")
        ranks = np.empty(len(p))
        sp = p[order]
        i = 0
        while i < len(sp):  # average ranks of ties
            j = i
            while j + 1 < len(sp) and sp[j + 1] == sp[i]:
                j += 1
            ranks[order[i:j + 1]] = (i + j) / 2 + 1
            i = j + 1
        out["auc"] = float((ranks[y].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))
    else:
        out["auc"] = float("nan")
    return out
