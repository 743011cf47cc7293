"""``revolt-train task=frontier_head``: build the frontier samples, train the head, score it on val houses.

Writes into the run dir ``frontier_head.pt`` (the head checkpoint; ship it by copying it to
``revolt/assets/priors/frontier_head.pt``), ``frontier_metrics.json`` and prints the held-out table.
``mode=eval`` scores the ``frontier.head`` checkpoint (null = shipped) without training.

Held-out metrics (:func:`score`, on the samples of ``frontier.houses.val`` houses; pairs
``(frontier, target category)`` over the ObjectNav categories, the pairs whose target is already
among the frontier's evidence ``A_f ∪ B_f`` left out: the agent walks to a seen target and never
asks for that frontier's value):

* "target beyond ``f``": accuracy at 0.5, ROC AUC and Brier score of
  ``head`` (its :math:`P(t \\text{ beyond } f \\mid E_f)`), ``cooccurrence`` and ``revolt``
  (:func:`~revolt.priors.frontier_value.frontier_value` of the relation prior, the value
  ``agent=semantic_frontier`` uses today: :math:`\\pi_f` = 1 at a door, else
  ``frontier.open_new_region``) and ``category_oracle`` (the training houses' fraction of rooms of
  the true label holding the target: it knows the label of the room, not the room);
* "next label": accuracy of the argmax of the head's :math:`p(l \\mid E_f)` and of
  :func:`~revolt.priors.frontier_value.frontier_label_distribution` (the category oracle knows
  the label: 1 by construction, not listed).
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from revolt.errors import ConfigError
from revolt.priors.frontier_data import FrontierSamples, SnapshotParams, build_frontier_data
from revolt.priors.frontier_head import FrontierHead, binary_metrics, load_head, save_head, train_head
from revolt.priors.frontier_value import frontier_label_distribution, target_given_label
from revolt.types import OBJECTNAV_CATEGORIES

log = logging.getLogger("revolt.priors.frontier_head")

METHODS = ("head", "cooccurrence", "revolt", "category_oracle")


def _targets(categories: list[str], which: str) -> list[int]:
    if which == "objectnav":
        return [i for i, c in enumerate(categories) if c in OBJECTNAV_CATEGORIES]
    if which == "all":
        return list(range(len(categories)))
    raise ConfigError("must be objectnav or all", field="frontier.targets", value=which)


def score(samples: FrontierSamples, net: FrontierHead, priors: dict[str, Any], table: dict[str, dict[str, float]],
          open_new_region: float, targets: list[int]) -> dict[str, Any]:
    """The held-out metrics of the module docstring, ``{method: {...}}`` plus pair counts.

    Args:
        priors: ``{name: Prior}`` scored through ``frontier_value`` (e.g. ``cooccurrence``, ``revolt``).
        table: the category oracle's ``[label][category]`` from the training houses.
    """
    cats, labs = samples.categories, samples.region_labels
    n, n_t = len(samples), len(targets)
    pt_head, pl_head = net.predict(samples.features())
    scores: dict[str, np.ndarray] = {"head": pt_head[:, targets]}
    label_pred: dict[str, np.ndarray] = {"head": pl_head.argmax(1)}
    for name, prior in priors.items():
        ptl = np.stack([target_given_label(prior, cats[t]) for t in targets], 1)  # (L', T) in the prior's labels
        lab_ix = [list(prior.region_labels).index(lab) if lab in prior.region_labels else -1 for lab in labs]
        s = np.zeros((n, n_t))
        pred = np.zeros(n, dtype=np.int64)
        memo: dict[tuple[Any, ...], np.ndarray] = {}
        for k in range(n):
            a = [cats[i] for i in np.flatnonzero(samples.around[k])]
            b = [cats[i] for i in np.flatnonzero(samples.beyond[k])]
            pi = 1.0 if samples.door[k] else float(open_new_region)
            key = (tuple(a), tuple(b), pi)
            if key not in memo:
                memo[key] = frontier_label_distribution(prior, a, b, pi)
            dist = memo[key]
            s[k] = np.clip(dist @ ptl, 0.0, 1.0)
            ours = np.array([dist[j] if j >= 0 else -1.0 for j in lab_ix])
            pred[k] = int(ours.argmax())
        scores[name], label_pred[name] = s, pred
    scores["category_oracle"] = np.array([[float(table.get(labs[samples.label[k]], {}).get(cats[t], 0.0))
                                           for t in targets] for k in range(n)])
    y = samples.holds[:, targets]
    seen = (samples.around | samples.beyond)[:, targets]
    mask = ~seen
    out: dict[str, Any] = {"frontiers": n, "door_frontiers": int(samples.door.sum()), "pairs": int(mask.sum()),
                           "targets": [cats[t] for t in targets]}
    for name, s in scores.items():
        s = s.copy()
        s[seen] = 1.0  # the convention of every provider: a target among the evidence gives P_f = 1
        m = binary_metrics(s[mask], y[mask])
        m["door"] = binary_metrics(s[mask & samples.door[:, None]], y[mask & samples.door[:, None]])
        if name in label_pred:
            m["next_label_accuracy"] = float((label_pred[name] == samples.label).mean())
            m["next_label_accuracy_door"] = float((label_pred[name][samples.door] == samples.label[samples.door]).mean()) \
                if samples.door.any() else float("nan")
        out[name] = m
    return out


def table_text(m: dict[str, Any]) -> str:
    """The held-out metrics as a markdown table."""
    rows = ["| value | acc | AUC | Brier | AUC (door) | Brier (door) | next-label acc | next-label acc (door) |",
            "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name in METHODS:
        if name not in m:
            continue
        r = m[name]
        nl = f"{r['next_label_accuracy']:.3f}" if "next_label_accuracy" in r else "(knows it)"
        nld = f"{r['next_label_accuracy_door']:.3f}" if "next_label_accuracy_door" in r else "(knows it)"
        rows.append(f"| {name} | {r['accuracy']:.3f} | {r['auc']:.3f} | {r['brier']:.4f} | {r['door']['auc']:.3f} | "
                    f"{r['door']['brier']:.4f} | {nl} | {nld} |")
    head = (f"{m['frontiers']} val frontiers ({m['door_frontiers']} door gaps), {m['pairs']} (frontier, target) pairs, "
            f"target-beyond rate {m['head']['positive_rate']:.3f}")
    return head + "\n" + "\n".join(rows)


def run_from_config(cfg: Any) -> dict[str, Any]:
    """``revolt-train task=frontier_head``: :func:`run` on ``cfg`` merged over ``conf/train.yaml``
    (a key it does not have is a :class:`ConfigError`); torch's thread count is restored after."""
    from revolt.priors.train import run_task

    return run_task(run, cfg)


