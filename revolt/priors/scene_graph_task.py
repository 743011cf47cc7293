"""``revolt-train task=scene_graph``: train the scene-graph value and score it on held-out houses
against its baselines (issue 26, items 2–3; docs/priors.md, "Scene-graph value").

Data: :func:`revolt.priors.scene_graph_data.collect` — rollouts of real agents on the
``scene_graph.train`` split's houses (training) and on the eval ``val`` split's houses
(held-out), cached. Training: Adam, mini-batches of snapshots, early stopping on a held-out
tenth of the *training houses*; ``trainer.threads`` torch threads.

**Metrics** (``scene_graph_metrics.json``): over ``(frontier, target)`` pairs of the held-out
snapshots, for the 21 ObjectNav targets, leaving out pairs whose target the agent has already
detected anywhere (it walks to a seen target): ROC AUC and Brier of "target in the subtree
beyond f" and of "target in the room f leads into", each with a 95 % bootstrap interval over
**houses** (resampled with replacement, ``bootstrap`` times). The same pairs are scored by:

* ``scene_graph``: this model;
* ``gbm``: scikit-learn's histogram gradient boosting over the same whole-graph features without
  the graph (the graph features, the frontier's region and its stub features, the target),
  trained on the same training pairs — so the graph network is shown to earn its place;
* ``head``: the frontier-value head (``value=head``) on the frontier's 3 m evidence;
* ``counting``: ``prior=cooccurrence`` through PriorFrontierValue's formula;
* ``revolt_formula``: ``prior=revolt`` through the same formula;
* ``category_oracle``: :math:`p(t \\mid l)` of the *true* label of the room beyond (counts of the
  priors' training houses);
* ``room_oracle`` (subtree only): whether the room beyond holds the target.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from revolt.priors.scene_graph_data import SceneGraphSamples, collect, load_samples
from revolt.priors.scene_graph_model import Featurizer, SceneGraphNet, save_model, to_batch
from revolt.types import OBJECTNAV_CATEGORIES

log = logging.getLogger(__name__)


def featurize(ds: SceneGraphSamples, fz: Featurizer) -> list[dict[str, np.ndarray]]:
    return [fz(ds.graph(s)) for s in range(ds.num_snapshots)]


def _targets(ds: SceneGraphSamples, s: slice) -> dict[str, torch.Tensor]:
    a = ds.arrays
    d = a["subtree_dist"][s]
    return {"subtree": torch.from_numpy(a["subtree_holds"][s].astype(np.float32)),
            "next": torch.from_numpy(a["next_holds"][s].astype(np.float32)),
            "label": torch.from_numpy(a["next_label"][s]),
            "dist": torch.from_numpy(np.log1p(np.where(np.isfinite(d), d, 0.0)).astype(np.float32)),
            "dist_mask": torch.from_numpy(np.isfinite(d))}


def _loss(out: dict[str, torch.Tensor], y: dict[str, torch.Tensor]) -> torch.Tensor:
    bce = torch.nn.functional.binary_cross_entropy_with_logits
    loss = bce(out["subtree"], y["subtree"]) + bce(out["next"], y["next"])
    ok = y["label"] >= 0
    if ok.any():
        loss = loss + 0.3 * torch.nn.functional.cross_entropy(out["label"][ok], y["label"][ok])
    m = y["dist_mask"]
    if m.any():
        loss = loss + 0.1 * torch.nn.functional.smooth_l1_loss(out["dist"][m], y["dist"][m])
    return loss


def _batches(ds: SceneGraphSamples, feats: list[dict[str, np.ndarray]], snaps: np.ndarray, size: int
             ) -> list[tuple[dict[str, torch.Tensor], dict[str, torch.Tensor]]]:
    out = []
    for i in range(0, len(snaps), size):
        chunk = snaps[i:i + size]
        b = to_batch([feats[s] for s in chunk])
        idx = np.concatenate([np.arange(*ds.stub_slice(int(s)).indices(ds.num_stubs)) for s in chunk])
        y = _targets(ds, idx)  # type: ignore[arg-type]
        out.append((b, y))
    return out


def train_model(ds: SceneGraphSamples, feats: list[dict[str, np.ndarray]], fz: Featurizer, hidden: int = 96,
                layers: int = 3, lr: float = 2e-3, batch: int = 64, epochs: int = 40, patience: int = 5,
                seed: int = 0, max_minutes: float = 20.0, weight_decay: float = 1e-5,
                dropout: float = 0.1) -> tuple[SceneGraphNet, dict[str, Any]]:
    """Train on ``ds`` with early stopping on a tenth of its houses (by sorted house id)."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    houses = np.array(sorted(set(ds.arrays["snap_house"].tolist())))
    hold = set(houses[::10].tolist())
    is_hold = np.array([h in hold for h in ds.arrays["snap_house"]])
    tr, va = np.flatnonzero(~is_hold), np.flatnonzero(is_hold)
    net = SceneGraphNet(fz.node_dim, fz.graph_dim, fz.C, fz.L, hidden=hidden, layers=layers, dropout=dropout)
    opt = torch.optim.Adam(net.parameters(), lr=lr, weight_decay=weight_decay)
    val_batches = _batches(ds, feats, va, 256)
    best, best_state, best_epoch, bad = float("inf"), None, -1, 0
    hist: list[dict[str, float]] = []
    t0 = time.perf_counter()
    for ep in range(int(epochs)):
        net.train()
        order = rng.permutation(tr)
        tl, n = 0.0, 0
        for b, y in _batches(ds, feats, order, batch):
            opt.zero_grad()
            loss = _loss(net(**b), y)
            loss.backward()
            opt.step()
            tl, n = tl + float(loss), n + 1
        net.eval()
        with torch.no_grad():
            vl = float(np.mean([float(_loss(net(**b), y)) for b, y in val_batches])) if val_batches else tl / max(n, 1)
        hist.append({"epoch": ep, "train_loss": tl / max(n, 1), "val_loss": vl, "time_s": time.perf_counter() - t0})
        log.info("scene_graph epoch %d: train %.4f  held-out %.4f  (%.0f s)", ep, tl / max(n, 1), vl, time.perf_counter() - t0)
        if vl < best - 1e-4:
            best, best_epoch, bad = vl, ep, 0
            best_state = {k: v.detach().clone() for k, v in net.state_dict().items()}
        else:
            bad += 1
            if bad >= patience:
                break
        if time.perf_counter() - t0 > 60 * max_minutes:
            break
    assert best_state is not None
    net.load_state_dict(best_state)
    net.eval()
    return net, {"history": hist, "best_epoch": best_epoch, "train_snapshots": int(len(tr)),
                 "holdout_snapshots": int(len(va)), "train_stubs": int(ds.num_stubs), "seconds": time.perf_counter() - t0}


