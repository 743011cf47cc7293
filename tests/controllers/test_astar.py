import math

import numpy as np
import pytest

from revolt.controllers.astar import lookahead_point, steer
from revolt.core import ControlStatus
from revolt.types import Action, Pose2D


def test_steer_turns_beyond_the_tolerance():
    p = Pose2D(0.0, 0.0, 0.0)
    tol = math.radians(15)
    assert steer(p, np.array([1.0, 0.1]), tol) == Action.MOVE_FORWARD
    assert steer(p, np.array([1.0, 1.0]), tol) == Action.TURN_LEFT
    assert steer(p, np.array([1.0, -1.0]), tol) == Action.TURN_RIGHT
    assert steer(p, np.array([-1.0, 0.01]), tol) == Action.TURN_LEFT


def test_lookahead_point_respects_arc_length_and_visibility():
    path = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.0]])
    assert np.allclose(lookahead_point(path, np.array([0.0, 0.0]), 1.2), [1.0, 0.0])
    assert np.allclose(lookahead_point(path, np.array([0.0, 0.0]), 1.6), [1.0, 0.5])
    blocked = lambda a, b: b[1] < 0.3  # noqa: E731 - nothing above y = 0.3 is visible
    assert np.allclose(lookahead_point(path, np.array([0.0, 0.0]), 5.0, blocked), [1.0, 0.0])


def test_astar_reaches_a_goal_around_an_obstacle(sim, run_controller, length):
    c, traj = run_controller(sim, {"type": "astar"})
    assert c.status == ControlStatus.REACHED, c.failure
    assert np.linalg.norm(traj[-1] - [5.0, 2.0]) <= 0.25
    # it went around the cabinet (x 2.7..3.3, y 0.8..3.2) through one of the gaps
    crossing = traj[np.argmin(np.abs(traj[:, 0] - 3.0))]
    assert crossing[1] < 0.8 or crossing[1] > 3.2
    geodesic = sim.geodesic_distance((1.0, 2.0), np.array([[5.0, 2.0]]))
    assert length(traj) < 1.5 * geodesic
    assert len(traj) < 150


def test_astar_fails_on_an_unreachable_goal(sim, run_controller):
    # inside the cabinet: the closest reachable point stays > tolerance away
    c, traj = run_controller(sim, {"type": "astar"}, goal=(3.0, 2.0), tolerance_m=0.2)
    assert c.status == ControlStatus.FAILED and c.failure
    assert len(traj) < 300


def test_astar_new_goal_restarts(sim, run_controller):
    c, _ = run_controller(sim, {"type": "astar"}, goal=(1.5, 2.0))
    assert c.status == ControlStatus.REACHED
    obs = sim.step(Action.TURN_LEFT)
    a = c.act(obs, Pose2D.from_gps_compass(obs), np.array([0.5, -1.0]), 0.25)
    assert c.status == ControlStatus.RUNNING and a != Action.STOP


def test_astar_bad_config():
    from revolt.registries import CONTROLLERS

    with pytest.raises(ValueError, match="turn_tolerance_deg"):
        CONTROLLERS.build({"type": "astar", "turn_tolerance_deg": 0})


def test_astar_path_reuse_plans_less_and_still_reaches(sim, run_controller, monkeypatch):
    from revolt.planners.grid import OccupancyGrid

    calls = {"n": 0}
    plan = OccupancyGrid.plan

    def counting(self, *a, **kw):
        calls["n"] += 1
        return plan(self, *a, **kw)

    monkeypatch.setattr(OccupancyGrid, "plan", counting)
    runs = {}
    for reuse in (0, 3):
        calls["n"] = 0
        c, traj = run_controller(sim, {"type": "astar", "reuse_steps": reuse})
        assert c.status == ControlStatus.REACHED, c.failure
        runs[reuse] = (calls["n"], len(traj))
    # planning every step: at least one plan per step; reuse: far fewer, same goal reached
    assert runs[0][0] >= runs[0][1] - 1
    assert runs[3][0] < 0.6 * runs[3][1]


def test_astar_reused_path_is_dropped_when_the_map_blocks_it(sim):
    from revolt.controllers.astar import AStarController

    c = AStarController(reuse_steps=5)
    c.grid.ensure_contains(np.array([-1.0, -1.0]), np.array([3.0, 1.0]))
    c.path = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0], [2.0, 0.0]])
    c._path_radius = 0.18
    pose = Pose2D(0.1, 0.05, 0.0)
    assert c._reusable_path(pose) is c.path
    assert c._reusable_path(Pose2D(0.1, 0.6, 0.0)) is None  # off the path
    c._path_age = 5
    assert c._reusable_path(pose) is None  # re-planned every reuse_steps
    c._path_age = 0
    c.grid.mark_occupied(np.array([[1.5, 0.0]]))  # an obstacle appears on the path
    assert c._reusable_path(pose) is None
    with pytest.raises(ValueError, match="reuse_steps"):
        AStarController(reuse_steps=-1)
