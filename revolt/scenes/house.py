"""The house data model and its versioned JSON format.

A house is a set of axis-aligned rectangular **regions** (rooms) on one floor,
**doors** joining pairs of regions, **walls** (segments with the door gaps already
cut out) and **objects** (axis-aligned 3D boxes). All coordinates are world-frame
metres (see :mod:`revolt.types`).

JSON (``format_version`` 1)::

    {"format": "revolt-house", "format_version": 1, "house_id": "train_000001",
     "seed": 1, "grammar": "default", "wall_height_m": 2.6,
     "bounds": [xmin, ymin, xmax, ymax],
     "regions": [{"id": 0, "label": "kitchen", "polygon": [[x, y], ...], "floor": 0}],
     "doors":   [{"id": 0, "position": [x, y], "width_m": 0.9, "axis": "x", "regions": [0, 1]}],
     "walls":   [{"start": [x, y], "end": [x, y], "thickness_m": 0.1}],
     "objects": [{"id": 1, "category": "toilet", "center": [x, y, z], "size": [sx, sy, sz],
                  "region_id": 3, "placement": "wall"}]}

``doors[].axis`` is the axis the door's wall runs along ("x": a wall of constant y).
Object ids start at 1 and are the semantic sensor's instance ids (0 = no object).
"""
from __future__ import annotations

from revolt.errors import InputError
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = "revolt-house"
FORMAT_VERSION = 1


class HouseFormatError(InputError):
    """A house file that does not follow the format; the message names file and field."""


@dataclass
class Region:
    id: int
    label: str
    polygon: list[tuple[float, float]]
    floor: int = 0

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        p = np.asarray(self.polygon, dtype=np.float64)
        return float(p[:, 0].min()), float(p[:, 1].min()), float(p[:, 0].max()), float(p[:, 1].max())

    @property
    def centroid(self) -> np.ndarray:
        x0, y0, x1, y1 = self.bbox
        return np.array([(x0 + x1) / 2, (y0 + y1) / 2])

    @property
    def area(self) -> float:
        p = np.asarray(self.polygon, dtype=np.float64)
        x, y = p[:, 0], p[:, 1]
        return float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2)

    def contains(self, xy: Any) -> bool:
        x0, y0, x1, y1 = self.bbox
        return x0 <= xy[0] <= x1 and y0 <= xy[1] <= y1


@dataclass
class Door:
    id: int
    position: tuple[float, float]
    width_m: float
    axis: str  # "x": the wall runs along x (constant y); "y": along y
    regions: tuple[int, int]


@dataclass
class Wall:
    start: tuple[float, float]
    end: tuple[float, float]
    thickness_m: float = 0.1


