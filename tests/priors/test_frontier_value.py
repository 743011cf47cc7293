"""The per-frontier value P_f = sum_l p(l | E_f) p(t | l) (revolt/priors/frontier_value.py) on the
shipped checkpoint's real priors: each case is recomputed from the priors' own tables."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from revolt.errors import ConfigError
from revolt.planners.grid import OccupancyGrid
from revolt.priors.cooccurrence import CooccurrencePrior
from revolt.priors.frontier_value import (door_gap, frontier_label_distribution,
                                          frontier_value, target_given_label)
from revolt.values.prior import PriorFrontierValue
from revolt.priors.revolt_prior import RevoltPrior
from revolt.priors.uniform import UniformPrior


@pytest.fixture(scope="module")
def counting():
    return CooccurrencePrior()


@pytest.fixture(scope="module")
def learned():
    return RevoltPrior()


def _two(prior):
    """Two categories of the vocabulary other than the target, and the target."""
    cats = [c for c in prior.categories]
    target = "toilet" if "toilet" in cats else cats[0]
    others = [c for c in cats if c != target]
    return target, others[0], others[1]


def test_p_target_given_label_is_each_priors_own_label_value(counting, learned):
    t, _, _ = _two(counting)
    ti = counting.categories.index(t)
    assert np.allclose(target_given_label(counting, t), counting.tables.p_cat_label[:, ti])
    z = learned.category_embedding(t)
    want = 1 / (1 + np.exp(-(learned.r_l @ z)))
    assert np.allclose(target_given_label(learned, t), want)
    u = UniformPrior(value=0.25, categories=["a", "b"], region_labels=["x", "y", "z"])
    assert np.allclose(target_given_label(u, "a"), [0.25] * 3)
    with pytest.raises(KeyError):
        target_given_label(counting, "no_such_category")


@pytest.mark.parametrize("which", ["counting", "learned"])
def test_a_door_gap_with_nothing_beyond_is_the_rollout(which, request):
    """pi = 1, B empty: P_f = sum_l p_next(l | A) p(t | l), which is the prior's rollout_value([A], t)."""
    prior = request.getfixturevalue(which)
    t, a, b = _two(prior)
    for around in ([a], [a, b], []):
        got = frontier_value(prior, t, around, [], 1.0)
        assert got == pytest.approx(prior.rollout_value([sorted(set(around))], t), abs=1e-9)


def test_an_open_frontier_that_continues_the_region_is_the_region_value(counting):
    """pi = 0: P_f = sum_l p(l | A u B) p(t | l) = the counting prior's objects_value(A u B, t)."""
    t, a, b = _two(counting)
    assert frontier_value(counting, t, [a], [b], 0.0) == pytest.approx(counting.objects_value([a, b], t), abs=1e-9)
    assert frontier_value(counting, t, [], [], 0.0) == pytest.approx(counting.objects_value([], t), abs=1e-9)


def test_what_is_seen_beyond_a_door_updates_the_next_region_by_its_likelihood(counting):
    """pi = 1: p(l) ∝ p_next(l | A) prod_{c in B} p(c | l) (naive Bayes counts: p(l | B) / p(l))."""
    t, a, b = _two(counting)
    tab = counting.tables
    ai, bi, ti = (counting.categories.index(c) for c in (a, b, t))
    p_next = tab.label_posterior([ai]) @ tab.trans
    p_next = p_next / p_next.sum()
    post = p_next * tab.p_cat_label[:, bi]
    post = post / post.sum()
    assert np.allclose(frontier_label_distribution(counting, [a], [b], 1.0), post)
    want = float(post @ tab.p_cat_label[:, ti])
    assert frontier_value(counting, t, [a], [b], 1.0) == pytest.approx(want, abs=1e-12)
    # the mixture: pi weighs the new-region and same-region values linearly
    same = counting.objects_value([a, b], t)
    assert frontier_value(counting, t, [a], [b], 0.3) == pytest.approx(0.3 * want + 0.7 * same, abs=1e-12)
    # and the beyond evidence matters (not the plain rollout)
    assert not math.isclose(want, counting.rollout_value([[a]], t), abs_tol=1e-6)


def test_the_target_seen_beyond_gives_one(counting, learned):
    for prior in (counting, learned):
        t, a, _ = _two(prior)
        assert frontier_value(prior, t, [a], [a, t], 0.3) == 1.0


def test_objects_split_into_around_and_beyond_by_the_frontier_direction(counting):
    t, a, b = _two(counting)
    prov = PriorFrontierValue(counting, beyond_radius_m=2.0, around_radius_m=1.5)
    objs = [SimpleNamespace(category=a, position=np.array([-1.0, 0.0])),   # behind, 1 m: around
            SimpleNamespace(category=b, position=np.array([1.2, 0.5])),    # ahead, 1.3 m: beyond
            SimpleNamespace(category=t, position=np.array([0.0, -1.9])),   # beside-behind, 1.9 m > 1.5: neither
            SimpleNamespace(category=t, position=np.array([3.0, 0.0]))]    # ahead, 3 m > 2: neither
    prov.bind(SimpleNamespace(objects=objs, grid=None))  # the agent's core: its memory
    prov.reset(SimpleNamespace(target=t))  # only the target is read
    p = prov.value(np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]))
    assert prov.last[0][:3] == ((a,), (b,), False)
    assert p[0] == pytest.approx(frontier_value(counting, t, [a], [b], 0.3), abs=1e-12)
    # the opposite direction swaps them: b is now around ... (a beyond)
    p2 = prov.value(np.array([[0.0, 0.0]]), np.array([[-1.0, 0.0]]))
    assert prov.last[0][:2] == ((b,), (a,))
    assert p2[0] == pytest.approx(frontier_value(counting, t, [b], [a], 0.3), abs=1e-12)


