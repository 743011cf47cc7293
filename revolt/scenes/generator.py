"""Procedural houses from a scene grammar (:mod:`revolt.scenes.grammar`).

``generate_house(grammar, seed)`` turns a grammar and a seed into a
:class:`~revolt.scenes.house.House`, deterministically (one ``numpy.random.Generator``
seeded with ``seed`` drives every choice). The steps:

1. **Labels.** The room count :math:`n` (argument, else uniform in ``house.n_rooms``);
   connectors (hallways: with probability ``connector_p`` once :math:`n \\ge`
   ``connector_min_rooms``, always from ``connector_min_rooms + rooms_per_connector`` rooms on,
   one more per ``rooms_per_connector`` rooms), the ``required`` labels, every label's count
   minimum, then extra labels drawn with probability :math:`\\propto` ``weight`` among those
   under their count maximum.
2. **Footprint.** Room areas :math:`a_i \\sim U(\\text{area\\_m2})`; the footprint is a
   rectangle of area :math:`\\sum_i a_i` (clipped to ``house.area_m2``) and aspect
   :math:`\\sim U(\\text{house.aspect})`.
3. **Layout** by recursive subdivision (a slicing tree). The rooms are ordered as a chain in
   which each next room is drawn with probability :math:`\\propto w(\\ell_{prev}, \\ell) + 0.05`
   (related rooms stay contiguous, so they end up side by side). A group holding a connector
   gets a corridor *spine* of width ``width_m`` along its long axis, with the rest of the chain
   on both sides and possibly at one end (a one-sided strip when the group is too small).
   Any other group is cut, along x or y, between a chain prefix and the rest, at the position
   minimising :math:`3\\,c_{shape} + 0.6\\,|\\log(a/\\hat a)|` of the pieces (:math:`c_{shape}`:
   how far a room breaks ``min_side_m`` / ``max_aspect``; :math:`a, \\hat a`: actual and target
   area). Cuts are snapped to ``snap_m``; when a room still breaks its limits, coordinate
   descent moves the cuts (steps 0.8 to 0.05 m). Layouts with a room more than 0.3 off its
   limits, or not connected by positive weights, are retried (``max_tries``; the best is kept).
   A local search then swaps the labels of two rooms when that raises
   :math:`\\sum_{(i,j)\\ \\text{adjacent}} \\log(1 + w(\\ell_i, \\ell_j))` minus penalties for rooms
   without a positive-weight neighbour and for shape violations.
4. **Doors.** Two rooms can get a door where they share a wall of at least the door width plus
   ``2 door_margin_m``. A spanning tree (Kruskal on :math:`\\log w + \\text{Gumbel}` keys, i.e.
   weighted-random, ``max_doors`` respected) makes every room reachable; every other candidate
   pair gets a door with probability ``extra_door_p`` :math:`\\cdot w / w_{max}`. Pairs of weight
   0 are used only when nothing else connects the house (then ``meta["forced_doors"]`` counts them).
5. **Walls**: the union of room edges on each boundary line, door gaps cut out, ends
   extended by half the thickness so exterior corners are closed.
6. **Objects** (per room, rules in grammar order): with probability :math:`p` a category gets
   :math:`k \\sim U(\\text{count})` instances, each placed by rejection sampling
   (``wall`` / ``corner`` / ``middle`` / ``wall_mounted`` / ``on_top`` / ``near``). A pose is
   accepted when its box lies inside the room (walls excluded), overlaps no other box in 3D,
   stays out of every door's clearance zone, and - for floor obstacles - leaves the free floor
   (a 0.1 m raster; walls and obstacles grown by ``corridor_m``/2) connected between the room's
   doors, covering at least ``min_free_fraction`` of the room and passing within 1 m of every
   object of the room.

Example::

    from revolt.scenes.grammar import load_grammar
    from revolt.scenes.generator import generate_house
    house = generate_house(load_grammar("default"), seed=7, n_rooms=8)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage

from revolt.scenes.grammar import Grammar, ObjectRule, RegionRule, load_grammar
from revolt.scenes.house import Door, House, HouseObject, Region, Wall

GENERATOR_VERSION = 1
_EPS = 1e-6
_CELL_M = 0.1  # raster cell of the free-space checks
_REACH_M = 1.0  # every object must be this close to the free floor reachable from the doors
_TRIES_PER_OBJECT = 14
_DOOR_HEIGHT_M = 2.1
_ACCEPT_ROOM_COST = 0.3  # a layout is taken once no room breaks its shape limits by more than this


# -- small records ------------------------------------------------------------------------
@dataclass
class _Room:
    idx: int
    label: str
    area: float
    x0: float = 0.0
    y0: float = 0.0
    x1: float = 0.0
    y1: float = 0.0

    @property
    def w(self) -> float:
        return self.x1 - self.x0

    @property
    def h(self) -> float:
        return self.y1 - self.y0


@dataclass
class _Cand:
    """A pair of rooms sharing a wall stretch long enough for a door."""

    i: int
    j: int
    axis: str  # "x": the wall runs along x (constant y = coord)
    coord: float
    lo: float
    hi: float
    weight: float


@dataclass
class _Box:
    x0: float
    y0: float
    z0: float
    x1: float
    y1: float
    z1: float
    category: str
    placement: str
    obstacle: bool
    normal: tuple[int, int] | None = None  # outward normal of the wall it stands against
    extra: dict[str, Any] = field(default_factory=dict)


class _Stream:
    """Scalar random draws served from blocks of ``Generator.random`` (deterministic, and much
    cheaper per draw than numpy's scalar calls)."""

    def __init__(self, rng: np.random.Generator, block: int = 2048) -> None:
        self.rng, self.block = rng, block
        self.buf: list[float] = rng.random(block).tolist()
        self.i = 0

    def random(self) -> float:
        if self.i >= self.block:
            self.buf, self.i = self.rng.random(self.block).tolist(), 0
        v = self.buf[self.i]
        self.i += 1
        return v

    def uniform(self, a: float, b: float) -> float:
        """Uniform in ``[a, b]`` (``a`` when the interval is empty or reversed by rounding)."""
        return a if b <= a else a + (b - a) * self.random()

    def integers(self, lo: int, hi: int) -> int:
        """Uniform integer in ``[lo, hi)``."""
        return lo + min(int(self.random() * (hi - lo)), hi - lo - 1)

    def choice_p(self, weights: Any) -> int:
        """An index drawn with probability proportional to ``weights`` (non-negative, sum > 0)."""
        w = [float(x) for x in weights]
        u = self.random() * sum(w)
        acc = 0.0
        for i, x in enumerate(w):
            acc += x
            if u < acc:
                return i
        return len(w) - 1

    def permutation(self, n: int) -> tuple[int, ...]:
        p = list(range(n))
        for i in range(n - 1, 0, -1):
            j = self.integers(0, i + 1)
            p[i], p[j] = p[j], p[i]
        return tuple(p)


def _snap(v: float, s: float) -> float:
    return round(round(v / s) * s, 6)


# -- public API ---------------------------------------------------------------------------
def generate_house(
    grammar: "Grammar | str",
    seed: int,
    house_id: str | None = None,
    n_rooms: int | None = None,
) -> House:
    """Generate one house from a grammar, deterministically for ``seed``.

    Args:
        grammar: a :class:`~revolt.scenes.grammar.Grammar`, or a grammar name / path
            (loaded with :func:`~revolt.scenes.grammar.load_grammar`).
        seed: non-negative integer seed; the same (grammar, seed, n_rooms) gives the same house.
        house_id: stored id; default ``f"{grammar.name}_{seed:06d}"``.
        n_rooms: number of rooms; default uniform in the grammar's ``house.n_rooms``.

    Returns:
        A :class:`~revolt.scenes.house.House` (world metres, footprint from ``(0, 0)``;
        object ids from 1; ``meta`` holds the generator version, tries and door statistics).

    Raises:
        ValueError: a negative seed, or ``n_rooms`` outside what the grammar's counts allow.
    """
    g = load_grammar(grammar) if not isinstance(grammar, Grammar) else grammar
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"generate_house: seed must be a non-negative integer, got {seed!r}")
    seed = int(seed)
    rng = np.random.default_rng(seed)
    hr = g.house
    if n_rooms is None:
        n = int(rng.integers(hr.n_rooms[0], hr.n_rooms[1] + 1))
    else:
        if isinstance(n_rooms, bool) or not isinstance(n_rooms, (int, np.integer)) or n_rooms < 1:
            raise ValueError(f"generate_house: n_rooms must be a positive integer, got {n_rooms!r}")
        n = int(n_rooms)
    cap = g.max_rooms()
    if n > cap:
        raise ValueError(
            f"generate_house: n_rooms={n} but grammar {g.name!r} ({g.source}) allows at most {cap} rooms "
            "(sum of the labels' count maxima)"
        )
    min_needed = sum(r.count[0] for r in g.regions.values())
    if n < min_needed:
        raise ValueError(
            f"generate_house: n_rooms={n} but grammar {g.name!r} ({g.source}) needs at least {min_needed} rooms "
            "(sum of the labels' count minima)"
        )

    best: tuple[float, list[_Room], list[_Cand]] | None = None
    tries = 0
    for tries in range(1, hr.max_tries + 1):
        rooms = _sample_rooms(g, n, rng)
        if not _layout_house(g, rooms, rng):
            continue
        cands = _candidates(g, rooms)
        _improve_labels(g, rooms, cands, rng)
        cands = _candidates(g, rooms)  # weights follow the labels
        worst = max(_room_cost(g.regions[r.label], r.w, r.h) for r in rooms)
        conn = _connect_violation(g, rooms, cands)
        bad = _shape_violation(g, rooms) + conn
        if best is None or bad < best[0]:
            best = (bad, rooms, cands)
        if conn == 0 and worst <= _ACCEPT_ROOM_COST:
            break
    if best is None:  # pragma: no cover - the layout of one rectangle always succeeds
        raise RuntimeError(f"generate_house: no layout found for {n} rooms with grammar {g.source}")
    _, rooms, cands = best
    doors, forced = _make_doors(g, rooms, cands, rng)
    walls = _make_walls(g, rooms, doors)
    objects = _furnish(g, rooms, doors, rng)

    t = hr.wall_thickness_m
    xs = [r.x1 for r in rooms]
    ys = [r.y1 for r in rooms]
    bounds = (-t / 2, -t / 2, max(xs) + t / 2, max(ys) + t / 2)
    regions = [
        Region(r.idx, r.label, [(r.x0, r.y0), (r.x1, r.y0), (r.x1, r.y1), (r.x0, r.y1)], 0) for r in rooms
    ]
    return House(
        house_id=house_id if house_id is not None else f"{g.name}_{seed:06d}",
        regions=regions,
        doors=doors,
        walls=walls,
        objects=objects,
        bounds=bounds,
        wall_height_m=hr.wall_height_m,
        seed=seed,
        grammar=g.name,
        meta={
            "generator": "revolt.scenes.generator",
            "generator_version": GENERATOR_VERSION,
            "grammar_digest": g.digest,
            "n_rooms": n,
            "layout_tries": tries,
            "forced_doors": forced,
        },
    )


