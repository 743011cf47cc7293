"""Every option of every config group composes, and every component config builds."""
from __future__ import annotations

from pathlib import Path

import pytest
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from revolt.agents.base import agent_groups, build_agent
from revolt.agents.revolt import ReVoLTAgent
from revolt.errors import ConfigError
from revolt.plugins import load_plugins
from revolt.registries import ALL

CONF = Path(__file__).resolve().parents[1] / "revolt" / "conf"
KIND_GROUPS = ["simulator", "detector", "prior", "reasoner", "planner", "controller", "value", "agent"]


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def all_group_options() -> list[tuple[str, str]]:
    # value=none is "no value", not a registered name (test_value_none_is_no_value)
    return [(g, o) for g in KIND_GROUPS for o in options(g) if (g, o) != ("value", "none")]


@pytest.fixture(autouse=True, scope="module")
def _plugins():
    load_plugins(force=True)


def test_value_none_is_no_value(compose):
    from revolt.values import build_value

    cfg = compose("eval", ["value=none", "agent=frontier"])
    assert cfg.value.type == "none" and build_value(OmegaConf.to_container(cfg.value)) is None
    assert build_agent(cfg).value_provider is None
    assert compose("eval").get("value") is None  # nothing chosen: the agent's own default


def test_every_kind_group_has_options():
    for g in KIND_GROUPS:
        assert options(g), f"conf/{g}/ has no option"
    assert options("experiment") and options("sweep") and options("paths") and options("hydra")


@pytest.mark.parametrize("group,option", all_group_options())
def test_option_composes_and_builds(group: str, option: str, compose):
    cfg = compose("eval", [f"{group}={option}"])
    node = cfg[group]
    assert node.type in ALL[group], ALL[group].unknown_message(node.type)
    if group == "agent":
        build_agent(cfg)
    elif group == "value":
        from revolt.values import build_value

        prior = OmegaConf.to_container(cfg.prior, resolve=True)
        assert build_value(OmegaConf.to_container(node, resolve=True), prior=prior) is not None
    elif group == "simulator":
        sim = ALL[group].build(node)
        sim.close()
    else:
        ALL[group].build(node)


@pytest.mark.parametrize("experiment", options("experiment"))
def test_experiment_composes(experiment: str, compose):
    cfg = compose("eval", [f"experiment={experiment}"], return_hydra_config=True)
    text = (CONF / "experiment" / f"{experiment}.yaml").read_text()
    assert text.startswith("# @package _global_"), "experiments override the global config"
    assert "revolt-eval" in text.splitlines()[1] or "revolt-eval" in text[:400], "header carries its command"
    OmegaConf.to_container(cfg, resolve=False)


@pytest.mark.parametrize("variant", options("ablation"))
def test_ablation_variant_composes_and_builds(variant: str, compose):
    cfg = compose("eval", [f"ablation={variant}"], return_hydra_config=True)
    ALL["prior"].build(cfg.prior)
    ALL["reasoner"].build(cfg.reasoner)
    expected = {"no_priors": ("uniform", "uct"), "no_bonus": ("revolt", "uct_no_bonus"),
                "no_distance": ("revolt", "uct_no_distance"), "cooccurrence": ("cooccurrence", "uct"),
                "full": ("revolt", "uct")}[variant]
    choices = cfg.hydra.runtime.choices
    assert (choices["prior"], choices["reasoner"]) == expected
    # the variant also wins over an experiment's own component choices
    cfg = compose("eval", ["experiment=revolt_i", f"ablation={variant}"], return_hydra_config=True)
    choices = cfg.hydra.runtime.choices
    assert (choices["prior"], choices["reasoner"]) == expected


@pytest.mark.parametrize("sweep", options("sweep"))
def test_sweep_composes(sweep: str, compose):
    cfg = compose("eval", [f"sweep={sweep}"], return_hydra_config=True)
    assert cfg.hydra.sweeper.params, f"sweep {sweep} sets no sweeper params"


@pytest.mark.parametrize("config_name", ["eval", "train", "dataset", "bench"])
def test_top_level_configs_compose(config_name: str, compose):
    cfg = compose(config_name)
    assert "paths" in cfg and cfg.task_name == config_name
    GlobalHydra.instance().clear()


# -- one source of defaults: the shipped YAML's keys are constructor parameters, with its defaults --
def _normal(v: object) -> object:
    if isinstance(v, (tuple, list)):
        return [_normal(x) for x in v]
    if isinstance(v, dict):
        return {k: _normal(x) for k, x in v.items()}
    return v


@pytest.mark.parametrize("group,option", [pytest.param(g, o, id=f"{g}={o}") for g, o in all_group_options()])
def test_yaml_keys_are_constructor_parameters_with_the_same_defaults(group: str, option: str, compose):
    import inspect

    from revolt.registry import constructor_parameters

    cfg = compose("eval", [f"{group}={option}"])
    node = OmegaConf.to_container(cfg[group], resolve=True)
    cls = ALL[group].get(node.pop("type"))
    params = constructor_parameters(cls)
    defaults = {k: p.default for k, p in params.items()}
    unknown = sorted(set(node) - set(params))
    assert not unknown, f"conf/{group}/{option}.yaml: keys {unknown} are not parameters of {cls.__qualname__}"
    differ = {k: (v, defaults[k]) for k, v in node.items()
              if defaults[k] is not inspect.Parameter.empty and _normal(defaults[k]) != _normal(v)
              # a nested component config (agent.grid, agent.graph) with a None default: its keys are
              # checked against the class it builds (tests/agents/test_strict_configs.py)
              and not (isinstance(v, dict) and defaults[k] is None)}
    if option in _PRESETS.get(group, ()):
        # a preset file (e.g. detector=semantic_noisy) sets other values on purpose: only the keys it
        # shares with the group's default file must agree with the constructor
        differ = {k: d for k, d in differ.items() if k not in _PRESETS[group][option]}
    assert not differ, f"conf/{group}/{option}.yaml vs {cls.__qualname__} defaults (yaml, constructor): {differ}"


