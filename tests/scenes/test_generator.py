"""House generator: determinism, connectivity, walls and doors, object placement, grammar effects."""
from __future__ import annotations

import collections
import copy
import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml
from scipy import ndimage

from revolt.scenes.generator import generate_house
from revolt.scenes.grammar import GRAMMAR_DIR, load_grammar
from revolt.scenes.house import House

EPS = 1e-6
AGENT_R = 0.18


@pytest.fixture(scope="module")
def grammar():
    return load_grammar("default")


@pytest.fixture(scope="module")
def houses(grammar) -> list[House]:
    """A spread of sizes, 3 to 22 rooms."""
    return [generate_house(grammar, seed, n_rooms=n) for seed, n in
            [(0, 3), (1, 4), (2, 6), (3, 8), (4, 8), (5, 10), (6, 12), (7, 16), (8, 22), (9, None)]]


def test_deterministic_for_a_seed(grammar):
    a = generate_house(grammar, 123, n_rooms=8)
    b = generate_house(load_grammar(GRAMMAR_DIR / "default.yaml"), 123, n_rooms=8)
    assert json.dumps(a.to_dict(), sort_keys=True) == json.dumps(b.to_dict(), sort_keys=True)
    c = generate_house(grammar, 124, n_rooms=8)
    assert json.dumps(a.to_dict()) != json.dumps(c.to_dict())
    assert a.house_id == "default_000123" and a.seed == 123 and a.grammar == "default"
    assert generate_house("default", 5, house_id="h5").house_id == "h5"


def test_deterministic_across_processes(grammar):
    """Nothing depends on Python's per-process hash seed (set order, dict of floats...)."""
    code = ("import hashlib, json; from revolt.scenes.generator import generate_house; "
            "print(hashlib.sha1(json.dumps(generate_house('default', 77, n_rooms=14).to_dict(), sort_keys=True)"
            ".encode()).hexdigest())")
    env = dict(os.environ, PYTHONHASHSEED="4242")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    here = hashlib.sha1(json.dumps(generate_house(grammar, 77, n_rooms=14).to_dict(), sort_keys=True).encode()).hexdigest()
    assert out.stdout.strip() == here


def test_json_round_trip(grammar, tmp_path):
    h = generate_house(grammar, 11, n_rooms=9)
    p = h.save(tmp_path / "h.json")
    back = House.load(p)
    assert back.to_dict() == h.to_dict()


def test_room_counts(grammar, houses):
    for h in houses:
        n = h.meta["n_rooms"]
        assert len(h.regions) == n
        assert 3 <= n <= 22
    lo, hi = grammar.house.n_rooms
    assert lo <= len(houses[-1].regions) <= hi  # drawn from the grammar's range
    labels = [r.label for r in houses[3].regions]
    for req in ("living room", "kitchen", "bedroom", "bathroom"):
        assert req in labels


def test_rooms_tile_the_footprint(houses):
    for h in houses:
        area = sum(r.area for r in h.regions)
        x0 = min(r.bbox[0] for r in h.regions)
        y0 = min(r.bbox[1] for r in h.regions)
        x1 = max(r.bbox[2] for r in h.regions)
        y1 = max(r.bbox[3] for r in h.regions)
        assert area == pytest.approx((x1 - x0) * (y1 - y0), rel=1e-6)
        boxes = [r.bbox for r in h.regions]
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                a, b = boxes[i], boxes[j]
                ox = min(a[2], b[2]) - max(a[0], b[0])
                oy = min(a[3], b[3]) - max(a[1], b[1])
                assert ox <= EPS or oy <= EPS, f"{h.house_id}: rooms {i} and {j} overlap"


def test_every_room_reachable_through_doors(houses):
    for h in houses:
        adj = collections.defaultdict(set)
        for d in h.doors:
            a, b = d.regions
            adj[a].add(b)
            adj[b].add(a)
        start = h.regions[0].id
        seen, stack = {start}, [start]
        while stack:
            for nb in adj[stack.pop()]:
                if nb not in seen:
                    seen.add(nb)
                    stack.append(nb)
        assert seen == {r.id for r in h.regions}, f"{h.house_id}: unreachable rooms {set(r.id for r in h.regions) - seen}"