# -- 1. labels and areas ------------------------------------------------------------------------
def _sample_rooms(g: Grammar, n: int, rng: np.random.Generator) -> list[_Room]:
    counts = {l: 0 for l in g.regions}
    labels: list[str] = []

    def add(l: str) -> None:
        labels.append(l)
        counts[l] += 1

    # connectors first (they shape the layout)
    for l, r in g.regions.items():
        if not r.connector:
            continue
        k = r.count[0]
        sure = n >= r.connector_min_rooms + r.rooms_per_connector
        if n >= r.connector_min_rooms and (rng.random() < r.connector_p or sure):
            k = max(k, 1 + (n - r.connector_min_rooms) // r.rooms_per_connector)
        k = min(k, r.count[1])
        for _ in range(k):
            if len(labels) < n:
                add(l)
    for l in g.required:
        if len(labels) < n and counts[l] < g.regions[l].count[1] and counts[l] == 0:
            add(l)
    for l, r in g.regions.items():
        while counts[l] < r.count[0] and len(labels) < n:
            add(l)
    while len(labels) < n:
        free = [l for l, r in g.regions.items() if counts[l] < r.count[1] and not r.connector]
        if not free:
            free = [l for l, r in g.regions.items() if counts[l] < r.count[1]]
        w = np.array([g.regions[l].weight for l in free], dtype=np.float64)
        if w.sum() <= 0:
            w = np.ones(len(free))
        add(free[int(rng.choice(len(free), p=w / w.sum()))])
    rooms = []
    for i, l in enumerate(labels):
        a0, a1 = g.regions[l].area_m2
        rooms.append(_Room(i, l, float(rng.uniform(a0, a1))))
    return rooms


def _chain(g: Grammar, rooms: list[_Room], rng: np.random.Generator) -> list[_Room]:
    """Order rooms so that each next one likes its predecessor (weights + epsilon)."""
    left = list(rooms)
    first = int(rng.integers(len(left)))
    out = [left.pop(first)]
    while left:
        w = np.array([g.neighbour_weight(out[-1].label, r.label) + 0.05 for r in left])
        out.append(left.pop(int(rng.choice(len(left), p=w / w.sum()))))
    return out


# -- 2./3. footprint and layout ---------------------------------------------------------------
def _layout_house(g: Grammar, rooms: list[_Room], rng: np.random.Generator) -> bool:
    hr = g.house
    s = hr.snap_m
    conns = [r for r in rooms if g.regions[r.label].connector]
    others = sum(r.area for r in rooms if not g.regions[r.label].connector)
    for k, r in enumerate(conns):  # a corridor's area follows the house: width x about the house's side
        wl, wh = g.regions[r.label].width_m or (1.2, 1.6)
        length = math.sqrt(max(others, 1.0) * 1.4) * (1.0 if k == 0 else 0.5)
        r.area = (wl + wh) / 2 * length
    total = sum(r.area for r in rooms)
    area = float(np.clip(total, hr.area_m2[0], hr.area_m2[1]))
    aspect = float(rng.uniform(*hr.aspect))
    long_side = max(_snap(math.sqrt(area * aspect), s), s)
    short_side = max(_snap(area / long_side, s), s)
    if rng.random() < 0.5:
        W, H = long_side, short_side
    else:
        W, H = short_side, long_side
    scale = W * H / total
    for r in rooms:
        r.area *= scale
    order = _chain(g, rooms, rng)
    rect = (0.0, 0.0, W, H)
    root = _split(g, rect, order, rng)
    if root is None or not _place(root, rect, s):
        return False
    if _shape_violation(g, rooms) > 0:
        _tune(g, root, rect, rooms)
    return True


# slicing tree: the greedy split records it, _place turns it into rectangles, _tune moves its cuts
@dataclass
class _Leaf:
    room: _Room


@dataclass
class _Cut:
    along_x: bool  # the cut is a line of constant x (pieces side by side along x)
    frac: float  # cut position as a fraction of the cut side
    a: Any  # low piece
    b: Any  # high piece
    L: float = 0.0  # length of the cut side at the last placement
    rect: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # at the last placement


@dataclass
class _Spine:
    along_x: bool  # the corridor runs along x
    w: float  # corridor width, metres
    frac_d: float  # depth of side A as a fraction of (short side - w)
    frac_e: float  # length of the end block as a fraction of the long side (0: none)
    end_first: bool
    hall: _Room
    A: Any
    B: Any
    E: Any
    L: float = 0.0
    S: float = 0.0
    rect: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)


