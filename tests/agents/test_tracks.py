"""Target tracks: fusion, the posterior, negative evidence, verification before STOP (revolt/agents/tracks.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from revolt.agents.frontier import FrontierAgent
from revolt.agents.tracks import TargetTracks, Track, build_tracks
from revolt.conf import __file__ as conf_init
from revolt.errors import ConfigError
from revolt.eval.runner import EpisodeOptions, EpisodeRunner
from revolt.simulators.prochouse import ProcHouseSimulator
from revolt.testing.scenes import toy_episode
from revolt.types import Action, AgentContext, CameraIntrinsics, CameraModel, Detection, Pose2D

CAM = CameraModel(CameraIntrinsics(160, 120, 79.0), height_m=0.88, min_depth_m=0.5, max_depth_m=5.0)
IDENTITY = [[0.0, 0.0], [1.0, 1.0]]


def tracks(**kw) -> TargetTracks:
    t = TargetTracks(**{"calibration": IDENTITY, "base_rate": 0.9, "p_hit_real": 0.9, "p_hit_false": 0.2, **kw})
    t.reset("chair", CAM, True)
    return t


def test_posterior_formula_by_hand():
    t = tracks()
    tr = Track("chair", np.zeros(2), np.zeros(2))
    tr.hits = {(0, 1): 0.8}
    assert t.posterior(tr) == pytest.approx(0.8)  # one hit: the calibrated score itself
    # a second hit cell at 0.6: odds 4 * [(0.6/0.4) / (0.9/0.1)] * (0.9/0.2) = 4 * (1/6) * 4.5 = 3 -> 0.75
    tr.hits[(1, 1)] = 0.6
    assert t.posterior(tr) == pytest.approx(0.75)
    # a miss cell (2 frames): odds * (1 - 0.9)/(1 - 0.2) = 3 * 0.125 = 0.375 -> 0.375 / 1.375
    tr.miss_frames = {(2, 1): 2, (3, 1): 1, (0, 1): 5}  # (3, 1): one frame only; (0, 1): a hit cell
    assert t.posterior(tr) == pytest.approx(0.375 / 1.375)


def test_calibration_interpolates_its_knots():
    t = TargetTracks(calibration=[[0.4, 0.1], [0.8, 0.9]])
    assert t.calibrated(0.6) == pytest.approx(0.5) and t.calibrated(0.1) == 0.1 and t.calibrated(0.95) == 0.9


def det(x, y, score=0.9, cat="chair", z=0.5):
    return Detection(cat, score, (70, 50, 90, 70), position=np.array([x, y, z]), nearest=np.array([x - 0.2, y, z]))


def free_depth(d=4.9):
    return np.full((120, 160), d, np.float32)


def test_fusion_per_category_and_radius():
    t = tracks()
    p = Pose2D(0.0, 0.0, 0.0)
    t.update([det(2.0, 0.0), det(2.3, 0.1), det(2.0, 0.0, cat="sofa"), det(4.0, 0.0)], p, None, 0)
    assert sorted((tr.category, tr.count) for tr in t.tracks) == [("chair", 1), ("chair", 1), ("sofa", 1)]
    a = t.tracks[0]
    assert a.hits and a.posterior == pytest.approx(0.9)


def test_negative_evidence_rejects_a_phantom_and_it_is_never_chased_again():
    t = tracks(reject_threshold=0.3, stop_threshold=0.9)
    t.update([det(2.0, 0.0, score=0.8)], Pose2D(0.0, 0.0, 0.0), free_depth(), 0)
    tr = t.tracks[0]
    assert t.chaseable(tr) and tr.posterior == pytest.approx(0.8)
    # frames from the hit's own view cell (same sector, band 1.5-3 m) without a detection count nothing
    t.update([], Pose2D(0.2, 0.0, 0.0), free_depth(), 1)
    t.update([], Pose2D(0.2, 0.0, 0.0), free_depth(), 2)
    assert tr.posterior == pytest.approx(0.8)
    # closer (band < 1.5 m), the missing frames count as one miss cell
    for s in range(1, 4):
        t.update([], Pose2D(0.8, 0.0, 0.0), free_depth(), s)
    assert tr.posterior == pytest.approx(1 / (1 + 1 / (4 * 0.125)))  # odds 4 * 0.125 = 0.5
    # occluded (a wall 0.8 m ahead) or out of the field of view: no evidence
    t.update([], Pose2D(0.0, 1.0, 0.0), free_depth(0.8), 4)
    t.update([], Pose2D(0.0, 0.0, math.pi), free_depth(), 5)
    assert len([c for c, n in tr.miss_frames.items() if n >= 2 and c not in tr.hits]) == 1
    # another view cell (from the side, 90 degrees round, facing it) without a detection: a second miss
    for s in range(6, 8):
        t.update([], Pose2D(2.0, -1.5, math.pi / 2), free_depth(), s)
    assert tr.posterior == pytest.approx(1 / (1 + 1 / (4 * 0.125 ** 2)))
    assert not t.chaseable(tr) and tr.rejected
    # seen again at the same place: it joins the rejected hypothesis, which stays rejected
    t.update([det(2.1, 0.0, score=0.95)], Pose2D(0.0, 0.0, 0.0), free_depth(), 8)
    assert len(t.tracks) == 1 and tr.rejected and not t.chaseable(tr)
    assert t.stop_decision(tr) == "reject"


def test_stop_decision_and_verification_switch():
    t = tracks(stop_threshold=0.9, reject_threshold=0.3, max_looks=1)
    tr = Track("chair", np.zeros(2), np.zeros(2), hits={(0, 0): 0.8})
    assert t.stop_decision(tr) == "look"
    tr.looks = 1
    assert t.stop_decision(tr) == "reject" and tr.rejected
    tr2 = Track("chair", np.zeros(2), np.zeros(2), hits={(0, 0): 0.95})
    assert t.stop_decision(tr2) == "stop" and tr2.verified
    off = tracks(verify=False)
    assert off.stop_decision(Track("chair", np.zeros(2), np.zeros(2), hits={(0, 0): 0.1})) == "stop"


@pytest.mark.parametrize("kw,field", [
    ({"calibration": []}, "agent.tracks.calibration"),
    ({"p_hit_false": 0.95}, "agent.tracks.p_hit_false"),
    ({"stop_threshold": 1.5}, "agent.tracks.stop_threshold"),
    ({"stop_thresold": 0.5}, "agent.tracks"),
])
def test_bad_track_configs(kw, field):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        build_tracks(kw)


def test_shipped_tracks_block_equals_the_constructor_defaults():
    import inspect
    from pathlib import Path

    for agent in ("frontier", "revolt", "semexp"):
        block = yaml.safe_load((Path(conf_init).parent / "agent" / f"{agent}.yaml").read_text())["tracks"]
        defaults = {k: p.default for k, p in inspect.signature(TargetTracks.__init__).parameters.items() if k != "self"}
        assert set(block) == set(defaults), agent
        for k, v in block.items():
            d = defaults[k]
            norm = (lambda x: [list(map(float, r)) if isinstance(r, (list, tuple)) else float(r) for r in x]
                    if isinstance(x, (list, tuple)) else x)
            assert norm(v) == norm(d), (agent, k, v, d)


@pytest.fixture(scope="module")
def sim():
    s = ProcHouseSimulator()
    yield s
    s.close()


def _phantom_detector(sim, ep):
    """A realistic detector whose chair, seen from the start, is a phantom 'table' (seed found by search)."""
    from revolt.registries import DETECTORS

    cfg = {"type": "realistic", "categories": ["table", "chair", "picture"], "confusion_prob": 0.0,
           "phantom_object_prob": 1.0, "phantom_wall_prob": 0.0, "phantom_fire_prob": 1.0,
           "phantom_half_width_deg": [30, 30], "phantom_near_m": [0.5, 0.5], "phantom_span_m": [6, 6],
           "error_score": [0.6, 0.65], "score_noise": 0.0}
    sim.reset(ep)
    labels = dict(sim.semantic_labels)
    chair = next(k for k, c in labels.items() if c == "chair")
    for seed in range(200):
        d = DETECTORS.build({**cfg, "seed": seed})
        d.reset(AgentContext(target="table", camera=sim.camera, semantic_labels=labels, episode_id=ep.episode_id))
        a = d.errors.object_anchor.get(chair)
        # the start view of the chair in the episode frame (the start pose (2, 1, pi) is its origin, the
        # chair at (1, 1) is 1 m ahead): bearing chair -> camera = pi
        if a is not None and a[0] == "table" and abs(math.remainder(a[1] - math.pi, 2 * math.pi)) < math.radians(20):
            return cfg, seed
    raise AssertionError("no seed makes the chair a phantom table from the start")


def test_a_phantom_is_looked_at_again_rejected_and_never_chased_twice(sim):
    ep = toy_episode(sim, 2, "table", (2.0, 1.0), math.pi, "v1")
    cfg, seed = _phantom_detector(sim, ep)
    ag = FrontierAgent(detector=cfg, controller={"type": "astar"}, seed=seed, tracks={"max_looks": 2})
    obs = sim.reset(ep)
    ag.seed(seed)
    ag.reset(AgentContext(target="table", camera=sim.camera, action_spec=sim.action_spec,
                          agent_radius_m=sim.agent_radius_m, semantic_labels=dict(sim.semantic_labels),
                          episode_id=ep.episode_id, scene_id=ep.scene_id))
    log = []
    for _ in range(300):
        a = ag.act(obs)
        core = ag.core
        chased = core._look["track"] if core._look is not None else core.goal_object  # approached or looked at
        log.append((core.goal_kind, chased, [t for t in core.objects if t.rejected]))
        if a == Action.STOP:
            break
        obs = sim.step(a)
    chair = Pose2D(2.0, 1.0, math.pi).to_local(np.array([1.0, 1.0]))  # episode frame
    phantom = [t for t in ag.objects if t.category == "table" and np.linalg.norm(t.position - chair) < 0.6]
    assert phantom, "the chair was seen as a table"
    ph = phantom[0]
    assert ph.rejected and ph.looks >= 1
    assert any(kind == "verify" for kind, _, _ in log), "it looked again before deciding"
    first = next(i for i, (_, _, rej) in enumerate(log) if any(t is ph for t in rej))
    assert any(g is ph for _, g, _ in log[:first + 1]), "it went for the phantom first"
    assert not any(g is ph for _, g, _ in log[first + 1:]), "and never again after rejecting it"
    # the episode's verification counters (agent_metrics of the record)
    m = ag.episode_metrics()
    rejected_now = [t for t in ag.objects if t.rejected]
    assert m["verify_rejections"] == len(rejected_now) >= 1
    assert m["verify_looks"] == sum(t.looks for t in ag.objects) >= 1
    assert m["verify_look_steps"] == sum(1 for kind, _, _ in log if kind == "verify") > 0
    approached = sum(1 for kind, g, _ in log if kind == "target" and any(g is t for t in rejected_now))
    assert m["verify_rejected_approach_steps"] == approached  # 0 here: the phantom is within STOP range at once


def test_end_to_end_with_verification_on_and_the_default_detector(sim):
    ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, "f1")
    ag = FrontierAgent(detector={"type": "realistic"}, controller={"type": "astar"})
    assert ag.core.tracks.verify
    rec = EpisodeRunner(sim, ag, 0, "independent", EpisodeOptions()).run(ep, 0, False)
    assert rec["error"] is None and rec["stop_called"] and rec["success"] == 1.0
    stopped = [t for t in ag.objects if t.category == "table" and t.verified]
    assert stopped and all(t.posterior >= ag.core.tracks.stop_threshold for t in stopped)
