"""The contract suites of revolt/testing/contracts over every registered reasoner, planner and agent."""
from __future__ import annotations

from revolt.testing.contracts.agent import AgentContract
from revolt.testing.contracts.planner import PlannerContract
from revolt.testing.contracts.reasoner import ReasonerContract


class TestReasoners(ReasonerContract):
    pass


class TestPlanners(PlannerContract):
    pass


class TestAgents(AgentContract):
    """Every registered agent from its shipped config (agent=ppo / semexp: the shipped policies)."""


def test_the_example_plugin_passes_the_reasoner_contract(tmp_path):
    """plugins/revolt-example/tests subclass ReasonerContract; run them with the plugin installed."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    from revolt.testing.plugins import pip_install_plugin

    repo = Path(__file__).resolve().parents[1]
    site = pip_install_plugin(repo / "plugins" / "revolt-example", tmp_path / "site")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]),
           "REVOLT_HOME": str(tmp_path / "home")}
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
                          str(repo / "plugins" / "revolt-example" / "tests")],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "6 passed" in out.stdout, out.stdout[-2000:]