@dataclass
class _Strip:
    along_x: bool
    w: float
    low: bool
    hall: _Room
    rest: Any


def _place(node: Any, rect: tuple[float, float, float, float], s: float) -> bool:
    """Assign the rectangles of a slicing tree inside ``rect`` (False if a piece degenerates)."""
    x0, y0, x1, y1 = rect
    if x1 - x0 < s - _EPS or y1 - y0 < s - _EPS:
        return False
    if isinstance(node, _Leaf):
        r = node.room
        r.x0, r.y0, r.x1, r.y1 = x0, y0, x1, y1
        return True
    if isinstance(node, _Cut):
        L = (x1 - x0) if node.along_x else (y1 - y0)
        node.L, node.rect = L, rect
        cut = _snap(node.frac * L, s)
        if cut < s - _EPS or L - cut < s - _EPS:
            return False
        if node.along_x:
            a, b = (x0, y0, round(x0 + cut, 6), y1), (round(x0 + cut, 6), y0, x1, y1)
        else:
            a, b = (x0, y0, x1, round(y0 + cut, 6)), (x0, round(y0 + cut, 6), x1, y1)
        return _place(node.a, a, s) and _place(node.b, b, s)
    if isinstance(node, _Strip):
        w = node.w
        if node.along_x:
            h = (x0, y0, x1, y0 + w) if node.low else (x0, y1 - w, x1, y1)
            rr = (x0, y0 + w, x1, y1) if node.low else (x0, y0, x1, y1 - w)
        else:
            h = (x0, y0, x0 + w, y1) if node.low else (x1 - w, y0, x1, y1)
            rr = (x0 + w, y0, x1, y1) if node.low else (x0, y0, x1 - w, y1)
        hr_ = tuple(round(v, 6) for v in h)
        node.hall.x0, node.hall.y0, node.hall.x1, node.hall.y1 = hr_
        return _place(node.rest, tuple(round(v, 6) for v in rr), s)  # type: ignore[arg-type]
    assert isinstance(node, _Spine)
    L, S = (x1 - x0, y1 - y0) if node.along_x else (y1 - y0, x1 - x0)
    node.L, node.S, node.rect = L, S, rect
    w = node.w
    if S - w < 2 * s:
        return False
    le = _snap(node.frac_e * L, s) if node.E is not None else 0.0
    ls = L - le
    dA = _snap(node.frac_d * (S - w), s)
    if dA < s - _EPS or S - w - dA < s - _EPS or ls < s - _EPS or (node.E is not None and le < s - _EPS):
        return False
    o = le if (node.E is not None and node.end_first) else 0.0

    def mk(a0: float, b0: float, a1: float, b1: float) -> tuple[float, float, float, float]:
        if node.along_x:
            return (round(x0 + a0, 6), round(y0 + b0, 6), round(x0 + a1, 6), round(y0 + b1, 6))
        return (round(x0 + b0, 6), round(y0 + a0, 6), round(x0 + b1, 6), round(y0 + a1, 6))

    h = mk(o, dA, o + ls, dA + w)
    node.hall.x0, node.hall.y0, node.hall.x1, node.hall.y1 = h
    ok = _place(node.A, mk(o, 0.0, o + ls, dA), s) and _place(node.B, mk(o, dA + w, o + ls, S), s)
    if node.E is not None:
        ok = ok and _place(node.E, mk(0.0, 0.0, le, S) if node.end_first else mk(ls, 0.0, L, S), s)
    return ok


def _room_layout_cost(g: Grammar, r: _Room) -> float:
    rule = g.regions[r.label]
    c = 3.0 * _room_cost(rule, r.w, r.h)
    if not rule.connector:
        c += 0.3 * abs(math.log(max(r.w * r.h, 1e-6) / max(r.area, 1e-6)))
    return c


def _leaves(node: Any) -> list[_Room]:
    out: list[_Room] = []
    stack = [node]
    while stack:
        nd = stack.pop()
        if isinstance(nd, _Leaf):
            out.append(nd.room)
        elif isinstance(nd, _Cut):
            stack += [nd.a, nd.b]
        elif isinstance(nd, _Strip):
            out.append(nd.hall)
            stack.append(nd.rest)
        else:
            out.append(nd.hall)
            stack += [nd.A, nd.B] + ([nd.E] if nd.E is not None else [])
    return out


