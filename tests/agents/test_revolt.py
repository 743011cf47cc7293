"""The ReVoLT agent end to end: the whole hierarchy on small houses."""
from __future__ import annotations

import math

import numpy as np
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
    assert first["success"] == 1.0
    ep2 = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "c2")  # the same search again
    second = runner.run(ep2, 1, True)
    assert ag.graph is graph, "continuous mode keeps the topological graph"
    assert graph.objects("table"), "the last view of episode 1 (the target) was fused at the reset"
    # with no frontier left the reasoner picks a place of the kept graph not reached in this
    # episode (arrivals are cleared per episode), and gets its own candidate types back
    from revolt.types import Pose2D

    own = ag.reasoner.candidate_types
    graph.clear_arrivals()
    pick = ag._revisit(Pose2D(1.0, 3.0, 0.0))
    assert pick is not None and graph.node(pick).type in (NodeType.VERTEX, NodeType.OBJECT, NodeType.CLIQUE)
    assert ag.reasoner.candidate_types == own
    assert second["success"] == 1.0
    assert second["steps"] < first["steps"]
    # a new house resets it
    fresh = ReVoLTAgent(**COMPONENTS)
    rec = EpisodeRunner(sim, fresh, 0, "independent", EpisodeOptions()).run(ep2, 0, False)
    assert rec["steps"] > second["steps"]


def test_black_ghosts_are_the_map_frontiers_and_distances_go_around_walls(sim):
    from revolt.types import Action, AgentContext, Pose2D

    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "fg")
    ag = ReVoLTAgent(**COMPONENTS)
    obs = sim.reset(ep)
    ag.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                          episode_id=ep.episode_id, scene_id=ep.scene_id))
    for _ in range(20):
        a = ag.act(obs)
        assert a != Action.STOP
        obs = sim.step(a)
    pose = Pose2D.from_gps_compass(obs)
    ag._choose_frontier(pose)
    grid = ag.planner.grid
    ghosts = [ag.graph.node(i).position for i in ag.graph.ids(NodeType.BLACK_GHOST)]
    assert ghosts, "the rooms beyond the first are unexplored: there are frontiers"
    # every black ghost is a frontier cluster's nearest reachable cell (the map's unexplored directions)
    cells = [f.cells for f in grid.frontiers(ag.min_frontier_cells, radius_m=ag.radius_m - grid.resolution_m)]
    for p in ghosts:
        assert any(np.min(np.linalg.norm(c - p, axis=1)) < 1e-9 for c in cells)
    # the reasoner measures path lengths on the occupancy grid: never shorter than the straight line
    assert ag.reasoner.distance == "geodesic"
    ag.ghost_cost, ag._ghost_extra = "path", {}
    P = np.array(ghosts)
    geo = ag._map_distances(P)
    eu = np.linalg.norm(P - pose.xy, axis=1)
    assert np.all(geo >= eu - math.sqrt(2) * ag.snap_radius_m - grid.resolution_m)  # the snap box
    # ghost_cost=frontier: a ghost's distance is the frontier baseline's cost J of its frontier
    ag.ghost_cost = "frontier"
    pts = {ag._ghost_key(p): (p, d, length) for p, d, length in ag._frontier_points(pose, ag._dist)}
    ag._frontier_ghosts(np.zeros((0, 2)), pose)
    for p, g_path in zip(P, geo):
        q, d, length = pts[ag._ghost_key(p)]
        assert ag._map_distances(p[None])[0] == pytest.approx(g_path + ag._frontier_cost(pose, q, d, length) - d)
    ag.ghost_cost, ag._ghost_extra = "path", {}
    # a point straight behind the wall of the start room is much farther by path than by line
    behind = np.array([[pose.x, -0.6]]) if pose.y > 0 else np.array([[pose.x, 6.6]])
    assert ag._map_distances(behind)[0] > np.linalg.norm(behind[0] - pose.xy) + 0.5


def test_a_promising_reached_subgoal_gets_one_look_around(sim):
    from revolt.core import ControlStatus
    from revolt.types import AgentContext, Pose2D

    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "lk")
    ag = ReVoLTAgent(**COMPONENTS, look_value=0.6, look_turns=12, look_radius_m=1.5)
    obs = sim.reset(ep)
    ag.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                          episode_id=ep.episode_id, scene_id=ep.scene_id))
    for _ in range(14):  # the initial look-around (12 turns), then a sub-goal
        obs = sim.step(ag.act(obs))
    assert ag.turns_left == 0 and ag.goal_node is not None
    pose = Pose2D.from_gps_compass(obs)

    def reach(omega, where):
        ag.goal_omega, ag.goal = omega, np.asarray(where, dtype=float)
        ag.controller.status = ControlStatus.REACHED
        ag.turns_left = 0
        ag._settle_goal(Pose2D(where[0], where[1], 0.0))
        return ag.turns_left

    assert reach(0.3, pose.xy) == 0  # not promising: no look-around
    assert reach(0.9, pose.xy) == 12 and ag.looks == 1
    assert reach(0.9, pose.xy + [1.0, 0.0]) == 0  # one per place
    assert reach(0.9, pose.xy + [2.0, 0.0]) == 12 and ag.looks == 2
    ag.look_value = None
    assert reach(1.0, pose.xy + [5.0, 0.0]) == 0


def test_bad_agent_options_name_the_field_and_value():
    with pytest.raises(ValueError, match="revisit_types must be among vertex, clique, black_ghost; got 'door'"):
        ReVoLTAgent(**COMPONENTS, revisit_types=["clique", "door"])
    with pytest.raises(ValueError, match="ghosts must be 'frontier' or 'planner'; got 'grid'"):
        ReVoLTAgent(**COMPONENTS, ghosts="grid")
    with pytest.raises(ValueError, match="ghost_cost must be 'frontier' or 'path'; got 'time'"):
        ReVoLTAgent(**COMPONENTS, ghost_cost="time")
