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


def test_agent_bench_times_the_shipped_revolt_i_or_the_given_overrides(tmp_path: Path):
    from revolt.agents.bench import bench_agent

    cfg = OmegaConf.create({"agent": {"episodes": 1, "houses": 1, "max_steps": 15, "data_dir": str(tmp_path)}})
    out = bench_agent(cfg)
    assert out["agent"] == "experiment=revolt_i"
    assert out["episodes"] == 1 and out["steps"] == 15  # 12 initial turns + 3 steps: no STOP yet
    assert 0 < out["decision_cpu_ms_median"] <= out["decision_cpu_ms_p90"]
    cfg.agent.overrides = ["agent=frontier"]
    assert bench_agent(cfg)["agent"] == "agent=frontier"
