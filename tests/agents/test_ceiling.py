"""The ceiling agents: ground-truth frontier values on a tiny house, and the category table."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.agents.ceiling import CategoryOracleAgent, RoomOracleAgent, SubtreeOracleAgent
from revolt.agents.frontier import FrontierAgent
from revolt.eval.runner import EpisodeOptions, EpisodeRunner, wants_oracle
from revolt.scenes.dataset import toy_house
from revolt.scenes.episodes import Episode, goals_for_house
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.compose import agent_from_yaml
from revolt.types import AgentContext, CameraIntrinsics, CameraModel, Pose2D
from revolt.values.oracle import RoomOracleValue, SubtreeOracleValue, category_table

#: three 5 m rooms in a row (x in [0, 15]); the bed stands in the corner of room 0, hidden from
#: the start in room 1, which is 1 m from the door to room 2 and 4 m from the door to room 0
ROOM = 5.0
LABELS = ["bedroom", "living room", "kitchen"]
BED = {"category": "bed", "center": (0.8, 0.8, 0.3), "size": (1.0, 1.0, 0.6)}


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def _episode(sim, eid: str) -> tuple[Episode, object]:
    house = toy_house(3, room_size_m=ROOM, objects=[BED], house_id="ceil3", labels=LABELS)
    sim.add_house(house, "ceil3")
    _, grid, _ = sim.load_scene("ceil3")
    goals = goals_for_house(house, grid, ["bed"])["bed"]
    return Episode(eid, "ceil3", np.array([9.0, 2.5, 0.0]), 0.0, "bed", goals), house


def _rooms_visited(sim, agent, ep, house) -> tuple[list[int], dict]:
    """Run the episode by hand through the runner's own loop, recording the ground-truth rooms."""
    visited: list[int] = []
    orig = sim.step

    def step(a):
        obs = orig(a)
        r = house.region_at(sim.agent_pose().xy)
        if r is not None and (not visited or visited[-1] != r.id):
            visited.append(r.id)
        return obs

    sim.step = step
    try:
        rec = EpisodeRunner(sim, agent, 0, "independent",
                            EpisodeOptions(max_steps=400, give_oracle=wants_oracle({"agent": {"type": agent.name}})),
                            ).run(ep, 0, False)
    finally:
        sim.step = orig
    return visited, rec


def test_the_room_oracle_enters_the_target_room_first_where_the_frontier_agent_does_not(sim):
    ep, house = _episode(sim, "ceil_a")
    frontier = agent_from_yaml(["agent=frontier"])
    fr_rooms, fr = _rooms_visited(sim, frontier, ep, house)
    assert fr["error"] is None, fr["traceback"]
    # geometry alone: the near door first, into the empty kitchen (room 2)
    assert 2 in fr_rooms and (0 not in fr_rooms or fr_rooms.index(2) < fr_rooms.index(0)), fr_rooms
    oracle = agent_from_yaml(["agent=room_oracle"])
    assert isinstance(oracle, RoomOracleAgent) and oracle.uses_oracle
    or_rooms, rec = _rooms_visited(sim, oracle, ep, house)
    assert rec["error"] is None, rec["traceback"]
    assert 0 in or_rooms and (2 not in or_rooms or or_rooms.index(0) < or_rooms.index(2)), or_rooms
    assert rec["success"] == 1.0
    assert rec["steps"] < fr["steps"] and rec["spl"] > fr["spl"]


def test_the_provider_looks_up_the_room_beyond_each_frontier_in_the_world_frame(sim):
    ep, house = _episode(sim, "ceil_b")
    # the episode starts rotated: the world → episode transform must be undone
    ep = Episode("ceil_b", "ceil3", np.array([9.0, 2.5, 0.0]), math.pi / 2, "bed", ep.goals)
    sim.reset(ep)

    class View:  # what the runner's OracleView exposes
        def __init__(self):
            self.house = sim.house

        def agent_pose(self):
            return sim.agent_pose()

    p = RoomOracleValue(0.5)
    p.reset(AgentContext(target="bed", camera=sim.camera, oracle=View()))
    p.observe(Pose2D(0.0, 0.0, 0.0))
    start = Pose2D(9.0, 2.5, math.pi / 2)  # world pose of the episode frame's origin
    to_ep = lambda w: start.to_local(np.asarray(w, float))  # noqa: E731
    # a frontier at the left door of room 1 leading west into room 0 (the bedroom with the bed)
    west = to_ep([5.05, 2.5]), start.to_local(np.array([start.x - 1.0, start.y])) - start.to_local(start.xy)
    east = to_ep([9.95, 2.5]), start.to_local(np.array([start.x + 1.0, start.y])) - start.to_local(start.xy)
    own = to_ep([7.0, 4.0]), np.zeros(2)
    pts = np.array([west[0], east[0], own[0]])
    dirs = np.array([west[1], east[1], own[1]])
    assert p.value(pts, dirs).tolist() == [1.0, 0.0, 0.0]
    # the category oracle's P is the label's frequency
    q = RoomOracleValue(0.5, lambda label, target: {"bedroom": 0.75, "kitchen": 0.25}.get(label, 0.1))
    q.reset(AgentContext(target="bed", camera=sim.camera, oracle=View()))
    q.observe(Pose2D(0.0, 0.0, 0.0))
    assert q.value(pts, dirs).tolist() == [0.75, 0.25, 0.1]
    # the subtree oracle: from room 1 (entered), west leads to the bedroom's part of the house (the bed),
    # east to the kitchen's (no bed); a frontier inside room 1 itself leads into room 1, whose subtree
    # (House.subtree: the start room is never blocked) is everything reached through it, the bedroom too
    s = SubtreeOracleValue(0.5)
    s.reset(AgentContext(target="bed", camera=sim.camera, oracle=View()))
    s.observe(Pose2D(0.0, 0.0, 0.0))
    assert s.entered == {1}
    assert s.value(pts, dirs).tolist() == [1.0, 0.0, 1.0]
    assert s.value(np.zeros((0, 2)), np.zeros((0, 2))).shape == (0,)


