"""Plugin discovery: the example plugin, pip-installed by the test, and a broken plugin."""
from __future__ import annotations

import logging
import os
import subprocess
from pathlib import Path

import pytest

from revolt.plugins import ENTRY_POINT_GROUP, load_plugins
from revolt.registries import REASONERS
from revolt.testing.plugins import pip_install_plugin

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "plugins" / "revolt-example"


@pytest.fixture(scope="module")
def example_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``pip install plugins/revolt-example`` (a real, non-editable install) into a folder."""
    target = pip_install_plugin(EXAMPLE, tmp_path_factory.mktemp("example"))
    assert (target / "revolt_example" / "conf" / "reasoner" / "example_random.yaml").is_file()
    assert (target / "hydra_plugins" / "revolt_example" / "searchpath.py").is_file()
    return target


def write_broken_plugin(root: Path) -> None:
    dist = root / "revolt_broken-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: revolt-broken\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\nbroken = revolt_broken_mod:register\n")
    (root / "revolt_broken_mod.py").write_text(
        "def register():\n    raise RuntimeError('this plugin is broken on purpose')\n"
    )


def test_example_plugin_is_discovered_in_process(example_site: Path, monkeypatch: pytest.MonkeyPatch):
    monkeypatch.syspath_prepend(str(example_site))
    reports = {r.name: r for r in load_plugins(force=True)}
    assert reports["example"].ok, reports["example"].error
    assert reports["example"].value == "revolt_example:register"
    assert "example_random" in REASONERS
    assert REASONERS.get("example_random").__module__ == "revolt_example.reasoner"


def test_broken_plugin_is_reported_and_others_still_load(
    example_site: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
):
    write_broken_plugin(tmp_path / "broken_site")
    monkeypatch.syspath_prepend(str(tmp_path / "broken_site"))
    monkeypatch.syspath_prepend(str(example_site))
    with caplog.at_level(logging.ERROR, logger="revolt.plugins"):
        reports = {r.name: r for r in load_plugins(force=True)}
    assert not reports["broken"].ok
    assert reports["broken"].error == "RuntimeError: this plugin is broken on purpose"
    assert "revolt plugin 'broken' (revolt_broken_mod:register) failed to load" in caplog.text
    assert reports["example"].ok
    load_plugins(force=True)  # leave the process as other tests expect


def test_example_reasoner_is_selectable_from_the_cli(example_site: Path, cli_env: dict, tmp_path: Path):
    env = {**cli_env, "PYTHONPATH": os.pathsep.join([str(example_site), cli_env.get("PYTHONPATH", "")])}
    out = subprocess.run(
        ["revolt-eval", "reasoner=example_random", "--cfg", "job"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "type: example_random" in out.stdout
    # without the plugin on the path the option does not exist, and Hydra says which do
    out = subprocess.run(
        ["revolt-eval", "reasoner=example_random", "--cfg", "job"],
        cwd=tmp_path, env=cli_env, capture_output=True, text=True, timeout=120,
    )
    assert out.returncode != 0
    assert "Could not find 'reasoner/example_random'" in out.stderr
