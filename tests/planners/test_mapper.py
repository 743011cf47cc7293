import math

import numpy as np
import pytest

from revolt.planners.mapper import Mapper, ObjectWindow, rasterize_scans, voxel_downsample
from revolt.types import Detection, Pose2D


@pytest.mark.parametrize("pitch", [0.0, -math.radians(30)])
def test_wall_projects_onto_the_wall(camera, render, pitch):
    # a wall across the episode-frame x axis at x = 3 (faces -x), robot at (1, 0.5) looking along +x (slightly turned)
    wall = (3.0, -5.0, 0.0, 3.2, 5.0, 2.6)
    pose = Pose2D(1.0, 0.5, 0.2)
    depth = render(camera, pose, [wall], pitch)
    m = Mapper(window_steps=5, voxel_m=0.05)
    m.reset(camera)
    st = m.integrate(depth, pose, pitch)
    obst = m.obstacles()
    assert len(obst) > 50
    # every obstacle point on the wall's face x = 3, within one voxel
    assert np.abs(obst[:, 0] - 3.0).max() <= 0.05 + 1e-6
    # and within the height band
    assert obst[:, 2].min() >= 0.1 - 1e-6 and obst[:, 2].max() <= 0.98 + 1e-6
    # floor points lie between the robot and the wall
    fl = m.floor_xy()
    assert len(fl) > 10 and fl[:, 0].max() <= 3.0 + 0.05 and fl[:, 0].min() > 1.0
    # the scan's central bins end at the wall
    mid = len(st.scan_ranges) // 2
    expected = (3.0 - 1.0) / math.cos(0.2)  # range along the robot's heading
    assert st.scan_hit[mid]
    assert abs(st.scan_ranges[mid] - expected) < 0.15


def test_window_is_bounded(camera, render):
    wall = (3.0, -5.0, 0.0, 3.2, 5.0, 2.6)
    m = Mapper(window_steps=4)
    m.reset(camera)
    sizes = []
    for i in range(12):
        pose = Pose2D(0.1 * i, 0.0, 0.0)
        m.integrate(render(camera, pose, [wall]), pose)
        sizes.append(len(m.obstacles()))
    assert len(m.window) == 4 and m.steps == 12
    assert [s.step for s in m.window] == [8, 9, 10, 11]
    assert sizes[-1] == sum(len(s.obstacles) for s in m.window)  # only the last W frames


def test_voxel_downsample_means():
    pts = np.array([[0.01, 0.01, 0.0], [0.03, 0.03, 0.0], [0.51, 0.0, 0.0]])
    out = voxel_downsample(pts, 0.1)
    assert out.shape == (2, 3)
    assert np.allclose(sorted(out[:, 0]), [0.02, 0.51], atol=1e-6)
    assert voxel_downsample(np.zeros((0, 3)), 0.1).shape == (0, 3)


def test_observed_area_stops_at_the_wall(camera, render):
    wall = (3.0, -5.0, 0.0, 3.2, 5.0, 2.6)
    pose = Pose2D(0.0, 0.0, 0.0)
    m = Mapper()
    m.reset(camera)
    st = m.integrate(render(camera, pose, [wall]), pose)
    origin, res = np.array([-1.0, -4.0]), 0.1
    mask = rasterize_scans([st], origin, res, (80, 60))

    def at(x, y):
        return mask[int((y - origin[1]) / res), int((x - origin[0]) / res)]

    assert at(1.5, 0.0) == 1 and at(2.7, 0.3) == 1  # in front, before the wall
    assert at(3.5, 0.0) == 0  # behind the wall
    assert at(-0.5, 0.0) == 0  # behind the robot
    assert at(1.0, 2.5) == 0  # outside the field of view (79 deg)


def test_blind_radius(camera):
    m = Mapper(obstacle_min_z_m=0.1)
    m.reset(camera)
    k = camera.intrinsics
    half_v = math.atan2(k.height / 2, k.fy)
    assert m.blind_radius(0.0) == pytest.approx(0.78 / math.tan(half_v))
    assert m.blind_radius(-0.3) < m.blind_radius(0.0)
    assert m.blind_radius(half_v + 0.1) == math.inf


def test_object_window_fuses_and_forgets():
    w = ObjectWindow(window_steps=3, fuse_m=0.5)
    pose = Pose2D(1.0, 0.0, math.pi / 2)
    for _ in range(3):
        w.add([Detection("chair", 0.8, (0, 0, 1, 1), position=np.array([2.0, 0.0, 0.5])),
               Detection("sofa", 0.6, (0, 0, 1, 1), position=np.array([1.0, 1.0, 0.4]), instance_id=7)], pose)
    objs = {o.category: o for o in w.fused()}
    assert objs["chair"].count == 3
    assert np.allclose(objs["chair"].position, [1.0, 2.0, 0.5])  # rotated into the episode frame
    assert objs["sofa"].instance_id == 7
    for _ in range(3):
        w.add([], pose)
    assert w.fused() == []