def _tune(g: Grammar, root: Any, rect: tuple[float, float, float, float], rooms: list[_Room]) -> None:
    """Coordinate descent on the cut positions of the slicing tree (shape limits, then areas).

    A move of one cut only re-places that node's subtree, so its cost change is computed on
    the subtree's rooms alone.
    """
    s = g.house.snap_m
    params: list[tuple[Any, str, list[_Room]]] = []
    stack = [root]
    while stack:
        nd = stack.pop()
        if isinstance(nd, _Cut):
            params.append((nd, "frac", _leaves(nd)))
            stack += [nd.a, nd.b]
        elif isinstance(nd, _Spine):
            sub = _leaves(nd)
            params.append((nd, "frac_d", sub))
            if nd.E is not None:
                params.append((nd, "frac_e", sub))
                stack.append(nd.E)
            stack += [nd.A, nd.B]
        elif isinstance(nd, _Strip):
            stack.append(nd.rest)
    for step_m in (0.8, 0.4, 0.2, 0.05):
        for _ in range(3):
            improved = False
            for nd, attr, sub in params:
                span = nd.L if attr in ("frac", "frac_e") else (nd.S - nd.w)
                if span <= 0:
                    continue
                base = sum(_room_layout_cost(g, r) for r in sub)
                old = getattr(nd, attr)
                best_v, best_c = old, base
                for sign in (1.0, -1.0):
                    v = old + sign * step_m / span
                    if not 0.0 < v < 1.0:
                        continue
                    setattr(nd, attr, v)
                    if _place(nd, nd.rect, s):
                        c = sum(_room_layout_cost(g, r) for r in sub)
                        if c < best_c - 1e-9:
                            best_v, best_c = v, c
                setattr(nd, attr, best_v)
                _place(nd, nd.rect, s)
                improved = improved or best_v != old
            if not improved:
                break
        if step_m <= 0.2 and _shape_violation(g, rooms) <= 0:
            break
    _place(root, rect, s)


def _aspect(w: float, h: float) -> float:
    return max(w, h) / max(min(w, h), 1e-9)


def _room_cost(rule: RegionRule, w: float, h: float) -> float:
    """Shape violation of a ``w`` x ``h`` room: 0 within the label's side / aspect limits (1 cm
    slack) and within 25 % of its area range."""
    side = min(w, h)
    c = max(0.0, rule.min_side_m - side - 0.01) * 4.0
    if not rule.connector:
        c += max(0.0, _aspect(w, h) - rule.max_aspect - 0.01)
        a = w * h  # area more than 25 % outside its range
        c += 0.5 * (max(0.0, a / rule.area_m2[1] - 1.25) + max(0.0, rule.area_m2[0] / max(a, 1e-6) - 1.25))
    return c


def _split(g: Grammar, rect: tuple[float, float, float, float], items: list[_Room], rng: np.random.Generator) -> Any:
    """Greedy slicing of ``rect`` among ``items`` (chain order); returns the tree or None."""
    x0, y0, x1, y1 = rect
    s = g.house.snap_m
    if x1 - x0 < s - _EPS or y1 - y0 < s - _EPS:
        return None
    if len(items) == 1:
        return _Leaf(items[0])
    conn = [k for k, r in enumerate(items) if g.regions[r.label].connector]
    if conn and len(items) >= 2:
        node = _spine(g, rect, items, conn[0], rng)
        if node is not None:
            return node
    W, H = x1 - x0, y1 - y0
    total = sum(r.area for r in items)
    best: tuple[float, bool, float, int] | None = None
    for along_x in (True, False):
        L, S = (W, H) if along_x else (H, W)
        acc = 0.0
        for k in range(1, len(items)):
            acc += items[k - 1].area
            ideal = L * acc / total
            cuts = {ideal * f for f in (0.75, 0.85, 0.93, 1.0, 1.07, 1.15, 1.3)}
            for part, first in ((items[:k], True), (items[k:], False)):
                if len(part) == 1:  # cuts that give a single room its shape limits
                    rr = g.regions[part[0].label]
                    for extent in (rr.min_side_m, S / rr.max_aspect, rr.area_m2[0] / S, rr.area_m2[1] / S):
                        cuts.add(extent if first else L - extent)
            for cut0 in sorted(cuts):
                cut = _snap(cut0, s)
                if cut < s - _EPS or L - cut < s - _EPS:
                    continue
                cost = 0.0
                for part, length in ((items[:k], cut), (items[k:], L - cut)):
                    pw, ph = (length, S) if along_x else (S, length)
                    want = sum(r.area for r in part)
                    got = pw * ph
                    if len(part) == 1:
                        rr = g.regions[part[0].label]
                        cost += 3.0 * _room_cost(rr, pw, ph)
                        cost += 0.6 * abs(math.log(got / want))
                        if not rr.connector:
                            cost += 2.0 * max(0.0, got / rr.area_m2[1] - 1.0) + 2.0 * max(0.0, rr.area_m2[0] / got - 1.0)
                    else:
                        need = max(g.regions[r.label].min_side_m for r in part)
                        cost += 1.5 * max(0.0, need - min(pw, ph))
                        cost += 0.3 * max(0.0, math.log(_aspect(pw, ph)) - math.log(2.5))
                        cost += 0.3 * abs(math.log(got / want))
                cost += 0.01 * float(rng.random())
                if best is None or cost < best[0]:
                    best = (cost, along_x, cut, k)
    if best is None:
        return None
    _, along_x, cut, k = best
    L = W if along_x else H
    if along_x:
        a, b = (x0, y0, round(x0 + cut, 6), y1), (round(x0 + cut, 6), y0, x1, y1)
    else:
        a, b = (x0, y0, x1, round(y0 + cut, 6)), (x0, round(y0 + cut, 6), x1, y1)
    na = _split(g, a, items[:k], rng)
    nb = _split(g, b, items[k:], rng) if na is not None else None
    if na is None or nb is None:
        return None
    return _Cut(along_x, cut / L, na, nb, L)


