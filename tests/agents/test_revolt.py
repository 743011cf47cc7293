"""The ReVoLT agent end to end: the whole hierarchy on small houses."""
from __future__ import annotations

import math

import pytest

from revolt.agents.revolt import ReVoLTAgent
from revolt.eval.runner import EpisodeOptions, EpisodeRunner
from revolt.reasoners.graph import NodeType
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.scenes import toy_episode as _toy_episode

COMPONENTS = dict(
    detector={"type": "semantic"},
    prior={"type": "revolt", "checkpoint": None},
    reasoner={"type": "uct"},
    planner={"type": "voronoi"},
    controller={"type": "astar"},
)


def toy_episode(sim, rooms, target, start_xy, start_yaw, eid):
    return _toy_episode(sim, rooms, target, start_xy, start_yaw, eid, key=f"rv_toy{rooms}")


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def test_one_room_target_behind_the_agent(sim):
    # the chair of the room stands at (1, 1); the agent starts at (3, 1.5) facing away (+x)
    ep = toy_episode(sim, 1, "chair", (3.0, 1.5), 0.0, "r1")
    ag = ReVoLTAgent(**COMPONENTS)
    rec = EpisodeRunner(sim, ag, 0, "independent", EpisodeOptions()).run(ep, 0, False)
    assert rec["error"] is None, rec["traceback"]
    assert rec["success"] == 1.0 and rec["stop_called"]
    assert rec["steps"] <= 40  # a look-around finds it, then a short drive


def test_explores_through_doors_with_the_topological_graph(sim):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "r2")  # the table is two rooms away
    ag = ReVoLTAgent(**COMPONENTS)
    rec = EpisodeRunner(sim, ag, 0, "independent", EpisodeOptions()).run(ep, 0, False)
    assert rec["error"] is None, rec["traceback"]
    assert rec["success"] == 1.0
    g = ag.graph
    assert g is not None and g.count(NodeType.VERTEX) > 3 and g.count(NodeType.CLIQUE) > 0
    assert g.objects("chair"), "objects seen on the way are in the graph"
    state = ag.debug_state()["graph"]
    types = {n["type"] for n in state["nodes"]}
    assert {"vertex", "clique", "object"} <= types
    assert all(0 <= i < len(state["nodes"]) and 0 <= j < len(state["nodes"]) for i, j in state["edges"])


def test_continuous_mode_reuses_the_graph(sim):
    ep1 = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "c1")
    ag = ReVoLTAgent(**COMPONENTS)
    runner = EpisodeRunner(sim, ag, 0, "continuous", EpisodeOptions())
    first = runner.run(ep1, 0, False)
    graph = ag.graph
    assert first["success"] == 1.0 and graph.objects("table")
    ep2 = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "c2")  # the same search again
    second = runner.run(ep2, 1, True)
    assert ag.graph is graph, "continuous mode keeps the topological graph"
    assert second["success"] == 1.0
    assert second["steps"] < first["steps"]
    # a new house resets it
    fresh = ReVoLTAgent(**COMPONENTS)
    rec = EpisodeRunner(sim, fresh, 0, "independent", EpisodeOptions()).run(ep2, 0, False)
    assert rec["steps"] > second["steps"]