@torch.no_grad()
def predict(net: SceneGraphNet, feats: list[dict[str, np.ndarray]], size: int = 256) -> dict[str, np.ndarray]:
    outs: dict[str, list[np.ndarray]] = {"subtree": [], "next": [], "label": [], "dist": []}
    for i in range(0, len(feats), size):
        b = to_batch(feats[i:i + size])
        if not bool(b["is_stub"].any()):
            continue
        o = net(**b)
        outs["subtree"].append(torch.sigmoid(o["subtree"]).double().numpy())
        outs["next"].append(torch.sigmoid(o["next"]).double().numpy())
        outs["label"].append(torch.softmax(o["label"], -1).double().numpy())
        outs["dist"].append(torch.expm1(o["dist"]).double().numpy())
    return {k: np.concatenate(v) if v else np.zeros((0, 1)) for k, v in outs.items()}


# ---------------------------------------------------------------------------------------------- pairs and baselines
def pair_index(ds: SceneGraphSamples, targets: list[str]) -> dict[str, np.ndarray]:
    """The evaluated ``(stub, target)`` pairs (module docstring): stub row, target column, house."""
    cidx = [ds.categories.index(t) for t in targets]
    a = ds.arrays
    stub_snap = np.repeat(np.arange(ds.num_snapshots), np.diff(a["stub_ptr"]))
    seen = np.zeros((ds.num_snapshots, len(ds.categories)), bool)
    for s in range(ds.num_snapshots):
        seen[s] = ds.graph(s).seen_categories()
    rows, cols = np.nonzero(~seen[stub_snap][:, cidx])
    return {"stub": rows, "cat": np.asarray(cidx)[cols], "house": a["snap_house"][stub_snap[rows]], "snap": stub_snap[rows]}


def graph_features(ds: SceneGraphSamples, feats: list[dict[str, np.ndarray]], fz: Featurizer) -> np.ndarray:
    """Per stub, the non-graph model's inputs: the graph features ``u``, its region's node
    features (zeros for none) and its own stub features."""
    rows = []
    for f in feats:
        n_r = int(f["num_regions"])
        for j, reg in enumerate(f["stub_region"]):
            r = f["x"][int(reg), 1:1 + fz.region_dim] if reg >= 0 else np.zeros(fz.region_dim, np.float32)
            rows.append(np.concatenate([f["u"], r, f["x"][n_r + j, 1 + fz.region_dim:]]))
    return np.stack(rows).astype(np.float32) if rows else np.zeros((0, fz.graph_dim + fz.region_dim + fz.stub_dim))


