"""UCT reasoner: the exploration value, n_i = 0, the ablations, back-tracking, object level."""
from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf
from reasoner_helpers import TablePrior, clique, local_graph

import revolt.reasoners  # noqa: F401  (registers the reasoners)
from revolt.topograph import NodeType, TopoGraph
from revolt.reasoners.uct import UCTReasoner
from revolt.registries import REASONERS
from revolt.types import Pose2D

CONF = Path(revolt.reasoners.__file__).resolve().parent.parent / "conf" / "reasoner"
TABLE = {"sink": 0.7, "towel": 0.6, "counter": 0.05, "sofa": 0.2}


def _node(decision):
    """The node id of a reasoner decision (None when nothing was left)."""
    return None if decision is None else decision.node


@functools.lru_cache(maxsize=None)
def _composed(name: str):
    """conf/reasoner/<name>.yaml as Hydra composes it (the ablation files extend uct.yaml)."""
    from hydra import compose, initialize_config_module

    with initialize_config_module("revolt.conf", version_base="1.3"):
        return compose("eval", [f"reasoner={name}"]).reasoner


def uct(name: str = "uct", **kw) -> UCTReasoner:
    cfg = OmegaConf.create(OmegaConf.to_container(_composed(name)))
    for k, v in kw.items():
        cfg[k] = v
    r = REASONERS.build(cfg)
    assert isinstance(r, UCTReasoner)
    return r


def hand_tree():
    """root R (0,0) ─┬─ A (3,0) ── clique C1 (3.5,1) ─┬─ sink
                     │                                  └─ towel
                     └─ B (-4,0) ── black ghost G (-6,0)"""
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([3.0, 0.0], parent=R)
    B = g.add_vertex([-4.0, 0.0], parent=R)
    C1 = g.add_clique([3.5, 1.0])
    sink = g.add_object("sink", [3.5, 1.0], C1)
    towel = g.add_object("towel", [3.6, 1.1], C1)
    G = g.add_ghost([-6.0, 0.0], vertex=B, direction=[-1.0, 0.0])
    return g, dict(R=R, A=A, B=B, C1=C1, sink=sink, towel=towel, G=G)


def test_value_on_a_hand_built_tree_equals_the_formula():
    g, n = hand_tree()
    p = TablePrior(TABLE, sets={("sink", "towel"): 0.9}, rollout_default=0.4)
    # arrivals: born at R, walked to A, looked at the sink, came back to A
    for i in ("R", "A", "sink", "A"):
        g.mark_arrival(n[i])
    assert [g.node(n[i]).n for i in ("R", "A", "B", "C1", "sink", "towel", "G")] == [1, 2, 0, 1, 1, 0, 0]
    assert g.node(n["C1"]).parent == n["A"]
    r = uct(c1=1.0, c2=0.5, distance_scale_m=10.0)
    r.reset("toilet", p)
    x = [0.0, 0.0]
    # ω: sink .7, towel .6, C1 = objects_value(sink, towel) = .9, A governs C1 -> .9,
    # R and B govern nothing (no evidence), G = rollout of an empty region sequence = .4
    # A: descendants with evidence C1, sink, towel; n_A = 2; N_A = 2 + 1 + 1 + 0 = 4; |x - A| = 3
    expected_a = (0.9 + 0.7 + 0.6) / 3 + 1.0 * math.sqrt(math.log(4) / 2) - 0.5 * 3 / 10
    assert r.value(g, n["A"], x) == pytest.approx(expected_a)
    # R: descendants with evidence A, C1, sink, towel, G; n_R = 1; N_R = 1 + 4 = 5; distance 0
    assert r.value(g, n["R"], x) == pytest.approx((0.9 + 0.9 + 0.7 + 0.6 + 0.4) / 5 + math.sqrt(math.log(5) / 1))
    # C1: descendants sink, towel; n = 1, N = 1 + 1 = 2
    d_c1 = math.hypot(3.5, 1.0)
    assert r.value(g, n["C1"], x) == pytest.approx((0.7 + 0.6) / 2 + math.sqrt(math.log(2)) - 0.5 * d_c1 / 10)
    # C1 reached once with N = 1 would have no bonus: sqrt(ln 1 / 1) = 0 (checked via the terms)
    t = r.terms(g, n["C1"], x)
    assert (t["n"], t["N"], t["distance_m"]) == (1, 2, pytest.approx(d_c1))
    # n_i = 0: the bonus is c1 · unvisited_bonus (100); B's only descendant with evidence is G
    assert r.value(g, n["B"], x) == pytest.approx(0.4 + 100.0 - 0.5 * 4 / 10)
    # leaves (m = 0) count themselves: the mean term is their own ω
    assert r.value(g, n["G"], x) == pytest.approx(0.4 + 100.0 - 0.5 * 6 / 10)
    d_towel = math.hypot(3.6, 1.1)
    assert r.value(g, n["towel"], x) == pytest.approx(0.6 + 100.0 - 0.5 * d_towel / 10)
    # include_self: the mean is over the node and its descendants
    r2 = uct(include_self=True, distance_scale_m=10.0)
    r2.reset("toilet", p)
    assert r2.value(g, n["A"], x) == pytest.approx((0.9 + 0.9 + 0.7 + 0.6) / 4 + math.sqrt(math.log(4) / 2) - 0.15)
    # empty_value: nodes without evidence count with that ω
    r3 = uct(empty_value=0.1, distance_scale_m=10.0)
    r3.reset("toilet", p)
    assert r3.value(g, n["R"], x) == pytest.approx((0.9 + 0.1 + 0.9 + 0.7 + 0.6 + 0.4) / 6 + math.sqrt(math.log(5)))
    # c1, c2 are honoured
    r4 = uct(c1=2.0, c2=1.0, distance_scale_m=5.0)
    r4.reset("toilet", p)
    assert r4.value(g, n["A"], x) == pytest.approx(2.2 / 3 + 2.0 * math.sqrt(math.log(4) / 2) - 1.0 * 3 / 5)