def run(c: dict[str, Any]) -> dict[str, Any]:
    """``task=frontier_head`` on the merged ``conf/train.yaml`` dict ``c`` (see module docstring)."""
    from revolt.priors.checkpoint import load_checkpoint
    from revolt.priors.train import task_setup
    from revolt.registries import PRIORS
    import revolt.priors  # noqa: F401  (registers the built-in priors)

    f = dict(c["frontier"])
    mode, out_dir = task_setup(c)
    t0 = time.perf_counter()
    params = SnapshotParams(**dict(f["sampling"]))
    params.check()
    ckpt = load_checkpoint(c.get("checkpoint"))
    cats, labs = list(ckpt["categories"]), list(ckpt["region_labels"])
    head_ckpt = None
    if mode == "eval":
        net, head_ckpt = load_head(f.get("head"))
        if list(head_ckpt["categories"]) != cats or list(head_ckpt["region_labels"]) != labs:
            raise ConfigError("the head's vocabulary differs from the priors checkpoint's", file=head_ckpt["path"],
                              field="categories", value=len(head_ckpt["categories"]))
    d, houses = c["data"], dict(f["houses"])
    cache = c.get("paths", {}).get("cache_dir") if bool(d.get("cache", True)) else None
    progress = bool(c["trainer"]["progress"])
    data: dict[str, FrontierSamples] = {}
    tables: dict[str, dict[str, dict[str, float]]] = {}
    for split in ("train", "val"):  # eval mode too: the category oracle's table is the training houses'

        data[split], tables[split] = build_frontier_data(str(d["grammar"]), split, int(d["seeds"][split]),
                                                         int(houses[split]), cats, labs, params, cache,
                                                         int(d.get("workers", 1)), progress)
    data_s = time.perf_counter() - t0
    history: list[dict[str, float]] = []
    if mode == "train":
        # early stopping on a held-out tenth of the training houses (the val houses are for the metrics)
        tr = data["train"]
        stop = tr.house % 10 == 0
        sub = [FrontierSamples(cats, labs, *(getattr(tr, k)[m] for k in ("around", "beyond", "door", "label", "holds",
                                                                          "house"))) for m in (~stop, stop)]
        net, history = train_head(sub[0], sub[1], hidden=int(f["hidden"]), epochs=int(f["epochs"]), lr=float(f["lr"]),
                                  batch=int(f["batch"]), patience=int(f["patience"]),
                                  label_weight=float(f["label_weight"]), seed=int(c["seed"]),
                                  max_seconds=float(f["max_minutes"]) * 60 if f.get("max_minutes") else None,
                                  log=log.info)
    train_s = time.perf_counter() - t0 - data_s
    priors = {name: PRIORS.build({"type": name, "checkpoint": c.get("checkpoint")})
              for name in ("cooccurrence", "revolt")}
    metrics = score(data["val"], net, priors, tables["train"], float(f["open_new_region"]),
                    _targets(cats, str(f["targets"])))
    metrics.update({"task": "frontier_head", "mode": mode, "train_frontiers": len(data["train"]),
                    "houses": houses, "epochs_run": len(history), "data_time_s": round(data_s, 2),
                    "train_time_s": round(train_s, 2), "total_time_s": round(time.perf_counter() - t0, 2),
                    "head_checkpoint": head_ckpt["path"] if head_ckpt else str(out_dir / "frontier_head.pt")})
    if mode == "train":
        save_head(net, cats, labs, out_dir / "frontier_head.pt",
                  evidence={"beyond_radius_m": params.beyond_radius_m, "around_radius_m": params.around_radius_m},
                  meta={"grammar": str(d["grammar"]), "houses": houses, "seeds": dict(d["seeds"]),
                        "seed": int(c["seed"]), "epochs_run": len(history),
                        "val": {k: metrics["head"][k] for k in ("accuracy", "auc", "brier", "next_label_accuracy")}})
    (out_dir / "frontier_metrics.json").write_text(json.dumps({**metrics, "history": history}, indent=2))
    print(table_text(metrics))
    print(f"data {data_s:.1f} s, training {train_s:.1f} s ({len(history)} epochs), total "
          f"{metrics['total_time_s']:.1f} s -> {out_dir}")
    return metrics


__all__ = ["METHODS", "score", "table_text", "run", "run_from_config"]