def train_gbm(X: np.ndarray, pairs: dict[str, np.ndarray], y: np.ndarray, n_cat: int, seed: int = 0,
              max_rows: int = 400_000) -> Any:
    from sklearn.ensemble import HistGradientBoostingClassifier

    rng = np.random.default_rng(seed)
    sel = np.arange(len(pairs["stub"]))
    if len(sel) > max_rows:
        sel = rng.choice(sel, max_rows, replace=False)
    Z = np.concatenate([X[pairs["stub"][sel]], np.eye(n_cat, dtype=np.float32)[pairs["cat"][sel]]], 1)
    clf = HistGradientBoostingClassifier(max_iter=300, learning_rate=0.08, max_leaf_nodes=63, early_stopping=True,
                                         validation_fraction=0.1, random_state=seed)
    clf.fit(Z, y[sel])
    return clf


def gbm_scores(clf: Any, X: np.ndarray, pairs: dict[str, np.ndarray], n_cat: int) -> np.ndarray:
    Z = np.concatenate([X[pairs["stub"]], np.eye(n_cat, dtype=np.float32)[pairs["cat"]]], 1)
    return clf.predict_proba(Z)[:, 1]


def formula_scores(ds: SceneGraphSamples, pairs: dict[str, np.ndarray], prior: Any, open_new_region: float = 0.3) -> np.ndarray:
    """PriorFrontierValue's P_f of each pair (its A_f, B_f and door test, recorded with the sample)."""
    from revolt.priors.frontier_value import frontier_value, target_given_label

    a = ds.arrays
    cats = ds.categories
    memo: dict[Any, float] = {}
    ptl = {t: target_given_label(prior, cats[t]) for t in set(pairs["cat"].tolist())}
    out = np.zeros(len(pairs["stub"]))
    for i, (s, t) in enumerate(zip(pairs["stub"], pairs["cat"])):
        key = (int(t), tuple(np.flatnonzero(a["stub_around"][s])), tuple(np.flatnonzero(a["stub_beyond"][s])),
               bool(a["stub_door"][s]))
        v = memo.get(key)
        if v is None:
            v = memo[key] = frontier_value(prior, cats[t], [cats[c] for c in key[1]], [cats[c] for c in key[2]],
                                           1.0 if key[3] else open_new_region, ptl[int(t)])
        out[i] = v
    return out


def head_scores(ds: SceneGraphSamples, pairs: dict[str, np.ndarray], head_path: str | None = None) -> np.ndarray:
    from revolt.priors.frontier_data import encode
    from revolt.priors.frontier_head import load_head

    net, ck = load_head(head_path)
    if list(ck["categories"]) != list(ds.categories):
        raise ValueError("the head's vocabulary is not the samples'")
    a = ds.arrays
    p, _ = net.predict(encode(a["stub_around"], a["stub_beyond"], a["stub_door"]))
    v = p[pairs["stub"], pairs["cat"]]
    beyond = a["stub_beyond"][pairs["stub"], pairs["cat"]]  # a target glimpsed beyond: 1 (as the provider)
    return np.where(beyond, 1.0, v)


def category_oracle_scores(ds: SceneGraphSamples, pairs: dict[str, np.ndarray], tables: Any) -> np.ndarray:
    """:math:`p(t \\mid l)` of the true label beyond (``tables``: the counting prior's CountTables)."""
    tab = tables.p_cat_label  # (L, C)
    lab = ds.arrays["next_label"][pairs["stub"]]
    return np.where(lab >= 0, tab[np.maximum(lab, 0), pairs["cat"]], 0.0)


def _auc(y: np.ndarray, p: np.ndarray) -> float:
    from sklearn.metrics import roc_auc_score

    return float(roc_auc_score(y, p)) if 0 < y.sum() < len(y) else float("nan")


