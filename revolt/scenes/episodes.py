"""ObjectNav episodes (habitat-lab's ObjectNav json.gz format on disk).

The in-memory :class:`Episode` uses the world frame of :mod:`revolt.types`; the
habitat conversion lives here: ``ours = (x_h, -z_h, y_h)``, ``yaw = theta_h + pi/2``
(habitat agents face ``-z`` at identity rotation, a rotation ``theta_h`` about ``+y``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class ObjectGoal:
    """One goal object and its view points.

    Args:
        object_id: the house object id (= semantic instance id).
        category: its category.
        position: ``(3,)`` object centre, world metres.
        view_points: ``(K, 2)`` navigable world positions within 1.0 m of the object
            from which it is visible (floor-level ``x, y``).
    """

    object_id: int
    category: str
    position: np.ndarray
    view_points: np.ndarray


@dataclass
class Episode:
    """One ObjectNav episode.

    Args:
        episode_id: unique within its file.
        scene_id: the house: for ``prochouse`` a house JSON path relative to the
            episode file's folder (or absolute); for habitat a scene path.
        start_position: ``(3,)`` world metres (z = floor height).
        start_yaw: radians, world frame.
        object_category: the target category.
        goals: every object of that category in the house, with view points.
        geodesic_distance: start → nearest view point, metres.
    """

    episode_id: str
    scene_id: str
    start_position: np.ndarray
    start_yaw: float
    object_category: str
    goals: list[ObjectGoal]
    geodesic_distance: float = float("nan")
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def view_points(self) -> np.ndarray:
        """All goals' view points, ``(K, 2)``."""
        pts = [g.view_points for g in self.goals if len(g.view_points)]
        return np.concatenate(pts, 0) if pts else np.zeros((0, 2))