def test_never_reached_nodes_are_selected_first():
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([1.0, 0.0], parent=R)
    q = g.add_clique([1.0, 1.0])
    s = g.add_object("sink", [1.0, 1.0], q)
    Z = g.add_vertex([9.0, 0.0], parent=R)  # far, nothing known about it
    for i in (R, A, s):
        g.mark_arrival(i)
    r = uct()
    r.reset("toilet", TablePrior(TABLE))
    assert _node(r.select(g, [0.0, 0.0])) == Z
    # every candidate except Z has been reached; Z's value alone is far below A's
    assert r.value(g, Z, [0.0, 0.0]) - 100.0 < r.value(g, A, [0.0, 0.0])
    g.mark_arrival(Z)
    assert _node(r.select(g, [0.0, 0.0])) != Z


def test_no_bonus_variant_stops_selecting_a_node_after_two_arrivals():
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([2.0, 0.0], parent=R)
    g.add_object("sink", [2.0, 1.0], g.add_clique([2.0, 1.0]))
    B = g.add_vertex([-2.0, 0.0], parent=R)
    g.add_object("sofa", [-2.0, 1.0], g.add_clique([-2.0, 1.0]))
    for q in g.ids(NodeType.CLIQUE):
        for o in g.node(q).children:
            g.mark_arrival(o)
            g.mark_arrival(o)  # cliques and objects seen often: out of the way
        g.mark_arrival(R)
        g.mark_arrival(q)
    r = uct("uct_no_bonus")
    assert r.bonus == "threshold" and r.max_arrivals == 2
    r.reset("toilet", TablePrior(TABLE))
    picks = []
    for _ in range(5):
        pick = _node(r.select(g, [0.0, 0.0]))
        picks.append(pick)
        if pick is None:
            break
        g.mark_arrival(pick)
        g.mark_arrival(R)  # back home between trips
    assert picks == [A, A, B, B, None]
    # the full UCT keeps A selectable after two arrivals
    full = uct()
    full.reset("toilet", TablePrior(TABLE))
    assert _node(full.select(g, [0.0, 0.0])) is not None


def backtrack_tree(counter_seen: bool):
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([4.0, 0.0], parent=R)
    B = g.add_vertex([-3.0, 0.0], parent=R)
    QA = g.add_clique([4.0, 1.0])
    objs = [g.add_object("sink", [4.0, 1.1], QA)]
    GA = g.add_ghost([6.0, 0.0], vertex=A, direction=[1.0, 0.0])
    GB = g.add_ghost([-5.0, 0.0], vertex=B, direction=[-1.0, 0.0])
    if counter_seen:
        objs.append(g.add_object("counter", [4.2, 0.9], QA))
    g.mark_arrival(R)
    g.mark_arrival(A)
    for o in objs:  # the agent looked at the clique
        g.mark_arrival(o)
    g.mark_arrival(A)
    return g, dict(R=R, A=A, B=B, QA=QA, GA=GA, GB=GB)


