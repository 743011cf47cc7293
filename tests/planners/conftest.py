"""Synthetic depth: exact ray casting of axis-aligned boxes over a floor (no simulator)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.types import CameraIntrinsics, CameraModel, Pose2D


def make_camera(width: int = 160, height: int = 120, hfov_deg: float = 79.0) -> CameraModel:
    return CameraModel(CameraIntrinsics(width, height, hfov_deg), height_m=0.88, min_depth_m=0.5, max_depth_m=5.0)


def render_depth(camera: CameraModel, pose: Pose2D, boxes, pitch_rad: float = 0.0) -> np.ndarray:
    """Depth (camera-frame z, metres) of boxes ``(xmin, ymin, zmin, xmax, ymax, zmax)`` and the floor
    seen from ``pose`` (episode frame); 0 below the minimum range, the maximum where nothing is hit."""
    k = camera.intrinsics
    vs, us = np.mgrid[0 : k.height, 0 : k.width].astype(np.float64)
    xc, yc = (us - k.cx) / k.fx, (vs - k.cy) / k.fy
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    fwd, up, left = c + yc * s, s - yc * c, -xc  # base-frame ray per unit of camera z
    cy, sy = math.cos(pose.yaw), math.sin(pose.yaw)
    ray = np.stack([fwd * cy - left * sy, fwd * sy + left * cy, up], -1)
    o = np.array([pose.x, pose.y, camera.height_m])
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ray[..., 2] < 0, -o[2] / ray[..., 2], np.inf)
        for b in boxes:
            t1 = (np.array(b[:3]) - o) / ray
            t2 = (np.array(b[3:]) - o) / ray
            tmin = np.nanmax(np.minimum(t1, t2), -1)
            tmax = np.nanmin(np.maximum(t1, t2), -1)
            hit = (tmax >= tmin) & (tmin > 0)
            t = np.where(hit, np.minimum(t, tmin), t)
    d = np.where(np.isfinite(t), t, camera.max_depth_m)
    d = np.minimum(d, camera.max_depth_m)
    return np.where(d < camera.min_depth_m, 0.0, d).astype(np.float32)


@pytest.fixture
def camera() -> CameraModel:
    return make_camera()


@pytest.fixture
def render():
    return render_depth
