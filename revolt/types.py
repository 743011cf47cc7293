"""Plain data types shared by every component kind.

Frames and units (used everywhere in the project):

* **World / house frame**: metres, right-handed, ``x`` east, ``y`` north, ``z`` up;
  floor at ``z = 0``. Houses, episodes and the simulator's oracle API use it.
  (Habitat's frame is y-up; :mod:`revolt.scenes.episodes` converts:
  ``ours = (x_h, -z_h, y_h)`` and ``yaw = theta_h + pi/2``.)
* **Episode (start) frame**: the frame of the agent's birth pose, ``x`` forward,
  ``y`` left, ``z`` up. GPS and compass are given in it; agents only ever know this frame.
* **Base frame**: the agent's current pose, ``x`` forward, ``y`` left, ``z`` up
  from the floor. Sub-goals handed to controllers are ``(x, y)`` in this frame.
* **Camera frame** (OpenCV): ``x`` right, ``y`` down, ``z`` forward (optical axis).
  Depth images hold the camera-frame ``z`` in metres (not the ray length), as habitat's.
* Yaw: radians, counter-clockwise from ``x``, wrapped to ``(-pi, pi]``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np

#: Observation dictionary: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres
#: (0 = invalid / closer than the minimum range; the maximum range means "nothing
#: within range"), ``semantic`` (H, W) int32 instance ids (0 = no object: walls,
#: floor, ceiling), ``gps`` (2,) float32 position in the episode frame, ``compass`` (1,)
#: float32 heading in the episode frame.
Observations = dict[str, np.ndarray]

#: The 21 Matterport3D ObjectNav target categories (habitat's mp3d ObjectNav order).
OBJECTNAV_CATEGORIES: tuple[str, ...] = (
    "chair", "table", "picture", "cabinet", "cushion", "sofa", "bed", "chest_of_drawers",
    "plant", "sink", "toilet", "stool", "towel", "tv_monitor", "shower", "bathtub",
    "counter", "fireplace", "gym_equipment", "seating", "clothes",
)

#: The paper's "small" mode targets (as SemExp).
SMALL_CATEGORIES: tuple[str, ...] = ("chair", "sofa", "plant", "bed", "toilet", "tv_monitor")


class Action(IntEnum):
    """Discrete actions, in habitat ObjectNav's order."""

    STOP = 0
    MOVE_FORWARD = 1
    TURN_LEFT = 2
    TURN_RIGHT = 3
    LOOK_UP = 4
    LOOK_DOWN = 5


def wrap_angle(a: float) -> float:
    """Wrap an angle in radians to ``(-pi, pi]``."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position in metres and yaw in radians."""

    x: float
    y: float
    yaw: float

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y], dtype=np.float64)

    def to_local(self, pts: np.ndarray) -> np.ndarray:
        """Points ``(..., 2)`` in this pose's parent frame → this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(pts, dtype=np.float64) - self.xy
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], -1)

    def to_parent(self, pts: np.ndarray) -> np.ndarray:
        """Points ``(..., 2)`` in this pose's frame → the parent frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        p = np.asarray(pts, dtype=np.float64)
        return np.stack([c * p[..., 0] - s * p[..., 1] + self.x, s * p[..., 0] + c * p[..., 1] + self.y], -1)

    def compose(self, other: "Pose2D") -> "Pose2D":
        """``self ∘ other``: ``other`` is expressed in this pose's frame."""
        x, y = self.to_parent(np.array([other.x, other.y]))
        return Pose2D(float(x), float(y), wrap_angle(self.yaw + other.yaw))

    @staticmethod
    def from_gps_compass(obs: Observations) -> "Pose2D":
        """The agent's pose in the episode frame, from its GPS + compass sensors."""
        g = obs["gps"]
        return Pose2D(float(g[0]), float(g[1]), float(np.asarray(obs["compass"]).reshape(-1)[0]))


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a camera with square pixels.

    Args:
        width: image width in pixels.
        height: image height in pixels.
        hfov_deg: horizontal field of view in degrees.
    """

    width: int
    height: int
    hfov_deg: float

    @property
    def fx(self) -> float:
        return (self.width / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def fy(self) -> float:
        return self.fx

    @property
    def cx(self) -> float:
        return (self.width - 1) / 2.0

    @property
    def cy(self) -> float:
        return (self.height - 1) / 2.0

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1]], dtype=np.float64)


@dataclass(frozen=True)
class CameraModel:
    """Where the camera sits on the agent and how it sees.

    Args:
        intrinsics: pinhole intrinsics.
        height_m: camera height above the floor, metres (habitat ObjectNav: 0.88).
        min_depth_m: depth sensor minimum range, metres.
        max_depth_m: depth sensor maximum range, metres.
    """

    intrinsics: CameraIntrinsics
    height_m: float = 0.88
    min_depth_m: float = 0.5
    max_depth_m: float = 5.0


@dataclass
class Detection:
    """One detected object in one frame.

    Args:
        category: category name (one of the prior's vocabulary).
        score: confidence in ``[0, 1]``.
        box: ``(x0, y0, x1, y1)`` pixel box, inclusive-exclusive.
        mask: optional ``(H, W)`` boolean mask.
        position: optional ``(3,)`` object centre in the **base frame** (metres),
            from depth; ``None`` where depth gave no valid point.
        nearest: optional ``(3,)`` base-frame point of the object's depth points
            nearest to the agent in the floor plane (for "am I close enough to stop").
        instance_id: the simulator's instance id where the detector knows it (the
            semantic detector), else -1.
    """

    category: str
    score: float
    box: tuple[int, int, int, int]
    mask: np.ndarray | None = None
    position: np.ndarray | None = None
    nearest: np.ndarray | None = None
    instance_id: int = -1


@dataclass
class ActionSpec:
    """What the discrete actions do (habitat ObjectNav challenge values)."""

    forward_step_m: float = 0.25
    turn_deg: float = 30.0
    tilt_deg: float = 30.0


@dataclass
class AgentContext:
    """What an agent is told at the start of an episode.

    Only what a real robot would know: the target category, its own camera and body,
    its action spec, and the semantic sensor's id → category table. ``oracle`` is set
    only for the oracle baselines (``agent=oracle``, ``controller=oracle``), which are
    allowed the simulator's shortest paths; agents under evaluation must not use it.
    """

    target: str
    camera: CameraModel
    action_spec: ActionSpec = field(default_factory=ActionSpec)
    agent_radius_m: float = 0.18
    success_distance_m: float = 0.1
    max_steps: int = 500
    semantic_labels: dict[int, str] = field(default_factory=dict)
    episode_id: str = ""
    scene_id: str = ""
    oracle: Any = None  # a revolt.core.Simulator; only for oracle components