def test_back_tracking_when_a_subtree_value_drops():
    prior = TablePrior(TABLE, sets={("sink",): 0.8, ("counter", "sink"): 0.05},
                       rollouts={("sink",): 0.9, ("counter", "sink"): 0.05}, rollout_default=0.4)
    r = uct(distance_scale_m=10.0)
    r.reset("toilet", prior)
    at_a = [4.0, 0.0]
    # a bathroom-like region around A: keep going through A's doorway
    g, n = backtrack_tree(counter_seen=False)
    assert _node(r.select(g, at_a)) == n["GA"]
    assert r.last_decision.backtrack is False
    # the same place turns out kitchen-like (a counter next to the sink): A's subtree value
    # drops (its region and the rollout behind its doorway), the agent turns back
    g, n = backtrack_tree(counter_seen=True)
    pick = _node(r.select(g, at_a))
    assert g.omega(n["GA"]) == pytest.approx(0.05)
    assert pick == n["B"]
    assert not g.is_descendant(pick, n["A"])
    assert r.last_decision.backtrack is True


def test_back_tracking_to_the_parent_through_the_bonus():
    """All nodes reached: an ancestor with few own arrivals but many below it wins."""
    g = TopoGraph()
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([4.0, 0.0], parent=R)
    A2 = g.add_vertex([8.0, 0.0], parent=A)
    B = g.add_vertex([-3.0, 0.0], parent=R)
    g.mark_arrival(R)
    g.mark_arrival(B)
    for _ in range(3):  # pacing between A and A2
        g.mark_arrival(A)
        g.mark_arrival(A2)
    r = uct(distance_scale_m=10.0)
    r.reset("toilet", TablePrior(TABLE))
    pos = [8.0, 0.0]
    v = {i: r.value(g, i, pos) for i in (R, A, B)}
    assert v[R] == pytest.approx(math.sqrt(math.log(8)) - 0.5 * 0.8)
    assert v[A] == pytest.approx(math.sqrt(math.log(6) / 3) - 0.5 * 0.4)
    assert _node(r.select(g, pos)) == R
    assert r.last_decision.backtrack is True


def test_no_distance_variant_ignores_how_far_a_node_is():
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    near = g.add_vertex([2.0, 0.0], parent=R)
    g.add_object("towel", [2.0, 1.0], g.add_clique([2.0, 1.0]))
    far = g.add_vertex([20.0, 0.0], parent=R)
    g.add_object("sink", [20.0, 1.0], g.add_clique([20.0, 1.0]))
    g.mark_arrival(R)
    prior = TablePrior(TABLE)
    full, nodist = uct(), uct("uct_no_distance")
    assert nodist.c2 == 0.0
    for r in (full, nodist):
        r.reset("toilet", prior)
    assert g.is_descendant(_node(full.select(g, [0.0, 0.0])), near)
    assert g.is_descendant(_node(nodist.select(g, [0.0, 0.0])), far)


def test_object_level_selection_inside_the_chosen_clique():
    g = TopoGraph()
    R = g.add_vertex([0.0, 0.0])
    q = g.add_clique([3.0, 0.0])
    sink = g.add_object("sink", [3.0, 0.3], q)
    towel = g.add_object("towel", [3.0, -0.3], q)
    ghost = g.add_ghost([-8.0, 0.0], vertex=R, direction=[-1.0, 0.0])
    g.mark_arrival(R)
    r = uct()
    r.reset("toilet", TablePrior(TABLE, rollout_default=0.3))
    assert _node(r.select(g, [0.0, 0.0])) == sink  # the clique wins, then its best object
    assert r.last_decision.level1 == q and r.last_decision.focus is False
    g.mark_arrival(sink)
    assert _node(r.select(g, [2.0, 0.0])) == towel  # another view of the same clique
    assert r.last_decision.focus is True
    g.mark_arrival(towel)
    assert g.node(q).n == 1  # one visit of the clique
    assert _node(r.select(g, [2.0, 0.0])) == ghost  # the clique is done, back to level 1
    assert r.last_decision.level1 == ghost


def test_failed_nodes_are_skipped_and_nothing_left_gives_none():
    g = TopoGraph()
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([3.0, 0.0], parent=R)
    r = uct(max_failures=2)
    r.reset("toilet", TablePrior(TABLE))
    assert _node(r.select(g, [0.0, 0.0])) == A
    g.mark_failure(A)
    assert _node(r.select(g, [0.0, 0.0])) == A
    g.mark_failure(A)
    assert _node(r.select(g, [0.0, 0.0])) is None  # R is where the agent stands
    assert r.last_decision is None


