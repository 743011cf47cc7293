"""Node types, nodes, tree statistics and the geometry helpers of the topological graph."""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from revolt.geometry import convex_hull, points_in_convex_polygon
from revolt.types import Pose2D

log = logging.getLogger(__name__)


class NodeType(str, Enum):
    """The layers of the topological graph."""

    VERTEX = "vertex"
    CLIQUE = "clique"
    OBJECT = "object"
    BLACK_GHOST = "black_ghost"
    GREY_GHOST = "grey_ghost"


#: Node types that are sub-goal candidates at the vertex/clique level.
LEVEL1_TYPES: tuple[NodeType, ...] = (NodeType.VERTEX, NodeType.CLIQUE, NodeType.BLACK_GHOST)


@dataclass(eq=False)
class Node:
    """One node of the topological graph (treat as read-only outside :class:`TopoGraph`).

    Args:
        id: unique within the graph, never reused.
        type: its layer.
        position: ``(2,)`` episode-frame metres (clique: hull centroid; grey ghost: the
            midpoint of its two vertices).
        parent: tree parent id, ``-1`` for the root and for grey ghosts.
        children: tree children ids.
        n: arrivals at this node (``n_i``).
        absorbed: arrivals at removed (explored) black-ghost children; counted in ``N``.
        failures: times the agent reported it could not reach the node.
        first_step, last_step: steps at which it was first and last observed.
        count: observations fused into it.
        category, score, height_m, instance_id: objects only (``height_m`` is the z of
            the object's centre).
        hull: ``(K, 2)`` counter-clockwise convex hull (cliques).
        n_points: obstacle points of the cluster, largest seen (cliques).
        governors: vertices governing this clique.
        governed: the cliques this vertex governs (vertices).
        clearance_m: distance to the nearest obstacle (vertices).
        direction: ``(2,)`` unit vector into the unknown (black ghosts).
        ends: the two vertex ids, smaller first (grey ghosts).
        offset: ``(2,)`` measured position of ``ends[1]`` relative to ``ends[0]`` (grey ghosts).
    """

    id: int
    type: NodeType
    position: np.ndarray
    parent: int = -1
    children: list[int] = field(default_factory=list)
    n: int = 0
    absorbed: int = 0
    failures: int = 0
    first_step: int = 0
    last_step: int = 0
    count: int = 1
    category: str = ""
    score: float = 0.0
    height_m: float = 0.0
    instance_id: int = -1
    hull: np.ndarray | None = None
    n_points: int = 0
    governors: set[int] = field(default_factory=set)
    governed: tuple[int, ...] = ()
    clearance_m: float = 0.0
    direction: np.ndarray | None = None
    ends: tuple[int, int] = (-1, -1)
    offset: np.ndarray | None = None
    misses: int = 0  # black ghosts: updates it went unreported inside the planner's window
    gov_xy: np.ndarray | None = None  # vertices/cliques: position at the last governance pass

    @property
    def objects(self) -> list[int]:
        """A clique's object ids (its tree children)."""
        return list(self.children) if self.type is NodeType.CLIQUE else []


#: Integer codes of the node types in :class:`TreeStats` (``type_code``).
TYPE_CODE: dict[NodeType, int] = {t: k for k, t in enumerate(NodeType)}


@dataclass
class TreeStats:
    """Per-node arrays over every tree node, from :meth:`TopoGraph.tree_stats`.

    Row ``k`` is node ``ids[k]`` (depth-first pre-order from the root; ``index`` maps an id
    to its row). For node ``i`` with closed subtree ``T(i) = {i} ∪ desc(i)``:
    ``value_sum = Σ_{j∈T(i), ω_j known} ω_j``, ``evidence = |{j ∈ T(i): ω_j known}|``,
    ``arrivals = N_i = Σ_{j∈T(i)} n_j`` (plus arrivals at removed ghosts), ``own_value = ω_i``
    (NaN where unknown), ``n = n_i``, ``failures``, ``type_code`` (:data:`TYPE_CODE`),
    ``xy`` the ``(K, 2)`` positions.
    """

    index: dict[int, int]
    ids: np.ndarray
    value_sum: np.ndarray
    evidence: np.ndarray
    arrivals: np.ndarray
    own_value: np.ndarray
    n: np.ndarray
    failures: np.ndarray
    type_code: np.ndarray
    xy: np.ndarray

    @property
    def order(self) -> list[int]:
        return self.ids.tolist()


def _pose_xy_yaw(pose: Any) -> tuple[np.ndarray, float | None]:
    if isinstance(pose, Pose2D):
        return pose.xy, float(pose.yaw)
    a = np.asarray(pose, dtype=np.float64).reshape(-1)
    if a.size < 2 or not np.all(np.isfinite(a[:2])):
        raise ValueError(f"TopoGraph.update: pose must be a Pose2D or (x, y[, yaw]) in metres; got {pose!r}")
    return a[:2].copy(), (float(a[2]) if a.size > 2 and np.isfinite(a[2]) else None)


def _sqdist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Squared distances ``(len(A), len(B))`` between two point sets ``(*, 2)``."""
    return (A[:, None, 0] - B[None, :, 0]) ** 2 + (A[:, None, 1] - B[None, :, 1]) ** 2


def _ccw_hull(points: np.ndarray) -> np.ndarray | None:
    """Counter-clockwise convex hull of ``(M, 2)`` points (:func:`revolt.geometry.convex_hull`);
    ``None`` if degenerate (fewer than 3 hull vertices)."""
    hull = convex_hull(points)
    return hull if len(hull) >= 3 else None


def _inside_convex(hull: np.ndarray | None, pts: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Which of ``pts (M, 2)`` lie inside the convex polygon ``hull (K, 2)`` (grown by ``margin``);
    :func:`revolt.geometry.points_in_convex_polygon`."""
    return points_in_convex_polygon(hull, pts, margin)