def test_doors_sit_on_shared_walls(grammar, houses):
    lo, hi = grammar.house.door_width_m
    for h in houses:
        for d in h.doors:
            assert lo - EPS <= d.width_m <= hi + EPS
            ra, rb = (h.region(i).bbox for i in d.regions)
            x, y = d.position
            if d.axis == "x":  # a wall of constant y
                assert (abs(ra[3] - y) < EPS and abs(rb[1] - y) < EPS) or (abs(rb[3] - y) < EPS and abs(ra[1] - y) < EPS)
                lo_s, hi_s = max(ra[0], rb[0]), min(ra[2], rb[2])
                assert lo_s + d.width_m / 2 - EPS <= x <= hi_s - d.width_m / 2 + EPS
            else:
                assert (abs(ra[2] - x) < EPS and abs(rb[0] - x) < EPS) or (abs(rb[2] - x) < EPS and abs(ra[0] - x) < EPS)
                lo_s, hi_s = max(ra[1], rb[1]), min(ra[3], rb[3])
                assert lo_s + d.width_m / 2 - EPS <= y <= hi_s - d.width_m / 2 + EPS


def _covered(h: House, p: tuple[float, float]) -> bool:
    """Whether a point lies on (inside the thickness of) some wall segment."""
    for w in h.walls:
        (ax, ay), (bx, by) = w.start, w.end
        t = w.thickness_m / 2
        if min(ax, bx) - t - EPS <= p[0] <= max(ax, bx) + t + EPS and min(ay, by) - t - EPS <= p[1] <= max(ay, by) + t + EPS:
            return True
    return False


def test_walls_have_gaps_at_doors_and_close_elsewhere(houses):
    for h in houses:
        for d in h.doors:
            x, y = d.position
            along = np.array([1.0, 0.0]) if d.axis == "x" else np.array([0.0, 1.0])
            c = np.array([x, y])
            for f in (0.0, -0.35, 0.35):  # inside the gap
                assert not _covered(h, tuple(c + f * d.width_m * along)), f"{h.house_id}: door {d.id} blocked"
            for s in (-1, 1):  # wall continues just beyond the gap
                assert _covered(h, tuple(c + s * (d.width_m / 2 + 0.05) * along)), f"{h.house_id}: door {d.id} jamb"
        # the exterior boundary is closed
        x0 = min(r.bbox[0] for r in h.regions)
        y0 = min(r.bbox[1] for r in h.regions)
        x1 = max(r.bbox[2] for r in h.regions)
        y1 = max(r.bbox[3] for r in h.regions)
        for t in np.linspace(0, 1, 97):
            for p in ((x0 + t * (x1 - x0), y0), (x0 + t * (x1 - x0), y1), (x0, y0 + t * (y1 - y0)), (x1, y0 + t * (y1 - y0))):
                assert _covered(h, p), f"{h.house_id}: exterior wall open at {p}"
        # every interior room boundary away from doors is a wall: sample room edges
        for r in h.regions:
            bx0, by0, bx1, by1 = r.bbox
            for t in np.linspace(0.02, 0.98, 25):
                for p in ((bx0 + t * (bx1 - bx0), by0), (bx0 + t * (bx1 - bx0), by1),
                          (bx0, by0 + t * (by1 - by0)), (bx1, by0 + t * (by1 - by0))):
                    in_door = any(
                        (abs(p[1] - d.position[1]) < EPS and abs(p[0] - d.position[0]) < d.width_m / 2 + EPS) if d.axis == "x"
                        else (abs(p[0] - d.position[0]) < EPS and abs(p[1] - d.position[1]) < d.width_m / 2 + EPS)
                        for d in h.doors
                    )
                    assert in_door or _covered(h, p), f"{h.house_id}: room {r.id} boundary open at {p}"


def test_objects_do_not_overlap(houses):
    for h in houses:
        if len(h.objects) < 2:
            continue
        lo = np.array([[o.footprint[0], o.footprint[1], o.zmin] for o in h.objects])
        hi = np.array([[o.footprint[2], o.footprint[3], o.zmax] for o in h.objects])
        inter = np.minimum(hi[:, None], hi[None]) - np.maximum(lo[:, None], lo[None])
        overlap = (inter > 1e-4).all(-1)
        np.fill_diagonal(overlap, False)
        i, j = np.nonzero(overlap)
        assert not len(i), f"{h.house_id}: objects {h.objects[i[0]].id} and {h.objects[j[0]].id} overlap"


