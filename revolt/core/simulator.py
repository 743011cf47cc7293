"""Simulator contract: an ObjectNav world the evaluation runner drives."""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from revolt.types import ActionSpec, CameraModel, Observations, Pose2D

if TYPE_CHECKING:
    from revolt.scenes.episodes import Episode


class Simulator(ABC):
    """One ObjectNav world: loads a house for an episode, steps discrete actions.

    Agents never see this object (except the oracle baselines through
    ``AgentContext.oracle``): the runner calls :meth:`reset`/:meth:`step` and hands
    the observations on. The ``oracle_*``/``geodesic`` methods are the simulator's
    ground truth, used for metrics and by oracle components only.
    """

    #: The camera every observation comes from.
    camera: CameraModel
    #: What the discrete actions do.
    action_spec: ActionSpec
    #: Agent body radius, metres.
    agent_radius_m: float = 0.18

    @abstractmethod
    def reset(self, episode: "Episode") -> Observations:
        """Load the episode's house (if not loaded), place the agent, return the first frame."""

    @abstractmethod
    def step(self, action: int) -> Observations:
        """Apply one :class:`revolt.types.Action`; return the new frame."""

    @property
    @abstractmethod
    def semantic_labels(self) -> dict[int, str]:
        """Instance id → category of the current house's semantic sensor."""

    @abstractmethod
    def agent_pose(self) -> Pose2D:
        """Ground-truth agent pose in the world frame (oracle/metrics only)."""

    @abstractmethod
    def geodesic_distance(self, start_xy: Sequence[float], targets_xy: np.ndarray) -> float:
        """Shortest navigable path length from ``start_xy`` to the nearest of ``targets_xy``
        (``(K, 2)`` world metres); ``inf`` where none is reachable (oracle/metrics only)."""

    @abstractmethod
    def shortest_path(self, start_xy: Sequence[float], targets_xy: np.ndarray) -> np.ndarray:
        """``(N, 2)`` world way-points of a shortest path to the nearest target (oracle only)."""

    def episode_metrics(self) -> dict[str, float]:
        """Simulator-computed metrics for the finished episode, if the backend has its own
        (habitat does); the runner records them beside its own. Default: none."""
        return {}

    def close(self) -> None:
        """Release resources."""
