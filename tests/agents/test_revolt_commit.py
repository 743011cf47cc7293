"""agent=revolt's sub-goal commitment (``commit``), the reasoners' ``score`` and head-valued ghosts."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "reasoners"))
from reasoner_helpers import TablePrior  # noqa: E402

from revolt.agents.revolt import ReVoLTAgent  # noqa: E402
from revolt.errors import ConfigError  # noqa: E402
from revolt.values.head import HeadFrontierValue  # noqa: E402
from revolt.registries import REASONERS  # noqa: E402
from revolt.simulators.prochouse import ProcHouseSimulator  # noqa: E402
from revolt.testing.compose import agent_from_yaml  # noqa: E402
from revolt.testing.scenes import toy_episode  # noqa: E402
from revolt.topograph import NodeType, TopoGraph  # noqa: E402
from revolt.types import Action, AgentContext, Pose2D  # noqa: E402

import revolt.reasoners  # noqa: E402,F401  (registers the reasoners)


def revolt_agent(*overrides: str, **agent_keys) -> ReVoLTAgent:
    ag = agent_from_yaml(("agent=revolt", *overrides), **agent_keys)
    assert isinstance(ag, ReVoLTAgent)
    return ag


def small_tree():
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([3.0, 0.0], parent=R)
    G1 = g.add_ghost([5.0, 0.0], vertex=A, direction=[1.0, 0.0])
    G2 = g.add_ghost([-2.0, 0.0], vertex=R, direction=[-1.0, 0.0])
    return g, dict(R=R, A=A, G1=G1, G2=G2)


def test_score_is_the_value_the_reasoner_selects_by():
    g, n = small_tree()
    prior = TablePrior({"sink": 0.7}, rollout_default=0.4)
    uct = REASONERS.build({"type": "uct", "c1": 1.0, "c2": 0.5, "distance_scale_m": 5.0})
    uct.reset("toilet", prior)
    x = np.array([0.0, 0.0])
    for k in ("A", "G1", "G2"):
        assert uct.score(g, n[k], x) == pytest.approx(uct.value(g, n[k], x))
    # a ghost is a leaf: its rollout ω + c1 * unvisited bonus - c2 d / d0
    assert uct.score(g, n["G1"], x) == pytest.approx(0.4 + 100.0 - 0.5 * 5.0 / 5.0)
    # distance_fn is honoured (geodesic): 9 m instead of 5
    assert uct.score(g, n["G1"], x, distance_fn=lambda xy: np.full(len(xy), 9.0)) == pytest.approx(
        0.4 + 100.0 - 0.5 * 9.0 / 5.0)
    dec = uct.select(g, x, candidate_types=["black_ghost"])
    assert dec is not None and dec.score == pytest.approx(uct.score(g, dec.level1, x))
    assert uct.score(g, 10_000, x) is None  # not a node of the tree
    greedy = REASONERS.build({"type": "greedy"})
    greedy.reset("toilet", prior)
    assert greedy.score(g, n["G1"], x) == pytest.approx(0.4)  # greedy scores by ω
    rnd = REASONERS.build({"type": "random"})
    rnd.reset("toilet", None)
    assert rnd.score(g, n["G1"], x) is None  # random has nothing to compare
    with pytest.raises(RuntimeError, match="reset"):
        REASONERS.build({"type": "uct"}).score(g, n["G1"], x)


def test_follow_keeps_a_re_made_ghost_and_drops_a_seen_frontier():
    ag = revolt_agent(commit="frontier", follow_radius_m=0.5)
    ex = ag.exploration
    assert ex.commit == "frontier" and not ex.core_hysteresis
    assert revolt_agent().exploration.commit == "frontier"  # the default (the shipped ReVoLT-i)
    paper = agent_from_yaml(("table_row=revolt_paper",))
    assert paper.exploration.commit == "reached" and paper.exploration.core_hysteresis  # the paper's
    g, n = small_tree()
    ex.graph = g
    # the goal point of G1's old ghost; its cluster moved 0.3 m: the new ghost continues it
    g.remove(n["G1"], explored=False)
    G1b = g.add_ghost([5.3, 0.0], vertex=n["A"], direction=[1.0, 0.0])
    assert ex._follow((n["G1"], True, np.array([5.0, 0.0]))) == G1b
    # 0.8 m away is another frontier: the old one was seen
    g.remove(G1b, explored=False)
    g.add_ghost([5.8, 0.0], vertex=n["A"], direction=[1.0, 0.0])
    assert ex._follow((n["G1"], True, np.array([5.0, 0.0]))) is None
    # a vertex goal is followed while it is in the graph
    assert ex._follow((n["A"], False, np.array([3.0, 0.0]))) == n["A"]
    assert ex._follow((10_000, False, np.array([3.0, 0.0]))) is None


def test_bad_commit_value_and_radius_are_config_errors():
    with pytest.raises(ConfigError, match="agent.commit"):
        revolt_agent(commit="forever")
    with pytest.raises(ConfigError, match="agent.follow_radius_m"):
        revolt_agent(commit="frontier", follow_radius_m=0.0)
    with pytest.raises(ConfigError, match="agent.value.*value=head"):  # the old flag: the value is a group now
        revolt_agent(value="head")


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def _context(sim, ep):
    return AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                        agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                        episode_id=ep.episode_id, scene_id=ep.scene_id)


def test_commit_frontier_switches_when_the_goal_frontier_was_seen_and_keeps_it_otherwise(sim):
    """On a toy house: with commit=frontier every goal change happens because the goal was
    reached, its frontier vanished, or a node beat its current score by switch_margin; with
    commit=reached only on arrival/failure."""
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "commit", key="commit_toy3")
    far_switches = {}
    for commit in ("frontier", "reached"):
        ag = revolt_agent(commit=commit)
        obs = sim.reset(ep)
        ag.reset(_context(sim, ep))
        far_switches[commit] = 0
        for _ in range(150):
            before = None if ag.core.goal is None else ag.core.goal.copy()
            kind, failed = ag.core.goal_kind, len(ag.core.blacklist)
            pose = Pose2D.from_gps_compass(obs)
            a = ag.act(obs)
            if a == Action.STOP:
                break
            after = ag.core.goal
            if (kind == "frontier" and ag.core.goal_kind == "frontier" and before is not None
                    and after is not None and float(np.linalg.norm(after - before)) > 1e-9):
                far = float(np.linalg.norm(pose.xy - before)) > 0.8 and len(ag.core.blacklist) == failed
                far_switches[commit] += int(far)
            obs = sim.step(a)
    # reached: a sub-goal is only left at arrival (or a failure); frontier: also on the way
    assert far_switches["reached"] == 0
    assert far_switches["frontier"] > 0, far_switches


def test_head_valued_ghosts_take_the_heads_p_f(sim):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "gvh", key="gvh_toy3")
    ag = revolt_agent("value=head")
    assert isinstance(ag.value_provider, HeadFrontierValue)
    obs = sim.reset(ep)
    ag.reset(_context(sim, ep))
    for _ in range(30):
        a = ag.act(obs)
        assert a != Action.STOP
        obs = sim.step(a)
    pose = Pose2D.from_gps_compass(obs)
    ag.exploration.choose(pose)
    g = ag.graph
    gids = g.ids(NodeType.BLACK_GHOST)
    assert gids
    fr = ag.exploration._frontiers
    xy = np.array([f.point for f in fr]).reshape(-1, 2)
    dirs = np.array([f.direction for f in fr]).reshape(-1, 2)
    p = ag.value_provider.value(xy, dirs)
    by = {(round(float(q[0]), 3), round(float(q[1]), 3)): float(v) for q, v in zip(xy, p)}
    for gid in gids:
        q = g.node(gid).position
        assert g.omega(gid) == pytest.approx(by[(round(float(q[0]), 3), round(float(q[1]), 3))])
