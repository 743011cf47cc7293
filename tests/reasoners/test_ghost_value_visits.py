"""Issue 15 items 1-2: a black ghost's ω from its own frontier (an agent's ``value=``) and
visit counts on the branch a ghost opens from (``reasoner.ghost_visits=branch``)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from omegaconf import OmegaConf
from reasoner_helpers import TablePrior

import revolt.reasoners  # noqa: F401  (registers the reasoners)
from revolt.reasoners.uct import UCTReasoner
from revolt.registries import REASONERS
from revolt.testing.compose import compose_eval
from revolt.topograph import TopoGraph

TABLE = {"sink": 0.7, "sofa": 0.2}


def uct(**kw) -> UCTReasoner:
    cfg = OmegaConf.to_container(compose_eval(["reasoner=uct"]).reasoner, resolve=True)
    r = REASONERS.build({**cfg, **kw})
    assert isinstance(r, UCTReasoner)
    return r


def room_with_two_ghosts():
    """root R with a sofa clique; two ghosts G1 (east), G2 (west) leaving R."""
    g = TopoGraph(govern_max_m=2.0)
    R = g.add_vertex([0.0, 0.0])
    q = g.add_clique([0.5, 0.5])
    g.add_object("sofa", [0.5, 0.5], q)
    G1 = g.add_ghost([4.0, 0.0], vertex=R, direction=[1.0, 0.0])
    G2 = g.add_ghost([-4.0, 0.0], vertex=R, direction=[-1.0, 0.0])
    return g, R, G1, G2


def test_region_ghosts_share_their_regions_value_frontier_ghosts_get_their_own():
    p = TablePrior(TABLE)
    g, R, G1, G2 = room_with_two_ghosts()
    g.refresh_values(p, "toilet")
    assert g.omega(G1) == pytest.approx(g.omega(G2))  # nobody set a value (value=none): the region's
    region = g.omega(G1)
    assert region == pytest.approx(p.objects_value(["sofa"], "toilet"))
    assert g.omega(G1) == pytest.approx(region)  # no P_f set yet: the region value
    g.set_ghost_values({G1: 0.9, G2: 0.1})
    assert g.omega(G1) == pytest.approx(0.9) and g.omega(G2) == pytest.approx(0.1)
    g.set_ghost_values({G1: 0.4})  # replaces the mapping: G2 back to the region value
    assert g.omega(G1) == pytest.approx(0.4) and g.omega(G2) == pytest.approx(region)
    # the UCT mean of a leaf ghost is its own ω: the better frontier wins at equal distance
    r = uct(candidate_types=["black_ghost"])
    r.reset("toilet", p)
    g.set_ghost_values({G1: 0.3, G2: 0.8})
    assert r.select(g, [0.0, 0.0]).node == G2
    g.set_ghost_values({G1: 0.8, G2: 0.3})
    assert r.select(g, [0.0, 0.0]).node == G1


def test_set_ghost_values_rejects_non_ghosts_and_values_outside_0_1():
    g, R, G1, _ = room_with_two_ghosts()
    with pytest.raises(ValueError, match="not a black ghost"):
        g.set_ghost_values({R: 0.5})
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        g.set_ghost_values({G1: 1.5})


def branchy():
    """R → A → A2, R → B; ghosts GA (on A), GA2 (on A2), GB (on B), GR (on R)."""
    g = TopoGraph(govern_max_m=0.1)
    R = g.add_vertex([0.0, 0.0])
    A = g.add_vertex([3.0, 0.0], parent=R)
    A2 = g.add_vertex([6.0, 0.0], parent=A)
    B = g.add_vertex([-3.0, 0.0], parent=R)
    GA = g.add_ghost([3.0, 2.0], vertex=A, direction=[0.0, 1.0])
    GA2 = g.add_ghost([8.0, 0.0], vertex=A2, direction=[1.0, 0.0])
    GB = g.add_ghost([-5.0, 0.0], vertex=B, direction=[-1.0, 0.0])
    GR = g.add_ghost([0.0, -2.0], vertex=R, direction=[0.0, -1.0])
    return g, (R, A, A2, B), (GA, GA2, GB, GR)


def test_branch_visit_counts_of_ghosts_are_their_vertex_subtree_and_its_parents():
    g, (R, A, A2, B), (GA, GA2, GB, GR) = branchy()
    for v, k in ((R, 1), (A, 2), (A2, 1)):
        for _ in range(k):
            g.mark_arrival(v)
            g.mark_arrival(R if v != R else A)  # leave, so the next arrival counts
    # n: R 1+... count them from the graph, the test checks the mapping, not mark_arrival
    n = {v: g.node(v).n for v in (R, A, A2, B)}
    N = {A2: n[A2], A: n[A] + n[A2], B: n[B], R: n[R] + n[A] + n[A2] + n[B]}
    assert n[B] == 0 and n[A2] >= 1
    p = TablePrior(TABLE)
    r = uct(candidate_types=["black_ghost"], ghost_visits="branch")
    r.reset("toilet", p)
    st = r._tree(g)
    rows = np.array([st.index[x] for x in (GA, GA2, GB, GR)])
    nn, NN = r.visit_counts(g, st, rows)
    assert nn.tolist() == [N[A], N[A2], N[B], N[R]]
    assert NN.tolist() == [N[R], N[A], N[R], N[R]]  # the root ghost: its own vertex's N
    own = uct(candidate_types=["black_ghost"])
    own.reset("toilet", p)
    assert own.visit_counts(g, st, rows)[0].tolist() == [0, 0, 0, 0]
    # the bonus is UCB on those counts; the never-visited branch B gets unvisited_bonus
    t = r.terms(g, GA, [0.0, 0.0])
    assert t["bonus"] == pytest.approx(math.sqrt(math.log(N[R]) / N[A]))
    assert r.terms(g, GB, [0.0, 0.0])["bonus"] == pytest.approx(100.0)
    assert r.terms(g, GA2, [0.0, 0.0])["bonus"] == pytest.approx(math.sqrt(math.log(N[A]) / N[A2]))
    with pytest.raises(ValueError, match="ghost_visits"):
        uct(ghost_visits="ghost")


def test_an_explored_ghost_counts_in_its_branch():
    g, (R, A, A2, B), (GA, GA2, GB, GR) = branchy()
    p = TablePrior(TABLE)
    r = uct(candidate_types=["black_ghost"], ghost_visits="branch", unvisited_bonus=1.0)
    r.reset("toilet", p)
    assert r.terms(g, GB, [0.0, 0.0])["n"] == 0
    extra = g.add_ghost([-3.0, 2.0], vertex=B, direction=[0.0, 1.0])
    g.mark_arrival(extra)  # reached: removed, its arrival stays in B's N
    assert extra not in g
    t = r.terms(g, GB, [0.0, 0.0])
    assert t["n"] == 1
    assert t["bonus"] == pytest.approx(math.sqrt(math.log(t["N"]) / 1.0))
