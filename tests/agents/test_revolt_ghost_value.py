"""agent=revolt with a value (issue 15, item 1; issue 26: ``value=``): every black ghost's ω is the
P_f of its own frontier, from the agent's own detections and grid."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.topograph.values import position_key as _key
from revolt.agents.revolt import ReVoLTAgent
from revolt.errors import ConfigError
from revolt.priors.frontier_value import frontier_value
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.compose import agent_from_yaml
from revolt.testing.scenes import toy_episode
from revolt.topograph import NodeType
from revolt.types import Action, AgentContext, Pose2D
from revolt.values.head import HeadFrontierValue  # noqa: F401
from revolt.values.scene_graph import SceneGraphValue
from revolt.values.prior import PriorFrontierValue


def revolt_agent(*overrides: str, **agent_keys) -> ReVoLTAgent:
    ag = agent_from_yaml(("agent=revolt", *overrides), **agent_keys)
    assert isinstance(ag, ReVoLTAgent)
    return ag


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def test_each_black_ghost_gets_the_p_f_of_its_frontier(sim):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "gv", key="gv_toy3")
    ag = revolt_agent("value=prior", "value.open_new_region=0.2")
    assert isinstance(ag.value_provider, PriorFrontierValue) and ag.value_provider.open_new_region == 0.2
    assert ag.value_provider.prior is ag.prior  # the agent's own prior, shared
    obs = sim.reset(ep)
    ag.reset(AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                          episode_id=ep.episode_id, scene_id=ep.scene_id))
    for _ in range(30):
        a = ag.act(obs)
        assert a != Action.STOP
        obs = sim.step(a)
    assert ag.core.objects, "objects were detected on the way (the evidence A_f, B_f)"
    pose = Pose2D.from_gps_compass(obs)
    ex = ag.exploration
    ex.choose(pose)
    g = ag.graph
    gids = g.ids(NodeType.BLACK_GHOST)
    assert gids
    fronts = {_key(f.point): f for f in ag.core.frontier_points(pose, ag.core.dist)}
    prov = ag.value_provider
    objs = [(o.category, np.asarray(o.position, dtype=np.float64)[:2]) for o in ag.core.objects]
    values = []
    for gid in gids:
        f = fronts[_key(g.node(gid).position)]
        around, beyond = prov.evidence(f.point, f.direction, objs)
        door = prov.last[[_key(q.point) for q in ex._frontiers].index(_key(f.point))][2]
        expect = frontier_value(ag.prior, ep.object_category, around, beyond, 1.0 if door else 0.2)
        assert g.omega(gid) == pytest.approx(expect)
        values.append(expect)
    # the reasoner's mean term of a ghost (a leaf) is that value
    for gid, v in zip(gids, values):
        assert ag.reasoner.terms(g, gid, pose.xy)["mean"] == pytest.approx(v)


def test_shipped_revolt_i_and_ablations_value_ghosts_by_p_f_and_bad_combinations_are_config_errors():
    # the learnt value (the scene-graph value) where the learnt prior is used; the ablations that take the
    # learnt relations away (no priors, counting) value ghosts by their own prior's P_f
    for overrides, kind in ((("experiment=revolt_i",), SceneGraphValue),
                            (("experiment=revolt_c",), SceneGraphValue),
                            (("experiment=revolt_i_small",), SceneGraphValue),
                            (("ablation=no_bonus",), SceneGraphValue),
                            (("experiment=ablation", "ablation=no_distance"), SceneGraphValue),
                            (("experiment=ablation", "ablation=full"), SceneGraphValue),
                            (("experiment=ablation", "ablation=no_priors"), PriorFrontierValue),
                            (("experiment=ablation", "ablation=cooccurrence"), PriorFrontierValue)):
        ag = agent_from_yaml(overrides)
        assert isinstance(ag.value_provider, kind), overrides
        assert ag.exploration.value is ag.value_provider
        assert ag.exploration.commit == "frontier", overrides
    assert isinstance(revolt_agent().value_provider, SceneGraphValue)  # agent=revolt alone: the shipped ReVoLT-i
    paper = agent_from_yaml(("table_row=revolt_paper",))  # the paper's: region values, no value
    assert paper.value_provider is None and paper.exploration.value is None and paper.exploration.commit == "reached"
    with pytest.raises(ConfigError, match="agent.ghosts"):
        revolt_agent(ghosts="planner")
    revolt_agent("value=none", ghosts="planner")  # without a value the planner's ghosts are fine
    with pytest.raises(ConfigError, match="beyond_m"):
        agent_from_yaml(("agent=revolt", "value=prior", "+value.beyond_m=2.0"))
    with pytest.raises(ConfigError, match="value.open_new_region"):
        revolt_agent("value=prior", "value.open_new_region=2.0")