def _walls(gap_m: float) -> OccupancyGrid:
    """A wall along x = 2 with a gap of ``gap_m`` centred on y = 0, free space on x < 2."""
    g = OccupancyGrid(resolution_m=0.05, size_m=8.0)
    g.logodds[:] = -1.0
    for y in np.arange(-3.0, 3.0, 0.025):
        if abs(y) > gap_m / 2:
            g.mark_occupied(np.array([[2.0, y]]))
    g._cache.clear()
    return g


@pytest.mark.parametrize("gap,want", [(0.9, True), (1.3, True), (2.0, False)])
def test_door_gap_from_walls_on_both_sides(gap, want):
    g = _walls(gap)
    assert door_gap(g.occupied, g.world_to_cell, g.resolution_m, np.array([2.0, 0.0]), np.array([1.0, 0.0]),
                    1.4) is want


def test_no_wall_on_one_side_is_no_door():
    g = OccupancyGrid(resolution_m=0.05, size_m=8.0)
    g.logodds[:] = -1.0
    for y in np.arange(0.5, 3.0, 0.025):
        g.mark_occupied(np.array([[2.0, y]]))
    g._cache.clear()
    assert not door_gap(g.occupied, g.world_to_cell, g.resolution_m, np.array([2.0, 0.0]), np.array([1.0, 0.0]), 1.4)
    assert not door_gap(g.occupied, g.world_to_cell, g.resolution_m, np.array([2.0, 0.0]), np.zeros(2), 1.4)


def test_the_provider_uses_pi_one_at_a_door(counting):
    t, a, _ = _two(counting)
    g = _walls(1.0)
    objs = [SimpleNamespace(category=a, position=np.array([1.0, 0.0]))]
    prov = PriorFrontierValue(counting, open_new_region=0.0)
    prov.bind(SimpleNamespace(objects=objs, grid=g))
    prov.reset(SimpleNamespace(target=t))  # only the target is read
    p = prov.value(np.array([[2.0, 0.0], [0.0, 2.5]]), np.array([[1.0, 0.0], [0.0, 1.0]]))
    assert [e[2] for e in prov.last] == [True, False]
    assert p[0] == pytest.approx(counting.rollout_value([[a]], t), abs=1e-12)     # door: the next region
    assert p[1] == pytest.approx(counting.objects_value([a], t), abs=1e-12)        # no door, pi = 0: same region


def test_bad_settings_name_the_field(counting):
    with pytest.raises(ConfigError, match="value.open_new_region"):
        PriorFrontierValue(counting, open_new_region=1.5)
    with pytest.raises(ConfigError, match="value.door_width_m"):
        PriorFrontierValue(counting, door_width_m=0)
    prov = PriorFrontierValue(counting)
    with pytest.raises(RuntimeError):
        prov.value(np.zeros((1, 2)), np.zeros((1, 2)))


def _door_gap_per_sample(occupied, cell_of, resolution_m, point, direction, door_width_m):
    """The definition sample by sample (what door_gap computes at once)."""
    d = np.asarray(direction, dtype=np.float64)
    if not np.linalg.norm(d) > 0:
        return False
    d = d / np.linalg.norm(d)
    perp = np.array([-d[1], d[0]])
    hits = []
    for side in (1.0, -1.0):
        hit = None
        for s in np.arange(0.0, door_width_m + resolution_m, resolution_m / 2):
            rc = cell_of(point + side * s * perp)
            if not (0 <= rc[0] < occupied.shape[0] and 0 <= rc[1] < occupied.shape[1]):
                break
            if occupied[rc[0], rc[1]]:
                hit = s
                break
        if hit is None:
            return False
        hits.append(hit)
    return bool(hits[0] + hits[1] <= door_width_m)


def test_door_gap_agrees_with_the_per_sample_definition():
    rng = np.random.default_rng(0)
    g = OccupancyGrid(resolution_m=0.05, size_m=3.0)
    seen = set()
    for _ in range(400):
        occ = rng.random(g.shape) < rng.uniform(0.005, 0.05)
        p = rng.uniform(-1.6, 1.6, 2)  # near the edges some samples leave the grid
        d = rng.normal(size=2)
        w = float(rng.uniform(0.3, 1.6))
        want = _door_gap_per_sample(occ, g.world_to_cell, g.resolution_m, p, d, w)
        assert door_gap(occ, g.world_to_cell, g.resolution_m, p, d, w) is want
        seen.add(want)
    assert seen == {True, False}
