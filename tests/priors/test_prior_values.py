"""prior=revolt | cooccurrence | uniform from the real configs and the shipped checkpoint."""
from __future__ import annotations

import math

import pytest

from revolt.priors.checkpoint import load_checkpoint, shipped_checkpoint_path
from revolt.registries import PRIORS

BATHROOM = ["sink", "towel", "bathtub", "shower", "mirror"]
BEDROOM = ["bed", "nightstand", "chest_of_drawers", "wardrobe"]


@pytest.fixture(scope="module")
def priors(tmp_path_factory):
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra

    out = {}
    root = tmp_path_factory.mktemp("home")
    for name in ("revolt", "cooccurrence", "uniform"):
        GlobalHydra.instance().clear()
        with initialize_config_module("revolt.conf", version_base="1.3"):
            cfg = compose("eval", overrides=[f"prior={name}", f"paths.root_dir={root}"])
        assert cfg.prior.checkpoint is None  # the default: the shipped checkpoint
        out[name] = PRIORS.build(cfg.prior)
    GlobalHydra.instance().clear()
    return out


def test_shipped_checkpoint_is_small_and_complete():
    p = shipped_checkpoint_path()
    assert p.is_file() and p.stat().st_size < 5 * 2**20
    ck = load_checkpoint(None)
    assert set(ck["nets"]) == {"object", "region", "rollout"} and ck["counts"]
    assert "toilet" in ck["categories"] and "bathroom" in ck["region_labels"]


@pytest.mark.parametrize("name", ["revolt", "cooccurrence"])
def test_toilet_ranks_above_bed_for_a_bathroom(priors, name):
    p = priors[name]
    assert p.objects_value(BATHROOM, "toilet") > p.objects_value(BATHROOM, "bed")
    assert p.objects_value(BEDROOM, "bed") == 1.0  # the target itself is among the objects
    assert p.objects_value(BEDROOM[1:], "bed") > p.objects_value(BEDROOM[1:], "toilet")
    dist = p.region_distribution(BATHROOM)
    assert max(dist, key=dist.get) == "bathroom"
    assert p.object_value("towel", "toilet") > p.object_value("towel", "sofa")


@pytest.mark.parametrize("name", ["revolt", "cooccurrence", "uniform"])
def test_values_are_probabilities(priors, name):
    p = priors[name]
    for t in ("toilet", "bed", "tv_monitor", "chair"):
        for v in (p.object_value("sofa", t), p.objects_value(BATHROOM, t), p.objects_value([], t),
                  p.rollout_value([BEDROOM, ["picture"]], t), p.rollout_value([], t)):
            assert 0.0 <= v <= 1.0
    for d in (p.region_distribution(BATHROOM), p.region_distribution([]), p.next_region_distribution([BEDROOM]),
              p.next_region_distribution([])):
        assert set(d) == set(p.region_labels)
        assert math.isclose(sum(d.values()), 1.0, rel_tol=1e-6)
    # unknown observed categories carry no information; memoised calls repeat exactly
    assert p.objects_value(BATHROOM + ["spaceship"], "toilet") == p.objects_value(BATHROOM, "toilet")
    assert p.rollout_value([BEDROOM], "toilet") == p.rollout_value([list(reversed(BEDROOM))], "toilet")


@pytest.mark.parametrize("name", ["revolt", "cooccurrence", "uniform"])
def test_unknown_target_is_a_clear_error(priors, name):
    p = priors[name]
    with pytest.raises(KeyError, match="Unknown target category 'spaceship'.*known: chair"):
        p.objects_value(BATHROOM, "spaceship")
    with pytest.raises(KeyError, match="spaceship"):
        p.rollout_value([BATHROOM], "spaceship")


def test_rollout_uses_the_house_structure(priors):
    """After a bedroom the next region is likelier a bathroom/closet/hallway than a kitchen
    (default grammar neighbours); the learned rollout and the counts agree on that."""
    for name in ("revolt", "cooccurrence"):
        d = priors[name].next_region_distribution([BEDROOM])
        assert max(d["bathroom"], d["closet"], d["hallway"]) > d["kitchen"], name


def test_uniform_is_constant(priors):
    u = priors["uniform"]
    assert u.objects_value(BATHROOM, "toilet") == u.objects_value(BATHROOM, "bed") == 0.5
    assert len(set(u.next_region_distribution([BATHROOM]).values())) == 1
    with pytest.raises(ValueError, match="prior.value"):
        PRIORS.build({"type": "uniform", "value": 2.0, "categories": ["a"], "region_labels": ["b"]})
