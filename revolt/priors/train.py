"""``revolt-train``: build the scene-graph datasets, train the three relation networks,
evaluate them (and the counting baseline) on held-out test houses, write a checkpoint.

Run directory (Hydra's): ``revolt_priors.pt`` (checkpoint), ``metrics.json``,
``losses.csv`` and ``tb/`` (TensorBoard). See ``docs/priors.md``.
"""
from __future__ import annotations

import copy
import difflib
import json
import logging
import time
from collections.abc import Callable, Mapping
from datetime import datetime, timezone
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from revolt.errors import ConfigError
from revolt.priors.checkpoint import CheckpointError, check_vocabulary, load_checkpoint, save_checkpoint
from revolt.priors.cooccurrence import CountTables, compute_counts
from revolt.priors.data import SceneGraphDataset
from revolt.priors.datasets import build_datasets, eval_dataset
from revolt.priors.evaluate import object_metrics, region_metrics, rollout_metrics, summarize
from revolt.priors.features import word_vectors
from revolt.priors.fit import LossLog, mean_within_weight, train_object, train_region, train_rollout
from revolt.priors.models import ObjectEmbedding, RegionEmbedding, RegionRollout

log = logging.getLogger("revolt.priors.train")

NETS = ("object", "region", "rollout")
#: Keys a caller may add beside ``conf/train.yaml``'s: the run directory and Hydra's own node.
EXTRA_KEYS = ("out_dir", "paths", "hydra")


def load_train_config() -> DictConfig:
    """``conf/train.yaml`` (the one source of ``revolt-train``'s defaults), without its
    ``defaults`` list; ``paths`` is ``conf/paths/default.yaml``."""
    conf = resources.files("revolt.conf")
    base = OmegaConf.create(OmegaConf.to_container(OmegaConf.load(conf.joinpath("train.yaml").open()), resolve=False))
    base.pop("defaults", None)
    base["paths"] = OmegaConf.load(conf.joinpath("paths", "default.yaml").open())
    return base


def _check_keys(user: Mapping[str, Any], base: Mapping[str, Any], prefix: str = "") -> None:
    """Every key of ``user`` must be one of ``base`` (recursively): a misspelt key is an error."""
    for k, v in user.items():
        key = str(k)
        if not prefix and key in EXTRA_KEYS:
            continue
        if key not in base:
            close = difflib.get_close_matches(key, [str(x) for x in base], n=3, cutoff=0.6)
            hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
            raise ConfigError(f"unknown key of revolt-train (conf/train.yaml){hint}", field=prefix + key, value=v)
        if isinstance(v, Mapping) and isinstance(base[key], Mapping):
            _check_keys(v, base[key], prefix + key + ".")


def _merge(cfg: DictConfig | dict[str, Any] | None) -> dict[str, Any]:
    """The config over ``conf/train.yaml``, resolved, as plain containers.

    A key that ``conf/train.yaml`` does not have is a :class:`~revolt.errors.ConfigError`
    (``out_dir`` is allowed: where the run writes, instead of ``paths.output_dir``).
    ``paths.*`` entries that cannot be resolved outside a Hydra run (``output_dir``) are
    dropped.
    """
    base = load_train_config()
    if cfg is not None:
        user_cfg = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False)) if isinstance(cfg, DictConfig) \
            else OmegaConf.create(copy.deepcopy(dict(cfg)))
        user_cfg.pop("defaults", None)
        _check_keys(OmegaConf.to_container(user_cfg, resolve=False), OmegaConf.to_container(base, resolve=False))
        base = OmegaConf.merge(base, user_cfg)
    for k in list(base.paths.keys()):
        try:
            base.paths[k] = base.paths[k]  # resolve now (Hydra's resolvers are live here)
        except Exception:  # noqa: BLE001 - ${hydra:...} outside a Hydra run
            base.paths[k] = None
    base.pop("hydra", None)
    out = OmegaConf.to_container(base, resolve=True)
    assert isinstance(out, dict)
    out["paths"] = dict(out.get("paths") or {})
    return out  # type: ignore[return-value]


