"""``agent=semantic_frontier``: the frontier agent with the prior's per-frontier value (issue 15, item 4).

The simple value-map-on-frontiers design of SemExp / VLFM-style explorers, the rival that tells
what ReVoLT's topological graph and bandit add beyond a semantic value on frontiers: the
:class:`~revolt.agents.frontier.FrontierAgent` (navigation core + frontier strategy, no
topological graph, no UCT, no Voronoi) whose frontier cost is

.. math::
    J'(f) = J(f) + w\\,(1 - P_f), \\qquad P_f = \\sum_l p(l \\mid E_f)\\, p(t \\mid l)

(``w`` = ``value_weight_m``), :math:`P_f` from the relation ``prior``
(:class:`revolt.priors.frontier_value.PriorFrontierValue`: the objects this agent has detected
around and beyond the frontier, whether it is a door gap on its occupancy grid; docs/reasoner.md,
"Per-frontier value"). It uses only its own sensors (no ``AgentContext.oracle``).

``value: head`` replaces that :math:`P_f` by the trained frontier-value head's
:math:`P(t \\text{ beyond } f \\mid E_f)` on the same evidence
(:class:`revolt.priors.frontier_head.HeadFrontierValue`, ``head_checkpoint``; docs/priors.md);
the default ``value: prior`` is the behaviour above.
"""
from __future__ import annotations

from typing import Any

import revolt.priors  # noqa: F401  (registers the built-in priors)
from revolt.agents.frontier import FrontierAgent
from revolt.core import FrontierValueProvider
from revolt.errors import ConfigError
from revolt.priors.frontier_value import PriorFrontierValue

VALUES = ("prior", "head")
from revolt.registries import AGENTS, PRIORS


@AGENTS.register("semantic_frontier")
class SemanticFrontierAgent(FrontierAgent):
    """``agent=semantic_frontier`` (module docstring). Every default equals
    ``conf/agent/semantic_frontier.yaml``.

    Args:
        prior: the relation prior's config (``prior`` group: ``revolt`` | ``cooccurrence`` | ``uniform``).
        value_weight_m: ``w``, metres added to the cost of a frontier with :math:`P_f = 0`.
        beyond_radius_m, around_radius_m, door_width_m, open_new_region: the provider's
            (:class:`~revolt.priors.frontier_value.PriorFrontierValue`).
        value: ``prior`` (:class:`~revolt.priors.frontier_value.PriorFrontierValue` of ``prior``) or
            ``head`` (:class:`~revolt.priors.frontier_head.HeadFrontierValue`; ``prior`` and
            ``open_new_region`` unused).
        head_checkpoint: ``value: head``'s checkpoint (``None`` = the shipped one).
        **frontier: every argument of :class:`~revolt.agents.frontier.FrontierAgent`.
    """

    name = "semantic_frontier"

    def __init__(self, prior: dict[str, Any] | None = None, value_weight_m: float = 5.0,
                 beyond_radius_m: float = 3.0, around_radius_m: float = 3.0, door_width_m: float = 1.4,
                 open_new_region: float = 0.3, value: str = "prior", head_checkpoint: str | None = None,
                 **frontier: Any) -> None:
        if value not in VALUES:
            raise ConfigError(f"must be one of {', '.join(VALUES)}", field="agent.value", value=value)
        if not float(value_weight_m) >= 0:
            raise ConfigError("must be >= 0", field="agent.value_weight_m", value=value_weight_m)
        self.value_weight_m = float(value_weight_m)
        self.value = value
        self.value_provider: PriorFrontierValue | Any
        if value == "head":
            from revolt.priors.frontier_head import HeadFrontierValue

            self.prior = None
            self.value_provider = HeadFrontierValue(head_checkpoint, beyond_radius_m, around_radius_m, door_width_m)
        else:
            if not prior:
                raise ConfigError("agent semantic_frontier needs a prior", field="prior", value=prior)
            self.prior = PRIORS.build(dict(prior))
            self.value_provider = PriorFrontierValue(self.prior, beyond_radius_m, around_radius_m, door_width_m,
                                                     open_new_region)
        super().__init__(**frontier)
        self.value_provider.attach(objects=lambda: self.core.objects, grid=lambda: self.core.grid)

    def _provider(self) -> tuple[FrontierValueProvider | None, float]:
        return self.value_provider, self.value_weight_m

    def debug_state(self) -> dict[str, Any]:
        out = super().debug_state()
        out["frontier_values"] = [
            {"around": list(a), "beyond": list(b), "door": d, "p": p} for a, b, d, p in self.value_provider.last]
        return out
