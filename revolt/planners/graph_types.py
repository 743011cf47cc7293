"""The local graph a planner hands to the reasoner (paper §III-E, Fig. 4 and 6).

All positions are episode-frame metres (see :mod:`revolt.types`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class ObservedObject:
    """A detected object attached to a clique.

    Args:
        category: detected category.
        position: ``(3,)`` episode-frame centre (metres; z above the floor).
        score: detector confidence.
        instance_id: simulator instance id if the detector knows it, else -1.
        count: how many detections were fused into it.
    """

    category: str
    position: np.ndarray
    score: float = 1.0
    instance_id: int = -1
    count: int = 1


@dataclass
class Clique:
    """A cluster of obstacle points (DBSCAN) and the objects inside its convex hull.

    Args:
        id: index within this local graph.
        hull: ``(K, 2)`` convex hull polygon, counter-clockwise.
        centroid: ``(2,)`` mean of the cluster's points.
        objects: detected objects inside the hull (or within a margin of it).
        n_points: number of obstacle points in the cluster.
        points: optional ``(n_points, 2)`` the cluster's obstacle points.
    """

    id: int
    hull: np.ndarray
    centroid: np.ndarray
    objects: list[ObservedObject] = field(default_factory=list)
    n_points: int = 0
    points: np.ndarray | None = None


@dataclass
class Ghost:
    """An unexplored direction: a navigable edge that leaves the observed area (black ghost).

    Args:
        position: ``(2,)`` where the observed area ends along that direction.
        vertex: index of the vertex it leaves from (-1 if none).
        direction: ``(2,)`` unit vector pointing into the unknown.
    """

    position: np.ndarray
    vertex: int = -1
    direction: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass
class LocalGraph:
    """The planner's graph over the current window.

    Args:
        vertices: ``(N, 2)`` navigable positions (Voronoi vertices / grid cells).
        clearance: ``(N,)`` distance to the nearest obstacle point, metres.
        edges: ``(E, 2)`` vertex index pairs.
        cliques: obstacle clusters with their objects.
        ghosts: unexplored candidates.
        step: the step at which it was built.
        objects: every object detected over the planner's window (fused), attached to a
            clique or not (a clique's ``objects`` are a subset).
    """

    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    clearance: np.ndarray = field(default_factory=lambda: np.zeros((0,)))
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    cliques: list[Clique] = field(default_factory=list)
    ghosts: list[Ghost] = field(default_factory=list)
    step: int = 0
    objects: list[ObservedObject] = field(default_factory=list)

    @property
    def empty(self) -> bool:
        return len(self.vertices) == 0 and not self.cliques and not self.ghosts
