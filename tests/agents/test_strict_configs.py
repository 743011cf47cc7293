"""One source of defaults: every shipped agent / reasoner YAML key is a constructor parameter,
and constructor defaults equal the YAML's; a misspelt key is an error naming it."""
from __future__ import annotations

import inspect

import pytest
from omegaconf import OmegaConf

from revolt.agents.base import agent_groups, agent_parameters
from revolt.plugins import import_builtins
from revolt.topograph import TopoGraph
from revolt.planners.grid import GridPlanner
from revolt.registries import AGENTS, REASONERS
from revolt.testing.compose import agent_from_yaml, compose_eval
from revolt.testing.composition import group_options

import_builtins()


def _defaults(cls: type) -> dict[str, object]:
    """Constructor defaults along the MRO while ``**kwargs`` forwards to the base."""
    out: dict[str, object] = {}
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters.values()
        for p in params:
            if p.default is not p.empty and p.name not in out:
                out[p.name] = p.default
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    return out


def _plain(v: object) -> object:
    return list(v) if isinstance(v, tuple) else v


def _check(cls: type, yaml: dict, where: str, skip: tuple[str, ...] = ()) -> None:
    params = agent_parameters(cls)
    defaults = _defaults(cls)
    for key, value in yaml.items():
        if key == "type" or key in skip:
            continue
        assert key in params, f"{where}: key {key!r} is no parameter of {cls.__name__}"
        if key in defaults and not isinstance(value, dict):
            assert _plain(defaults[key]) == value, f"{where}: {key} default {defaults[key]!r} != YAML {value!r}"


@pytest.mark.parametrize("name", group_options("agent"))
def test_agent_yaml_keys_are_parameters_with_equal_defaults(name):
    cfg = OmegaConf.to_container(compose_eval([f"agent={name}"]), resolve=True)
    yaml = cfg["agent"]
    cls = AGENTS.get(yaml["type"])
    if name != yaml["type"]:
        # a named variant (conf/agent/<name>.yaml: another agent's file plus the keys it changes on
        # purpose): its keys must still be parameters, and every key it does not set is the base's
        base = OmegaConf.to_container(compose_eval([f"agent={yaml['type']}"]), resolve=True)["agent"]
        changed = {k for k in yaml if yaml[k] != base.get(k)}
        assert set(yaml) == set(base), f"conf/agent/{name}.yaml: keys differ from agent={yaml['type']}"
        _check(cls, yaml, f"conf/agent/{name}.yaml", skip=tuple(changed))
    else:
        _check(cls, yaml, f"conf/agent/{name}.yaml")
    # ... and every constructor default is in the YAML (one source of defaults)
    groups = {"detector", "prior", "reasoner", "planner", "controller", "value", "seed"}
    missing = sorted(set(_defaults(cls)) - set(yaml) - groups)
    assert not missing, f"conf/agent/{name}.yaml lacks {missing}"
    for sub, target in (("grid", GridPlanner), ("graph", TopoGraph)):
        if isinstance(yaml.get(sub), dict):
            _check(target, yaml[sub], f"conf/agent/{name}.yaml {sub}",
                   skip=() if name == yaml["type"] else tuple(yaml[sub]))
    # the agent gets only the component groups it names
    assert set(agent_groups(yaml["type"])) <= {"detector", "prior", "reasoner", "planner", "controller", "value"}


@pytest.mark.parametrize("name", group_options("reasoner"))
def test_reasoner_yaml_keys_are_parameters_with_equal_defaults(name):
    cfg = OmegaConf.to_container(compose_eval([f"reasoner={name}"]), resolve=True)
    yaml = cfg["reasoner"]
    cls = REASONERS.get(yaml["type"])
    if name == yaml["type"]:  # the ablation files change values on purpose; their keys must still exist
        _check(cls, yaml, f"conf/reasoner/{name}.yaml")
    else:
        params = agent_parameters(cls)
        assert all(k in params for k in yaml if k != "type"), name


def test_builders_pass_only_the_groups_an_agent_names():
    # the frontier family takes a value (and the prior a value=prior builds from)
    assert agent_groups("frontier") == ("detector", "prior", "planner", "controller", "value")
    assert agent_groups("room_oracle") == agent_groups("subtree_oracle") == agent_groups("frontier")
    assert agent_groups("revolt") == ("detector", "prior", "reasoner", "planner", "controller", "value")
    assert agent_groups("random") == ()


@pytest.mark.parametrize("agent,key", [("frontier", "replan_stepz"), ("revolt", "swich_margin"),
                                       ("random", "actionz"), ("oracle", "turn_cost")])
def test_a_misspelt_agent_key_is_an_error_naming_it(agent, key):
    with pytest.raises(TypeError, match=key):
        agent_from_yaml([f"agent={agent}"], **{key: 1})


def test_a_misspelt_reasoner_key_is_an_error_naming_it():
    with pytest.raises(TypeError, match="distance_scale"):
        REASONERS.build({"type": "uct", "distance_scale": 5.0})
