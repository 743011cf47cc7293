"""Frontier-value contract (component kind ``value``): how promising the unexplored space beyond a
frontier is, and what reaching the target there would cost.

The frontier exploration strategy (``agent=frontier`` and the agents built on it,
:mod:`revolt.agents.exploration`) asks the agent's value, when it has one (``value=``, docs/values.md),
for :math:`P_f \\in [0, 1]`, the probability that the target lies in the unexplored space beyond
frontier :math:`f`, and optionally for :math:`C_f`, the expected extra path (metres) to reach it
from the frontier. The frontier cost becomes

.. math::
    J'(f) = J(f) + w\\,(1 - P_f) + w_c\\, C_f

(``w`` = the agent's ``value_weight_m``, :math:`w_c` = its ``value_cost_weight``; the last term only
where :meth:`FrontierValueProvider.expected_cost_m` gives an estimate). Without a value :math:`J` is
unchanged. ``agent=revolt`` gives every black ghost the :math:`P_f` of its own frontier as its ω.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from revolt.types import AgentContext, Pose2D


class FrontierValueProvider(ABC):
    """``P_f`` (and optionally ``C_f``) for the frontiers of the agent's occupancy grid.

    The agent hands over its navigation core once, at construction (:meth:`bind`); the provider
    reads what it needs from it lazily (``core.objects``: the remembered detections with
    ``category`` and ``position``; ``core.grid``: the occupancy grid). Then the agent calls
    :meth:`reset` at every episode, :meth:`observe` every step with its episode-frame pose, and
    :meth:`value` (and :meth:`expected_cost_m`) whenever it re-chooses a frontier.
    """

    #: Providers that read the simulator's ground truth (the ceiling values) set this: an agent
    #: built with one gets ``AgentContext.oracle`` (and no other agent does; docs/agents.md).
    uses_oracle: bool = False
    #: the navigation core (:class:`revolt.agents.navigation.NavigationCore`) after :meth:`bind`
    core: Any = None

    def bind(self, core: Any) -> None:
        """The agent's navigation core, handed over once when the agent is built."""
        self.core = core

    def reset(self, context: AgentContext) -> None:
        """Start an episode (the target category is ``context.target``)."""
        self.context = context

    def seed(self, seed: int) -> None:
        """Reseed any random choice (default: nothing to seed)."""

    def observe(self, pose: Pose2D) -> None:
        """The agent's episode-frame pose this step (default: ignored)."""

    @abstractmethod
    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        """``(N,)`` float array of :math:`P_f` in ``[0, 1]``.

        Args:
            points_xy: ``(N, 2)`` float array, the frontiers' goal cells (episode frame, metres).
            directions_xy: ``(N, 2)`` float array, each frontier's unit vector from the free
                side into the unknown (zero where the cluster has no direction).
        """

    def expected_cost_m(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray | None:
        """``(N,)`` float array of :math:`C_f \\ge 0`, the expected extra path (metres) from each
        frontier to the target beyond it, or ``None``: no estimate (the default)."""
        return None
