"""The frontier-value head (issue 15, item 3): its samples, training, checkpoint, provider and task."""
from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from revolt.errors import ConfigError, InputError
from revolt.priors.checkpoint import CheckpointError, CheckpointNotFound
from revolt.priors.frontier_data import FrontierSamples, SnapshotParams, house_samples, samples_from_houses
from revolt.priors.frontier_head import (
    FrontierHead,
    binary_metrics,
    load_head,
    save_head,
    shipped_head_path,
    train_head,
)
from revolt.scenes.house import Door, House, HouseObject, Region
from revolt.types import AgentContext, CameraIntrinsics, CameraModel
from revolt.values.head import HeadFrontierValue

CAM = CameraModel(CameraIntrinsics(80, 60, 79.0))

CATS = ["chair", "toilet", "bed", "sink"]
LABS = ["living room", "bathroom", "bedroom"]


def _obj(i, cat, x, y, rid):
    return HouseObject(i, cat, (x, y, 0.4), (0.5, 0.5, 0.8), rid)


def two_rooms() -> House:
    """A [0,4]x[0,4] living room and a [4,8]x[0,4] bathroom joined by a door at (4, 2)."""
    regions = [Region(0, "living room", [(0, 0), (4, 0), (4, 4), (0, 4)]),
               Region(1, "bathroom", [(4, 0), (8, 0), (8, 4), (4, 4)])]
    doors = [Door(0, (4.0, 2.0), 0.9, "y", (0, 1))]
    objects = [_obj(0, "chair", 1.0, 2.0, 0), _obj(1, "toilet", 5.0, 2.0, 1), _obj(2, "bed", 7.5, 3.5, 1),
               _obj(3, "sofa", 2.0, 1.0, 0)]  # sofa: outside CATS, skipped
    return House("two", regions, doors, [], objects, (0.0, 0.0, 8.0, 4.0))


def test_door_samples_record_the_evidence_on_each_side_and_the_room_behind():
    p = SnapshotParams(snapshots=8, max_revealed=1, keep_min=1.0, glimpse_max=0.0, open_frontiers=0)
    rows = house_samples(two_rooms(), CATS, LABS, p, np.random.default_rng(0))
    assert rows and all(door for _a, _b, door, _l, _h in rows)
    seen = {}
    for around, beyond, _door, label, holds in rows:
        seen[label] = (around, beyond, holds)
    # from the living room: the chair (3 m behind the door) is around, nothing glimpsed, the bathroom holds toilet+bed
    a, b, h = seen[LABS.index("bathroom")]
    assert a == {CATS.index("chair")} and b == set() and h == {CATS.index("toilet"), CATS.index("bed")}
    # from the bathroom: the toilet is around; the bed is 3.8 m from the door: outside A_f
    a, b, h = seen[LABS.index("living room")]
    assert a == {CATS.index("toilet")} and b == set() and h == {CATS.index("chair")}


def test_glimpses_put_objects_through_the_door_into_beyond():
    p = SnapshotParams(snapshots=40, max_revealed=1, keep_min=1.0, glimpse_max=1.0, open_frontiers=0)
    rows = house_samples(two_rooms(), CATS, LABS, p, np.random.default_rng(1))
    into_bath = [b for _a, b, _d, lab, _h in rows if lab == LABS.index("bathroom")]
    # the toilet (1 m beyond the door) is sometimes glimpsed, the bed (3.8 m) never
    assert any(CATS.index("toilet") in b for b in into_bath) and not any(CATS.index("bed") in b for b in into_bath)


def test_open_frontiers_lead_into_the_region_at_the_lookahead_point():
    h = two_rooms()
    p = SnapshotParams(snapshots=30, max_revealed=1, keep_min=1.0, glimpse_max=0.0, open_frontiers=2)
    rows = house_samples(h, CATS, LABS, p, np.random.default_rng(2))
    opens = [r for r in rows if not r[2]]
    assert len(opens) == 60
    for around, beyond, _d, label, holds in opens:
        assert beyond == set()  # glimpse_max = 0: the unknown side is unseen
        assert holds == ({CATS.index("chair")} if label == 0 else {CATS.index("toilet"), CATS.index("bed")})