# -- checkpoint <-> nets -----------------------------------------------------------------
def _hp_object(net: ObjectEmbedding) -> dict[str, Any]:
    return {"in_channels": net.in_channels, "hidden_channels": net.hidden_channels, "out_channels": net.out_channels,
            "num_layers": net.num_layers}


def _hp_region(net: RegionEmbedding) -> dict[str, Any]:
    return {"in_channels": net.in_channels, "hidden_channels": net.hidden_channels, "out_channels": net.out_channels,
            "num_labels": net.num_labels, "mlp_hidden": net.mlp_hidden}


def _hp_rollout(net: RegionRollout) -> dict[str, Any]:
    return {"embed_dim": net.embed_dim, "n_max": net.n_max, "hidden": net.hidden, "num_labels": net.num_labels, "pooled": net.pooled}


def nets_from_checkpoint(ckpt: dict[str, Any]) -> dict[str, torch.nn.Module]:
    """Rebuild the torch modules stored in a checkpoint (eval mode)."""
    classes: dict[str, Callable[..., torch.nn.Module]] = {
        "object": ObjectEmbedding, "region": RegionEmbedding, "rollout": RegionRollout}
    out: dict[str, torch.nn.Module] = {}
    for name, entry in (ckpt.get("nets") or {}).items():
        if name not in classes:
            raise CheckpointError(f"{ckpt.get('path', 'checkpoint')}: unknown net {name!r} in field 'nets'")
        try:
            mod = classes[name](**entry["hparams"])
            mod.load_state_dict(entry["state"])
        except (KeyError, TypeError, RuntimeError) as e:
            raise CheckpointError(f"{ckpt.get('path', 'checkpoint')}: field 'nets.{name}' does not fit this revolt: {e}") from e
        mod.eval()
        out[name] = mod
    return out


def _state(net: torch.nn.Module) -> dict[str, torch.Tensor]:
    return {k: v.detach().clone() for k, v in net.state_dict().items()}


# -- metrics ------------------------------------------------------------------------------
def evaluate_all(test: SceneGraphDataset, ckpt: dict[str, Any], nets: dict[str, torch.nn.Module],
                 seed: int = 0) -> dict[str, Any]:
    """All metrics (module :mod:`revolt.priors.evaluate`) of a checkpoint on ``test``."""
    feats = ckpt["features"]["vectors"].float()
    z_c = ckpt["tables"]["z_c"].float()
    tables = CountTables(ckpt["counts"]) if ckpt.get("counts") else None
    out: dict[str, Any] = {}
    if "object" in nets:
        out.update(object_metrics(test, nets["object"], feats, z_c, tables, seed))  # type: ignore[arg-type]
    if "region" in nets:
        out.update(region_metrics(test, nets["region"], z_c, tables,  # type: ignore[arg-type]
                                  float(ckpt["graph"]["mean_edge_weight"]), seed=seed))
    if "rollout" in nets and "region" in nets:
        out.update(rollout_metrics(test, nets["rollout"], nets["region"], z_c,  # type: ignore[arg-type]
                                   ckpt["tables"]["r_l"].float(), tables))
    return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()}


# -- entry point ---------------------------------------------------------------------------
def task_setup(c: dict[str, Any]) -> tuple[str, Path]:
    """``(mode, out_dir)`` of a merged task config: ``mode`` checked (``train`` | ``eval``),
    ``trainer.threads`` applied, the run dir (``out_dir`` or ``paths.output_dir``) created."""
    mode = str(c["mode"])
    if mode not in ("train", "eval"):
        raise ConfigError("must be 'train' or 'eval'", field="mode", value=mode)
    threads = c["trainer"].get("threads")
    if threads:
        torch.set_num_threads(int(threads))
    out_dir = Path(c.get("out_dir") or c.get("paths", {}).get("output_dir") or ".")
    out_dir.mkdir(parents=True, exist_ok=True)
    return mode, out_dir


