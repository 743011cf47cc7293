"""Training data of the frontier-value head (issue 15, item 3): simulated partial observations.

For each house of a split, :func:`house_samples` simulates exploration snapshots and records,
for every frontier of the snapshot, the evidence an agent would have there and what lies behind it:

* **Snapshot**: a start region and a random walk over the door graph of ``0 .. max_revealed - 1``
  steps give the *revealed* regions; each of their objects was detected with probability
  ``keep ~ U(keep_min, 1)`` (one draw per snapshot: detector misses, partial views).
* **Door frontiers** (``door = 1``): every door from a revealed region into an unrevealed one.
  Point ``p_f`` = the door's position, direction ``d_f`` = the door normal into the unrevealed
  region. Objects of the unrevealed region within ``beyond_radius_m`` of ``p_f`` were glimpsed
  through the doorway, each with probability ``glimpse ~ U(0, glimpse_max)``.
* **Open frontiers** (``door = 0``): in the region the walk ended in (the agent's current region),
  a point ``p_f`` inside it and a random direction ``d_f``; that region's objects on the free side
  ``(o - p_f) . d_f <= 0`` count as seen (probability ``keep``), those on the unknown side as
  glimpsed (probability ``glimpse``), and no other region is revealed.

The evidence is exactly :class:`~revolt.values.prior.PriorFrontierValue`'s: ``A_f``
(``around``) the seen objects within ``around_radius_m`` of ``p_f`` on its free side, ``B_f``
(``beyond``) those within ``beyond_radius_m`` on its unknown side, and the door flag ``g_f``.
The labels describe **the room the frontier leads into** (the ceiling agents' definition,
:class:`revolt.values.oracle.RoomOracleValue`: the region holding ``p_f + lookahead_m d_f``, then
``p_f + lookahead_m d_f / 2`` and ``p_f + 2 lookahead_m d_f``): ``label`` its region label and
``holds[c]`` whether it holds an instance of category ``c`` — "a target of category ``c`` lies
in the unexplored space beyond ``f``".

:func:`build_frontier_data` generates the houses of a split (seeded, as ``revolt-train``'s
``data.seeds``) and caches the arrays as ``<cache_dir>/frontier_head/<split>_<key>.npz``, the key
a digest of the grammar, seeds, counts, sampling parameters, vocabulary and the generator's
source. No downloads.
"""
from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from revolt.errors import ConfigError

log = logging.getLogger("revolt.priors.frontier_head")

#: Bump when the sampling changes: cached sample files are rebuilt.
DATA_VERSION = 1


@dataclass(frozen=True)
class SnapshotParams:
    """How the partial observations are drawn (``conf/train.yaml``, ``frontier.sampling``)."""

    snapshots: int = 16           #: snapshots per house
    max_revealed: int = 4         #: at most this many regions revealed by the walk
    keep_min: float = 0.4         #: per-snapshot detection probability ~ U(keep_min, 1)
    glimpse_max: float = 0.6      #: per-snapshot glimpse probability ~ U(0, glimpse_max)
    open_frontiers: int = 2       #: open (non-door) frontiers per snapshot
    beyond_radius_m: float = 3.0  #: radius of B_f, metres
    around_radius_m: float = 3.0  #: radius of A_f, metres
    lookahead_m: float = 0.5      #: the room a frontier leads into holds p_f + lookahead_m d_f

    def check(self) -> None:
        for k in ("snapshots", "max_revealed"):
            if not int(getattr(self, k)) >= 1:
                raise ConfigError("must be >= 1", field=f"frontier.sampling.{k}", value=getattr(self, k))
        if not int(self.open_frontiers) >= 0:
            raise ConfigError("must be >= 0", field="frontier.sampling.open_frontiers", value=self.open_frontiers)
        for k in ("keep_min", "glimpse_max"):
            if not 0.0 <= float(getattr(self, k)) <= 1.0:
                raise ConfigError("must be in [0, 1]", field=f"frontier.sampling.{k}", value=getattr(self, k))
        for k in ("beyond_radius_m", "around_radius_m", "lookahead_m"):
            if not float(getattr(self, k)) > 0:
                raise ConfigError("must be > 0", field=f"frontier.sampling.{k}", value=getattr(self, k))