def scored(y: np.ndarray, p: np.ndarray, houses: np.ndarray, reps: int = 200, seed: int = 0) -> dict[str, Any]:
    """AUC and Brier with 95 % bootstrap intervals over houses."""
    y = np.asarray(y, bool)
    p = np.asarray(p, np.float64)
    uh, inv = np.unique(houses, return_inverse=True)
    groups = [np.flatnonzero(inv == k) for k in range(len(uh))]
    rng = np.random.default_rng(seed)
    aucs, briers = [], []
    for _ in range(int(reps)):
        idx = np.concatenate([groups[k] for k in rng.integers(0, len(uh), len(uh))])
        aucs.append(_auc(y[idx], p[idx]))
        briers.append(float(((p[idx] - y[idx]) ** 2).mean()))
    return {"auc": _auc(y, p), "auc_ci": [float(np.nanpercentile(aucs, 2.5)), float(np.nanpercentile(aucs, 97.5))],
            "brier": float(((p - y) ** 2).mean()),
            "brier_ci": [float(np.percentile(briers, 2.5)), float(np.percentile(briers, 97.5))],
            "n": int(len(y)), "positive_rate": float(y.mean()) if len(y) else float("nan")}


def evaluate(net: SceneGraphNet, fz: Featurizer, train_ds: SceneGraphSamples, train_feats: list[dict[str, np.ndarray]],
             val_ds: SceneGraphSamples, val_feats: list[dict[str, np.ndarray]], reps: int = 200, seed: int = 0,
             head_path: str | None = None) -> dict[str, Any]:
    """The held-out table of the module docstring."""
    import revolt.priors  # noqa: F401
    from revolt.registries import PRIORS

    targets = [t for t in OBJECTNAV_CATEGORIES if t in val_ds.categories]
    pairs = pair_index(val_ds, targets)
    a = val_ds.arrays
    y_sub = a["subtree_holds"][pairs["stub"], pairs["cat"]]
    y_next = a["next_holds"][pairs["stub"], pairs["cat"]]
    pred = predict(net, val_feats)
    cooc = PRIORS.build({"type": "cooccurrence", "checkpoint": None})
    rev = PRIORS.build({"type": "revolt", "checkpoint": None})
    scores: dict[str, dict[str, np.ndarray]] = {
        "scene_graph": {"subtree": pred["subtree"][pairs["stub"], pairs["cat"]],
                        "next": pred["next"][pairs["stub"], pairs["cat"]]}}
    t0 = time.perf_counter()
    tr_pairs = pair_index(train_ds, targets)
    Xtr, Xva = graph_features(train_ds, train_feats, fz), graph_features(val_ds, val_feats, fz)
    n_cat = len(val_ds.categories)
    g_sub = train_gbm(Xtr, tr_pairs, train_ds.arrays["subtree_holds"][tr_pairs["stub"], tr_pairs["cat"]], n_cat, seed)
    g_next = train_gbm(Xtr, tr_pairs, train_ds.arrays["next_holds"][tr_pairs["stub"], tr_pairs["cat"]], n_cat, seed)
    scores["gbm"] = {"subtree": gbm_scores(g_sub, Xva, pairs, n_cat), "next": gbm_scores(g_next, Xva, pairs, n_cat)}
    gbm_s = time.perf_counter() - t0
    h = head_scores(val_ds, pairs, head_path)
    scores["head"] = {"subtree": h, "next": h}
    c = formula_scores(val_ds, pairs, cooc)
    scores["counting"] = {"subtree": c, "next": c}
    r = formula_scores(val_ds, pairs, rev)
    scores["revolt_formula"] = {"subtree": r, "next": r}
    o = category_oracle_scores(val_ds, pairs, cooc.tables)
    scores["category_oracle"] = {"subtree": o, "next": o}
    scores["room_oracle"] = {"subtree": y_next.astype(np.float64)}
    table: dict[str, Any] = {}
    for name, sc in scores.items():
        table[name] = {k: scored(y_sub if k == "subtree" else y_next, v, pairs["house"], reps, seed) for k, v in sc.items()}
    houses = sorted(set(a["snap_house"].tolist()))
    return {"pairs": int(len(y_sub)), "snapshots": val_ds.num_snapshots, "frontiers": val_ds.num_stubs,
            "houses": len(houses), "subtree_rate": float(y_sub.mean()), "next_rate": float(y_next.mean()),
            "gbm_seconds": gbm_s, "table": table,
            "label_acc": float((pred["label"].argmax(1) == a["next_label"])[a["next_label"] >= 0].mean())}


