"""The RL view of ObjectNav: actions, the policy's observations and habitat's ObjectNav reward."""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from revolt.errors import ConfigError
from revolt.rl.env import ACTIONS, ObjectNavReward, ObjectNavRLEnv, ObsSpec, policy_observation
from revolt.simulators.gym_env import ProcHouseEnv
from revolt.types import OBJECTNAV_CATEGORIES, Action

SMALL = {"simulator": {"width": 64, "height": 48}, "n_rooms": 3, "houses": 2, "max_steps": 30}


def test_reward_is_habitats_objectnav_reward():
    r = ObjectNavReward()
    assert r(3.0, 2.75, False) == pytest.approx(0.25 - 0.01)
    assert r(2.0, 2.25, False) == pytest.approx(-0.25 - 0.01)
    assert r(0.05, 0.05, True) == pytest.approx(2.5 - 0.01)
    assert r(math.inf, 4.0, False) == pytest.approx(-0.01)  # no shaping from an unreachable start
    assert ObjectNavReward(success=10.0, slack=-0.1, distance_weight=2.0)(1.0, 0.5, True) == pytest.approx(1.0 - 0.1 + 10)
    assert r(3.0, 3.0, False, stopped=True) == pytest.approx(-0.01)  # habitat: no penalty for a wrong STOP
    pen = ObjectNavReward(failed_stop=-0.5)
    assert pen(3.0, 3.0, False, stopped=True) == pytest.approx(-0.51)
    assert pen(0.05, 0.05, True, stopped=True) == pytest.approx(2.49)  # a successful STOP is not penalised
    assert pen(3.0, 2.75, False) == pytest.approx(0.24)


def test_policy_observation_resizes_scales_depth_and_encodes_the_goal():
    spec = ObsSpec(width=40, height=36, max_depth_m=5.0, gps_scale_m=10.0)
    rgb = np.zeros((72, 80, 3), np.uint8)
    rgb[:, :40] = (255, 0, 0)
    depth = np.full((72, 80), 2.5, np.float32)
    depth[:36] = 5.0
    depth[-2:] = 0.0
    obs = {"rgb": rgb, "depth": depth, "gps": np.array([3.0, -2.0], np.float32), "compass": np.array([math.pi / 2], np.float32)}
    x = policy_observation(obs, "sofa", spec)
    assert x["rgbd"].shape == (36, 40, 4) and x["rgbd"].dtype == np.uint8
    assert tuple(x["rgbd"][5, 5, :3]) == (255, 0, 0) and tuple(x["rgbd"][5, 30, :3]) == (0, 0, 0)
    assert x["rgbd"][0, 0, 3] == 255 and x["rgbd"][30, 0, 3] == 128  # 2.5 m of 5 m -> 127.5 rounds to 128
    assert x["rgbd"][-1, 0, 3] == 0  # nearest-neighbour resize keeps the sensor's "too close" zeros
    st = x["state"]
    assert st.shape == (4 + len(OBJECTNAV_CATEGORIES),)
    np.testing.assert_allclose(st[:4], [0.3, -0.2, 0.0, 1.0], atol=1e-6)
    assert st[4 + OBJECTNAV_CATEGORIES.index("sofa")] == 1.0 and st[4:].sum() == 1.0
    assert policy_observation(obs, "unicorn", spec)["state"][4:].sum() == 0.0  # not an ObjectNav category
    bad = depth[::2, ::2].copy()  # at the policy's size (36 x 40): no resize
    bad[0, 0], bad[0, 1], bad[0, 2] = np.nan, np.inf, -np.inf
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a NaN cast to uint8 is undefined (numpy warns): must not happen
        d = policy_observation({**obs, "rgb": rgb[::2, ::2], "depth": bad}, "sofa", spec)["rgbd"][..., 3]
    assert (d[0, 0], d[0, 1], d[0, 2]) == (0, 255, 0) and d[0, 3] == 255  # missing, beyond range, missing; 5 m


@pytest.mark.parametrize("field,value", [("width", 20), ("height", 12.5), ("max_depth_m", 0.0)])
def test_bad_obs_spec_names_the_field(field, value):
    with pytest.raises(ConfigError, match=rf"obs\.{field}"):
        ObsSpec(**{field: value})


def test_wrapped_env_steps_with_four_actions_and_the_reward():
    env = ObjectNavRLEnv(ProcHouseEnv(**SMALL), ObsSpec(48, 36))
    assert env.action_space.n == 4 and [int(a) for a in ACTIONS] == [int(Action.STOP), int(Action.MOVE_FORWARD),
                                                                      int(Action.TURN_LEFT), int(Action.TURN_RIGHT)]
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    d = info["distance_to_goal"]
    for a in (1, 1, 2, 1, 3, 1):
        obs, r, term, trunc, info = env.step(a)
        assert env.observation_space.contains(obs)
        assert r == pytest.approx((d - info["distance_to_goal"]) - 0.01)
        d = info["distance_to_goal"]
        assert not term
    obs, r, term, trunc, info = env.step(0)  # STOP ends it; far from the goal: no bonus
    assert term and info["is_success"] is False and info["success"] is False
    assert r == pytest.approx(-0.01)
    penalised = ObjectNavRLEnv(ProcHouseEnv(**SMALL), ObsSpec(48, 36), ObjectNavReward(failed_stop=-0.5))
    penalised.reset(seed=1)
    assert penalised.step(0)[1] == pytest.approx(-0.51)
    penalised.close()
    with pytest.raises(ValueError, match="Discrete"):
        env.step(4)
    env.close()


def test_stop_at_a_view_point_earns_the_success_bonus():
    env = ObjectNavRLEnv(ProcHouseEnv(**SMALL), ObsSpec(48, 36))
    env.reset(seed=2)
    base = env.unwrapped
    vp = base.episode.view_points[0]
    from revolt.types import Pose2D

    base.sim.set_agent_pose(Pose2D(float(vp[0]), float(vp[1]), 0.0))
    base._d = base._distance()
    env._d = base._d
    _, r, term, _, info = env.step(0)
    assert term and info["is_success"] is True
    assert r == pytest.approx(2.5 - 0.01)
    env.close()


def test_stable_baselines3_accepts_the_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    env = ObjectNavRLEnv(ProcHouseEnv(**SMALL), ObsSpec(48, 36))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env, warn=False)
    env.close()
