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
