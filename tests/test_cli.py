"""The console scripts: --help, --cfg job, overrides, typos."""
from __future__ import annotations

import subprocess

import pytest

SCRIPTS = ["revolt-eval", "revolt-train", "revolt-dataset", "revolt-bench"]


def run(args: list[str], env: dict, cwd) -> subprocess.CompletedProcess:
    return subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=180)


@pytest.mark.parametrize("script", SCRIPTS)
def test_help_and_cfg_job(script: str, cli_env: dict, tmp_path):
    out = run([script, "--help"], cli_env, tmp_path)
    assert out.returncode == 0, out.stderr
    assert "== Configuration groups ==" in out.stdout and "paths:" in out.stdout
    out = run([script, "--cfg", "job", "seed=7"], cli_env, tmp_path)
    assert out.returncode == 0, out.stderr
    assert "seed: 7" in out.stdout


def test_eval_help_lists_every_group(cli_env: dict, tmp_path):
    out = run(["revolt-eval", "--help"], cli_env, tmp_path).stdout
    for group in ["simulator:", "detector:", "prior:", "reasoner:", "planner:", "controller:", "agent:",
                  "experiment:", "sweep:"]:
        assert group in out


def test_typo_in_a_group_names_group_value_and_options(cli_env: dict, tmp_path):
    out = run(["revolt-eval", "planner=voronio"], cli_env, tmp_path)
    assert out.returncode != 0
    assert "Could not find 'planner/voronio'" in out.stderr
    assert "Available options in 'planner':" in out.stderr
    assert "voronoi" in out.stderr and "grid" in out.stderr


def test_typo_in_a_type_names_kind_value_and_registered(cli_env: dict, tmp_path):
    out = run(["revolt-eval", "planner.type=voronio", "episodes=1"], cli_env, tmp_path)
    assert out.returncode != 0
    assert "Unknown planner 'voronio' (config key planner.type). Did you mean 'voronoi'?" in out.stderr


def test_multirun_writes_one_dir_per_job(cli_env: dict, tmp_path):
    out = run(["revolt-dataset", "-m", f"out={tmp_path / 'ds'}", "split=a,b", "houses=1", "episodes_per_house=1",
               "n_rooms=3", "progress=false", f"hydra.sweep.dir={tmp_path / 'sweep'}"], cli_env, tmp_path)
    assert out.returncode == 0, out.stderr
    jobs = sorted(p.name for p in (tmp_path / "sweep").iterdir() if p.is_dir())
    assert len(jobs) == 2 and jobs[0].startswith("0_") and jobs[1].startswith("1_")
    for split in ("a", "b"):
        assert (tmp_path / "ds" / split / "episodes.json.gz").is_file()
