"""Reasoner contract: pick the next semantic sub-goal node of the topological graph."""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: ``distance_fn(points)``: ``points`` an ``(k, 2)`` float array of episode-frame positions
#: (metres) → ``(k,)`` path lengths from the agent to them (metres, ``inf`` where the caller's
#: map has no path).
DistanceFn = Callable[[np.ndarray], np.ndarray]


@dataclass
class Decision:
    """What one :meth:`Reasoner.select` chose, and why.

    Args:
        node: the node id to go to (an object inside ``level1`` for object-level picks).
        level1: the vertex, clique or black ghost chosen at the vertex/clique level
            (``node`` itself for reasoners with one level).
        score: the chooser's score of ``level1`` (UCT: its value ``V``; greedy: ω; random:
            ``1 / |C|``); ``nan`` where the pick has no score (a focus pick).
        backtrack: ``level1`` lies outside the subtree of the agent's current vertex
            (the agent turns back: "revolt" reasoning).
        focus: the pick continued the object-level exploration of an earlier clique.
        candidates: how many vertex/clique-level candidates there were.
    """

    node: int
    level1: int
    score: float
    backtrack: bool = False
    focus: bool = False
    candidates: int = 0


class Reasoner(ABC):
    """Chooses which node of the agent's topological graph to go to next (paper §III-D).

    ``graph`` is a :class:`revolt.topograph.TopoGraph` (episode frame, metres);
    ``prior`` a :class:`revolt.core.Prior` that gives ω (``None`` for reasoners that never
    read ω). The agent calls :meth:`reset` at every episode, then :meth:`select` whenever a
    new sub-goal is due; :meth:`seed` before every episode (the runner's per-episode seed).
    """

    def reset(self, target: str, prior: Any, seed: int | None = None) -> None:
        """Start an episode: the target category, the prior giving ω, optionally a new seed."""
        self.target = target
        self.prior = prior
        if seed is not None:
            self.seed(seed)

    def seed(self, seed: int) -> None:
        """Reseed any random choice (default: nothing to seed)."""

    def score(
        self,
        graph: Any,
        node_id: int,
        position_xy: Sequence[float] | np.ndarray,
        *,
        distance_fn: DistanceFn | None = None,
    ) -> float | None:
        """This reasoner's score of one vertex/clique-level node now, on the scale of
        :attr:`Decision.score` (higher is better), with the agent at ``position_xy``
        (``distance_fn`` as in :meth:`select`); ``None`` where the reasoner has no score to
        compare (default). An agent's hysteresis compares it with a new decision's score."""
        return None

    @abstractmethod
    def select(
        self,
        graph: Any,
        position_xy: Sequence[float] | np.ndarray,
        *,
        candidate_types: Sequence[str] | None = None,
        distance_fn: DistanceFn | None = None,
    ) -> Decision | None:
        """The node to explore next, or ``None`` when no candidate is left.

        Args:
            graph: the topological graph.
            position_xy: the agent's ``(2,)`` episode-frame position, metres.
            candidate_types: node types (``vertex``, ``clique``, ``black_ghost``) that may be
                vertex/clique-level candidates for this call; ``None``: the reasoner's own.
            distance_fn: the caller's path lengths (see :data:`DistanceFn`); when given, the
                reasoner's distance term uses it (``geodesic``) instead of its own mode.
        """
