"""``agent=semantic_frontier``: the frontier agent with the prior's per-frontier value (issue 15, item 4).

The simple value-map-on-frontiers design of SemExp / VLFM-style explorers, the rival that tells
what ReVoLT's topological graph and bandit add beyond a semantic value on frontiers: the
:class:`~revolt.agents.frontier.FrontierAgent` (navigation core + frontier strategy, no
topological graph, no UCT, no Voronoi) whose frontier cost is

.. math::
    J'(f) = J(f) + w\\,(1 - P_f), \\qquad P_f = \\sum_l p(l \\mid E_f)\\, p(t \\mid l)

(``w`` = ``value_weight_m``), :math:`P_f` by default (``value: null``) from ``value=prior``
(:class:`revolt.values.prior.PriorFrontierValue` of the relation ``prior`` group: the objects this
agent has detected around and beyond the frontier, whether it is a door gap on its occupancy
grid; docs/reasoner.md, "Per-frontier value"). It uses only its own sensors (no
``AgentContext.oracle``). ``value=head`` replaces that :math:`P_f` by the trained frontier-value
head's (:class:`revolt.values.head.HeadFrontierValue`; docs/priors.md).
"""
from __future__ import annotations

from revolt.agents.frontier import FrontierAgent
from revolt.registries import AGENTS


@AGENTS.register("semantic_frontier")
class SemanticFrontierAgent(FrontierAgent):
    """``agent=semantic_frontier`` (module docstring): the frontier agent with ``value=prior`` by
    default; every key is :class:`~revolt.agents.frontier.FrontierAgent`'s."""

    name = "semantic_frontier"
    default_value = "prior"
