"""Camera geometry shared by detectors, mappers and planners."""
from __future__ import annotations

import math

import numpy as np

from revolt.types import CameraModel


def depth_to_base_points(
    depth: np.ndarray, camera: CameraModel, pitch_rad: float = 0.0, stride: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Back-project a depth image into the agent's base frame.

    A pixel ``(u, v)`` with depth ``d`` (camera-frame ``z``) is the camera point
    ``(d (u - cx) / fx, d (v - cy) / fy, d)``; with the camera pitched up by
    ``pitch_rad`` at height ``h`` its base-frame point is

    .. math::
        x = d\\cos\\theta + y_c\\sin\\theta,\\quad y = -x_c,\\quad
        z = h + d\\sin\\theta - y_c\\cos\\theta

    Args:
        depth: ``(H, W)`` metres; invalid pixels (0, or at/over the maximum range) are dropped.
        camera: the camera model.
        pitch_rad: camera pitch, positive looking up, radians.
        stride: keep every ``stride``-th pixel in each direction.

    Returns:
        ``(points, valid)``: ``(N, 3)`` float32 base-frame points (x forward, y left,
        z up, metres) and the ``(H', W')`` boolean mask of the pixels they came from.
    """
    k = camera.intrinsics
    d = np.asarray(depth, dtype=np.float32)[::stride, ::stride]
    vs, us = np.mgrid[0 : depth.shape[0] : stride, 0 : depth.shape[1] : stride]
    valid = (d > max(camera.min_depth_m * 0.999, 1e-6)) & (d < camera.max_depth_m * 0.999)
    dv = d[valid]
    xc = (us[valid] - k.cx) / k.fx * dv  # right
    yc = (vs[valid] - k.cy) / k.fy * dv  # down
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    fwd = dv * c - (-yc) * s
    up = dv * s + (-yc) * c
    pts = np.stack([fwd, -xc, camera.height_m + up], axis=-1).astype(np.float32)
    return pts, valid
