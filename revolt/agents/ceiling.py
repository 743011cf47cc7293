"""Ceiling agents: the frontier agent with a ground-truth value (issue 12; issue 26 item 4).

They answer "how much could knowing where the target is buy the frontier agent?" and bound
what any prior can give. Each is :class:`~revolt.agents.frontier.FrontierAgent` whose default
value (``value: null``) is a ground-truth one of :mod:`revolt.values.oracle`:

* ``agent=room_oracle``: ``value=room_oracle`` (the room a frontier leads into holds the target);
* ``agent=subtree_oracle``: ``value=subtree_oracle`` (the part of the house first reached through
  that room holds it, not crossing the rooms already entered);
* ``agent=category_oracle``: ``value=category_oracle`` (the true ``p(target | room label)``).

They choose the frontier of least :math:`J'(f) = J(f) + w\\,(1 - P_f)` (``w`` = ``value_weight_m``,
metres; :class:`~revolt.agents.exploration.FrontierExploration`). ``agent=frontier value=room_oracle``
is the same agent as ``agent=room_oracle``. Ground truth reaches them only through
``AgentContext.oracle``, which the runner gives because the value declares ``uses_oracle``.
"""
from __future__ import annotations

from revolt.agents.frontier import FrontierAgent
from revolt.registries import AGENTS


@AGENTS.register("room_oracle")
class RoomOracleAgent(FrontierAgent):
    """``agent=room_oracle``: the frontier agent with ``value=room_oracle`` by default
    (module docstring; every key is :class:`~revolt.agents.frontier.FrontierAgent`'s)."""

    name = "room_oracle"
    default_value = "room_oracle"


@AGENTS.register("subtree_oracle")
class SubtreeOracleAgent(FrontierAgent):
    """``agent=subtree_oracle``: the frontier agent with ``value=subtree_oracle`` by default."""

    name = "subtree_oracle"
    default_value = "subtree_oracle"


@AGENTS.register("category_oracle")
class CategoryOracleAgent(FrontierAgent):
    """``agent=category_oracle``: the frontier agent with ``value=category_oracle`` by default
    (its ``table`` from the dataset config: ``conf/value/category_oracle.yaml``)."""

    name = "category_oracle"
    default_value = "category_oracle"