def format_table(m: dict[str, Any]) -> str:
    lines = ["| value | subtree AUC [95 %] | subtree Brier | next-room AUC [95 %] | next-room Brier |",
             "|---|---|---:|---|---:|"]
    for name, row in m["table"].items():
        cells = []
        for k in ("subtree", "next"):
            r = row.get(k)
            if r is None:
                cells += ["—", "—"]
            else:
                cells += [f"{r['auc']:.3f} [{r['auc_ci'][0]:.3f}, {r['auc_ci'][1]:.3f}]", f"{r['brier']:.4f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------- revolt-train task=scene_graph
def _samples(c: dict[str, Any], part: str, cats: list[str], labs: list[str]) -> SceneGraphSamples:
    sg = c["scene_graph"]
    d = dict(sg[part])
    paths = c.get("paths", {})
    root = [f"paths.data_dir={paths['data_dir']}", f"paths.cache_dir={paths['cache_dir']}"] if paths.get("data_dir") else []
    p = collect(str(d["split"]), int(d["houses"]), int(d["episodes_per_house"]), int(d["episodes"]), cats, labs,
                paths.get("cache_dir") or "~/.cache/revolt/cache", agents={str(a): str(a).split() for a in sg["agents"]},
                every=int(sg["every"]), workers=int(sg["workers"]), root_overrides=root,
                new_split=str(d["split"]) not in ("train", "val", "test"), episode_stride=int(d.get("stride", 1)))
    return load_samples(p)


def run(c: dict[str, Any]) -> dict[str, Any]:
    """``task=scene_graph`` on the merged ``conf/train.yaml`` dict ``c`` (module docstring)."""
    import revolt.priors  # noqa: F401
    from revolt.priors.scene_graph import SEGMENT_DEFAULTS
    from revolt.priors.scene_graph_model import load_model
    from revolt.priors.train import task_setup
    from revolt.registries import PRIORS

    sg = dict(c["scene_graph"])
    mode, out_dir = task_setup(c)
    t0 = time.perf_counter()
    prior = PRIORS.build({"type": "revolt", "checkpoint": c.get("checkpoint")})
    cats, labs = list(prior.categories), list(prior.region_labels)
    fz = Featurizer(prior)
    train_ds, val_ds = _samples(c, "train", cats, labs), _samples(c, "val", cats, labs)
    data_s = time.perf_counter() - t0
    train_feats, val_feats = featurize(train_ds, fz), featurize(val_ds, fz)
    info: dict[str, Any] = {}
    if mode == "train":
        m = dict(sg["model"])
        net, info = train_model(train_ds, train_feats, fz, hidden=int(m["hidden"]), layers=int(m["layers"]),
                                lr=float(m["lr"]), batch=int(m["batch"]), epochs=int(m["epochs"]),
                                patience=int(m["patience"]), seed=int(c["seed"]), max_minutes=float(m["max_minutes"]))
    else:
        net, _ = load_model(sg.get("model_checkpoint"), field="scene_graph.model_checkpoint")
    train_s = time.perf_counter() - t0 - data_s
    metrics = evaluate(net, fz, train_ds, train_feats, val_ds, val_feats, reps=int(sg["bootstrap"]), seed=int(c["seed"]))
    metrics.update({"task": "scene_graph", "mode": mode, "train_snapshots": train_ds.num_snapshots,
                    "train_frontiers": train_ds.num_stubs, "data_time_s": round(data_s, 1),
                    "train_time_s": round(train_s, 1), "total_time_s": round(time.perf_counter() - t0, 1), **info})
    if mode == "train":
        from revolt.priors.checkpoint import load_checkpoint

        prior_hash = str(load_checkpoint(c.get("checkpoint")).get("data_hash", ""))
        save_model(net, cats, labs, out_dir / "scene_graph.pt", dict(SEGMENT_DEFAULTS), prior_hash,
                   meta={"seed": int(c["seed"]), "train": dict(sg["train"]), "val": dict(sg["val"]),
                         "agents": list(sg["agents"]), "best_epoch": info.get("best_epoch"),
                         "val_metrics": {k: {kk: v[kk]["auc"] for kk in v} for k, v in metrics["table"].items()}})
    (out_dir / "scene_graph_metrics.json").write_text(json.dumps(metrics, indent=2, default=float))
    print(f"{metrics['pairs']} (frontier, target) pairs on {metrics['houses']} held-out houses "
          f"({metrics['frontiers']} frontiers), subtree rate {metrics['subtree_rate']:.3f}, next-room rate "
          f"{metrics['next_rate']:.3f}")
    print(format_table(metrics))
    print(f"data {data_s:.0f} s, training {train_s:.0f} s, total {metrics['total_time_s']:.0f} s -> {out_dir}")
    return metrics


def run_from_config(cfg: Any) -> dict[str, Any]:
    """``revolt-train task=scene_graph``: :func:`run` on ``cfg`` merged over ``conf/train.yaml``."""
    from revolt.priors.train import run_task

    return run_task(run, cfg)
