"""Matterport3D ``house_segmentations/<id>.house`` files → :class:`~revolt.scenes.house.House`.

The format (Matterport3D ``data_organization.md``; habitat-sim reads the same files) is
ASCII, first line ``ASCII 1.1``, then one record per line, fields separated by spaces::

    H name label #images #panoramas #vertices #surfaces #segments #objects #categories
      #regions #portals #levels  0 0 0 0 0  xlo ylo zlo xhi yhi zhi  0 0 0 0 0
    L level_index #regions label  px py pz  xlo ylo zlo xhi yhi zhi  0 0 0 0 0
    R region_index level_index 0 0 label  px py pz  xlo ylo zlo xhi yhi zhi  height 0 0 0 0
    P portal_index region0_index region1_index label  xlo ylo zlo xhi yhi zhi  0 0 0 0
    S surface_index region_index 0 label px py pz  nx ny nz  xlo ylo zlo xhi yhi zhi  0 0 0 0 0
    V vertex_index surface_index label  px py pz  nx ny nz  0 0 0
    P name  panorama_index region_index 0  px py pz  0 0 0 0 0
    I image_index panorama_index name camera_index yaw_index e00..e33 i00..i22 width height px py pz 0 0 0 0 0
    C category_index category_mapping_index category_mapping_name mpcat40_index mpcat40_name 0 0 0 0 0
    O object_index region_index category_index px py pz  a0x a0y a0z  a1x a1y a1z  r0 r1 r2  0 0 0 0 0 0 0 0
    E segment_index object_index id area px py pz xlo ylo zlo xhi yhi zhi  0 0 0 0 0

``P`` is a portal (door) when its three fields after the letter are integers (portals come
first, ``#portals`` of them, before any surface), otherwise a panorama.

Mapping to our data model (z up in both):

* region (``R``): the axis-aligned rectangle of its bounding box, label from
  :data:`REGION_CODES` (single-letter codes); regions whose label maps to ``None``
  (outdoor, other room, junk, no label: the paper ignores them) are left out with their
  objects and portals;
* door (``P`` portal): centre of the portal box, width = its larger horizontal extent;
* object (``O``): category = the mpcat40 name of its ``C`` record (the ObjectNav
  categories are mpcat40 names: ``chest_of_drawers``, ``tv_monitor``, ...), centre = OBB
  centre, size = the axis-aligned extent of the oriented box; structural classes
  (:data:`SKIP_CATEGORIES`) and objects without region or category are left out.

A malformed record raises :class:`~revolt.scenes.house.HouseFormatError` naming the file,
the line number, the record and the field.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from revolt.scenes.house import Door, House, HouseFormatError, HouseObject, Region

#: Matterport3D region-label codes → our region labels (``None`` = left out).
REGION_CODES: dict[str, str | None] = {
    "a": "bathroom",
    "b": "bedroom",
    "c": "closet",
    "d": "dining room",
    "e": "entryway",
    "f": "family room",
    "g": "garage",
    "h": "hallway",
    "i": "library",
    "j": "laundry room",
    "k": "kitchen",
    "l": "living room",
    "m": "meeting room",
    "n": "lounge",
    "o": "office",
    "p": "porch",
    "r": "rec room",
    "s": "stairs",
    "t": "toilet",
    "u": "utility room",
    "v": "tv room",
    "w": "gym",
    "x": None,  # outdoor
    "y": "balcony",
    "z": None,  # other room
    "B": "bar",
    "C": "classroom",
    "D": "dining booth",
    "S": "spa",
    "Z": None,  # junk
    "-": None,  # no label
}

#: mpcat40 classes that are structure or unlabeled, not objects.
SKIP_CATEGORIES = frozenset(
    {"void", "wall", "floor", "ceiling", "door", "window", "stairs", "column", "beam", "railing",
     "blinds", "curtain", "board_panel", "lighting", "shelving", "furniture", "appliances",
     "objects", "misc", "unlabeled", "remove", ""}
)

# minimum token count of each record (letter included)
_MIN_TOKENS = {"H": 24, "L": 13, "R": 15, "S": 17, "V": 10, "I": 37, "C": 6, "O": 17, "E": 14}


class _Line:
    def __init__(self, path: Path, lineno: int, tokens: list[str]) -> None:
        self.path, self.lineno, self.tokens = path, lineno, tokens

    def fail(self, msg: str) -> HouseFormatError:
        return HouseFormatError(f"{self.path}:{self.lineno}: {self.tokens[0]} record: {msg}")

    def int(self, i: int, name: str) -> int:
        try:
            return int(self.tokens[i])
        except (IndexError, ValueError):
            raise self.fail(f"field '{name}' (token {i}) must be an integer, got {self._tok(i)!r}") from None

    def float(self, i: int, name: str) -> float:
        try:
            v = float(self.tokens[i])
        except (IndexError, ValueError):
            raise self.fail(f"field '{name}' (token {i}) must be a number, got {self._tok(i)!r}") from None
        if not np.isfinite(v):
            raise self.fail(f"field '{name}' (token {i}) must be finite, got {self.tokens[i]!r}")
        return v

    def vec(self, i: int, name: str, n: int = 3) -> np.ndarray:
        return np.array([self.float(i + k, f"{name}[{k}]") for k in range(n)])

    def _tok(self, i: int) -> str | None:
        return self.tokens[i] if i < len(self.tokens) else None


def load_mp3d_house(
    path: str | Path,
    region_codes: Mapping[str, str | None] | None = None,
    skip_categories: frozenset[str] | set[str] | None = None,
) -> House:
    """Parse a Matterport3D ``.house`` file.

    Args:
        path: the file.
        region_codes: label code → region label (default :data:`REGION_CODES`).
        skip_categories: mpcat40 names to leave out (default :data:`SKIP_CATEGORIES`).

    Returns:
        The house (ids: region = ``region_index``, object = ``object_index + 1``,
        door = ``portal_index``); ``meta`` keeps the source and the level of each region.

    Raises:
        HouseFormatError: wrong header, malformed record (names the line), or a reference
            to a region/category that is not defined.
    """
    path = Path(path)
    codes = dict(REGION_CODES if region_codes is None else region_codes)
    skip = SKIP_CATEGORIES if skip_categories is None else frozenset(skip_categories)
    try:
        text = path.read_text()
    except UnicodeDecodeError as e:
        raise HouseFormatError(f"{path}: not an ASCII .house file ({e})") from e
    lines = text.splitlines()
    if not lines or lines[0].strip() != "ASCII 1.1":
        got = lines[0].strip() if lines else ""
        raise HouseFormatError(f"{path}:1: expected the header 'ASCII 1.1', got {got[:40]!r}")

    name = path.stem
    bounds: tuple[float, float, float, float] | None = None
    n_portals: int | None = None
    regions: dict[int, tuple[str, np.ndarray, np.ndarray, int]] = {}
    portals: list[tuple[int, int, int, np.ndarray, np.ndarray]] = []
    categories: dict[int, str] = {}
    objects: list[tuple[_Line, int, int, int]] = []
    seen_surface = False
    for lineno, raw in enumerate(lines[1:], start=2):
        tokens = raw.split()
        if not tokens:
            continue
        rec = tokens[0]
        ln = _Line(path, lineno, tokens)
        if rec not in _MIN_TOKENS and rec != "P":
            raise HouseFormatError(
                f"{path}:{lineno}: unknown record type {rec!r} (expected one of H L R P S V I C O E)"
            )
        if rec in _MIN_TOKENS and len(tokens) < _MIN_TOKENS[rec]:
            raise ln.fail(f"expected at least {_MIN_TOKENS[rec]} fields, got {len(tokens)}")
        if rec == "H":
            name = tokens[1] if tokens[1] != "-" else name
            n_portals = ln.int(11, "#portals")
            lo, hi = ln.vec(18, "xlo ylo zlo"), ln.vec(21, "xhi yhi zhi")
            bounds = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
        elif rec == "R":
            idx = ln.int(1, "region_index")
            level = ln.int(2, "level_index")
            label = tokens[5]
            if label not in codes:
                raise ln.fail(f"field 'label' has unknown region code {label!r}; known: {' '.join(sorted(codes))}")
            lo, hi = ln.vec(9, "xlo ylo zlo"), ln.vec(12, "xhi yhi zhi")
            if idx in regions:
                raise ln.fail(f"duplicate region_index {idx}")
            regions[idx] = (label, lo, hi, level)
        elif rec == "P":
            if _is_portal(tokens, seen_surface, len(portals), n_portals):
                if len(tokens) < 11:
                    raise ln.fail(f"a portal needs at least 11 fields, got {len(tokens)}")
                portals.append((ln.int(1, "portal_index"), ln.int(2, "region0_index"), ln.int(3, "region1_index"),
                                ln.vec(5, "xlo ylo zlo"), ln.vec(8, "xhi yhi zhi")))
            elif len(tokens) < 8:
                raise ln.fail(f"a panorama needs at least 8 fields, got {len(tokens)}")
        elif rec in ("S", "V", "I"):
            seen_surface = True
        elif rec == "C":
            idx = ln.int(1, "category_index")
            ln.int(4, "mpcat40_index")
            categories[idx] = tokens[5].strip().lower().replace("#", "_").replace(" ", "_")
        elif rec == "O":
            objects.append((ln, ln.int(1, "object_index"), ln.int(2, "region_index"), ln.int(3, "category_index")))
        elif rec == "E":
            ln.int(1, "segment_index")
            ln.int(2, "object_index")

    if bounds is None:
        raise HouseFormatError(f"{path}: no H (house) record")

    out_regions: list[Region] = []
    kept: set[int] = set()
    levels: dict[str, int] = {}
    for idx in sorted(regions):
        code, lo, hi, level = regions[idx]
        label = codes[code]
        if label is None:
            continue
        x0, y0, x1, y1 = float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])
        if x1 <= x0 or y1 <= y0:
            continue  # degenerate box (annotation noise)
        out_regions.append(Region(idx, label, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], max(level, 0)))
        kept.add(idx)
        levels[str(idx)] = level
    doors: list[Door] = []
    for pidx, r0, r1, lo, hi in portals:
        for r in (r0, r1):
            if r >= 0 and r not in regions:
                raise HouseFormatError(f"{path}: portal {pidx} names region {r}, which has no R record")
        if r0 not in kept or r1 not in kept or r0 == r1:
            continue
        ext = hi[:2] - lo[:2]
        axis = "x" if ext[0] >= ext[1] else "y"
        width = float(max(ext[0], ext[1], 0.05))
        centre = (float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2))
        doors.append(Door(pidx, centre, width, axis, (r0, r1)))
    out_objects: list[HouseObject] = []
    for ln, oidx, ridx, cidx in objects:
        if ridx >= 0 and ridx not in regions:
            raise ln.fail(f"field 'region_index' names region {ridx}, which has no R record")
        if cidx >= 0 and cidx not in categories:
            raise ln.fail(f"field 'category_index' names category {cidx}, which has no C record")
        if ridx not in kept or cidx < 0:
            continue
        cat = categories[cidx]
        if cat in skip:
            continue
        centre = ln.vec(4, "px py pz")
        a0, a1 = ln.vec(7, "a0"), ln.vec(10, "a1")
        radii = ln.vec(13, "r0 r1 r2")
        a2 = np.cross(a0, a1)
        half = np.abs(a0) * radii[0] + np.abs(a1) * radii[1] + np.abs(a2) * radii[2]
        size = np.maximum(2 * half, 0.01)
        out_objects.append(HouseObject(oidx + 1, cat, tuple(float(v) for v in centre),  # type: ignore[arg-type]
                                       tuple(float(v) for v in size), ridx))  # type: ignore[arg-type]
    x0, y0, x1, y1 = bounds
    if x1 <= x0 or y1 <= y0:
        raise HouseFormatError(f"{path}: H record bounding box is empty: {list(bounds)}")
    return House(
        house_id=name,
        regions=out_regions,
        doors=doors,
        walls=[],
        objects=out_objects,
        bounds=bounds,
        grammar="mp3d",
        meta={"source": str(path), "format": "matterport3d-house", "region_levels": levels},
    )


def _is_portal(tokens: list[str], seen_surface: bool, n_seen: int, n_portals: int | None) -> bool:
    if seen_surface:
        return False
    if n_portals is not None and n_seen >= n_portals:
        return False
    try:
        int(tokens[1]), int(tokens[2]), int(tokens[3])
    except (IndexError, ValueError):
        return False
    return True


__all__ = ["REGION_CODES", "SKIP_CATEGORIES", "load_mp3d_house"]
