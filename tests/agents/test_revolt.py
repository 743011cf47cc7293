"""The ReVoLT agent end to end: the whole hierarchy on small houses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.topograph.values import position_key as _key
from revolt.agents.revolt import ReVoLTAgent
from revolt.errors import ConfigError
from revolt.eval.runner import EpisodeOptions, EpisodeRunner
from revolt.topograph import NodeType
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.compose import agent_from_yaml
from revolt.testing.scenes import toy_episode as _toy_episode

#: the shipped configuration of ``revolt-eval agent=revolt`` (conf/eval.yaml's defaults)
OVERRIDES = ("agent=revolt",)


def revolt_agent(**agent_keys) -> ReVoLTAgent:
    ag = agent_from_yaml(OVERRIDES, **agent_keys)
    assert isinstance(ag, ReVoLTAgent)
    return ag


def toy_episode(sim, rooms, target, start_xy, start_yaw, eid):
    return _toy_episode(sim, rooms, target, start_xy, start_yaw, eid, key=f"rv_toy{rooms}")


def start(ag, sim, ep):
    """Reset ``sim`` to ``ep`` and ``ag`` to its context; the first observation."""
    from revolt.types import AgentContext

    obs = sim.reset(ep)
    ag.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                          episode_id=ep.episode_id, scene_id=ep.scene_id))
    return obs


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def test_one_room_target_behind_the_agent(sim):
    # the chair of the room stands at (1, 1); the agent starts at (3, 1.5) facing away (+x)
    ep = toy_episode(sim, 1, "chair", (3.0, 1.5), 0.0, "r1")
    ag = revolt_agent()
    rec = EpisodeRunner(sim, ag, 0, "independent", EpisodeOptions()).run(ep, 0, False)
    assert rec["error"] is None, rec["traceback"]
    assert rec["success"] == 1.0 and rec["stop_called"]
    assert rec["steps"] <= 40  # a look-around finds it, then a short drive


def test_explores_through_doors_with_the_topological_graph(sim):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "r2")  # the table is two rooms away
    ag = revolt_agent()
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


@pytest.mark.parametrize("commit", ["frontier", "reached"])
def test_the_record_carries_the_reasoners_branch_counts(sim, commit):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "r2")
    ag = revolt_agent(commit=commit)
    rec = EpisodeRunner(sim, ag, 0, "independent", EpisodeOptions()).run(ep, 0, False)
    assert rec["error"] is None, rec["traceback"]
    m = rec["agent_metrics"]
    picks = sum(v for k, v in m.items() if k.startswith("picks_"))
    assert m["decisions"] >= 1 and picks == m["decisions"]  # every new sub-goal has one level-1 type
    assert m["picks_black_ghost"] == m["decisions"]  # the shipped agent's sub-goals: black ghosts only
    assert 0 <= m["backtracks"] <= m["decisions"] and 0 <= m["repicks"] < m["decisions"]
    g = ag.graph
    n = [nd.n for nd in g if nd.type is NodeType.VERTEX]
    assert m["vertices"] == len(n) == g.count(NodeType.VERTEX)
    assert m["vertex_arrivals"] == sum(n) >= 1  # the birthplace counts one arrival
    assert m["max_vertex_arrivals"] == max(n) and m["revisited_vertices"] == sum(k >= 2 for k in n)


def test_continuous_mode_reuses_the_graph(sim):
    ep1 = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "c1")
    ag = revolt_agent()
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
    pick = ag.exploration._revisit(Pose2D(1.0, 3.0, 0.0))
    assert pick is not None and graph.node(pick.node).type in (NodeType.VERTEX, NodeType.OBJECT, NodeType.CLIQUE)
    assert ag.reasoner.candidate_types == own
    assert second["success"] == 1.0
    assert second["steps"] < first["steps"]
    # a new house resets it
    fresh = revolt_agent()
    rec = EpisodeRunner(sim, fresh, 0, "independent", EpisodeOptions()).run(ep2, 0, False)
    assert rec["steps"] > second["steps"]


def test_black_ghosts_are_the_map_frontiers_and_distances_go_around_walls(sim):
    from revolt.types import Action, Pose2D

    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "fg")
    ag = revolt_agent()
    obs = start(ag, sim, ep)
    for _ in range(20):
        a = ag.act(obs)
        assert a != Action.STOP
        obs = sim.step(a)
    pose = Pose2D.from_gps_compass(obs)
    ex = ag.exploration
    ex.choose(pose)
    grid = ag.grid_planner.grid
    ghosts = [ag.graph.node(i).position for i in ag.graph.ids(NodeType.BLACK_GHOST)]
    assert ghosts, "the rooms beyond the first are unexplored: there are frontiers"
    # every black ghost is a frontier cluster's nearest reachable cell (the map's unexplored directions)
    cells = [f.cells for f in grid.frontiers(ag.core.min_frontier_cells, radius_m=ag.core.radius_m - grid.resolution_m)]
    for p in ghosts:
        assert any(np.min(np.linalg.norm(c - p, axis=1)) < 1e-9 for c in cells)
    # the reasoner measures path lengths on the occupancy grid: never shorter than the straight line
    assert ex.geodesic
    ex.ghost_cost, ex._ghost_extra = "path", {}
    P = np.array(ghosts)
    geo = ex._map_distances(P)
    eu = np.linalg.norm(P - pose.xy, axis=1)
    assert np.all(geo >= eu - math.sqrt(2) * ex.snap_radius_m - grid.resolution_m)  # the snap box
    # ...and they are the grid's own path distances (OccupancyGrid.path_distances)
    field = grid.path_distances(pose.xy, ag.core.radius_m - grid.resolution_m, ag.core.unknown_cost)
    rc = grid.world_to_cell(P[0])
    assert field[rc[0], rc[1]] >= geo[0] - 1e-9
    # ghost_cost=frontier: a ghost's distance is the frontier baseline's cost J of its frontier
    ex.ghost_cost = "frontier"
    pts = {_key(f.point): f for f in ag.core.frontier_points(pose, ag.core.dist)}
    ex._frontier_ghosts(np.zeros((0, 2)), pose)
    for p, g_path in zip(P, geo):
        f = pts[_key(p)]
        assert ex._map_distances(p[None])[0] == pytest.approx(g_path + ex.fallback.cost(pose, f) - f.distance_m)
    ex.ghost_cost, ex._ghost_extra = "path", {}
    # points behind a wall the robot has mapped are much farther by path than by line
    occ = grid.occupied
    behind = []
    for a in np.linspace(-math.pi, math.pi, 24, endpoint=False):
        u = np.array([math.cos(a), math.sin(a)])
        hits = [t for t in np.arange(0.3, 1.5, grid.resolution_m / 2)
                if occ[tuple(grid.world_to_cell(pose.xy + t * u))]]
        if hits:
            behind.append(pose.xy + (hits[0] + 0.6) * u)
    assert behind, "the robot has mapped walls around it"
    B = np.array(behind)
    longer = ex._map_distances(B) > np.linalg.norm(B - pose.xy, axis=1) + 0.5
    assert longer.mean() > 0.5, longer


def test_a_promising_reached_subgoal_gets_one_look_around(sim):
    from revolt.core import ControlStatus
    from revolt.types import Pose2D

    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "lk")
    ag = revolt_agent(look_value=0.6, look_turns=12, look_radius_m=1.5)
    obs = start(ag, sim, ep)
    for _ in range(14):  # the initial look-around (12 turns), then a sub-goal
        obs = sim.step(ag.act(obs))
    assert ag.turns_left == 0 and ag.goal_node is not None
    pose = Pose2D.from_gps_compass(obs)

    def reach(omega, where):
        ag.exploration.goal_omega, ag.core.goal = omega, np.asarray(where, dtype=float)
        ag.controller.status = ControlStatus.REACHED
        ag.turns_left = 0
        ag.exploration._settle_goal(Pose2D(where[0], where[1], 0.0))
        return ag.turns_left

    assert reach(0.3, pose.xy) == 0  # not promising: no look-around
    assert reach(0.9, pose.xy) == 12 and ag.looks == 1
    assert reach(0.9, pose.xy + [1.0, 0.0]) == 0  # one per place
    assert reach(0.9, pose.xy + [2.0, 0.0]) == 12 and ag.looks == 2
    ag.exploration.look_value = None
    assert reach(1.0, pose.xy + [5.0, 0.0]) == 0


def test_bad_agent_options_name_the_field_and_value():
    with pytest.raises(ConfigError, match=r"agent.revisit_types: must be among vertex, clique, black_ghost \(got 'door'\)"):
        revolt_agent(revisit_types=["clique", "door"])
    with pytest.raises(ConfigError, match=r"agent.ghosts: must be 'frontier' or 'planner' \(got 'grid'\)"):
        revolt_agent(ghosts="grid")
    with pytest.raises(ConfigError, match=r"agent.ghost_cost: must be 'frontier' or 'path' \(got 'time'\)"):
        revolt_agent(ghost_cost="time")
    with pytest.raises(ConfigError, match=r"agent.distance: must be 'geodesic' or null"):
        revolt_agent(distance="euclidean")


def test_frontier_points_from_the_lazy_field_are_those_of_the_full_field(sim):
    """``NavigationCore.frontier_points`` over the lazy distance field (``distance_field``, searched
    only as far as it is read) gives the same points and distances, bit for bit, as over the whole
    path-distance array, along a real ReVoLT-i episode."""
    from revolt.types import Action, Pose2D

    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "lazy")
    ag = revolt_agent()
    obs = start(ag, sim, ep)
    core = ag.core
    compared = 0
    for step in range(60):
        a = ag.act(obs)
        if a == Action.STOP:
            break
        obs = sim.step(a)
        if step % 5:
            continue
        pose = Pose2D.from_gps_compass(obs)
        lazy = core.distance_field(pose)
        got = core.frontier_points(pose, lazy)
        want = core.frontier_points(pose, core.distances(pose))  # the whole array
        assert [(tuple(p.point), p.distance_m, p.length_m) for p in got] == \
               [(tuple(p.point), p.distance_m, p.length_m) for p in want]
        compared += bool(got)
    assert compared >= 3
