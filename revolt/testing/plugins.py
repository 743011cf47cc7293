"""Helpers for plugin tests: a real, non-editable ``pip install`` of a plugin into a folder."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path


def pip_install_plugin(plugin_dir: str | Path, workdir: str | Path) -> Path:
    """``pip install --target`` the plugin distribution at ``plugin_dir``; return the target folder.

    The plugin is built from a copy under ``workdir`` (setuptools writes ``build/`` and
    ``*.egg-info/`` into the tree it builds), without dependencies or build isolation, so it
    needs no network. Put the returned folder on ``sys.path`` / ``PYTHONPATH`` to use it; the
    entry points and the ``hydra_plugins`` namespace are found from there.
    """
    plugin_dir, workdir = Path(plugin_dir), Path(workdir)
    src = workdir / "src" / plugin_dir.name
    shutil.copytree(plugin_dir, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    target = workdir / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--no-cache-dir", "--target", str(target), str(src)],
        check=True, capture_output=True, text=True,
        env={**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1"},
    )
    if (target / "hydra_plugins" / "__init__.py").exists():
        raise AssertionError(f"{plugin_dir}: hydra_plugins/ must stay a namespace package (no __init__.py)")
    return target
