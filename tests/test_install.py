"""A non-editable install (``pip install .``) runs from any directory with its packaged conf/."""
from __future__ import annotations

import os
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_non_editable_install_runs_eval_cfg_job_from_elsewhere(tmp_path: Path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = subprocess.run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True,
    ).stdout.strip()
    # Dependencies (torch, hydra, ...) come from the test venv's site-packages through a .pth
    # line: no download. That directory is appended, not processed as a site dir, so the
    # editable revolt of the test venv is NOT visible; revolt itself must come from the wheel.
    deps = [p for p in site.getsitepackages() if p.endswith("site-packages")] or [sysconfig.get_paths()["purelib"]]
    Path(purelib, "_revolt_test_deps.pth").write_text("\n".join(deps) + "\n")
    env = {**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1", "PYTHONNOUSERSITE": "1"}
    env.pop("PYTHONPATH", None)
    subprocess.run(
        [str(py), "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-cache-dir",
         "--prefix", str(venv), str(REPO)],
        check=True, capture_output=True, text=True, env=env, timeout=600,
    )
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = subprocess.run(
        [str(py), "-c", "import revolt, revolt.conf; print(revolt.__file__)"],
        cwd=elsewhere, check=True, capture_output=True, text=True, env=env,
    ).stdout.strip()
    assert where.startswith(str(venv)), f"revolt imported from {where}, not from the installed wheel"
    script = venv / "bin" / "revolt-eval"
    out = subprocess.run(
        [str(script), "--cfg", "job", "agent=frontier"], cwd=elsewhere, capture_output=True, text=True,
        env={**env, "REVOLT_HOME": str(tmp_path / "home")}, timeout=300,
    )
    assert out.returncode == 0, out.stderr
    assert "simulator:" in out.stdout and "type: prochouse" in out.stdout and "agent:" in out.stdout
