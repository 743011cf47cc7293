"""The ``example_random`` reasoner: a uniformly random candidate node."""
from __future__ import annotations

from typing import Any

import numpy as np

from revolt.core import Reasoner
from revolt.registries import REASONERS


@REASONERS.register("example_random")
class ExampleRandomReasoner(Reasoner):
    """Picks one of the topological graph's vertices, cliques and black ghosts uniformly.

    A deliberately small reasoner written only against the public
    :class:`revolt.reasoners.graph.TopoGraph` API (``ids``), as a template for plugins.

    Args:
        seed: seed of the choice (re-seeded at every episode reset).
    """

    def __init__(self, seed: int = 0) -> None:
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)

    def reset(self, target: str, prior: Any) -> None:
        super().reset(target, prior)
        self.rng = np.random.default_rng(self.seed)

    def select(self, graph: Any, position_xy: np.ndarray) -> int | None:
        candidates = graph.ids("vertex", "clique", "black_ghost")
        if not candidates:
            return None
        return int(candidates[int(self.rng.integers(len(candidates)))])
