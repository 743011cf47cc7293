"""Helpers for the reasoner tests: a small table-based Prior and local-graph builders."""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from revolt.core import Prior
from revolt.planners.graph_types import Clique, Ghost, LocalGraph, ObservedObject


class TablePrior(Prior):
    """A real Prior from lookup tables; counts its calls.

    ``objects_value`` looks up the sorted category tuple (default: the mean of the object
    values); ``rollout_value`` looks up the last region's sorted categories (default
    ``rollout_default``).
    """

    def __init__(self, objects: dict[str, float], sets: dict[tuple[str, ...], float] | None = None,
                 rollouts: dict[tuple[str, ...], float] | None = None, rollout_default: float = 0.4,
                 target: str = "toilet") -> None:
        self.table = dict(objects)
        self.sets = {tuple(sorted(k)): v for k, v in (sets or {}).items()}
        self.rollouts = {tuple(sorted(k)): v for k, v in (rollouts or {}).items()}
        self.rollout_default = rollout_default
        self.categories = sorted(set(objects) | {target})
        self.region_labels = ["bathroom", "kitchen"]
        self.calls: list[tuple] = []

    def object_value(self, category: str, target: str) -> float:
        self.check_target(target)
        self.calls.append(("object", category))
        return self.table[category]

    def objects_value(self, categories: Sequence[str], target: str) -> float:
        self.check_target(target)
        key = tuple(sorted(categories))
        assert key, "the graph never asks for the value of an empty object set"
        self.calls.append(("objects", key))
        if key in self.sets:
            return self.sets[key]
        return float(np.mean([self.table[c] for c in key]))

    def region_distribution(self, categories: Sequence[str]) -> dict[str, float]:
        return {"bathroom": 0.5, "kitchen": 0.5}

    def next_region_distribution(self, observed: Sequence[Sequence[str]]) -> dict[str, float]:
        return {"bathroom": 0.5, "kitchen": 0.5}

    def rollout_value(self, observed: Sequence[Sequence[str]], target: str) -> float:
        self.check_target(target)
        key = tuple(sorted(observed[-1])) if observed else ()
        self.calls.append(("rollout", tuple(tuple(r) for r in observed)))
        return self.rollouts.get(key, self.rollout_default)


def square(cx: float, cy: float, h: float = 0.3) -> np.ndarray:
    """A counter-clockwise square hull around ``(cx, cy)``."""
    return np.array([[cx - h, cy - h], [cx + h, cy - h], [cx + h, cy + h], [cx - h, cy + h]])


def clique(cx: float, cy: float, *objects: tuple[str, float, float], h: float = 0.3) -> Clique:
    objs = [ObservedObject(category=c, position=np.array([x, y, 0.5])) for c, x, y in objects]
    return Clique(id=0, hull=square(cx, cy, h), centroid=np.array([cx, cy]), objects=objs, n_points=50)


def local_graph(vertices: Sequence[Sequence[float]], edges: Sequence[Sequence[int]] = (),
                cliques: Sequence[Clique] = (), ghosts: Sequence[tuple] = (), step: int = 0) -> LocalGraph:
    """``ghosts``: ``(x, y, vertex_index, dx, dy)`` tuples."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
    return LocalGraph(
        vertices=v, clearance=np.full(len(v), 0.4),
        edges=np.asarray(edges, dtype=np.int64).reshape(-1, 2),
        cliques=list(cliques),
        ghosts=[Ghost(position=np.array([x, y], dtype=np.float64), vertex=k,
                      direction=np.array([dx, dy], dtype=np.float64))
                for x, y, k, dx, dy in ghosts],
        step=step,
    )