def test_configs_build_and_bad_values_fail_clearly():
    names = sorted(p.stem for p in CONF.glob("*.yaml"))
    assert names == ["greedy", "random", "uct", "uct_no_bonus", "uct_no_distance"]
    for name in names:
        cfg = _composed(name)
        assert REASONERS.build(cfg).__class__.__name__.lower().startswith(cfg.type)
    from hydra import compose, initialize_config_module

    with initialize_config_module(config_module="revolt.conf", version_base="1.3"):
        cfg = compose(overrides=["+reasoner=uct_no_bonus"])
    assert REASONERS.build(cfg.reasoner).bonus == "threshold"
    with pytest.raises(ValueError, match="reasoner uct: bonus must be one of ucb, threshold; got 'none'"):
        REASONERS.build({"type": "uct", "bonus": "none"})
    with pytest.raises(ValueError, match="distance_scale_m must be a finite number > 0"):
        REASONERS.build({"type": "uct", "distance_scale_m": 0})
    with pytest.raises(TypeError, match="building reasoner 'uct' from config"):
        REASONERS.build({"type": "uct", "c3": 1.0})
    with pytest.raises(ValueError, match="candidate_types must be one of vertex, clique, black_ghost; got 'door'"):
        REASONERS.build({"type": "uct", "candidate_types": ["vertex", "door"]})
    r = uct()
    with pytest.raises(RuntimeError, match="reset"):
        _node(r.select(TopoGraph(), [0.0, 0.0]))
    with pytest.raises(KeyError, match="Unknown target category 'piano'"):
        r.reset("piano", TablePrior(TABLE))


def test_online_episode_on_a_corridor_of_rooms():
    """A scripted walk: local graphs along a corridor of rooms, select → walk → arrive."""
    prior = TablePrior(TABLE, sets={("sink", "towel"): 0.9, ("counter",): 0.05, ("sofa",): 0.2},
                       rollouts={("sink", "towel"): 0.9}, rollout_default=0.3)
    g = TopoGraph()
    r = uct(distance_scale_m=10.0)

    def rollout_ghosts():  # the paper's ghost value, given by the caller as an agent's value would be
        g.set_ghost_values({gid: prior.rollout_value([list(q) for q in g.region_sequence(gid) if q], "toilet")
                            for gid in g.ids(NodeType.BLACK_GHOST)})
    r.reset("toilet", prior)

    rooms = {0: ("sofa",), 6: ("counter",), 12: ("sink", "towel")}

    def window(x0: float, step: int):
        xs = np.arange(x0 - 2.0, x0 + 2.01, 1.0)
        verts = np.stack([xs, np.zeros_like(xs)], 1)
        cl = [clique(rx, 1.5, *[(c, rx + 0.1 * k, 1.5) for k, c in enumerate(cats)])
              for rx, cats in rooms.items() if abs(rx - x0) <= 2.5]
        return local_graph(verts, edges=[[k, k + 1] for k in range(len(xs) - 1)], cliques=cl,
                           ghosts=[(x0 + 2.3, 0.0, len(xs) - 1, 1.0, 0.0)], step=step)

    x, visited = 0.0, []
    for step in range(40):
        g.update(window(x, step), Pose2D(x, 0.0, 0.0), step)
        g.refresh_values(prior, "toilet")
        rollout_ghosts()
        pick = _node(r.select(g, [x, 0.0]))
        if pick is None:
            break
        goal = g.node(pick).position
        x = float(np.clip(goal[0], x - 3.0, x + 3.0)) if g.node(pick).type is not NodeType.OBJECT else x
        if abs(goal[0] - x) < 0.5 or g.node(pick).type is not NodeType.VERTEX:
            g.mark_arrival(pick)
            visited.append(pick)
        if g.objects("sink"):
            break
    assert g.objects("sink"), f"never reached the bathroom; graph {g}"
    counts = {t: g.count(t) for t in NodeType}
    assert counts[NodeType.CLIQUE] == 3  # one clique per room, re-observed many times
    assert counts[NodeType.VERTEX] <= 17  # one per metre of corridor, not one per window
    assert counts[NodeType.BLACK_GHOST] <= 2


def test_candidate_types_restrict_the_vertex_clique_level():
    g, n = hand_tree()
    g.mark_arrival(n["R"])
    prior = TablePrior(TABLE, sets={("sink", "towel"): 0.9}, rollout_default=0.4)
    every = uct()
    every.reset("toilet", prior)
    assert _node(every.select(g, [0.0, 0.0])) != n["G"]
    ghosts = uct(candidate_types=["black_ghost"])
    ghosts.reset("toilet", prior)
    assert _node(ghosts.select(g, [0.0, 0.0])) == n["G"]


