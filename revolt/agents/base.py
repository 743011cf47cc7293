"""Building an agent from a composed config."""
from __future__ import annotations

from typing import Any

from omegaconf import DictConfig, OmegaConf

from revolt.core import Agent
from revolt.registries import AGENTS

#: Component groups an agent may compose; each reaches the agent's constructor as a
#: plain config dict (``{"type": ..., **kwargs}``) under the group's name.
COMPONENT_GROUPS = ("detector", "prior", "reasoner", "planner", "controller")


def component_configs(cfg: DictConfig | dict[str, Any]) -> dict[str, dict[str, Any] | None]:
    out: dict[str, dict[str, Any] | None] = {}
    for g in COMPONENT_GROUPS:
        v = cfg.get(g) if hasattr(cfg, "get") else None
        out[g] = OmegaConf.to_container(v, resolve=True) if isinstance(v, DictConfig) else v  # type: ignore[assignment]
    return out


def build_agent(cfg: DictConfig | dict[str, Any]) -> Agent:
    """``AGENTS.build(cfg.agent, detector=cfg.detector, ..., seed=cfg.seed)``.

    Every agent constructor takes the component configs it uses as keyword arguments
    and accepts (and ignores) the others through ``**unused``.
    """
    return AGENTS.build(cfg["agent"], **component_configs(cfg), seed=int(cfg.get("seed", 0) or 0))