#: Preset files of a group: {group: {option: keys it sets on purpose to other values than the constructor}}.
_PRESETS: dict[str, dict[str, set[str]]] = {
    "detector": {"semantic_noisy": {"min_pixel_area", "max_range_m", "miss_prob", "confusion_prob",
                                    "false_positives_per_frame"}},
    "reasoner": {"uct_no_bonus": {"bonus"}, "uct_no_distance": {"c2"}},
}


@pytest.mark.parametrize("group", ["simulator", "detector", "prior", "planner", "controller"])
def test_a_misspelt_key_names_key_component_and_close_matches(group: str, compose):
    from revolt.errors import ConfigError

    cfg = compose("eval")
    node = OmegaConf.to_container(cfg[group], resolve=True)
    key = sorted(k for k in node if k != "type")[0]
    node[key + "x"] = node[key]
    with pytest.raises(ConfigError) as e:
        ALL[group].build(node)
    msg = str(e.value)
    assert f"{group}.{key}x" in msg and repr(node["type"]) in msg and f"did you mean {key!r}" in msg


# -- presets are agent-agnostic: every experiment / ablation preset with every agent -------------------------
def _preset_agent_pairs() -> list:
    presets = [f"experiment={e}" for e in options("experiment")] + [f"ablation={a}" for a in options("ablation")]
    return [pytest.param(p, a, id=f"{p}-agent={a}") for p in presets for a in options("agent")]


@pytest.fixture(scope="module")
def shared_home(tmp_path_factory) -> list[str]:
    # one data / cache folder for the module, with small splits: agent=category_oracle estimates its
    # table on the train split when it is built (generated once here, not once per test)
    root = tmp_path_factory.mktemp("presets_home")
    return [f"paths.root_dir={root}", "dataset.houses=2", "dataset.episodes_per_house=1"]


@pytest.mark.parametrize("preset,agent", _preset_agent_pairs())
def test_every_preset_composes_and_builds_with_every_agent(preset: str, agent: str, compose, shared_home):
    # e.g. `revolt-eval experiment=revolt_i agent=frontier`: the same experiment with another agent
    cfg = compose("eval", [*shared_home, preset, f"agent={agent}"], return_hydra_config=True)
    assert cfg.hydra.runtime.choices.agent == agent
    expected = OmegaConf.to_container(compose("eval", [*shared_home, f"agent={agent}"]).agent, resolve=True)
    cfg = compose("eval", [*shared_home, preset, f"agent={agent}"])
    assert OmegaConf.to_container(cfg.agent, resolve=True) == expected, "a preset changed the agent's own keys"
    value = cfg.get("value")
    if value is not None and value.type != "none" and "value" not in agent_groups(agent):
        # a preset that picks a frontier value (ablation=no_priors: value=prior) with an agent that takes
        # none (random, oracle, ppo, semexp) is refused, naming the field, rather than silently ignored
        with pytest.raises(ConfigError, match=f"value: agent {agent} takes no frontier value"):
            build_agent(cfg)
        return
    build_agent(cfg)


def _agent(compose, overrides: list[str]) -> dict:
    return OmegaConf.to_container(compose("eval", overrides).agent, resolve=True)


def _diff(a: dict, b: dict, prefix: str = "") -> dict:
    out: dict = {}
    for k in sorted(set(a) | set(b)):
        x, y = a.get(k), b.get(k)
        if isinstance(x, dict) and isinstance(y, dict):
            out.update(_diff(x, y, f"{prefix}{k}."))
        elif x != y:
            out[prefix + k] = (x, y)
    return out


def test_the_default_agent_is_the_shipped_revolt_i_and_the_paper_configuration_is_a_named_preset(compose):
    shipped = _agent(compose, ["experiment=revolt_i"])
    # the measured best is the default: `revolt-eval` runs the agent experiment=revolt_i runs
    assert _agent(compose, []) == shipped == _agent(compose, ["agent=revolt"])
    assert compose("eval", ["experiment=revolt_i"]).get("value") is None  # value: null = agent=revolt's default
    assert ReVoLTAgent.default_value == "scene_graph" and shipped["commit"] == "frontier"
    # table_row=revolt_paper is the configuration agent=revolt had before: no value (region ghost values)
    # and commit=reached, nothing else
    assert _diff(shipped, _agent(compose, ["table_row=revolt_paper"])) == {"commit": ("frontier", "reached")}
    assert compose("eval", ["table_row=revolt_paper"]).value.type == "none"
    # the ablations without learnt relations take the prior's P_f instead of the head, nothing else
    for variant in ("no_priors", "cooccurrence"):
        cfg = compose("eval", ["experiment=ablation", f"ablation={variant}"])
        assert OmegaConf.to_container(cfg.agent, resolve=True) == shipped and cfg.value.type == "prior"
    for variant in ("full", "no_bonus", "no_distance"):
        cfg = compose("eval", ["experiment=ablation", f"ablation={variant}"])
        assert OmegaConf.to_container(cfg.agent, resolve=True) == shipped and cfg.get("value") is None
    # experiment=revolt_i keeps its component choices
    cfg = compose("eval", ["experiment=revolt_i"], return_hydra_config=True)
    choices = cfg.hydra.runtime.choices
    assert [choices[g] for g in ("agent", "detector", "prior", "reasoner", "planner", "controller")] == [
        "revolt", "realistic", "revolt", "uct", "voronoi", "astar"]
    assert (cfg.split, cfg.episodes, cfg.eval.mode) == ("test", 300, "independent")