def _spine(g: Grammar, rect: tuple[float, float, float, float], items: list[_Room], ci: int,
           rng: np.random.Generator) -> Any:
    """Carve a corridor along the long axis of ``rect``; rooms on both sides (and at an end)."""
    s = g.house.snap_m
    hall = items[ci]
    rule = g.regions[hall.label]
    rest = items[:ci] + items[ci + 1:]
    x0, y0, x1, y1 = rect
    along_x = (x1 - x0) >= (y1 - y0)
    L, S = (x1 - x0, y1 - y0) if along_x else (y1 - y0, x1 - x0)
    wlo, whi = rule.width_m or (1.2, 1.6)
    w = _snap(float(rng.uniform(wlo, whi)), s)
    if len(rest) < 3:
        return _strip(g, rect, hall, rest, w, along_x, rng)
    use_end = len(rest) >= 4 and rng.random() < 0.6
    T = sum(r.area for r in rest)
    cum = np.cumsum([r.area for r in rest]) / T
    groups: list[list[_Room]]  # chain chunks: side A | end E | side B
    if use_end:
        fe = float(rng.uniform(0.15, 0.35))
        fa = (1 - fe) / 2
        ka = int(np.clip(np.searchsorted(cum, fa) + 1, 1, len(rest) - 2))
        ke = int(np.clip(np.searchsorted(cum, fa + fe) + 1, ka + 1, len(rest) - 1))
        groups = [rest[:ka], rest[ka:ke], rest[ke:]]
    else:
        ka = int(np.clip(np.searchsorted(cum, 0.5) + 1, 1, len(rest) - 1))
        groups = [rest[:ka], [], rest[ka:]]
    aA, aE, aB = (sum(r.area for r in grp) for grp in groups)
    R = L * S
    le = 0.0
    if groups[1]:
        le = _snap(aE * (R - w * L) / max(S * T - aE * w, 1e-6), s)
        if le < 2.0 or L - le < 3.0:
            groups = [groups[0] + groups[1], [], groups[2]]
            aA, le = aA + aE, 0.0
    ls = L - le  # corridor length
    needA = max(g.regions[r.label].min_side_m for r in groups[0])
    needB = max(g.regions[r.label].min_side_m for r in groups[2])
    if S - w < needA + needB - _EPS:
        return _strip(g, rect, hall, rest, w, along_x, rng)
    dA = (S - w) * aA / max(aA + aB, 1e-6)
    dA = _snap(min(max(dA, needA), S - w - needB), s)
    if dA < needA - _EPS:
        dA = _snap(needA + s / 2, s)
    end_first = bool(rng.random() < 0.5)  # the end block at the low or high end of the long axis
    o = le if (groups[1] and end_first) else 0.0

    def mk(a0: float, b0: float, a1: float, b1: float) -> tuple[float, float, float, float]:
        # (a: along the long axis, b: across) -> world rect
        if along_x:
            return (round(x0 + a0, 6), round(y0 + b0, 6), round(x0 + a1, 6), round(y0 + b1, 6))
        return (round(x0 + b0, 6), round(y0 + a0, 6), round(x0 + b1, 6), round(y0 + a1, 6))

    nA = _split(g, mk(o, 0.0, o + ls, dA), groups[0], rng)
    nB = _split(g, mk(o, dA + w, o + ls, S), groups[2], rng) if nA is not None else None
    nE = None
    if groups[1] and nB is not None:
        nE = _split(g, mk(0.0, 0.0, le, S) if end_first else mk(ls, 0.0, L, S), groups[1], rng)
        if nE is None:
            return None
    if nA is None or nB is None:
        return None
    return _Spine(along_x, w, dA / (S - w), le / L if nE is not None else 0.0, end_first, hall, nA, nB, nE, L, S)


def _strip(g: Grammar, rect: tuple[float, float, float, float], hall: _Room, rest: list[_Room], w: float,
           along_x: bool, rng: np.random.Generator) -> Any:
    """A one-sided corridor: a strip of width ``w`` along one long edge of ``rect``, rooms beside it."""
    x0, y0, x1, y1 = rect
    S = (y1 - y0) if along_x else (x1 - x0)
    need = max(g.regions[r.label].min_side_m for r in rest)
    if S - w < need - _EPS:
        return None
    low = bool(rng.random() < 0.5)  # corridor on the low (south / west) or high edge
    if along_x:
        rr = (x0, y0 + w, x1, y1) if low else (x0, y0, x1, y1 - w)
    else:
        rr = (x0 + w, y0, x1, y1) if low else (x0, y0, x1 - w, y1)
    sub = _split(g, tuple(round(v, 6) for v in rr), rest, rng)  # type: ignore[arg-type]
    return None if sub is None else _Strip(along_x, w, low, hall, sub)


def _shape_violation(g: Grammar, rooms: list[_Room]) -> float:
    return sum(_room_cost(g.regions[r.label], r.w, r.h) for r in rooms)


# -- label local search -----------------------------------------------------------------------
def _adj_score(g: Grammar, rooms: list[_Room], cands: list[_Cand]) -> float:
    s = 0.0
    has = [False] * len(rooms)
    for c in cands:
        w = g.neighbour_weight(rooms[c.i].label, rooms[c.j].label)
        s += math.log1p(w)
        if w > 0:
            has[c.i] = has[c.j] = True
    return s - 5.0 * (len(rooms) - sum(has)) - 2.0 * _shape_violation(g, rooms)


def _improve_labels(g: Grammar, rooms: list[_Room], cands: list[_Cand], rng: np.random.Generator) -> None:
    """Swap labels of two non-connector rooms when it raises the adjacency score."""
    idx = [r.idx for r in rooms if not g.regions[r.label].connector]
    if len(idx) < 2:
        return
    cur = _adj_score(g, rooms, cands)
    for _ in range(6 * len(idx)):
        a, b = rng.choice(idx, size=2, replace=False)
        ra, rb = rooms[int(a)], rooms[int(b)]
        if ra.label == rb.label:
            continue
        ra.label, rb.label = rb.label, ra.label
        new = _adj_score(g, rooms, cands)
        if new > cur + 1e-9:
            cur = new
        else:
            ra.label, rb.label = rb.label, ra.label


# -- 4. doors --------------------------------------------------------------------------------
def _candidates(g: Grammar, rooms: list[_Room]) -> list[_Cand]:
    hr = g.house
    need = hr.door_width_m[0] + 2 * hr.door_margin_m - _EPS
    out = []
    for a in range(len(rooms)):
        ra = rooms[a]
        for b in range(a + 1, len(rooms)):
            rb = rooms[b]
            w = g.neighbour_weight(ra.label, rb.label)
            for (p, q) in ((ra, rb), (rb, ra)):
                if abs(p.x1 - q.x0) < _EPS:
                    lo, hi = max(p.y0, q.y0), min(p.y1, q.y1)
                    if hi - lo >= need:
                        out.append(_Cand(a, b, "y", p.x1, lo, hi, w))
                if abs(p.y1 - q.y0) < _EPS:
                    lo, hi = max(p.x0, q.x0), min(p.x1, q.x1)
                    if hi - lo >= need:
                        out.append(_Cand(a, b, "x", p.y1, lo, hi, w))
    return out


class _DSU:
    def __init__(self, n: int) -> None:
        self.p = list(range(n))

    def find(self, a: int) -> int:
        while self.p[a] != a:
            self.p[a] = self.p[self.p[a]]
            a = self.p[a]
        return a

    def union(self, a: int, b: int) -> bool:
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return False
        self.p[ra] = rb
        return True