def test_samples_are_seeded_and_arrays_match_the_rows():
    h = two_rooms()
    a = samples_from_houses([h, h], CATS, LABS, SnapshotParams(snapshots=5), seed=3)
    b = samples_from_houses([h, h], CATS, LABS, SnapshotParams(snapshots=5), seed=3)
    c = samples_from_houses([h, h], CATS, LABS, SnapshotParams(snapshots=5), seed=4)
    assert np.array_equal(a.features(), b.features()) and np.array_equal(a.holds, b.holds)
    assert not (len(a) == len(c) and np.array_equal(a.features(), c.features()))
    assert a.features().shape == (len(a), 2 * len(CATS) + 1) and set(a.house.tolist()) == {0, 1}


def test_sampling_parameters_are_checked():
    with pytest.raises(ConfigError, match="frontier.sampling.keep_min"):
        SnapshotParams(keep_min=1.5).check()
    with pytest.raises(ConfigError, match="frontier.sampling.beyond_radius_m"):
        SnapshotParams(beyond_radius_m=0).check()


def test_binary_metrics_match_hand_computed_values():
    m = binary_metrics(np.array([0.1, 0.4, 0.35, 0.8]), np.array([0, 0, 1, 1]))
    assert m["auc"] == pytest.approx(0.75) and m["accuracy"] == pytest.approx(0.75)
    assert m["brier"] == pytest.approx((0.01 + 0.16 + 0.4225 + 0.04) / 4)
    assert binary_metrics(np.array([0.5, 0.5]), np.array([0, 1]))["auc"] == pytest.approx(0.5)  # ties


def _planted(n: int, seed: int) -> FrontierSamples:
    """holds[toilet] iff a sink is around or the frontier is a door; label bathroom iff so, else bedroom."""
    rng = np.random.default_rng(seed)
    around = rng.random((n, len(CATS))) < 0.3
    beyond = rng.random((n, len(CATS))) < 0.1
    door = rng.random(n) < 0.5
    rule = around[:, CATS.index("sink")] | door
    holds = np.zeros((n, len(CATS)), dtype=bool)
    holds[:, CATS.index("toilet")] = rule
    label = np.where(rule, LABS.index("bathroom"), LABS.index("bedroom"))
    return FrontierSamples(CATS, LABS, around, beyond, door, label, holds, np.arange(n))


@pytest.fixture
def one_thread():
    before = torch.get_num_threads()
    torch.set_num_threads(1)  # these tiny nets: 1 thread is fastest on a shared machine
    yield
    torch.set_num_threads(before)


def test_the_head_learns_a_planted_rule_and_round_trips_through_its_checkpoint(tmp_path, one_thread):
    net, hist = train_head(_planted(1500, 0), _planted(300, 1), hidden=16, epochs=40, lr=0.02, seed=0)
    assert hist and hist[-1]["val_loss"] < hist[0]["val_loss"]
    val = _planted(400, 2)
    pt, pl = net.predict(val.features())
    t = CATS.index("toilet")
    assert binary_metrics(pt[:, t], val.holds[:, t])["accuracy"] > 0.97
    assert (pl.argmax(1) == val.label).mean() > 0.97
    assert pt[:, CATS.index("bed")].max() < 0.2  # never held: low everywhere
    path = save_head(net, CATS, LABS, tmp_path / "h.pt", evidence={"beyond_radius_m": 3.0, "around_radius_m": 3.0})
    net2, ck = load_head(path)
    assert ck["categories"] == CATS and np.allclose(net2.predict(val.features())[0], pt)


def test_a_head_checkpoint_of_another_shape_names_file_and_field(tmp_path):
    net = FrontierHead(len(CATS), len(LABS), 8)
    path = save_head(net, CATS, LABS, tmp_path / "h.pt", evidence={})
    ck = torch.load(path, weights_only=True)
    ck["state"]["target.weight"] = torch.zeros(len(CATS) + 1, 8)
    torch.save(ck, tmp_path / "bad.pt")
    with pytest.raises(CheckpointError) as e:
        load_head(tmp_path / "bad.pt")
    assert "bad.pt" in str(e.value) and "state.target.weight" in str(e.value) and isinstance(e.value, InputError)
    ck["state"]["target.weight"] = torch.zeros(len(CATS), 8)
    ck["categories"] = CATS[:-1]
    torch.save(ck, tmp_path / "vocab.pt")
    with pytest.raises(CheckpointError, match="hparams.num_categories"):
        load_head(tmp_path / "vocab.pt")
    torch.save({"format": "revolt-priors"}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="format"):
        load_head(tmp_path / "other.pt")
    with pytest.raises(CheckpointNotFound, match="value.checkpoint"):
        load_head(tmp_path / "none.pt")


