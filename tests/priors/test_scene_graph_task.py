"""revolt-train task=scene_graph end to end on tiny inputs: real rollouts of the frontier agent on
generated houses, recorded, cached, trained, scored against the baselines, saved and re-scored."""
from __future__ import annotations

import json

import numpy as np
import pytest

from revolt.errors import ConfigError


def _cfg(tmp_path):
    return {"out_dir": str(tmp_path / "run"), "seed": 0,
            "paths": {"data_dir": str(tmp_path / "data"), "cache_dir": str(tmp_path / "cache")},
            "scene_graph": {"train": {"split": "sg_t", "houses": 2, "episodes_per_house": 1, "episodes": 2},
                            "val": {"split": "sg_v", "houses": 1, "episodes_per_house": 1, "episodes": 1, "stride": 1},
                            "agents": ["agent=frontier eval.max_steps=150"], "every": 2, "workers": 1,
                            "bootstrap": 5, "model": {"hidden": 8, "epochs": 2, "patience": 2}}}


def test_the_task_records_trains_scores_and_reloads(tmp_path):
    from revolt.priors.scene_graph_data import load_samples
    from revolt.priors.scene_graph_model import load_model
    from revolt.priors.scene_graph_task import run_from_config

    cfg = _cfg(tmp_path)
    m = run_from_config(cfg)
    assert m["pairs"] > 0 and m["train_frontiers"] > 0 and len(m["history"]) == 2
    for name in ("scene_graph", "gbm", "head", "counting", "revolt_formula", "category_oracle"):
        for k in ("subtree", "next"):
            r = m["table"][name][k]
            assert 0.0 <= r["brier"] <= 1.0 and r["n"] == m["pairs"]
    assert m["table"]["room_oracle"]["subtree"]["n"] == m["pairs"]
    saved = json.loads((tmp_path / "run" / "scene_graph_metrics.json").read_text())
    assert saved["table"]["scene_graph"]["subtree"]["brier"] == pytest.approx(m["table"]["scene_graph"]["subtree"]["brier"])
    net, ck = load_model(tmp_path / "run" / "scene_graph.pt")
    assert ck["meta"]["train"]["houses"] == 2 and net.hp["hidden"] == 8
    # the samples are cached: two files (train, val) and their json
    cached = sorted(p.name for p in (tmp_path / "cache" / "scene_graph").iterdir())
    assert len(cached) == 4
    ds = load_samples(next((tmp_path / "cache" / "scene_graph").glob("sg_t_*.npz")))
    a = ds.arrays
    assert set(a["snap_agent"].tolist()) == {"agent=frontier eval.max_steps=150"} and len(set(a["snap_house"].tolist())) == 2
    # labels: a subtree holds whatever its next room holds
    assert not (a["next_holds"] & ~a["subtree_holds"]).any()
    assert np.all(a["subtree_size"] >= (a["next_label"] >= 0))
    again = run_from_config({**cfg, "mode": "eval",
                             "scene_graph": {**cfg["scene_graph"], "model_checkpoint": str(tmp_path / "run" / "scene_graph.pt")}})
    assert again["table"]["scene_graph"]["subtree"]["auc"] == pytest.approx(m["table"]["scene_graph"]["subtree"]["auc"],
                                                                           nan_ok=True)
    with pytest.raises(ConfigError, match="scene_graph.hiden"):
        run_from_config({**cfg, "scene_graph": {"hiden": 3}})
