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