def _connect_violation(g: Grammar, rooms: list[_Room], cands: list[_Cand]) -> float:
    """Rooms left unconnected by positive-weight candidates (0 when a valid tree exists)."""
    d = _DSU(len(rooms))
    comps = len(rooms)
    for c in cands:
        if c.weight > 0 and d.union(c.i, c.j):
            comps -= 1
    return 3.0 * (comps - 1)


def _make_doors(g: Grammar, rooms: list[_Room], cands: list[_Cand], rng: np.random.Generator) -> tuple[list[Door], int]:
    hr = g.house
    n = len(rooms)
    wmax = g.max_neighbour_weight
    gumbel = -np.log(-np.log(rng.uniform(1e-12, 1.0, size=len(cands))))
    keys = []
    for k, c in enumerate(cands):
        base = math.log(c.weight) if c.weight > 0 else -20.0
        keys.append((base + float(gumbel[k]), k))
    keys.sort(reverse=True)
    maxd = [g.regions[r.label].max_doors or 10**6 for r in rooms]
    deg = [0] * n
    d = _DSU(n)
    chosen: list[int] = []
    pairs: set[tuple[int, int]] = set()
    forced = 0
    for relax in (False, True):  # second pass: ignore max_doors to guarantee connectivity
        for _, k in keys:
            c = cands[k]
            if (c.i, c.j) in pairs or d.find(c.i) == d.find(c.j):
                continue
            if not relax and (deg[c.i] >= maxd[c.i] or deg[c.j] >= maxd[c.j]):
                continue
            d.union(c.i, c.j)
            chosen.append(k)
            pairs.add((c.i, c.j))
            deg[c.i] += 1
            deg[c.j] += 1
            if c.weight <= 0:
                forced += 1
    # extra doors
    for k, c in enumerate(cands):
        if (c.i, c.j) in pairs or c.weight <= 0:
            continue
        if deg[c.i] >= maxd[c.i] or deg[c.j] >= maxd[c.j]:
            continue
        if rng.random() < hr.extra_door_p * c.weight / wmax:
            chosen.append(k)
            pairs.add((c.i, c.j))
            deg[c.i] += 1
            deg[c.j] += 1
    s = hr.snap_m
    doors = []
    for k in sorted(chosen):
        c = cands[k]
        avail = c.hi - c.lo - 2 * hr.door_margin_m
        width = min(float(rng.uniform(*hr.door_width_m)), avail)
        width = max(math.floor(width / s + _EPS) * s, min(hr.door_width_m[0], avail))
        width = round(width, 6)
        lo = c.lo + hr.door_margin_m + width / 2
        hi = c.hi - hr.door_margin_m - width / 2
        centre = float(rng.uniform(lo, hi)) if hi > lo else (lo + hi) / 2
        snapped = _snap(centre, s)
        centre = snapped if lo - _EPS <= snapped <= hi + _EPS else centre
        centre = round(centre, 6)
        pos = (centre, c.coord) if c.axis == "x" else (c.coord, centre)
        doors.append(Door(len(doors), (round(pos[0], 6), round(pos[1], 6)), width, c.axis, (rooms[c.i].idx, rooms[c.j].idx)))
    return doors, forced


# -- 5. walls --------------------------------------------------------------------------------
def _make_walls(g: Grammar, rooms: list[_Room], doors: list[Door]) -> list[Wall]:
    t = g.house.wall_thickness_m
    lines: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for r in rooms:
        for key, iv in (
            (("x", round(r.y0, 6)), (r.x0, r.x1)), (("x", round(r.y1, 6)), (r.x0, r.x1)),
            (("y", round(r.x0, 6)), (r.y0, r.y1)), (("y", round(r.x1, 6)), (r.y0, r.y1)),
        ):
            lines.setdefault(key, []).append(iv)
    gaps: dict[tuple[str, float], list[tuple[float, float]]] = {}
    for d in doors:
        if d.axis == "x":
            key, c = ("x", round(d.position[1], 6)), d.position[0]
        else:
            key, c = ("y", round(d.position[0], 6)), d.position[1]
        gaps.setdefault(key, []).append((c - d.width_m / 2, c + d.width_m / 2))
    walls = []
    for key in sorted(lines):
        axis, coord = key
        ivs = sorted(lines[key])
        merged: list[list[float]] = []
        for a, b in ivs:
            if merged and a <= merged[-1][1] + _EPS:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        gl = sorted(gaps.get(key, []))
        for a, b in merged:
            pieces = []
            cur = a
            start_ext = True
            for ga, gb in gl:
                if gb <= a or ga >= b:
                    continue
                if ga - cur > _EPS:
                    pieces.append((cur, ga, start_ext, False))
                cur = gb
                start_ext = False
            if b - cur > _EPS:
                pieces.append((cur, b, start_ext, True))
            for p0, p1, e0, e1 in pieces:
                p0 = p0 - t / 2 if e0 else p0
                p1 = p1 + t / 2 if e1 else p1
                if axis == "x":
                    walls.append(Wall((round(p0, 6), coord), (round(p1, 6), coord), t))
                else:
                    walls.append(Wall((coord, round(p0, 6)), (coord, round(p1, 6)), t))
    return walls