def test_objects_inside_their_region_and_ids(grammar, houses):
    t = grammar.house.wall_thickness_m
    for h in houses:
        assert [o.id for o in h.objects] == list(range(1, len(h.objects) + 1))
        for o in h.objects:
            x0, y0, x1, y1 = h.region(o.region_id).bbox
            fx0, fy0, fx1, fy1 = o.footprint
            assert fx0 >= x0 + t / 2 - 1e-4 and fy0 >= y0 + t / 2 - 1e-4, (h.house_id, o)
            assert fx1 <= x1 - t / 2 + 1e-4 and fy1 <= y1 - t / 2 + 1e-4, (h.house_id, o)
            assert o.zmin >= -EPS and o.zmax <= h.wall_height_m + EPS
            assert all(s > 0 for s in o.size)


def test_object_categories_follow_the_grammar(grammar, houses):
    for h in houses:
        for o in h.objects:
            rule = grammar.regions[h.region(o.region_id).label]
            assert o.category in {r.category for r in rule.objects}, (h.house_id, o.category, rule.label)
    cats = collections.Counter(o.category for h in houses for o in h.objects)
    assert cats["picture"] > 0 and cats["bed"] > 0 and cats["toilet"] > 0 and cats["chair"] > 0
    # pictures hang on walls above the robot: not obstacles at floor level
    pics = [o for h in houses for o in h.objects if o.category == "picture"]
    assert pics and not any(o.is_obstacle() for o in pics)
    # supports: sinks in kitchens stand on counters
    for h in houses:
        for o in h.objects:
            if o.placement == "on_top":
                assert any(abs(s.zmax - o.zmin) < 1e-4 and s.region_id == o.region_id for s in h.objects if s is not o)


def test_door_clearance_is_free(grammar, houses):
    for h in houses:
        for d in h.doors:
            x, y = d.position
            hw = d.width_m / 2
            # the door gap itself and 0.5 m on both sides
            zone = (x - hw, y - 0.5, x + hw, y + 0.5) if d.axis == "x" else (x - 0.5, y - hw, x + 0.5, y + hw)
            for o in h.objects:
                fx0, fy0, fx1, fy1 = o.footprint
                hit = fx0 < zone[2] - EPS and zone[0] < fx1 - EPS and fy0 < zone[3] - EPS and zone[1] < fy1 - EPS
                assert not (hit and o.zmin < 2.0), f"{h.house_id}: object {o.id} ({o.category}) blocks door {d.id}"


def _free_raster(h: House, res: float = 0.05) -> tuple[np.ndarray, callable]:
    """Cells where a robot of radius AGENT_R fits (walls and floor obstacles inflated)."""
    bx0, by0, bx1, by1 = h.bounds
    nx, ny = int(np.ceil((bx1 - bx0) / res)), int(np.ceil((by1 - by0) / res))
    cx = bx0 + (np.arange(nx) + 0.5) * res
    cy = by0 + (np.arange(ny) + 0.5) * res
    blocked = np.zeros((nx, ny), bool)

    def paint(a, b, c, d):
        blocked[np.ix_((cx > a) & (cx < c), (cy > b) & (cy < d))] = True

    for w in h.walls:
        (ax, ay), (ex, ey) = w.start, w.end
        t = w.thickness_m / 2 + AGENT_R
        paint(min(ax, ex) - (t if ax == ex else 0), min(ay, ey) - (t if ay == ey else 0),
              max(ax, ex) + (t if ax == ex else 0), max(ay, ey) + (t if ay == ey else 0))
    for o in h.objects:
        if o.is_obstacle():
            fx0, fy0, fx1, fy1 = o.footprint
            paint(fx0 - AGENT_R, fy0 - AGENT_R, fx1 + AGENT_R, fy1 + AGENT_R)

    def cell(p):
        return int((p[0] - bx0) / res), int((p[1] - by0) / res)

    return ~blocked, cell


