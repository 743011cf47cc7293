"""Built-in frontier values (component kind ``value``, config group ``conf/value/``; docs/values.md).

:class:`revolt.core.FrontierValueProvider` is the contract: ``P(target beyond frontier f)`` and
the expected extra cost to reach it. Importing this package registers the built-ins:

* ``prior`` (:class:`~revolt.values.prior.PriorFrontierValue`): from the relation prior;
* ``head`` (:class:`~revolt.values.head.HeadFrontierValue`): the trained frontier-value head;
* ``scene_graph`` (:class:`~revolt.values.scene_graph.SceneGraphValue`): the scene-graph model
  on the agent's whole partial scene graph (subtree probability and expected extra path);
* ``room_oracle``, ``subtree_oracle``, ``category_oracle`` (:mod:`revolt.values.oracle`): ground
  truth through ``AgentContext.oracle`` (``uses_oracle``), the ceilings.

An agent that takes a value (``agent=frontier``, ``semantic_frontier``, the ceiling agents,
``revolt``) names a ``value`` constructor parameter and gets the ``value`` group's dict;
``value: null`` (nothing chosen) is the agent's own default (its ``default_value``),
``type: none`` no value at all. :func:`build_value` builds one.
"""
from __future__ import annotations

from typing import Any

from revolt.core import FrontierValueProvider
from revolt.registries import VALUES
from revolt.values import head as _head  # noqa: F401  (value=head)
from revolt.values import oracle as _oracle  # noqa: F401  (value=room_oracle | subtree_oracle | category_oracle)
from revolt.values import prior as _prior  # noqa: F401  (value=prior)
from revolt.values import scene_graph as _scene_graph  # noqa: F401  (value=scene_graph)

#: ``value.type`` of "no value" (``conf/value/none.yaml``)
NONE = "none"


def value_type(cfg: dict[str, Any] | None, default: str | None) -> str | None:
    """The value type a config selects: ``cfg["type"]``, the agent's ``default`` when ``cfg`` is
    ``None``; ``None`` for no value."""
    t = default if cfg is None else cfg.get("type", default)
    return None if t in (None, NONE) else str(t)


def build_value(cfg: dict[str, Any] | None, default: str | None = None, **shared: Any) -> FrontierValueProvider | None:
    """The value of the ``value`` group's ``cfg`` (``None``: the agent's ``default`` with its
    constructor defaults; ``type: none``: no value). ``shared`` are passed to a value whose
    constructor names them (``prior``: the ``prior`` group, or a built prior)."""
    t = value_type(cfg, default)
    if t is None:
        return None
    return VALUES.build({**dict(cfg or {}), "type": t}, **shared)


__all__ = ["NONE", "build_value", "value_type"]