# -- 6. objects ------------------------------------------------------------------------------
class _RoomFurnisher:
    """Places the objects of one room (rejection sampling + free-space raster)."""

    def __init__(self, g: Grammar, room: _Room, doors: list[Door], rng: "_Stream") -> None:
        hr = g.house
        self.g, self.room, self.rng = g, room, rng
        t = hr.wall_thickness_m
        self.ix0, self.iy0 = room.x0 + t / 2, room.y0 + t / 2
        self.ix1, self.iy1 = room.x1 - t / 2, room.y1 - t / 2
        self.boxes: list[_Box] = []
        self.zones: list[tuple[float, float, float, float]] = []
        cl = hr.door_clearance_m
        for d in doors:
            if room.idx not in d.regions:
                continue
            hw = d.width_m / 2 + 0.1
            px, py = d.position
            if d.axis == "x":
                if abs(py - room.y0) < _EPS:
                    self.zones.append((px - hw, self.iy0, px + hw, self.iy0 + cl))
                else:
                    self.zones.append((px - hw, self.iy1 - cl, px + hw, self.iy1))
            else:
                if abs(px - room.x0) < _EPS:
                    self.zones.append((self.ix0, py - hw, self.ix0 + cl, py + hw))
                else:
                    self.zones.append((self.ix1 - cl, py - hw, self.ix1, py + hw))
        # free-space raster
        self.res = _CELL_M
        self.nx = max(int(math.ceil((self.ix1 - self.ix0) / self.res)), 1)
        self.ny = max(int(math.ceil((self.iy1 - self.iy0) / self.res)), 1)
        self.cx = self.ix0 + (np.arange(self.nx) + 0.5) * self.res
        self.cy = self.iy0 + (np.arange(self.ny) + 0.5) * self.res
        self.grow = hr.corridor_m / 2
        self.base = np.zeros((self.nx, self.ny), dtype=bool)
        self._paint(self.base, (self.ix0 + self.grow, self.iy0 + self.grow, self.ix1 - self.grow, self.iy1 - self.grow))
        self.occ = np.zeros_like(self.base)
        self.zone_idx = [self._index(z) for z in self.zones]
        self.base_cells = max(int(self.base.sum()), 1)
        self.small = (self.ix1 - self.ix0) * (self.iy1 - self.iy0) < 4.0
        mf = g.regions[room.label].min_free_fraction
        self.min_free = hr.min_free_fraction if mf is None else mf
        self.door_mask = self.base.copy()
        self._ok_free(self.occ)  # sets door_mask for the empty room

    # raster helpers
    def _index(self, r: tuple[float, float, float, float]) -> tuple[slice, slice]:
        a, b, c, d = r
        i0 = int(math.ceil((a - self.ix0) / self.res - 0.5 - 1e-9))
        i1 = int(math.floor((c - self.ix0) / self.res - 0.5 + 1e-9))
        j0 = int(math.ceil((b - self.iy0) / self.res - 0.5 - 1e-9))
        j1 = int(math.floor((d - self.iy0) / self.res - 0.5 + 1e-9))
        return slice(max(i0, 0), max(min(i1 + 1, self.nx), 0)), slice(max(j0, 0), max(min(j1 + 1, self.ny), 0))

    def _paint(self, arr: np.ndarray, r: tuple[float, float, float, float]) -> None:
        si, sj = self._index(r)
        arr[si, sj] = True

    def _ok_free(self, occ: np.ndarray) -> bool:
        free = self.base & ~occ
        lab, nlab = ndimage.label(free)
        if nlab == 0:
            return False
        door_labels: set[int] | None = None
        for si, sj in self.zone_idx:
            zl = set(np.unique(lab[si, sj]).tolist()) - {0}
            if not zl:
                return False
            door_labels = zl if door_labels is None else door_labels & zl
        if door_labels is None:  # a room without doors (cannot happen after _make_doors)
            sizes = np.bincount(lab.ravel())[1:]
            door_labels = {int(np.argmax(sizes)) + 1}
        if not door_labels:
            return False  # the doors of this room are not connected through it
        mask = (lab == next(iter(door_labels))) if len(door_labels) == 1 else np.isin(lab, list(door_labels))
        if not self.small and mask.sum() < self.min_free * self.base_cells:
            return False
        self.door_mask = mask
        return True

    def _reachable(self, b: _Box, mask: np.ndarray) -> bool:
        si, sj = self._index((b.x0 - _REACH_M, b.y0 - _REACH_M, b.x1 + _REACH_M, b.y1 + _REACH_M))
        return bool(mask[si, sj].any())

    # acceptance
    def _accept(self, b: _Box) -> bool:
        if b.x0 < self.ix0 - _EPS or b.y0 < self.iy0 - _EPS or b.x1 > self.ix1 + _EPS or b.y1 > self.iy1 + _EPS:
            return False
        if b.z1 > self.g.house.wall_height_m + _EPS or b.z0 < -_EPS:
            return False
        for z in self.zones:
            if b.x0 < z[2] - _EPS and z[0] < b.x1 - _EPS and b.y0 < z[3] - _EPS and z[1] < b.y1 - _EPS \
                    and b.z0 < _DOOR_HEIGHT_M:
                return False
        for o in self.boxes:
            if (b.x0 < o.x1 - _EPS and o.x0 < b.x1 - _EPS and b.y0 < o.y1 - _EPS and o.y0 < b.y1 - _EPS
                    and b.z0 < o.z1 - _EPS and o.z0 < b.z1 - _EPS):
                return False
        if b.obstacle and b.placement != "on_top":
            occ = self.occ.copy()
            self._paint(occ, (b.x0 - self.grow, b.y0 - self.grow, b.x1 + self.grow, b.y1 + self.grow))
            prev = self.door_mask
            if not self._ok_free(occ):
                self.door_mask = prev
                return False
            if not all(self._reachable(o, self.door_mask) for o in self.boxes) or not self._reachable(b, self.door_mask):
                self.door_mask = prev
                return False
            self.occ = occ
        elif not self._reachable(b, self.door_mask):
            return False
        self.boxes.append(b)
        return True

    # pose samplers
    def _size(self, rule: ObjectRule) -> tuple[float, float, float]:
        (w0, w1), (d0, d1), (h0, h1) = rule.size
        r = self.rng
        return round(float(r.uniform(w0, w1)), 3), round(float(r.uniform(d0, d1)), 3), round(float(r.uniform(h0, h1)), 3)

    def _obstacle(self, z0: float, z1: float) -> bool:
        return z0 < 0.88 and z1 > 0.2

    def _wall_free(self, side: int, depth: float, z0: float, z1: float) -> list[tuple[float, float]]:
        """Free stretches along a wall side for a box ``depth`` deep spanning ``[z0, z1]``.

        Sides: 0 south (y = iy0), 1 north, 2 west (x = ix0), 3 east. Door zones block at any
        height; placed boxes block where they reach into the band and overlap in height.
        """
        if side < 2:
            u0, u1 = self.ix0, self.ix1
            b0, b1 = (self.iy0, self.iy0 + depth) if side == 0 else (self.iy1 - depth, self.iy1)
        else:
            u0, u1 = self.iy0, self.iy1
            b0, b1 = (self.ix0, self.ix0 + depth) if side == 2 else (self.ix1 - depth, self.ix1)
        blocked = []
        for z in self.zones:
            zb0, zb1, za0, za1 = (z[1], z[3], z[0], z[2]) if side < 2 else (z[0], z[2], z[1], z[3])
            if zb0 < b1 - _EPS and b0 < zb1 - _EPS and z0 < _DOOR_HEIGHT_M:
                blocked.append((za0, za1))
        for o in self.boxes:
            ob0, ob1, oa0, oa1 = (o.y0, o.y1, o.x0, o.x1) if side < 2 else (o.x0, o.x1, o.y0, o.y1)
            if ob0 < b1 - _EPS and b0 < ob1 - _EPS and o.z0 < z1 - _EPS and z0 < o.z1 - _EPS:
                blocked.append((oa0, oa1))
        blocked.sort()
        free = []
        cur = u0
        for a, b in blocked:
            if a > cur:
                free.append((cur, min(a, u1)))
            cur = max(cur, b)
            if cur >= u1:
                break
        if cur < u1:
            free.append((cur, u1))
        return free

    def _against_wall(self, rule: ObjectRule, w: float, d: float, h: float, z0: float) -> _Box | None:
        """A box with its back to a wall, at a free stretch of the walls (weighted by slack)."""
        r = self.rng
        opts: list[tuple[int, float, float]] = []
        for side in range(4):
            for a, b in self._wall_free(side, d, z0, z0 + h):
                if b - a >= w - _EPS:
                    opts.append((side, a, b))
        if not opts:
            return None
        slack = np.array([b - a - w + 0.05 for _, a, b in opts])
        side, a, b = opts[r.choice_p(slack)]
        u = r.uniform(a, b - w)
        if side < 2:
            y = self.iy0 if side == 0 else self.iy1 - d
            return _Box(u, y, z0, u + w, y + d, z0 + h, rule.category, rule.placement,
                        self._obstacle(z0, z0 + h), (0, -1) if side == 0 else (0, 1))
        x = self.ix0 if side == 2 else self.ix1 - d
        return _Box(x, u, z0, x + d, u + w, z0 + h, rule.category, rule.placement,
                    self._obstacle(z0, z0 + h), (-1, 0) if side == 2 else (1, 0))

    def _sample(self, rule: ObjectRule, attempt: int = 0, order: tuple[int, ...] = tuple(range(8))) -> _Box | None:
        r = self.rng
        w, d, h = self._size(rule)
        pl = rule.placement
        if pl == "wall":
            return self._against_wall(rule, w, d, h, 0.0)
        if pl == "wall_mounted":
            lo, hi = rule.height_m or (1.2, 1.6)
            z0 = round(float(r.uniform(lo, hi)), 3)
            return self._against_wall(rule, w, d, h, z0)
        if pl == "corner":  # attempt k takes the k-th of the 8 (corner, orientation) choices
            c = order[attempt % 8]
            if c >= 4:
                w, d = d, w
            cx, cy = c % 2, (c // 2) % 2
            x = self.ix0 if cx == 0 else self.ix1 - w
            y = self.iy0 if cy == 0 else self.iy1 - d
            return _Box(x, y, 0.0, x + w, y + d, h, rule.category, pl, self._obstacle(0.0, h),
                        (-1 if cx == 0 else 1, 0))
        if pl == "middle":
            if r.random() < 0.5:
                w, d = d, w
            m = self.g.house.corridor_m
            xa, xb = self.ix0 + m, self.ix1 - m - w
            ya, yb = self.iy0 + m, self.iy1 - m - d
            if xb < xa or yb < ya:
                return None
            x, y = float(r.uniform(xa, xb)), float(r.uniform(ya, yb))
            return _Box(x, y, 0.0, x + w, y + d, h, rule.category, pl, self._obstacle(0.0, h))
        sups = [b for b in self.boxes if b.category in rule.support]
        if not sups:
            return None
        s = sups[r.integers(0, len(sups))]
        if pl == "on_top":
            sw, sd = s.x1 - s.x0, s.y1 - s.y0
            if (sw >= sd) != (w >= d):
                w, d = d, w
            w, d = min(w, sw), min(d, sd)
            x = float(r.uniform(s.x0, s.x1 - w))
            y = float(r.uniform(s.y0, s.y1 - d))
            if s.normal is not None:  # keep wall-side items at the back (monitors, sinks)
                nx, ny = s.normal
                if nx:
                    x = s.x1 - w if nx > 0 else s.x0
                if ny:
                    y = s.y1 - d if ny > 0 else s.y0
            z0 = s.z1
            return _Box(x, y, z0, x + w, y + d, z0 + h, rule.category, pl, self._obstacle(z0, z0 + h), s.normal)
        # near: beside a support; sides: 0 -x, 1 +x, 2 -y, 3 +y (outward from the support)
        gap = float(r.uniform(*rule.gap_m))
        sides = [0, 1, 2, 3]
        if s.normal is not None:
            back = {(-1, 0): 0, (1, 0): 1, (0, -1): 2, (0, 1): 3}[s.normal]
            sides.remove(back)
        lens = np.array([(s.y1 - s.y0) if k < 2 else (s.x1 - s.x0) for k in sides])
        k = sides[r.choice_p(lens)]
        flank = s.normal is not None and k != ({0: 1, 1: 0, 2: 3, 3: 2}[{(-1, 0): 0, (1, 0): 1, (0, -1): 2, (0, 1): 3}[s.normal]])
        if k < 2:  # object faces the support across x: its w runs along y
            ow, od = d, w
            x = s.x0 - gap - ow if k == 0 else s.x1 + gap
            if flank:  # back at the same wall as the support
                y = s.y0 if s.normal == (0, -1) else s.y1 - od
            else:
                y = float(r.uniform(s.y0 - od / 3, s.y1 - 2 * od / 3))
        else:
            ow, od = w, d
            y = s.y0 - gap - od if k == 2 else s.y1 + gap
            if flank:
                x = s.x0 if s.normal == (-1, 0) else s.x1 - ow
            else:
                x = float(r.uniform(s.x0 - ow / 3, s.x1 - 2 * ow / 3))
        return _Box(x, y, 0.0, x + ow, y + od, h, rule.category, pl, self._obstacle(0.0, h))

    def furnish(self) -> list[_Box]:
        rule_of: RegionRule = self.g.regions[self.room.label]
        for rule in rule_of.objects:
            if self.rng.random() >= rule.p:
                continue
            k = self.rng.integers(rule.count[0], rule.count[1] + 1)
            for _ in range(k):
                order = self.rng.permutation(8)
                misses = 0  # poses that could not even be drawn (no free wall, no support...)
                for attempt in range(8 if rule.placement == "corner" else _TRIES_PER_OBJECT):
                    b = self._sample(rule, attempt, order)
                    if b is None:
                        misses += 1
                        if misses >= 3 and rule.placement != "corner":
                            break
                        continue
                    if self._accept(b):
                        break
        return self.boxes


def _furnish(g: Grammar, rooms: list[_Room], doors: list[Door], rng: np.random.Generator) -> list[HouseObject]:
    out: list[HouseObject] = []
    stream = _Stream(rng)
    for room in rooms:
        for b in _RoomFurnisher(g, room, doors, stream).furnish():
            cx, cy, cz = (b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, (b.z0 + b.z1) / 2
            out.append(HouseObject(
                id=len(out) + 1,
                category=b.category,
                center=(round(cx, 6), round(cy, 6), round(cz, 6)),
                size=(round(b.x1 - b.x0, 6), round(b.y1 - b.y0, 6), round(b.z1 - b.z0, 6)),
                region_id=room.idx,
                placement=b.placement,
            ))
    return out