def test_the_shipped_head_loads_and_the_provider_uses_it_on_the_agents_evidence():
    assert shipped_head_path().is_file()
    prov = HeadFrontierValue()
    cats = prov.categories
    objs = [SimpleNamespace(category="toilet", position=np.array([5.0, 2.0])),   # beyond the first frontier
            SimpleNamespace(category="bed", position=np.array([-1.0, 0.0])),     # around both
            SimpleNamespace(category="no_such_thing", position=np.array([0.5, 0.0]))]
    prov.bind(SimpleNamespace(objects=objs, grid=None))  # the agent's core: its memory
    prov.reset(AgentContext(target="toilet", camera=CAM))
    pts = np.array([[4.0, 2.0], [0.0, 0.0]])
    dirs = np.array([[1.0, 0.0], [0.0, -1.0]])
    v = prov.value(pts, dirs)
    assert v[0] == 1.0  # the target among B_f
    assert prov.last[1][0] == ("bed",) and prov.last[1][1] == ()
    x = np.zeros((1, 2 * len(cats) + 1), dtype=np.float32)
    x[0, cats.index("bed")] = 1.0
    assert v[1] == pytest.approx(prov.net.predict(x)[0][0, cats.index("toilet")])
    prov.reset(AgentContext(target="bed", camera=CAM))
    assert 0.0 <= prov.value(pts, dirs)[0] < 1.0
    with pytest.raises(ConfigError, match="categories"):
        prov.reset(AgentContext(target="unicorn", camera=CAM))


def test_semantic_frontier_selects_the_head_by_config_and_keeps_the_prior_by_default():
    from revolt.testing.compose import agent_from_yaml
    from revolt.values.prior import PriorFrontierValue

    default = agent_from_yaml(["agent=semantic_frontier", "prior=cooccurrence"])
    assert isinstance(default.exploration.provider, PriorFrontierValue)
    head = agent_from_yaml(["agent=semantic_frontier", "value=head"])
    assert isinstance(head.exploration.provider, HeadFrontierValue) and head.value_provider is head.exploration.provider
    with pytest.raises(ConfigError, match="agent.value"):  # the old string flag is gone
        agent_from_yaml(["agent=semantic_frontier"], value="head")


def test_the_task_trains_scores_and_caches(tmp_path):
    from revolt.priors.frontier_task import run_from_config

    cfg = {"out_dir": str(tmp_path / "run"), "paths": {"cache_dir": str(tmp_path / "cache")},
           "trainer": {"progress": False},
           "data": {"workers": 1},
           "frontier": {"houses": {"train": 5, "val": 2}, "sampling": {"snapshots": 3}, "epochs": 3, "hidden": 8}}
    m = run_from_config(cfg)
    for name in ("head", "cooccurrence", "revolt", "category_oracle"):
        assert 0.0 <= m[name]["brier"] <= 1.0 and 0.0 <= m[name]["accuracy"] <= 1.0
    assert m["pairs"] > 0 and m["epochs_run"] == 3
    saved = json.loads((tmp_path / "run" / "frontier_metrics.json").read_text())
    assert saved["head"]["auc"] == m["head"]["auc"]
    net, ck = load_head(tmp_path / "run" / "frontier_head.pt")
    assert ck["meta"]["houses"] == {"train": 5, "val": 2}
    cached = sorted(p.name for p in (tmp_path / "cache" / "frontier_head").iterdir())
    assert len(cached) == 4  # train / val samples and tables
    again = run_from_config({**cfg, "mode": "eval", "frontier": {**cfg["frontier"], "head": str(tmp_path / "run" / "frontier_head.pt")}})
    assert again["head"]["auc"] == pytest.approx(m["head"]["auc"]) and again["mode"] == "eval"
    with pytest.raises(ConfigError, match="frontier.hiden"):
        run_from_config({**cfg, "frontier": {"hiden": 3}})


def test_revolt_train_from_the_cli_does_not_trip_over_the_rl_block(cli_env, tmp_path):
    """conf/train.yaml's defaults add task=ppo's ``rl`` block; the priors and head tasks' strict merge
    must not see it (it did: ``rl: unknown key``). A missing checkpoint is the first real error."""
    import subprocess

    out = subprocess.run(["revolt-train", "mode=eval", f"checkpoint={tmp_path / 'none.pt'}",
                          f"hydra.run.dir={tmp_path / 'run'}"], env=cli_env, cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode != 0
    assert "none.pt" in out.stderr and "rl: unknown key" not in out.stderr, out.stderr[-2000:]
