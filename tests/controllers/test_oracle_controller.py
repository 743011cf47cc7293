import math

import numpy as np
import pytest

from revolt.controllers.oracle import inverse
from revolt.core import ControlStatus
from revolt.registries import CONTROLLERS
from revolt.types import AgentContext, CameraIntrinsics, CameraModel, Pose2D


def test_inverse_pose():
    p = Pose2D(1.0, -2.0, 0.7)
    q = p.compose(inverse(p))
    assert q.x == pytest.approx(0.0, abs=1e-12) and q.y == pytest.approx(0.0, abs=1e-12)
    assert q.yaw == pytest.approx(0.0, abs=1e-12)


def test_oracle_reaches_the_goal_on_the_geodesic(sim, run_controller, length):
    c, traj = run_controller(sim, {"type": "oracle"}, yaw=math.pi / 2)
    assert c.status == ControlStatus.REACHED, c.failure
    assert np.linalg.norm(traj[-1] - [5.0, 2.0]) <= 0.25
    geodesic = sim.geodesic_distance((1.0, 2.0), np.array([[5.0, 2.0]]))
    assert length(traj) < 1.15 * geodesic
    assert len(c.path) >= 3  # the simulator's path bends around the cabinet
    # the episode -> world transform was recovered from the first reading
    assert np.allclose(c.goal_to_world(Pose2D(1.0, 2.0, math.pi / 2).to_local(np.array([5.0, 2.0]))), [5.0, 2.0])


def test_oracle_needs_the_simulator():
    c = CONTROLLERS.build({"type": "oracle"})
    cam = CameraModel(CameraIntrinsics(160, 120, 79.0))
    with pytest.raises(ValueError, match="AgentContext.oracle"):
        c.reset(AgentContext(target="chair", camera=cam))