def run_task(run: Any, cfg: Any, drop: tuple[str, ...] = ("rl", "semexp")) -> dict[str, Any]:
    """``run(merged config)`` for a ``revolt-train`` task: ``cfg`` (a DictConfig or a dict) without
    the other tasks' blocks ``drop`` (defaults entries), merged over ``conf/train.yaml``
    (:func:`_merge`); torch's thread count is restored after."""
    if isinstance(cfg, DictConfig):
        cfg = OmegaConf.to_container(cfg, resolve=False)
    cfg = {k: v for k, v in dict(cfg or {}).items() if k not in drop}
    threads_before = torch.get_num_threads()
    try:
        return run(_merge(cfg))
    finally:
        torch.set_num_threads(threads_before)


def run_from_config(cfg: DictConfig | dict[str, Any]) -> dict[str, Any]:
    """Train (``mode=train``) or evaluate (``mode=eval``) the priors; returns metrics.json's dict.

    ``trainer.threads`` applies for the run; the previous torch thread count is restored.
    """
    threads_before = torch.get_num_threads()
    try:
        return _run(_merge(cfg))
    finally:
        torch.set_num_threads(threads_before)


def _run(c: dict[str, Any]) -> dict[str, Any]:
    mode = str(c["mode"])
    if mode not in ("train", "eval"):
        raise ConfigError("must be 'train' or 'eval'", field="mode", value=mode)
    nets_wanted = list(c["nets"]) if c["nets"] else list(NETS)
    bad = [n for n in nets_wanted if n not in NETS]
    if bad:
        raise ConfigError(f"unknown network(s) {bad}; choose from {list(NETS)}", field="nets", value=nets_wanted)
    threads = c["trainer"].get("threads")
    if threads:
        torch.set_num_threads(int(threads))
    out_dir = Path(c.get("out_dir") or c.get("paths", {}).get("output_dir") or ".")
    out_dir.mkdir(parents=True, exist_ok=True)
    progress = bool(c["trainer"]["progress"])
    t_start = time.perf_counter()

    if mode == "eval":
        ckpt = load_checkpoint(c.get("checkpoint"))
        ds, info = eval_dataset(c, ckpt, progress)
        nets = nets_from_checkpoint(ckpt)
        metrics = evaluate_all(ds, ckpt, nets, int(c["seed"]))
        metrics.update({"mode": "eval", "checkpoint": ckpt["path"], "test_houses": len(ds),
                        "test_source": info, "eval_time_s": round(time.perf_counter() - t_start, 2)})
        (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2))
        print(summarize(metrics))
        log.info("wrote %s", out_dir / "metrics.json")
        return metrics

    # -- train --
    base_ckpt = None
    if set(nets_wanted) != set(NETS):
        base_ckpt = load_checkpoint(c.get("checkpoint"))
    vocab = (list(base_ckpt["categories"]), list(base_ckpt["region_labels"])) if base_ckpt else None
    t_data = time.perf_counter()
    ds, info = build_datasets(c, vocab, progress)
    data_time = time.perf_counter() - t_data
    cats, labs = ds["train"].categories, ds["train"].region_labels
    if base_ckpt is not None:
        check_vocabulary(base_ckpt, base_ckpt["path"], cats, labs)
    logger = LossLog(out_dir)
    max_min = c["trainer"].get("max_minutes")
    deadline = time.perf_counter() + 60 * float(max_min) if max_min else None
    stats: dict[str, Any] = {}
    t_train = time.perf_counter()

    if "object" in nets_wanted or base_ckpt is None:
        feats = torch.from_numpy(word_vectors(cats, str(c["data"]["features"]), int(c["seed"])))
        feat_source = str(c["data"]["features"])
    else:
        feats = base_ckpt["features"]["vectors"].float()
        feat_source = base_ckpt["features"]["source"]
    base_nets = nets_from_checkpoint(base_ckpt) if base_ckpt is not None else {}

    if "object" in nets_wanted:
        obj, z_c, stats["object"] = train_object(ds, feats, c, logger, deadline)
    else:
        obj, z_c = base_nets["object"], base_ckpt["tables"]["z_c"].float()  # type: ignore[index,assignment]
    if "region" in nets_wanted:
        reg, r_l, stats["region"] = train_region(ds, z_c, c, logger, deadline)
    else:
        if "region" not in base_nets:
            raise CheckpointError(f"{base_ckpt['path']}: has no region net; train it too (nets=[region,rollout])")  # type: ignore[index]
        reg, r_l = base_nets["region"], base_ckpt["tables"]["r_l"].float()  # type: ignore[index,assignment]
        if "object" in nets_wanted:
            log.warning("the region net of %s was trained on other object embeddings; retrain it (nets=[object,region,...])",
                        base_ckpt["path"])  # type: ignore[index]
    if "rollout" in nets_wanted:
        rol, stats["rollout"] = train_rollout(ds, reg, z_c, r_l, c, logger, deadline)  # type: ignore[arg-type]
    else:
        rol = base_nets.get("rollout")
    train_time = time.perf_counter() - t_train
    logger.close()

    counts = compute_counts(ds["train"])
    config_plain = json.loads(json.dumps({k: v for k, v in c.items() if k not in ("paths",)}, default=str))
    ckpt: dict[str, Any] = {
        "config": config_plain,
        "seed": int(c["seed"]),
        "data_hash": ds["train"].digest(),
        "data": json.loads(json.dumps(info, default=str)),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "categories": list(cats),
        "region_labels": list(labs),
        "features": {"source": feat_source, "vectors": feats.clone()},
        "graph": {"length_scale_m": ds["train"].params.length_scale_m, "hop_decay": ds["train"].params.hop_decay,
                  "mean_edge_weight": mean_within_weight(ds["train"])},
        "nets": {},
        "tables": {"z_c": z_c.detach().clone(), "r_l": r_l.detach().clone()},
        "counts": {k: torch.from_numpy(np.asarray(v)) for k, v in counts.items()},
        "train_stats": json.loads(json.dumps(stats, default=float)),
    }
    ckpt["nets"]["object"] = {"hparams": _hp_object(obj), "state": _state(obj)}  # type: ignore[arg-type]
    ckpt["nets"]["region"] = {"hparams": _hp_region(reg), "state": _state(reg)}  # type: ignore[arg-type]
    if rol is not None:
        ckpt["nets"]["rollout"] = {"hparams": _hp_rollout(rol), "state": _state(rol)}  # type: ignore[arg-type]
    nets_all = {"object": obj, "region": reg, **({"rollout": rol} if rol is not None else {})}
    metrics = evaluate_all(ds["test"], ckpt, nets_all, int(c["seed"]))  # type: ignore[arg-type]
    metrics.update({
        "mode": "train", "nets_trained": nets_wanted, "train_time_s": round(train_time, 2),
        "data_time_s": round(data_time, 2), "total_time_s": round(time.perf_counter() - t_start, 2),
        "threads": torch.get_num_threads(), "houses": info["houses"], "data_hash": ckpt["data_hash"],
        "seed": int(c["seed"]), "train_stats": ckpt["train_stats"],
    })
    ckpt["metrics"] = json.loads(json.dumps(metrics, default=float))
    path = save_checkpoint(ckpt, out_dir / "revolt_priors.pt")
    metrics["checkpoint"] = str(path)
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2))
    print(summarize(metrics))
    print(f"train time {train_time:.1f} s ({torch.get_num_threads()} threads); checkpoint {path} "
          f"({path.stat().st_size / 1024:.0f} KiB)")
    log.info("wrote %s and %s", path, out_dir / "metrics.json")
    return metrics



__all__ = ["build_datasets", "evaluate_all", "load_train_config", "nets_from_checkpoint", "run_from_config",
           "train_object", "train_region", "train_rollout"]
