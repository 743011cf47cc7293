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


def write_value_plugin(root: Path) -> None:
    """A plugin that adds a frontier value (``value=const_value``): its class through the
    ``revolt.plugins`` entry point, its config through Hydra's search path."""
    dist = root / "revolt_constvalue-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: revolt-constvalue\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\nconstvalue = revolt_constvalue:register\n")
    pkg = root / "revolt_constvalue"
    (pkg / "conf" / "value").mkdir(parents=True)
    (pkg / "__init__.py").write_text("def register():\n    from revolt_constvalue import value  # noqa: F401\n")
    (pkg / "value.py").write_text(
        "import numpy as np\n"
        "from revolt.core import FrontierValueProvider\n"
        "from revolt.registries import VALUES\n\n\n"
        "@VALUES.register('const_value')\n"
        "class ConstValue(FrontierValueProvider):\n"
        "    calls = 0\n\n"
        "    def __init__(self, p: float = 0.5):\n"
        "        self.p = float(p)\n\n"
        "    def value(self, points_xy, directions_xy):\n"
        "        type(self).calls += 1\n"
        "        return np.full(len(points_xy), self.p)\n\n"
        "    def expected_cost_m(self, points_xy, directions_xy):\n"
        "        return np.zeros(len(points_xy))\n")
    (pkg / "conf" / "__init__.py").write_text("")
    (pkg / "conf" / "value" / "const_value.yaml").write_text("type: const_value\np: 0.25\n")
    hp = root / "hydra_plugins" / "revolt_constvalue"
    hp.mkdir(parents=True)
    (hp / "__init__.py").write_text("")
    (hp / "searchpath.py").write_text(
        "from hydra.core.config_search_path import ConfigSearchPath\n"
        "from hydra.plugins.search_path_plugin import SearchPathPlugin\n\n\n"
        "class ConstValueSearchPathPlugin(SearchPathPlugin):\n"
        "    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:\n"
        "        search_path.append(provider='revolt-constvalue', path='pkg://revolt_constvalue.conf')\n")


def test_a_plugin_adds_a_frontier_value_that_agent_frontier_runs_with(cli_env: dict, tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch):
    import json

    from revolt.registries import VALUES
    from revolt.testing.contracts.value import ValueContract

    site = tmp_path / "value_site"
    write_value_plugin(site)
    monkeypatch.syspath_prepend(str(site))
    reports = {r.name: r for r in load_plugins(force=True)}
    assert reports["constvalue"].ok, reports["constvalue"].error
    assert "const_value" in VALUES and VALUES.get("const_value").__module__ == "revolt_constvalue.value"
    # the kind's contract suite holds for it (as a plugin's own tests would run it)
    suite = ValueContract()
    suite.test_values_are_probabilities_of_the_right_shape("const_value", tmp_path / "contract")
    # revolt-eval agent=frontier value=const_value: one short episode with the plugin's value
    env = {**cli_env, "PYTHONPATH": os.pathsep.join([str(site), cli_env.get("PYTHONPATH", "")])}
    out = subprocess.run(
        ["revolt-eval", "agent=frontier", "value=const_value", "split=tiny", "dataset.new_split=true",
         "dataset.houses=1", "dataset.episodes_per_house=1", "episodes=1", "eval.max_steps=40", "eval.workers=1",
         "eval.progress=false", f"hydra.run.dir={tmp_path / 'run'}"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    meta = json.loads((tmp_path / "run" / "run.json").read_text())
    assert meta["config"]["value"] == {"type": "const_value", "p": 0.25}
    (rec,) = [json.loads(x) for x in (tmp_path / "run" / "episodes.jsonl").read_text().splitlines()]
    assert rec["error"] is None, rec.get("traceback")
    load_plugins(force=True)  # leave the process as other tests expect