def test_switch_margin_keeps_the_previous_pick_against_a_slightly_better_one():
    g = TopoGraph()
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([3.0, 0.0], parent=R)
    B = g.add_vertex([-3.2, 0.0], parent=R)
    g.mark_arrival(R)
    plain, sticky = uct(), uct(switch_margin=0.1)
    for r in (plain, sticky):
        r.reset("toilet", TablePrior(TABLE))
        assert _node(r.select(g, [0.0, 0.0])) == A  # nearer
    # the agent drifted west: B is now 0.4 m nearer than A (V differs by 0.5 * 0.4 / 10 = 0.02)
    assert _node(plain.select(g, [-0.3, 0.0])) == B
    assert _node(sticky.select(g, [-0.3, 0.0])) == A
    # far enough that B beats A by more than the margin: switch
    assert _node(sticky.select(g, [-1.5, 0.0])) == B
    # a kept pick that has been reached since is not kept any longer (threshold mode, where
    # an arrival does not change V: A stays a candidate with the same value)
    nb = uct("uct_no_bonus", switch_margin=0.1)
    nb.reset("toilet", TablePrior(TABLE))
    assert _node(nb.select(g, [0.0, 0.0])) == A
    assert _node(nb.select(g, [-0.3, 0.0])) == A
    g.mark_arrival(A)
    g.mark_arrival(R)
    assert _node(nb.select(g, [-0.3, 0.0])) == B
    with pytest.raises(ValueError, match="switch_margin"):
        uct(switch_margin=-1.0)


def test_a_focused_object_is_kept_until_reached():
    g = TopoGraph()
    R = g.add_vertex([0.0, 0.0])
    q = g.add_clique([3.0, 0.0])
    a = g.add_object("sink", [3.0, 0.5], q)
    b = g.add_object("sink", [3.0, -0.5], q)
    g.mark_arrival(R)
    r = uct()
    r.reset("toilet", TablePrior(TABLE))
    first = _node(r.select(g, [0.0, 0.4]))
    assert first == a  # nearer to the agent
    assert _node(r.select(g, [0.0, -0.4])) == a  # b is nearer now, but a is being viewed
    g.mark_arrival(a)
    assert _node(r.select(g, [0.0, -0.4])) == b


def test_geodesic_distance_takes_the_callers_path_lengths():
    g, n = hand_tree()
    r = uct(c2=0.5, distance_scale_m=10.0, distance="geodesic")
    r.reset("toilet", TablePrior(TABLE, sets={("sink", "towel"): 0.9}, rollout_default=0.4))
    with pytest.raises(RuntimeError, match="distance_fn"):
        r.value(g, n["G"], [0.0, 0.0])
    # a wall between the robot and G: the map's path is 9 m, not the straight 6 m
    paths = {(-6.0, 0.0): 9.0, (3.0, 0.0): 1.0, (-4.0, 0.0): np.inf}
    fn = lambda xy: np.array([paths.get(tuple(map(float, p)), 0.0) for p in xy])  # noqa: E731
    t = r.terms(g, n["G"], [0.0, 0.0], distance_fn=fn)
    assert t["distance_m"] == pytest.approx(9.0)
    assert t["value"] == pytest.approx(0.4 + 100.0 - 0.5 * 9.0 / 10)
    # the caller's cost is used as it is (it may add or subtract terms of its own)
    assert r.terms(g, n["A"], [0.0, 0.0], distance_fn=fn)["distance_m"] == pytest.approx(1.0)
    # no path on the map: the straight line plus the penalty
    assert r.terms(g, n["B"], [0.0, 0.0], distance_fn=fn)["distance_m"] == pytest.approx(4.0 + r.unreachable_penalty_m)
    bad = lambda xy: np.zeros(len(xy) + 1)  # noqa: E731
    with pytest.raises(ValueError, match="distance_fn returned"):
        r.value(g, n["G"], [0.0, 0.0], distance_fn=bad)
    # distance_fn given to select makes a euclidean reasoner's distance term geodesic for that call
    eu = uct(c2=0.5, distance_scale_m=10.0, distance="euclidean")
    eu.reset("toilet", TablePrior(TABLE, sets={("sink", "towel"): 0.9}, rollout_default=0.4))
    assert eu.terms(g, n["G"], [0.0, 0.0], distance_fn=fn)["distance_m"] == pytest.approx(9.0)
    assert eu.terms(g, n["G"], [0.0, 0.0])["distance_m"] == pytest.approx(6.0)
    assert eu.distance == "euclidean"