def test_navigable_space_connects_all_rooms(houses):
    for h in houses:
        free, cell = _free_raster(h)
        lab, n = ndimage.label(free)
        sizes = np.bincount(lab.ravel())
        sizes[0] = 0
        main = int(np.argmax(sizes))
        for r in h.regions:
            rx0, ry0, rx1, ry1 = r.bbox
            i0, j0 = cell((rx0, ry0))
            i1, j1 = cell((rx1, ry1))
            part = lab[i0:i1, j0:j1]
            reach = (part == main).sum()
            assert reach > 0, f"{h.house_id}: room {r.id} ({r.label}) not reachable by the robot"
            # the reachable free floor of a room is a real share of it (not just a sliver)
            assert reach * 0.05 ** 2 >= 0.15 * r.area, f"{h.house_id}: room {r.id} ({r.label}) is blocked"
        # every object can be approached within 1 m
        for o in h.objects:
            fx0, fy0, fx1, fy1 = o.footprint
            i0, j0 = cell((fx0 - 1.0, fy0 - 1.0))
            i1, j1 = cell((fx1 + 1.0, fy1 + 1.0))
            assert (lab[max(i0, 0):i1 + 1, max(j0, 0):j1 + 1] == main).any(), f"{h.house_id}: object {o.id} unreachable"


def test_large_and_small_houses(grammar):
    small = generate_house(grammar, 3, n_rooms=3)
    assert len(small.regions) == 3
    big = generate_house(grammar, 3, n_rooms=25)
    assert len(big.regions) == 25 and len(big.doors) >= 24
    assert any(r.label == "hallway" for r in big.regions)  # certain from 5 + 9 rooms on


def test_bad_arguments(grammar):
    with pytest.raises(ValueError, match=r"n_rooms=500 but grammar 'default'.*allows at most"):
        generate_house(grammar, 1, n_rooms=500)
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        generate_house(grammar, -1)
    with pytest.raises(ValueError, match="n_rooms must be a positive integer"):
        generate_house(grammar, 1, n_rooms=0)


def test_grammar_from_a_path_changes_the_statistics(tmp_path):
    base = yaml.safe_load((GRAMMAR_DIR / "default.yaml").read_text())
    only = copy.deepcopy(base)
    only["name"] = "bedrooms_only"
    only["required"] = ["bedroom"]
    only["regions"] = {"bedroom": copy.deepcopy(base["regions"]["bedroom"])}
    only["regions"]["bedroom"]["count"] = [1, 12]
    only["neighbours"] = {"bedroom": {"bedroom": 1.0}}
    # beds everywhere, never a picture
    objs = only["regions"]["bedroom"]["objects"]
    objs["bed"]["p"] = 1.0
    objs.pop("picture")
    path = tmp_path / "bedrooms.yaml"
    path.write_text(yaml.safe_dump(only, sort_keys=False))
    g = load_grammar(str(path))
    assert g.name == "bedrooms_only" and g.source == str(path.resolve())
    hs = [generate_house(str(path), s, n_rooms=6) for s in range(4)]
    default = [generate_house("default", s, n_rooms=6) for s in range(4)]
    assert all(r.label == "bedroom" for h in hs for r in h.regions)
    assert all(h.grammar == "bedrooms_only" for h in hs)
    assert sum(o.category == "bed" for h in hs for o in h.objects) >= 0.75 * sum(len(h.regions) for h in hs)
    assert not any(o.category == "picture" for h in hs for o in h.objects)
    # the default grammar's houses differ: kitchens, toilets, pictures
    assert any(r.label == "kitchen" for h in default for r in h.regions)
    assert any(o.category == "picture" for h in default for o in h.objects)
    assert any(o.category == "toilet" for h in default for o in h.objects)


def test_neighbour_weights_shape_adjacency(grammar):
    """Doors follow the weights: kitchens open onto dining rooms far more than onto bathrooms."""
    pairs = collections.Counter()
    for s in range(12):
        h = generate_house(grammar, 1000 + s, n_rooms=9)
        for a, b in h.region_adjacency():
            pairs[tuple(sorted((h.region(a).label, h.region(b).label)))] += 1
    assert pairs[("dining room", "kitchen")] >= 3
    assert pairs[("bathroom", "kitchen")] == 0
    assert pairs[("bedroom", "hallway")] >= 5