@dataclass
class FrontierSamples:
    """One split's frontier samples (``N`` frontiers, ``C`` categories, ``L`` labels).

    Attributes:
        around, beyond: ``(N, C)`` bool, the categories of ``A_f`` and ``B_f``.
        door: ``(N,)`` bool, ``g_f``.
        label: ``(N,)`` int, the label index of the room ``f`` leads into.
        holds: ``(N, C)`` bool, whether that room holds category ``c``.
        house: ``(N,)`` int, the house index in the split (for grouping).
    """

    categories: list[str]
    region_labels: list[str]
    around: np.ndarray
    beyond: np.ndarray
    door: np.ndarray
    label: np.ndarray
    holds: np.ndarray
    house: np.ndarray

    def __len__(self) -> int:
        return int(len(self.door))

    def features(self) -> np.ndarray:
        """``(N, 2C + 1)`` float32 model input: ``[around, beyond, door]``."""
        return encode(self.around, self.beyond, self.door)

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez_compressed(tmp, around=self.around, beyond=self.beyond, door=self.door, label=self.label,
                            holds=self.holds, house=self.house,
                            vocab=np.array(json.dumps([self.categories, self.region_labels])))
        tmp.replace(path)

    @staticmethod
    def load(path: Path) -> "FrontierSamples":
        z = np.load(path)
        cats, labs = json.loads(str(z["vocab"]))
        return FrontierSamples(cats, labs, z["around"], z["beyond"], z["door"], z["label"], z["holds"], z["house"])


def encode(around: np.ndarray, beyond: np.ndarray, door: np.ndarray) -> np.ndarray:
    """``[around, beyond, door]`` as the head's ``(N, 2C + 1)`` float32 input."""
    around = np.asarray(around, dtype=np.float32).reshape(len(door), -1)
    beyond = np.asarray(beyond, dtype=np.float32).reshape(len(door), -1)
    return np.concatenate([around, beyond, np.asarray(door, dtype=np.float32).reshape(-1, 1)], 1)


def _door_normal(house: Any, door: Any, into: int) -> np.ndarray:
    """Unit normal of ``door`` pointing into region ``into``."""
    c = house.region(into).centroid
    p = np.asarray(door.position, dtype=np.float64)
    if door.axis == "x":  # the wall runs along x: the door opens along y
        return np.array([0.0, 1.0 if c[1] >= p[1] else -1.0])
    return np.array([1.0 if c[0] >= p[0] else -1.0, 0.0])


def leads_into(house: Any, point: np.ndarray, direction: np.ndarray, lookahead_m: float) -> Any:
    """The region a frontier at ``point`` (direction ``direction``) leads into (the ceiling
    agents' rule, :meth:`revolt.values.oracle.RoomOracleValue.room`), or ``None``."""
    for k in (1.0, 0.5, 2.0):
        r = house.region_at(point + k * lookahead_m * direction)
        if r is not None:
            return r
    return house.region_at(point)


def _evidence(point: np.ndarray, direction: np.ndarray, cats: Sequence[int], pos: np.ndarray,
              p: SnapshotParams) -> tuple[set[int], set[int]]:
    around: set[int] = set()
    beyond: set[int] = set()
    if len(cats) == 0:
        return around, beyond
    v = pos - point
    r = np.hypot(v[:, 0], v[:, 1])
    side = v @ direction
    for c, rr, s in zip(cats, r, side):
        if s > 0 and rr <= p.beyond_radius_m:
            beyond.add(int(c))
        elif s <= 0 and rr <= p.around_radius_m:
            around.add(int(c))
    return around, beyond


