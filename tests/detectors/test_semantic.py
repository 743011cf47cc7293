import math

import numpy as np
import pytest

import revolt.detectors  # noqa: F401  (registers the built-in detectors)
from revolt.registries import DETECTORS
from revolt.types import AgentContext, CameraIntrinsics, CameraModel

CAM = CameraModel(CameraIntrinsics(160, 120, 79.0), height_m=0.88, min_depth_m=0.5, max_depth_m=5.0)
LABELS = {1: "chair", 2: "sofa", 3: "wall", 4: "unlisted_thing"}


def frame(depth_chair=2.0, depth_sofa=4.0):
    sem = np.zeros((120, 160), np.int32)
    depth = np.full((120, 160), 3.0, np.float32)
    sem[40:80, 20:60] = 1
    depth[40:80, 20:60] = depth_chair
    sem[60:100, 100:150] = 2
    depth[60:100, 100:150] = depth_sofa
    sem[0:10, :] = 3  # a wall labelled in the table: structural, never reported
    sem[110:115, 0:3] = 4  # 15 pixels
    return {"semantic": sem, "depth": depth, "rgb": np.zeros((120, 160, 3), np.uint8)}


def ctx(episode_id="ep0"):
    return AgentContext(target="chair", camera=CAM, semantic_labels=LABELS, episode_id=episode_id)


def base_points(us, vs, d):
    k = CAM.intrinsics
    return np.stack([d * np.ones_like(us, dtype=float), -(us - k.cx) / k.fx * d, CAM.height_m - (vs - k.cy) / k.fy * d], 1)


def test_noise_free_detections():
    det = DETECTORS.build({"type": "semantic"})
    det.reset(ctx())
    out = {d.category: d for d in det.detect(frame())}
    assert set(out) == {"chair", "sofa", "unlisted_thing"}  # everything non-structural it sees
    c = out["chair"]
    assert c.box == (20, 40, 60, 80) and c.score == 1.0 and c.instance_id == 1
    assert c.mask.sum() == 40 * 40
    vs, us = np.mgrid[40:80, 20:60]
    pts = base_points(us.ravel().astype(float), vs.ravel().astype(float), 2.0)
    assert np.allclose(c.position, pts.mean(0), atol=1e-5)
    near = pts[np.argmin(pts[:, 0] ** 2 + pts[:, 1] ** 2)]
    assert np.allclose(c.nearest, near, atol=1e-5)
    assert c.position[1] > 0  # left half of the image = +y (left)


def test_vocabulary_area_and_range_filters():
    det = DETECTORS.build({"type": "semantic", "categories": ["chair", "sofa"], "min_pixel_area": 100})
    det.reset(ctx())
    assert sorted(d.category for d in det.detect(frame())) == ["chair", "sofa"]
    det = DETECTORS.build({"type": "semantic", "max_range_m": 3.0})
    det.reset(ctx())
    cats = sorted(d.category for d in det.detect(frame()))
    assert "chair" in cats and "sofa" not in cats  # the sofa is ~4 m away
    f = frame(depth_chair=0.0)  # no valid depth on the chair (too close)
    det2 = DETECTORS.build({"type": "semantic"})
    det2.reset(ctx())
    chair = [d for d in det2.detect(f) if d.category == "chair"][0]
    assert chair.position is None and chair.nearest is None
    assert "chair" not in [d.category for d in det.detect(f)]  # a set range needs depth


def test_bad_noise_values_are_named():
    with pytest.raises(ValueError, match="miss_prob"):
        DETECTORS.build({"type": "semantic", "miss_prob": 1.5})
    with pytest.raises(ValueError, match="fp_box_frac"):
        DETECTORS.build({"type": "semantic", "fp_box_frac": [0.5, 0.1]})


def run_frames(cfg, n, episode_id="ep0"):
    det = DETECTORS.build({"type": "semantic", "categories": ["chair", "sofa"], **cfg})
    det.reset(ctx(episode_id))
    f = frame()
    return [det.detect(f) for _ in range(n)]


def test_miss_probability_is_respected():
    p, n = 0.3, 800
    frames = run_frames({"miss_prob": p, "seed": 3}, n)
    kept = sum(len([d for d in fr if d.instance_id > 0]) for fr in frames) / (2 * n)
    sd = math.sqrt(p * (1 - p) / (2 * n))
    assert abs((1 - kept) - p) < 4 * sd


def test_false_positives_and_confusion_rates():
    n = 800
    frames = run_frames({"false_positives_per_frame": 0.5, "seed": 1}, n)
    fps = [d for fr in frames for d in fr if d.instance_id < 0]
    assert abs(len(fps) / n - 0.5) < 4 * math.sqrt(0.5 / n)
    for d in fps[:50]:
        x0, y0, x1, y1 = d.box
        assert 0 <= x0 < x1 <= 160 and 0 <= y0 < y1 <= 120
        assert d.category in ("chair", "sofa") and 0.3 <= d.score <= 1.0 and d.mask.sum() == (x1 - x0) * (y1 - y0)
        assert d.position is not None
    frames = run_frames({"confusion_prob": 0.2, "seed": 2}, n)
    dets = [d for fr in frames for d in fr]
    truth = {1: "chair", 2: "sofa"}
    confused = [d for d in dets if d.instance_id < 0]  # confusion clears the instance id
    assert len(dets) == 2 * n
    assert all(d.category in ("chair", "sofa") and d.score == 0.5 for d in confused)
    assert abs(len(confused) / (2 * n) - 0.2) < 4 * math.sqrt(0.2 * 0.8 / (2 * n))
    assert all(truth[d.instance_id] == d.category for d in dets if d.instance_id > 0)


def test_noise_is_seeded_per_episode():
    def cats(seed, ep):
        return [[d.category for d in fr] for fr in run_frames({"miss_prob": 0.5, "seed": seed}, 40, ep)]

    assert cats(0, "a") == cats(0, "a")
    assert cats(0, "a") != cats(0, "b")
    assert cats(0, "a") != cats(1, "a")
