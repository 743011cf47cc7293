"""Building an agent from a composed config."""
from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from revolt.core import Agent
from revolt.errors import ConfigError
from revolt.registries import AGENTS

#: Component groups an agent may compose; each reaches the agent's constructor as a
#: plain config dict (``{"type": ..., **kwargs}``) under the group's name.
COMPONENT_GROUPS = ("detector", "prior", "reasoner", "planner", "controller", "value")
#: the ``value`` group's files (``value: null`` = an agent's ``default_value``, composed from here)
VALUE_CONF = Path(__file__).resolve().parents[1] / "conf" / "value"


def component_configs(cfg: DictConfig | dict[str, Any]) -> dict[str, dict[str, Any] | None]:
    out: dict[str, dict[str, Any] | None] = {}
    for g in COMPONENT_GROUPS:
        v = cfg.get(g) if isinstance(cfg, (DictConfig, dict)) else None
        out[g] = OmegaConf.to_container(v, resolve=True) if isinstance(v, DictConfig) else v  # type: ignore[assignment]
    return out


def agent_parameters(cls: type) -> set[str]:
    """The keyword parameters ``cls(...)`` accepts: its ``__init__``'s, and where that forwards
    ``**kwargs`` to a base class, the base's too (up the MRO)."""
    names: set[str] = set()
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters.values()
        names |= {p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name != "self"}
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    return names


def agent_groups(agent_type: str) -> tuple[str, ...]:
    """The component groups the registered agent ``agent_type``'s constructor names."""
    params = agent_parameters(AGENTS.get(agent_type))
    return tuple(g for g in COMPONENT_GROUPS if g in params)


def default_value_config(name: str | None, cfg: DictConfig | dict[str, Any]) -> dict[str, Any] | None:
    """The ``value`` group an agent gets when ``value`` is ``null``: its ``default_value``'s file
    ``conf/value/<name>.yaml`` with its interpolations (``${dataset.houses}``, ...) resolved
    against ``cfg``, as ``value=<name>`` would compose it; ``None`` for no default."""
    if name is None:
        return None
    path = VALUE_CONF / f"{name}.yaml"
    if not path.is_file():
        return {"type": name}
    root = OmegaConf.merge(cfg) if isinstance(cfg, DictConfig) else OmegaConf.create(dict(cfg))  # a copy
    OmegaConf.set_struct(root, False)
    root["value"] = OmegaConf.load(path)
    out = OmegaConf.to_container(root["value"], resolve=True)
    assert isinstance(out, dict)
    return out  # type: ignore[return-value]


def value_config(cfg: DictConfig | dict[str, Any]) -> dict[str, Any] | None:
    """The value config ``cfg``'s agent is built with (the ``value`` group, or the agent's default
    when it is ``null``); ``None`` when the agent takes no value or has none."""
    cls = AGENTS.get(str(cfg["agent"]["type"]))
    if "value" not in agent_parameters(cls):
        return None
    chosen = component_configs(cfg)["value"]
    return chosen if chosen is not None else default_value_config(getattr(cls, "default_value", None), cfg)


def build_agent(cfg: DictConfig | dict[str, Any]) -> Agent:
    """``AGENTS.build(cfg.agent, <the groups it names>, seed=cfg.seed)``.

    An agent's constructor receives only the component groups (``detector``, ``prior``,
    ``reasoner``, ``planner``, ``controller``, ``value``) that it names as parameters, each as a
    plain config dict, and ``seed``; every other key of ``cfg.agent`` must be one of its
    parameters (the registry reports a misspelt one). ``value: null`` gives an agent that takes
    one its ``default_value`` (:func:`default_value_config`); a value given to an agent that
    takes none is a :class:`~revolt.errors.ConfigError`.
    """
    agent_cfg = cfg["agent"]
    agent_type = str(agent_cfg["type"])
    groups = component_configs(cfg)
    names = agent_groups(agent_type)
    if "value" in agent_cfg:  # the string flag agent.value=<prior|head> of old: the value is its own group
        raise ConfigError(f"the frontier value is the value group, not an agent key: value={agent_cfg['value']}",
                          field="agent.value", value=agent_cfg["value"])
    chosen = groups["value"]
    if chosen is not None and "value" not in names and chosen.get("type") != "none":
        raise ConfigError(f"agent {agent_type} takes no frontier value (agents that do: frontier, semantic_frontier, "
                          "room_oracle, subtree_oracle, category_oracle, revolt); drop it or use value=none",
                          field="value", value=chosen.get("type"))
    kwargs: dict[str, Any] = {g: groups[g] for g in names}
    if "value" in names:
        kwargs["value"] = value_config(cfg)
    if "seed" in agent_parameters(AGENTS.get(agent_type)):
        kwargs["seed"] = int(cfg.get("seed", 0) or 0)
    return AGENTS.build(agent_cfg, **kwargs)