def house_samples(house: Any, categories: Sequence[str], region_labels: Sequence[str], params: SnapshotParams,
                  rng: np.random.Generator) -> list[tuple[set[int], set[int], bool, int, set[int]]]:
    """The frontier samples of one house: ``(around, beyond, door, label, holds)`` per frontier,
    categories and labels as indices into ``categories`` / ``region_labels`` (objects and rooms
    outside them are skipped). See the module docstring."""
    cat_ix = {c: i for i, c in enumerate(categories)}
    lab_ix = {lab: i for i, lab in enumerate(region_labels)}
    regions = [r for r in house.regions]
    if not regions:
        return []
    by_region: dict[int, list[Any]] = {r.id: [] for r in regions}
    for o in house.objects:
        if o.category in cat_ix and o.region_id in by_region:
            by_region[o.region_id].append(o)
    holds = {rid: {cat_ix[o.category] for o in objs} for rid, objs in by_region.items()}
    nbrs: dict[int, list[tuple[int, Any]]] = {r.id: [] for r in regions}
    for d in house.doors:
        a, b = d.regions
        if a in nbrs and b in nbrs:
            nbrs[a].append((b, d))
            nbrs[b].append((a, d))
    out: list[tuple[set[int], set[int], bool, int, set[int]]] = []

    def record(point: np.ndarray, direction: np.ndarray, cats: list[int], pos: list[np.ndarray], door: bool) -> None:
        room = leads_into(house, point, direction, params.lookahead_m)
        if room is None or room.label not in lab_ix:
            return
        a, b = _evidence(point, direction, cats, np.asarray(pos, dtype=np.float64).reshape(-1, 2), params)
        out.append((a, b, door, lab_ix[room.label], set(holds.get(room.id, set()))))

    for _ in range(int(params.snapshots)):
        keep = rng.uniform(params.keep_min, 1.0)
        glimpse = rng.uniform(0.0, params.glimpse_max)
        start = regions[int(rng.integers(len(regions)))].id
        revealed = [start]
        for _step in range(int(rng.integers(int(params.max_revealed)))):
            cand = sorted({n for r in revealed for n, _d in nbrs[r] if n not in revealed})
            if not cand:
                break
            revealed.append(cand[int(rng.integers(len(cand)))])
        current = revealed[-1]
        # door frontiers: the revealed regions fully walked, each object detected with p = keep
        seen_c, seen_p = [], []
        for rid in revealed:
            for o in by_region[rid]:
                if rng.random() < keep:
                    seen_c.append(cat_ix[o.category])
                    seen_p.append(np.asarray(o.center[:2], dtype=np.float64))
        for rid in revealed:
            for n, d in nbrs[rid]:
                if n in revealed:
                    continue
                pt = np.asarray(d.position, dtype=np.float64)
                dn = _door_normal(house, d, n)
                gc, gp = list(seen_c), list(seen_p)
                for o in by_region[n]:
                    op = np.asarray(o.center[:2], dtype=np.float64)
                    if np.hypot(*(op - pt)) <= params.beyond_radius_m and rng.random() < glimpse:
                        gc.append(cat_ix[o.category])
                        gp.append(op)
                record(pt, dn, gc, gp, True)
        # open frontiers inside the current region, only its free side seen
        reg = house.region(current)
        x0, y0, x1, y1 = reg.bbox
        for _k in range(int(params.open_frontiers)):
            m = min(0.3, (x1 - x0) / 4, (y1 - y0) / 4)
            pt = np.array([rng.uniform(x0 + m, x1 - m), rng.uniform(y0 + m, y1 - m)])
            ang = rng.uniform(-np.pi, np.pi)
            dn = np.array([np.cos(ang), np.sin(ang)])
            gc, gp = [], []
            for o in by_region[current]:
                op = np.asarray(o.center[:2], dtype=np.float64)
                if rng.random() < (keep if float((op - pt) @ dn) <= 0 else glimpse):
                    gc.append(cat_ix[o.category])
                    gp.append(op)
            record(pt, dn, gc, gp, False)
    return out


