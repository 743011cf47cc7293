"""Reasoner contract: pick the next semantic sub-goal node of the topological graph."""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np


class Reasoner(ABC):
    """Chooses which node of the agent's topological graph to go to next (paper §III-D).

    ``graph`` is a :class:`revolt.reasoners.graph.TopoGraph`; ``prior`` a
    :class:`revolt.core.Prior` that gives ω.
    """

    def reset(self, target: str, prior: Any) -> None:
        """Start an episode."""
        self.target = target
        self.prior = prior

    @abstractmethod
    def select(self, graph: Any, position_xy: np.ndarray) -> int | None:
        """The id of the node to explore next, or ``None`` when nothing is left."""