def test_the_subtree_oracle_sees_the_target_behind_a_room_that_does_not_hold_it(sim):
    """Start in the kitchen (room 2) of bedroom | living room | kitchen: the frontier west leads into the
    living room (no bed), whose subtree beyond it holds the bedroom's bed: room oracle 0, subtree oracle 1."""
    ep, house = _episode(sim, "ceil_c")
    ep = Episode("ceil_c", "ceil3", np.array([12.5, 2.5, 0.0]), 0.0, "bed", ep.goals)
    sim.reset(ep)

    class View:
        def __init__(self):
            self.house = sim.house

        def agent_pose(self):
            return sim.agent_pose()

    west = np.array([[10.05 - 12.5, 0.0]]), np.array([[-1.0, 0.0]])
    vals = {}
    for cls in (RoomOracleValue, SubtreeOracleValue):
        v = cls(0.5)
        v.reset(AgentContext(target="bed", camera=sim.camera, oracle=View()))
        v.observe(Pose2D(0.0, 0.0, 0.0))
        vals[cls.__name__] = v.value(*west).tolist()
    assert vals == {"RoomOracleValue": [0.0], "SubtreeOracleValue": [1.0]}
    # the same agent: agent=subtree_oracle = agent=frontier value=subtree_oracle
    a, b = agent_from_yaml(["agent=subtree_oracle"]), agent_from_yaml(["agent=frontier", "value=subtree_oracle"])
    assert isinstance(a, SubtreeOracleAgent) and a.uses_oracle and b.uses_oracle
    assert type(a.value_provider) is type(b.value_provider) is SubtreeOracleValue


def test_category_table_is_the_frequency_of_rooms_holding_the_target():
    a = toy_house(3, objects=[{"category": "bed", "center": (1.0, 1.0, 0.3), "size": (1, 1, 0.6)}],
                  labels=["bedroom", "bedroom", "kitchen"])
    b = toy_house(2, objects=[{"category": "bed", "center": (1.0, 1.0, 0.3), "size": (1, 1, 0.6)},
                              {"category": "bed", "center": (2.0, 2.0, 0.3), "size": (1, 1, 0.6)},
                              {"category": "sink", "center": (5.0, 1.0, 0.3), "size": (1, 1, 0.6)}],
                  labels=["bedroom", "kitchen"])
    t = category_table([a, b])
    # bedrooms: 3, two hold a bed (two beds in one room count once); kitchens: 2, one holds a sink
    assert t["bedroom"]["bed"] == pytest.approx(2 / 3)
    assert t["kitchen"]["bed"] == 0.0 and t["kitchen"]["sink"] == pytest.approx(0.5)


def test_only_the_ceiling_and_oracle_agents_get_the_ground_truth_channel():
    assert wants_oracle({"agent": {"type": "room_oracle"}}) and wants_oracle({"agent": {"type": "category_oracle"}})
    assert wants_oracle({"agent": {"type": "subtree_oracle"}, "value": None})
    for name in ("frontier", "revolt", "random"):
        assert not wants_oracle({"agent": {"type": name}, "controller": {"type": "astar"}})
    # the value decides: any agent that takes one gets the channel with a ground-truth value, and only then
    assert wants_oracle({"agent": {"type": "frontier"}, "value": {"type": "room_oracle"}})
    assert wants_oracle({"agent": {"type": "revolt"}, "value": {"type": "subtree_oracle"}})
    assert not wants_oracle({"agent": {"type": "room_oracle"}, "value": {"type": "prior"}})
    assert not wants_oracle({"agent": {"type": "random"}, "value": {"type": "room_oracle"}})  # refused when built
    # without the channel a ceiling agent refuses to run instead of guessing
    ag = RoomOracleAgent(detector={"type": "semantic"}, controller={"type": "astar"})
    with pytest.raises(RuntimeError, match="AgentContext.oracle"):
        ag.reset(AgentContext(target="bed", camera=CameraModel(CameraIntrinsics(160, 120, 79.0))))
    assert issubclass(CategoryOracleAgent, FrontierAgent) and CategoryOracleAgent.default_value == "category_oracle"
