"""agent=semantic_frontier: the frontier agent with the prior's per-frontier P_f (issue 15, item 4).
(The agent contract suite runs it too: it is a registered agent.)"""
from __future__ import annotations

import numpy as np
import pytest

from revolt.agents.semantic_frontier import SemanticFrontierAgent
from revolt.errors import ConfigError
from revolt.eval.runner import EpisodeOptions, EpisodeRunner, wants_oracle
from revolt.values.prior import PriorFrontierValue
from revolt.scenes.dataset import toy_house
from revolt.scenes.episodes import Episode, goals_for_house
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.compose import agent_from_yaml

ROOM = 5.0
LABELS = ["bedroom", "living room", "bathroom"]
OBJECTS = [{"category": "bed", "center": (0.8, 0.8, 0.3), "size": (1.0, 1.0, 0.6)},
           {"category": "sofa", "center": (7.5, 4.2, 0.4), "size": (1.6, 0.8, 0.8)},
           {"category": "toilet", "center": (14.0, 4.3, 0.4), "size": (0.6, 0.6, 0.8)}]


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def _episode(sim, eid: str, target: str) -> Episode:
    house = toy_house(3, room_size_m=ROOM, objects=OBJECTS, house_id="sem3", labels=LABELS)
    sim.add_house(house, "sem3")
    _, grid, _ = sim.load_scene("sem3")
    goals = goals_for_house(house, grid, [target])[target]
    return Episode(eid, "sem3", np.array([9.0, 2.5, 0.0]), 0.0, target, goals)


def _run(sim, agent, ep):
    trace: list[int] = []
    orig = agent.act

    def act(obs):
        a = orig(obs)
        trace.append(int(a))
        return a

    agent.act = act
    try:
        rec = EpisodeRunner(sim, agent, 0, "independent",
                            EpisodeOptions(max_steps=300, give_oracle=wants_oracle({"agent": {"type": agent.name}})),
                            ).run(ep, 0, False)
    finally:
        agent.act = orig
    return rec, trace


def test_it_is_built_from_its_yaml_with_the_prior_and_no_ground_truth():
    agent = agent_from_yaml(["agent=semantic_frontier", "prior=cooccurrence"])
    assert isinstance(agent, SemanticFrontierAgent) and not getattr(type(agent), "uses_oracle", False)
    assert isinstance(agent.exploration.provider, PriorFrontierValue)
    assert agent.exploration.value_weight_m == 5.0
    assert not wants_oracle({"agent": {"type": "semantic_frontier"}})


def test_a_constant_prior_makes_the_same_choices_as_the_frontier_agent(sim):
    """With prior=uniform every P_f is the same, so J' = J + const: the same actions as agent=frontier."""
    ep = _episode(sim, "sem_a", "bed")
    fr, fr_trace = _run(sim, agent_from_yaml(["agent=frontier"]), ep)
    sem, sem_trace = _run(sim, agent_from_yaml(["agent=semantic_frontier", "prior=uniform"]), ep)
    assert fr["error"] is None and sem["error"] is None, (fr["traceback"], sem["traceback"])
    assert sem_trace == fr_trace and sem["spl"] == fr["spl"]


@pytest.mark.parametrize("prior", ["revolt", "cooccurrence"])
def test_it_runs_an_episode_and_values_every_frontier_from_its_own_detections(sim, prior):
    ep = _episode(sim, f"sem_{prior}", "toilet")
    agent = agent_from_yaml(["agent=semantic_frontier", f"prior={prior}"])
    seen: list[list[dict]] = []
    orig = agent.exploration.choose

    def choose(pose, dist=None):
        out = orig(pose, dist)
        seen.append(agent.debug_state()["frontier_values"])
        return out

    agent.exploration.choose = choose
    rec, _ = _run(sim, agent, ep)
    assert rec["error"] is None, rec["traceback"]
    vals = [v for call in seen for v in call]
    assert vals, "no frontier was ever valued"
    assert all(0.0 <= v["p"] <= 1.0 for v in vals)
    # the start room's sofa is remembered and counts as evidence of some frontier
    assert any("sofa" in v["around"] + v["beyond"] for v in vals)
    # the values are the provider's formula on that evidence (not a constant)
    assert len({round(v["p"], 9) for v in vals}) > 1


def test_it_needs_a_prior():
    with pytest.raises(ConfigError, match="prior"):
        SemanticFrontierAgent(prior=None, detector={"type": "semantic"}, controller={"type": "astar"})