def samples_from_houses(houses: Sequence[Any], categories: Sequence[str], region_labels: Sequence[str],
                        params: SnapshotParams, seed: int) -> FrontierSamples:
    """:func:`house_samples` of every house (house ``i`` seeded by ``(seed, i)``), as arrays."""
    params.check()
    C = len(categories)
    rows: list[tuple[set[int], set[int], bool, int, set[int], int]] = []
    for i, h in enumerate(houses):
        rng = np.random.default_rng([int(seed), i])
        rows += [(*s, i) for s in house_samples(h, categories, region_labels, params, rng)]
    n = len(rows)
    around = np.zeros((n, C), dtype=bool)
    beyond = np.zeros((n, C), dtype=bool)
    holds = np.zeros((n, C), dtype=bool)
    for k, (a, b, _d, _l, hd, _i) in enumerate(rows):
        around[k, list(a)] = True
        beyond[k, list(b)] = True
        holds[k, list(hd)] = True
    return FrontierSamples(list(categories), list(region_labels), around, beyond,
                           np.array([r[2] for r in rows], dtype=bool), np.array([r[3] for r in rows], dtype=np.int64),
                           holds, np.array([r[5] for r in rows], dtype=np.int64))


def _cache_key(grammar: str, split: str, first_seed: int, n: int, params: SnapshotParams,
               categories: Sequence[str], region_labels: Sequence[str]) -> str:
    from revolt.scenes.generator import generator_fingerprint
    from revolt.scenes.grammar import load_grammar

    g = load_grammar(grammar)
    blob = json.dumps({"v": DATA_VERSION, "grammar": [g.name, g.digest], "split": split, "seed": int(first_seed), "n": int(n),
                       "params": asdict(params), "cats": list(categories), "labels": list(region_labels),
                       "gen": generator_fingerprint()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def build_frontier_data(grammar: str, split: str, first_seed: int, n: int, categories: Sequence[str],
                        region_labels: Sequence[str], params: SnapshotParams, cache_dir: str | None,
                        workers: int = 1, progress: bool = False) -> tuple[FrontierSamples, dict[str, dict[str, float]]]:
    """The frontier samples of ``n`` generated ``grammar`` houses (seeds ``first_seed ..``) and
    the houses' category table (:func:`revolt.values.oracle.category_table`: ``[label][c]`` the
    fraction of rooms of ``label`` holding ``c``, the category oracle's ``p(c | label)``).

    Cached (``cache_dir`` not ``None``) as ``<cache_dir>/frontier_head/<split>_<key>.npz`` and
    ``.json`` (the table).
    """
    from revolt.values.oracle import category_table
    from revolt.priors.datasets import generate_split

    if not int(n) >= 1:
        raise ConfigError("must be >= 1", field=f"frontier.houses.{split}", value=n)
    params.check()
    path = None
    if cache_dir:
        key = _cache_key(grammar, split, first_seed, n, params, categories, region_labels)
        path = Path(str(cache_dir)).expanduser() / "frontier_head" / f"{split}_{key}.npz"
        if path.is_file() and path.with_suffix(".json").is_file():
            log.info("frontier samples [%s] from the cache %s", split, path)
            return FrontierSamples.load(path), json.loads(path.with_suffix(".json").read_text())
    houses = generate_split(grammar, split, int(first_seed), int(n), workers=int(workers), progress=progress)
    s = samples_from_houses(houses, categories, region_labels, params, seed=int(first_seed))
    table = category_table(houses, list(categories))
    if path is not None:
        s.save(path)
        tmp = path.with_name(path.name + ".tmp.json")
        tmp.write_text(json.dumps(table, sort_keys=True))
        tmp.replace(path.with_suffix(".json"))
        log.info("frontier samples [%s]: %d frontiers of %d houses -> %s", split, len(s), n, path)
    return s, table


__all__ = ["DATA_VERSION", "SnapshotParams", "FrontierSamples", "encode", "leads_into", "house_samples",
           "samples_from_houses", "build_frontier_data"]
