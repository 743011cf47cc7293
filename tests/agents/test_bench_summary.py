"""``revolt-bench only=[agent_house_size]``: the summary restates the ratios and the targets."""
from __future__ import annotations

from pathlib import Path

import pytest
from omegaconf import OmegaConf


def test_house_size_summary_matches_the_rows(tmp_path: Path):
    from revolt.agents.bench import bench_agent_house_size

    cfg = OmegaConf.create({"agent_house_size": {"episodes": 1, "max_steps": 4, "agents": ["frontier"],
                                                 "small_rooms": 6, "large_rooms": 9, "data_dir": str(tmp_path)}})
    out = bench_agent_house_size(cfg)
    row, summ = out["frontier"], out["summary"]["frontier"]
    assert summ["decision_ratio"] == row["decision_ratio_large_small"]
    assert summ["steps_per_cpu_s_ratio"] == row["steps_per_cpu_s_ratio_small_large"] == pytest.approx(
        row["small"]["eval_steps_per_cpu_s"] / row["large"]["eval_steps_per_cpu_s"], abs=0.01)
    assert summ["ratio_met"] == (summ["decision_ratio"] <= 1.3 and summ["steps_per_cpu_s_ratio"] <= 1.3)
    assert "decision_ms_median_worst" not in summ  # ReVoLT's 10 ms target is reported for ReVoLT only
