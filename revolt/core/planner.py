"""Planner contract: the intermediate level between semantic nodes and metric sub-goals."""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

import numpy as np

from revolt.types import AgentContext, Detection, Observations, Pose2D


class Planner(ABC):
    """Builds a local graph from recent sensing (paper §III-E) and turns a chosen node or
    position into a sub-goal relative to the robot.

    All positions are in the episode frame (see :mod:`revolt.types`).
    """

    def reset(self, context: AgentContext) -> None:
        self.context = context

    @abstractmethod
    def update(
        self, obs: Observations, pose: Pose2D, detections: Sequence[Detection], pitch_rad: float = 0.0
    ) -> Any:
        """Integrate one frame; return the current local graph."""

    def subgoal(self, target_xy: np.ndarray, pose: Pose2D) -> np.ndarray:
        """``(x, y)`` of an episode-frame point in the robot's base frame (metres)."""
        return pose.to_local(np.asarray(target_xy, dtype=np.float64))
