"""Sweeps beyond one process (docs/scale-out.md): Hydra's joblib and Ray launchers run two
jobs of the ablation sweep on a tiny split and each job writes its results; the submitit
SLURM launcher config composes (no cluster is reached)."""
from __future__ import annotations

import importlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

#: Two variants of the paper's ablation (Table III); prior type tells them apart.
JOBS = {"full": "revolt", "no_priors": "uniform"}


@pytest.fixture(scope="module")
def tiny_episodes(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A one-house, one-episode split, generated once before the sweeps (jobs never race on it)."""
    from revolt.scenes.dataset import ensure_split

    return Path(ensure_split(tmp_path_factory.mktemp("launch_data"), "launch_tiny", 1, 1))


def _require(module: str, extra: str) -> None:
    """The launcher plugins are extras the Makefile installs; their absence is a failure, not a skip."""
    try:
        importlib.import_module(module)
    except ImportError as e:
        pytest.fail(f"{module} is not installed ({e}); pip install -e '.[{extra}]' (make test installs it)")


def _env(tmp_path: Path, **extra: str) -> dict[str, str]:
    env = {**os.environ, "REVOLT_HOME": str(tmp_path / "revolt_home"), "HYDRA_FULL_ERROR": "1",
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}", **extra}
    return env


def _ablation_sweep(tmp_path: Path, episodes: Path, *launcher: str, env: dict[str, str] | None = None,
                   base: tuple[str, ...] = ("experiment=ablation",)) -> Path:
    sweep = tmp_path / "sweep"
    cmd = [
        "revolt-eval", "-m", *base, f"ablation={','.join(JOBS)}",
        f"episodes_path={episodes}", "episodes=1", "eval.max_steps=30", "eval.progress=false", "eval.workers=1",
        f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=${hydra.job.num}", *launcher,
    ]
    out = subprocess.run(cmd, cwd=tmp_path, env=env or _env(tmp_path), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, f"{' '.join(cmd)}\n{out.stdout[-3000:]}\n{out.stderr[-6000:]}"
    return sweep


def _check_jobs(sweep: Path) -> None:
    """One run dir per job, each with its episode record and results of its own variant."""
    results = sorted(sweep.glob("*/results.json"))
    assert len(results) == len(JOBS), f"expected {len(JOBS)} job results under {sweep}: {list(sweep.iterdir())}"
    priors = set()
    for path in results:
        res = json.loads(path.read_text())
        assert res["episodes"] == 1 and res["failed_with_error"] == 0, res
        assert 0.0 <= res["sr"] <= 1.0 and 0.0 <= res["spl"] <= 1.0
        lines = (path.parent / "episodes.jsonl").read_text().splitlines()
        assert len(lines) == 1
        rec = json.loads(lines[0])
        assert rec.get("error") is None and rec["steps"] > 0, rec
        priors.add(res["config"]["prior"]["type"])
    assert priors == set(JOBS.values())
    assert (sweep / "multirun.yaml").is_file()


def test_joblib_launcher_runs_the_ablation_sweep(tmp_path: Path, tiny_episodes: Path):
    # experiment=ablation selects the joblib launcher itself (2 processes)
    sweep = _ablation_sweep(tmp_path, tiny_episodes)
    _check_jobs(sweep)


@pytest.fixture
def ray_tmp() -> Path:
    """Ray's temp dir: short (Ray's AF_UNIX socket paths must stay under 107 characters) and
    outside the repository; removed afterwards."""
    d = Path(tempfile.mkdtemp(prefix="rvray", dir="/tmp"))
    yield d
    shutil.rmtree(d, ignore_errors=True)


def test_ray_launcher_runs_the_ablation_sweep_on_a_local_ray_instance(tmp_path: Path, tiny_episodes: Path,
                                                                       ray_tmp: Path):
    _require("hydra_plugins.hydra_ray_launcher", "ray")
    # The launcher's ray.init starts a local Ray instance with 2 CPUs for the sweep and stops it
    # at the end; HOME keeps Ray's ~/.ray files in tmp_path.
    env = _env(tmp_path, HOME=str(tmp_path / "home"), RAY_TMPDIR=str(ray_tmp))
    # experiment=ablation pins the joblib launcher's n_jobs, a key the Ray launcher's schema
    # rejects; the same sweep is spelled out here (its agent and task name, the variants).
    sweep = _ablation_sweep(
        tmp_path, tiny_episodes, "hydra/launcher=ray_local", "hydra.launcher.ray.init.num_cpus=2",
        f"hydra.launcher.ray.init._temp_dir={ray_tmp}", env=env, base=("agent=revolt", "task_name=ablation"),
    )
    _check_jobs(sweep)
    assert any(ray_tmp.glob("session_*")), "the jobs did not run on a Ray instance"


def test_submitit_slurm_launcher_config_composes(compose):
    _require("hydra_plugins.hydra_submitit_launcher", "slurm")
    from hydra.utils import instantiate

    cfg = compose("eval", ["hydra/launcher=submitit_slurm", "hydra.launcher.partition=cpu",
                           "hydra.launcher.timeout_min=90", "hydra.launcher.cpus_per_task=3"],
                  return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_ == "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
    assert (launcher.partition, launcher.timeout_min, launcher.cpus_per_task) == ("cpu", 90, 3)
    assert launcher.submitit_folder == f"{cfg.hydra.sweep.dir}/.submitit/%j"  # logs beside the sweep
    assert instantiate(launcher).params["partition"] == "cpu"  # the config fits the launcher's constructor


def test_slurm_preset_composes_over_submitit_slurm(compose):
    _require("hydra_plugins.hydra_submitit_launcher", "slurm")
    cfg = compose("eval", ["hydra/launcher=slurm", "hydra.launcher.mem_gb=32", "eval.shard=0/4"],
                  return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert (launcher.timeout_min, launcher.cpus_per_task, launcher.mem_gb) == (240, 2, 32)
    assert launcher.array_parallelism == 64 and list(launcher.setup) == []
    assert cfg.eval.shard == "0/4"


def test_ray_local_preset_composes(compose):
    _require("hydra_plugins.hydra_ray_launcher", "ray")
    cfg = compose("eval", ["hydra/launcher=ray_local", "hydra.launcher.ray.init.num_cpus=4"],
                  return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_ == "hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher"
    assert launcher.ray.init.address is None and launcher.ray.init.num_cpus == 4
    assert launcher.ray.init.include_dashboard is False and launcher.ray.remote.num_cpus == 1
