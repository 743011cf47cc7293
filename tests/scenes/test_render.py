"""The box renderer against geometry worked out by hand and against a brute-force ray caster."""
from __future__ import annotations

import math

import numpy as np
import pytest

from revolt.scenes.dataset import toy_house
from revolt.scenes.render import Renderer
from revolt.types import CameraIntrinsics, CameraModel


def camera(w: int = 64, h: int = 48, hfov: float = 79.0) -> CameraModel:
    return CameraModel(CameraIntrinsics(w, h, hfov), height_m=0.88, min_depth_m=0.5, max_depth_m=5.0)


def one_box_house(center=(3.0, 2.0, 0.4), size=(0.6, 0.6, 0.8), category="cabinet"):
    return toy_house(1, 4.0, [{"category": category, "center": center, "size": size}])


def brute_force(house, cam: CameraModel, x: float, y: float, yaw: float, pitch: float, lintel_m: float = 2.05):
    """Per-pixel 3D ray vs every box (walls as full-height boxes, lintels, objects), floor, ceiling.

    Returns (t, sem) with t the camera-frame z of the nearest hit (unclipped) per pixel.
    """
    k = cam.intrinsics
    u, v = np.meshgrid(np.arange(k.width), np.arange(k.height))
    xc, yc = (u - k.cx) / k.fx, (v - k.cy) / k.fy
    c, s = math.cos(pitch), math.sin(pitch)
    fwd, right, up = c + yc * s, xc, s - yc * c
    F = np.array([math.cos(yaw), math.sin(yaw)])
    R = np.array([math.sin(yaw), -math.cos(yaw)])
    d = np.stack([fwd * F[0] + right * R[0], fwd * F[1] + right * R[1], up], -1).reshape(-1, 3)
    o = np.array([x, y, cam.height_m])
    H = house.wall_height_m
    boxes, sems = [], []
    for w in house.walls:
        (ax, ay), (bx, by), t = w.start, w.end, w.thickness_m / 2
        if ay == by:
            boxes.append((min(ax, bx), ay - t, 0.0, max(ax, bx), ay + t, H))
        else:
            boxes.append((ax - t, min(ay, by), 0.0, ax + t, max(ay, by), H))
        sems.append(0)
    for dr in house.doors:
        px, py = dr.position
        hw, t = dr.width_m / 2, 0.05
        if dr.axis == "x":
            boxes.append((px - hw, py - t, lintel_m, px + hw, py + t, H))
        else:
            boxes.append((px - t, py - hw, lintel_m, px + t, py + hw, H))
        sems.append(0)
    for ob in house.objects:
        x0, y0, x1, y1 = ob.footprint
        boxes.append((x0, y0, ob.zmin, x1, y1, ob.zmax))
        sems.append(ob.id)
    B = np.asarray(boxes)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (B[None, :, :3] - o) / d[:, None, :]
        t1 = (B[None, :, 3:] - o) / d[:, None, :]
    tin = np.nanmax(np.minimum(t0, t1), -1)
    tout = np.nanmin(np.maximum(t0, t1), -1)
    hit = (tin <= tout) & (tin > 1e-6)
    tb = np.where(hit, tin, np.inf)
    j = np.argmin(tb, 1)
    tbest = tb[np.arange(len(d)), j]
    sem = np.where(np.isfinite(tbest), np.asarray(sems)[j], 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        tf = np.where(d[:, 2] < 0, -o[2] / d[:, 2], np.where(d[:, 2] > 0, (H - o[2]) / d[:, 2], np.inf))
    closer = tf < tbest
    t = np.where(closer, tf, tbest)
    sem = np.where(closer, 0, sem)
    return t.reshape(k.height, k.width), sem.reshape(k.height, k.width)


def test_depth_of_a_known_box_face():
    # the box's near face is the plane x = 2.7; the camera at x = 1.0 looks along +x
    house = one_box_house()
    r = Renderer(house, camera(64, 48))
    o = r.render(1.0, 2.0, 0.0)
    d, sem = o["depth"], o["semantic"]
    assert d.dtype == np.float32 and sem.dtype == np.int32 and o["rgb"].dtype == np.uint8
    # centre pixel ray (camera height 0.88 > box top 0.8): rows below the horizon hit the face
    k = r.camera.intrinsics
    cols = np.arange(28, 36)
    v_face = int(k.cy + k.fy * (0.88 - 0.4) / 1.7)  # mid-height of the face
    assert np.allclose(d[v_face, cols], 1.7, atol=1e-4)  # camera-frame z, exact
    assert (sem[v_face, cols] == 1).all()
    # the leftmost column meets the north wall's face y = 3.95: forward distance 1.95 / |x_c|
    xc0 = (0 - k.cx) / k.fx
    assert np.isclose(d[int(k.cy), 0], 1.95 / abs(xc0), atol=1e-4)
    assert sem[int(k.cy), 0] == 0


def test_object_at_height_appears_in_the_right_rows():
    # a picture-like box floating from 1.5 to 1.9 m, 2 m in front of the camera
    house = one_box_house(center=(3.0, 2.0, 1.7), size=(0.04, 0.8, 0.4), category="picture")
    cam = camera(80, 60)
    r = Renderer(house, cam)
    o = r.render(1.0 - 0.02 + 0.0, 2.0, 0.0)  # face at x = 2.98 → z = 2.0 m
    sem = o["semantic"]
    k = cam.intrinsics
    rows = np.flatnonzero((sem == 1).any(1))
    # projected rows: v = cy - f (z - h) / Z for the top (1.9) and bottom (1.5) edges
    v_top = k.cy - k.fy * (1.9 - 0.88) / 2.0
    v_bot = k.cy - k.fy * (1.5 - 0.88) / 2.0
    assert rows.min() == math.ceil(v_top - 1e-9) and rows.max() == math.floor(v_bot + 1e-9)
    assert rows.max() < k.cy  # entirely above the horizon: nothing at floor level
    # the same object seen looking up 30° moves down the image by f·(tan(φ+θ)...) — compare with geometry
    o2 = r.render(1.0 - 0.02, 2.0, 0.0, math.radians(30))
    rows2 = np.flatnonzero((o2["semantic"] == 1).any(1))
    theta = math.radians(30)

    def row_of(z_m: float) -> float:  # a point 2 m ahead at height z in the pitched camera
        fwd, upv = 2.0, z_m - 0.88
        zc = fwd * math.cos(theta) + upv * math.sin(theta)
        yc = fwd * math.sin(theta) - upv * math.cos(theta)
        return k.cy + k.fy * yc / zc

    assert abs(rows2.min() - row_of(1.9)) <= 1.0 and abs(rows2.max() - row_of(1.5)) <= 1.0
    assert rows2.min() > rows.min()


def test_depth_clipping_like_habitat():
    house = one_box_house(center=(1.6, 2.0, 0.4))  # face at x = 1.3
    cam = camera(32, 24)
    r = Renderer(house, cam)
    o = r.render(1.0, 2.0, 0.0)  # face 0.3 m away (< 0.5 minimum): depth 0
    v = cam.intrinsics.height - 3  # a ray that meets the front face (height 0.88 - 0.3 y_c < 0.8)
    assert 0.88 - 0.3 * (v - cam.intrinsics.cy) / cam.intrinsics.fy < 0.8
    assert (o["depth"][v, 12:20] == 0).all() and (o["semantic"][v, 12:20] == 1).all()
    house2 = toy_house(3, 4.0, [])
    r2 = Renderer(house2, cam)
    o2 = r2.render(0.5, 2.0, 0.0)  # through both doors: far beyond 5 m → max depth
    assert (o2["depth"] <= 5.0).all() and np.isclose(o2["depth"][int(cam.intrinsics.cy), 16], 5.0)


@pytest.mark.parametrize("pitch_deg", [0.0, 30.0, -30.0])
def test_matches_a_brute_force_ray_caster(pitch_deg: float):
    house = toy_house(2, 4.0, [
        {"category": "chair", "center": (1.0, 1.0, 0.45), "size": (0.5, 0.5, 0.9)},
        {"category": "picture", "center": (2.0, 3.92, 1.6), "size": (0.8, 0.04, 0.6)},
        {"category": "table", "center": (6.0, 2.8, 0.375), "size": (1.2, 0.8, 0.75)},
        {"category": "tv_monitor", "center": (2.5, 0.5, 1.1), "size": (0.6, 0.1, 0.4)},
        {"category": "plant", "center": (3.0, 2.6, 0.3), "size": (0.3, 0.3, 0.6)},
    ])
    cam = camera(64, 48)
    r = Renderer(house, cam)
    rng = np.random.default_rng(0)
    for _ in range(4):
        x, y = rng.uniform(0.5, 3.5), rng.uniform(0.5, 3.5)
        yaw = rng.uniform(-math.pi, math.pi)
        o = r.render(x, y, yaw, math.radians(pitch_deg))
        t, sem = brute_force(house, cam, x, y, yaw, math.radians(pitch_deg))
        ref = np.where(t < 0.5, 0.0, np.minimum(t, 5.0))
        same = o["semantic"] == sem
        # pixel-centre sampling: only pixels on an edge may disagree
        assert same.mean() > (0.995 if pitch_deg == 0 else 0.985), same.mean()
        close = np.isclose(o["depth"], ref, atol=1e-4, rtol=1e-4)
        assert close[same].mean() > (0.999 if pitch_deg == 0 else 0.985), close[same].mean()


def test_semantic_ids_match_the_object_under_the_pixel():
    house = toy_house(1, 4.0, [
        {"category": "chair", "center": (2.5, 1.5, 0.45), "size": (0.5, 0.5, 0.9)},
        {"category": "sofa", "center": (2.5, 2.7, 0.4), "size": (0.6, 1.2, 0.8)},
    ])
    cam = camera(64, 48)
    r = Renderer(house, cam)
    o = r.render(0.8, 2.1, 0.0)
    k = cam.intrinsics
    fx = k.fx
    for oid, (cy_world,) in ((1, (1.5,)), (2, (2.7,))):
        # the column through the object's centre (its near face at x = 2.25 / 2.2)
        u = int(round(k.cx + fx * (2.1 - cy_world) / (2.5 - 0.8)))
        v = int(k.cy + 5)
        assert o["semantic"][v, u] == oid
    assert house.semantic_labels == {1: "chair", 2: "sofa"}
    # colours follow the category: every object pixel is a face shade of its category colour
    from revolt.scenes.render import FACE_SHADE, category_colour

    for oid, cat in house.semantic_labels.items():
        shades = {tuple(np.clip(np.rint(np.multiply(category_colour(cat), f)), 0, 255).astype(int)) for f in FACE_SHADE}
        px = {tuple(int(c) for c in p) for p in o["rgb"][o["semantic"] == oid]}
        assert px and px <= shades, (cat, px - shades)


def test_same_pose_same_frame():
    house = toy_house(2)
    r1, r2 = Renderer(house, camera()), Renderer(house, camera())
    a, b = r1.render(1.3, 2.2, 0.7, 0.3), r2.render(1.3, 2.2, 0.7, 0.3)
    for key in ("rgb", "depth", "semantic"):
        assert np.array_equal(a[key], b[key])


def test_pitch_beyond_vertical_is_refused():
    r = Renderer(toy_house(1), camera())
    with pytest.raises(ValueError, match="pitch"):
        r.render(1.0, 1.0, 0.0, math.radians(75))


def test_every_objectnav_category_has_a_fixed_colour():
    from revolt.scenes.render import CATEGORY_COLOURS, category_colour
    from revolt.types import OBJECTNAV_CATEGORIES

    assert set(CATEGORY_COLOURS) == set(OBJECTNAV_CATEGORIES)
    assert len(set(CATEGORY_COLOURS.values())) == len(CATEGORY_COLOURS)
    assert category_colour("lamp") == category_colour("lamp")  # distractors: hashed, stable