@dataclass
class HouseObject:
    id: int
    category: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    region_id: int
    placement: str = "middle"

    @property
    def zmin(self) -> float:
        return self.center[2] - self.size[2] / 2

    @property
    def zmax(self) -> float:
        return self.center[2] + self.size[2] / 2

    @property
    def footprint(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)``."""
        cx, cy, _ = self.center
        sx, sy, _ = self.size
        return cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2

    def is_obstacle(self, agent_height_m: float = 0.88, max_climb_m: float = 0.2) -> bool:
        """Whether the box blocks a robot of that height (a wall picture does not)."""
        return self.zmin < agent_height_m and self.zmax > max_climb_m


@dataclass
class House:
    house_id: str
    regions: list[Region]
    doors: list[Door]
    walls: list[Wall]
    objects: list[HouseObject]
    bounds: tuple[float, float, float, float]
    wall_height_m: float = 2.6
    seed: int | None = None
    grammar: str = ""
    meta: dict[str, Any] = field(default_factory=dict)

    # -- queries ---------------------------------------------------------------
    def region(self, region_id: int) -> Region:
        for r in self.regions:
            if r.id == region_id:
                return r
        raise KeyError(f"house {self.house_id}: no region {region_id}")

    def region_at(self, xy: Any) -> Region | None:
        for r in self.regions:
            if r.contains(xy):
                return r
        return None

    def objects_of(self, category: str) -> list[HouseObject]:
        return [o for o in self.objects if o.category == category]

    @property
    def semantic_labels(self) -> dict[int, str]:
        return {o.id: o.category for o in self.objects}

    def region_adjacency(self) -> list[tuple[int, int]]:
        """Region pairs joined by at least one door (sorted, unique)."""
        return sorted({tuple(sorted(d.regions)) for d in self.doors})  # type: ignore[misc]

    def subtree(self, start: int, entered: Any = ()) -> set[int]:
        """The part of the house first reached through a doorway into region ``start``:
        ``start`` and every region joined to it by doors through regions not in ``entered``
        (the regions an agent has already been in). ``start`` is part of it even if entered;
        entered regions are never crossed (they are reached another way)."""
        blocked = {int(r) for r in entered} - {int(start)}
        nbrs: dict[int, list[int]] = {}
        for a, b in self.region_adjacency():
            nbrs.setdefault(a, []).append(b)
            nbrs.setdefault(b, []).append(a)
        out, todo = {int(start)}, [int(start)]
        while todo:
            for n in nbrs.get(todo.pop(), ()):
                if n not in out and n not in blocked:
                    out.add(n)
                    todo.append(n)
        return out

    # -- JSON --------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "house_id": self.house_id,
            "seed": self.seed,
            "grammar": self.grammar,
            "wall_height_m": self.wall_height_m,
            "bounds": list(self.bounds),
            "regions": [asdict(r) for r in self.regions],
            "doors": [asdict(x) for x in self.doors],
            "walls": [asdict(w) for w in self.walls],
            "objects": [asdict(o) for o in self.objects],
            "meta": self.meta,
        }
        return json.loads(json.dumps(d))  # tuples → lists

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps(self.to_dict(), separators=(",", ":")))
        tmp.replace(path)
        return path

    @staticmethod
    def from_dict(d: dict[str, Any], source: str = "<dict>") -> "House":
        return _parse_house(d, source)

    @staticmethod
    def load(path: str | Path) -> "House":
        path = Path(path)
        try:
            d = json.loads(path.read_text())
        except FileNotFoundError:
            raise
        except (OSError, json.JSONDecodeError, UnicodeDecodeError) as e:
            raise HouseFormatError(f"{path}: not a readable JSON house file ({e})") from e
        return _parse_house(d, str(path))


# -- validation ------------------------------------------------------------------------
def _need(d: dict[str, Any], key: str, where: str, source: str) -> Any:
    if not isinstance(d, dict) or key not in d:
        raise HouseFormatError(f"{source}: missing field '{where}{key}'")
    return d[key]


def _num(v: Any, field_name: str, source: str, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise HouseFormatError(f"{source}: field '{field_name}' must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise HouseFormatError(f"{source}: field '{field_name}' must be > 0, got {v!r}")
    return float(v)


def _vec(v: Any, n: int, field_name: str, source: str, positive: bool = False) -> tuple[float, ...]:
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise HouseFormatError(f"{source}: field '{field_name}' must be a list of {n} numbers, got {v!r}")
    return tuple(_num(x, f"{field_name}[{i}]", source, positive) for i, x in enumerate(v))


def _parse_house(d: Any, source: str) -> House:
    if not isinstance(d, dict):
        raise HouseFormatError(f"{source}: a house must be a JSON object, got {type(d).__name__}")
    fmt = d.get("format")
    if fmt != FORMAT:
        raise HouseFormatError(f"{source}: field 'format' must be {FORMAT!r}, got {fmt!r}")
    ver = d.get("format_version")
    if ver != FORMAT_VERSION:
        raise HouseFormatError(
            f"{source}: field 'format_version' is {ver!r}; this revolt reads version {FORMAT_VERSION}"
        )
    house_id = str(_need(d, "house_id", "", source))
    regions = []
    for i, r in enumerate(_need(d, "regions", "", source)):
        w = f"regions[{i}]."
        poly = _need(r, "polygon", w, source)
        if not isinstance(poly, list) or len(poly) < 3:
            raise HouseFormatError(f"{source}: field '{w}polygon' needs ≥ 3 points, got {poly!r}")
        pts = [_vec(p, 2, f"{w}polygon[{j}]", source) for j, p in enumerate(poly)]
        label = _need(r, "label", w, source)
        if not isinstance(label, str) or not label:
            raise HouseFormatError(f"{source}: field '{w}label' must be a non-empty string, got {label!r}")
        regions.append(Region(int(_need(r, "id", w, source)), label, pts, int(r.get("floor", 0))))
    region_ids = {r.id for r in regions}
    if len(region_ids) != len(regions):
        raise HouseFormatError(f"{source}: field 'regions[].id' has duplicates")
    doors = []
    for i, x in enumerate(d.get("doors", [])):
        w = f"doors[{i}]."
        pair = _need(x, "regions", w, source)
        if not isinstance(pair, list) or len(pair) != 2 or any(p not in region_ids for p in pair):
            raise HouseFormatError(f"{source}: field '{w}regions' must name two existing regions, got {pair!r}")
        axis = _need(x, "axis", w, source)
        if axis not in ("x", "y"):
            raise HouseFormatError(f"{source}: field '{w}axis' must be 'x' or 'y', got {axis!r}")
        doors.append(
            Door(
                int(_need(x, "id", w, source)),
                _vec(_need(x, "position", w, source), 2, w + "position", source),  # type: ignore[arg-type]
                _num(_need(x, "width_m", w, source), w + "width_m", source, positive=True),
                axis,
                (int(pair[0]), int(pair[1])),
            )
        )
    walls = []
    for i, x in enumerate(d.get("walls", [])):
        w = f"walls[{i}]."
        walls.append(
            Wall(
                _vec(_need(x, "start", w, source), 2, w + "start", source),  # type: ignore[arg-type]
                _vec(_need(x, "end", w, source), 2, w + "end", source),  # type: ignore[arg-type]
                _num(x.get("thickness_m", 0.1), w + "thickness_m", source, positive=True),
            )
        )
    objects = []
    seen: set[int] = set()
    for i, x in enumerate(d.get("objects", [])):
        w = f"objects[{i}]."
        oid = _need(x, "id", w, source)
        if isinstance(oid, bool) or not isinstance(oid, int) or oid < 1 or oid in seen:
            raise HouseFormatError(f"{source}: field '{w}id' must be a unique integer ≥ 1, got {oid!r}")
        seen.add(oid)
        rid = _need(x, "region_id", w, source)
        if rid not in region_ids:
            raise HouseFormatError(f"{source}: field '{w}region_id' names no region: {rid!r}")
        cat = _need(x, "category", w, source)
        if not isinstance(cat, str) or not cat:
            raise HouseFormatError(f"{source}: field '{w}category' must be a non-empty string, got {cat!r}")
        objects.append(
            HouseObject(
                oid,
                cat,
                _vec(_need(x, "center", w, source), 3, w + "center", source),  # type: ignore[arg-type]
                _vec(_need(x, "size", w, source), 3, w + "size", source, positive=True),  # type: ignore[arg-type]
                int(rid),
                str(x.get("placement", "middle")),
            )
        )
    bounds = _vec(_need(d, "bounds", "", source), 4, "bounds", source)
    if bounds[2] <= bounds[0] or bounds[3] <= bounds[1]:
        raise HouseFormatError(f"{source}: field 'bounds' must be [xmin, ymin, xmax, ymax] with max > min, got {list(bounds)}")
    return House(
        house_id=house_id,
        regions=regions,
        doors=doors,
        walls=walls,
        objects=objects,
        bounds=bounds,  # type: ignore[arg-type]
        wall_height_m=_num(d.get("wall_height_m", 2.6), "wall_height_m", source, positive=True),
        seed=d.get("seed"),
        grammar=str(d.get("grammar", "")),
        meta=dict(d.get("meta", {})),
    )
