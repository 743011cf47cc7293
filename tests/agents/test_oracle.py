"""The Oracle baseline: lattice-optimal paths to the view points, then STOP."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.agents.oracle import OracleAgent, OracleError
from revolt.eval.runner import EpisodeOptions, EpisodeRunner
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.scenes import toy_episode
from revolt.types import AgentContext, CameraIntrinsics, CameraModel


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator(width=80, height=60)
    yield s
    s.close()


def test_oracle_crosses_two_doors_near_the_lattice_optimum(sim):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "o1")  # table in room 2, facing away
    rec = EpisodeRunner(sim, OracleAgent(), 0, "independent", EpisodeOptions(give_oracle=True)).run(ep, 0, False)
    assert rec["error"] is None and rec["success"] == 1.0 and rec["stop_called"]
    assert rec["dts"] < 0.1
    # forward steps of 0.25 m: the path can exceed L by the last step and the heading lattice only
    assert rec["path_length"] <= rec["geodesic_distance"] * 1.04 + 0.25
    assert rec["spl"] >= 0.93


def test_oracle_stops_at_once_when_it_starts_in_the_success_region(sim):
    ep = toy_episode(sim, 2, "chair", (1.0, 1.0), 0.0, "o2")
    vp = ep.goals[0].view_points[0]
    ep.start_position = np.array([vp[0], vp[1], 0.0])
    ep.geodesic_distance = 0.0
    rec = EpisodeRunner(sim, OracleAgent(), 0, "independent", EpisodeOptions(give_oracle=True)).run(ep, 0, False)
    assert rec["steps"] == 1 and rec["success"] == 1.0 and rec["spl"] == 1.0


def test_oracle_without_the_simulator_says_so():
    ctx = AgentContext(target="chair", camera=CameraModel(CameraIntrinsics(80, 60, 79.0)))
    with pytest.raises(OracleError, match="needs AgentContext.oracle"):
        OracleAgent().reset(ctx)
    assert OracleAgent.uses_oracle


def test_oracle_forward_test_is_the_simulators_move_to_the_last_bit(sim):
    """A forward step the oracle's lattice calls free must not collide in the simulator: the same
    samples as ``NavGrid.move`` (whose count comes from the segment's float length — 0.25 m can be
    0.2500000000000001 — one sample more than ``forward_step_m`` gives). The old count left the
    oracle pushing into a wall corner for hundreds of steps (test_000021_0004)."""
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "o3")
    sim.reset(ep)
    ag = OracleAgent()
    ag.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, oracle=sim, success_distance_m=0.1))
    g = sim.navgrid
    rng = np.random.default_rng(0)
    free = np.argwhere(g.navigable)
    # poses on navigable cells next to a blocked one (where a sample more or less matters)
    edge = [rc for rc in free[rng.permutation(len(free))[:6000]]
            if not g.navigable[max(rc[0] - 3, 0):rc[0] + 4, max(rc[1] - 3, 0):rc[1] + 4].all()]
    assert len(edge) > 500
    checked = blocked = 0
    for r, c in edge:
        x, y = g.cell_to_world(np.array([r, c])) + rng.uniform(-0.02, 0.02, 2)
        for _ in range(3):
            yaw = float(rng.uniform(-math.pi, math.pi))
            end = (x + ag.step_m * math.cos(yaw), y + ag.step_m * math.sin(yaw))
            moved, collided = g.move((x, y), end)
            mine = ag._free_move(float(x), float(y), yaw)
            assert (mine is None) == collided, (x, y, yaw)
            if mine is not None:
                assert mine == pytest.approx(tuple(moved), abs=0.0)
            checked += 1
            blocked += int(collided)
    assert checked > 1500 and 0 < blocked < checked


def test_way_point_follower_detours_instead_of_pushing_into_a_wall(sim):
    """Where the follower faces its next way-point (within half a turn) but the forward step would
    collide (a corner the way-point line cuts), it detours — turns to the free lattice heading
    lowest in the distance field and steps — and moves on, instead of pushing into the wall for the
    rest of the episode (test_000036_0000 before the fix). Poses like that are searched for on a
    toy house; from each, the follower alone (no lattice plan) must move within a few actions."""
    from revolt.types import Pose2D

    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "o4")
    sim.reset(ep)
    ag = OracleAgent(max_expansions=5)
    ag.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, oracle=sim, success_distance_m=0.1))
    g = sim.navgrid
    rng = np.random.default_rng(1)
    free = np.argwhere(g.navigable)
    found = 0
    for r, c in free[rng.permutation(len(free))]:
        if g.navigable[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3].all():
            continue  # not next to a wall
        x, y = (float(v) for v in g.cell_to_world(np.array([r, c])))
        path = np.asarray(sim.shortest_path(np.array([x, y]), ag.targets)).reshape(-1, 2)
        nxt = next((p for p in path[1:] if np.linalg.norm(p - [x, y]) > 0.5 * ag.step_m), None)
        if nxt is None:
            continue
        bearing = math.atan2(nxt[1] - y, nxt[0] - x)
        for off in np.linspace(-0.9, 0.9, 7) * ag.turn_rad / 2:
            yaw = bearing + float(off)
            if ag._free_move(x, y, yaw) is not None:
                continue  # forward is free: not the case
            sim.set_agent_pose(Pose2D(x, y, yaw))
            ag._detour_yaw = None
            for _ in range(ag.n_headings):  # turns, then a free step
                a = ag._follow_waypoints(sim.agent_pose())
                before = sim.agent_pose().xy
                sim.step(a)
                assert not (a == 1 and sim.collided), "a forward into the wall"
                if np.linalg.norm(sim.agent_pose().xy - before) > 1e-6:
                    break
            else:
                raise AssertionError(f"stuck at {(x, y, yaw)}")
            found += 1
            break
        if found >= 25:
            break
    assert found >= 5, "no corner case found on the toy house"


def test_default_budget_is_the_configs():
    from revolt.testing.compose import agent_from_yaml

    ag = agent_from_yaml(("agent=oracle",))
    assert ag.max_expansions == OracleAgent().max_expansions == 250_000
