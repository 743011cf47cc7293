"""Episode videos: RGB, depth and the top-down map side by side (GIF or MP4 via imageio).

GIF needs nothing beyond imageio + Pillow. MP4 needs an ffmpeg backend for imageio
(``pip install imageio-ffmpeg``, or PyAV); without one, writing ``.mp4`` raises an
``ImportError`` with that hint.
"""
from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from revolt.types import Pose2D
from revolt.viz.trajectory import TopDownCanvas, goal_footprints


def depth_panel(depth: np.ndarray | None, max_depth_m: float | None = None) -> np.ndarray | None:
    """A depth image (metres; 0 = invalid) as an RGB picture: near = bright, far = dark, invalid black."""
    if depth is None:
        return None
    d = np.asarray(depth, dtype=np.float32).squeeze()
    top = float(max_depth_m or (d.max() if d.size and d.max() > 0 else 1.0))
    g = np.clip(d / max(top, 1e-6), 0.0, 1.0)
    img = cv2.applyColorMap((255 * (1.0 - g)).astype(np.uint8), cv2.COLORMAP_INFERNO)[..., ::-1]
    img[d <= 0] = 0
    return np.ascontiguousarray(img)


def _fit_height(img: np.ndarray, h: int) -> np.ndarray:
    if img.shape[0] == h:
        return img
    w = max(1, int(round(img.shape[1] * h / img.shape[0])))
    return cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)


def compose_frame(rgb: np.ndarray | None, depth: np.ndarray | None, topdown: np.ndarray, height: int | None = None,
                  max_depth_m: float | None = None) -> np.ndarray:
    """``[RGB | depth | top-down]`` at one height (the RGB's, else the top-down's); even sizes for codecs."""
    panels = [p for p in (None if rgb is None else np.asarray(rgb)[..., :3].astype(np.uint8),
                          depth_panel(depth, max_depth_m)) if p is not None]
    h = int(height or (panels[0].shape[0] if panels else topdown.shape[0]))
    h = max(16, h + (h % 2))
    row = np.concatenate([_fit_height(p, h) for p in panels + [topdown]], axis=1)
    if row.shape[1] % 2:
        row = np.pad(row, ((0, 0), (0, 1), (0, 0)))
    return np.ascontiguousarray(row)


def _check_mp4_backend() -> None:
    if importlib.util.find_spec("imageio_ffmpeg") is None and importlib.util.find_spec("av") is None:
        raise ImportError("writing MP4 needs an ffmpeg backend for imageio: pip install imageio-ffmpeg "
                          "(or set eval.video_format=gif)")


def write_video(path: str | Path, frames: Sequence[np.ndarray], fps: float = 8.0) -> Path:
    """Write RGB frames as ``.gif`` or ``.mp4`` (by the path's suffix)."""
    import imageio.v3 as iio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not frames:
        raise ValueError(f"{path}: no frames to write")
    stack = np.stack([np.asarray(f, dtype=np.uint8) for f in frames])
    suffix = path.suffix.lower()
    if suffix == ".gif":
        iio.imwrite(path, stack, duration=int(round(1000.0 / fps)), loop=0)
    elif suffix == ".mp4":
        _check_mp4_backend()
        if importlib.util.find_spec("imageio_ffmpeg") is not None:
            iio.imwrite(path, stack, plugin="FFMPEG", fps=fps)
        else:
            iio.imwrite(path, stack, plugin="pyav", fps=fps, codec="libx264")
    else:
        raise ValueError(f"{path}: unknown video suffix {suffix!r}; expected .gif or .mp4")
    return path


def write_episode_video(path: str | Path, frames: Sequence[dict[str, Any]], *, house: Any, episode: Any,
                        frame_pose: Pose2D | None = None, resolution_m: float = 0.05, fps: float = 8.0,
                        max_depth_m: float | None = None) -> Path:
    """One episode's video.

    Args:
        path: ``*.gif`` or ``*.mp4``.
        frames: per step ``{"rgb", "depth", "pose": (x, y, yaw) world, "graph": optional}``
            (the runner records them).
        house, episode: for the top-down panel (goals, boundary).
        frame_pose: world pose of the episode frame the graphs are in (default: episode start).
        resolution_m: map resolution, metres per pixel.
        fps: frames per second.
        max_depth_m: depth colour scale (default: each frame's maximum).

    Returns:
        The written path.
    """
    if frame_pose is None:
        frame_pose = Pose2D(float(episode.start_position[0]), float(episode.start_position[1]), float(episode.start_yaw))
    canvas = TopDownCanvas(house, goal_footprints(house, episode), 1.0, resolution_m, min_size_px=320)
    if max_depth_m is None:
        valid = [float(np.max(f["depth"])) for f in frames if f.get("depth") is not None]
        max_depth_m = max(valid) if valid else None
    poses = np.array([f["pose"] for f in frames], dtype=np.float64).reshape(-1, 3)
    out = []
    for t, f in enumerate(frames):
        top = canvas.draw(poses[: t + 1], f.get("graph"), frame_pose)
        out.append(compose_frame(f.get("rgb"), f.get("depth"), top, max_depth_m=max_depth_m))
    return write_video(path, out, fps)
