"""Ground-truth frontier values, the ceilings (issue 12; issue 26 item 4): what knowing where the
target is would buy a frontier explorer.

* ``room_oracle``: :math:`P_f = 1` if the room the frontier leads into holds an instance of the
  target category, else 0;
* ``subtree_oracle``: :math:`P_f = 1` if the target has an instance anywhere in the part of the
  house first reached through that room (:meth:`revolt.scenes.house.House.subtree` of the room,
  not crossing the regions the agent has been in this episode), else 0: the ceiling for a value
  of the whole subtree behind a frontier;
* ``category_oracle``: :math:`P_f = p(\\text{target} \\mid \\text{label})` of the room the frontier
  leads into: the frequency, over the training split's houses, of rooms of that label holding at
  least one target instance (the best any category prior can do; it knows labels, not houses).

**The room a frontier leads into** is the ground-truth region holding the unknown cells just
beyond it: the region containing the point ``lookahead_m`` beyond the frontier's goal cell along
the cluster's direction into the unknown (then ``lookahead_m / 2`` and ``2 lookahead_m``, the
first that lies in a region; then the goal cell itself). A frontier whose point lies in no
region (outside the house) gets :math:`P_f = 0`.

**Ground truth channel**: these values declare ``uses_oracle = True``, so the runner hands an agent
built with one ``AgentContext.oracle`` (the simulator's :class:`~revolt.eval.runner.OracleView`:
its house, its ground-truth pose, the episode); no agent without one gets it but ``oracle``
(docs/agents.md). They need a simulator with a ``house`` (``prochouse``).
"""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np

from revolt.core import FrontierValueProvider
from revolt.errors import ConfigError
from revolt.registries import VALUES
from revolt.types import AgentContext, Pose2D

log = logging.getLogger(__name__)


@VALUES.register("room_oracle")
class RoomOracleValue(FrontierValueProvider):
    """``value=room_oracle``: :math:`P_f` = 1 if the ground-truth room the frontier leads into
    holds an instance of the target category, else 0 (module docstring).

    Args:
        lookahead_m: how far beyond the frontier the room is looked up, metres (default 0.5).
        label_value: ``None``: the room oracle; else a function ``(label, target) -> P`` (the
            category oracle's, :class:`CategoryOracleValue`).
    """

    uses_oracle = True

    def __init__(self, lookahead_m: float = 0.5, label_value: Any = None) -> None:
        if not float(lookahead_m) > 0:
            raise ConfigError("must be > 0", field="value.lookahead_m", value=lookahead_m)
        self.lookahead_m = float(lookahead_m)
        self.label_value = label_value
        self.to_world: Pose2D | None = None

    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        oracle = context.oracle
        house = getattr(oracle, "house", None) if oracle is not None else None
        if house is None:
            raise RuntimeError(f"value {type(self).__name__} needs AgentContext.oracle with the simulator's house (the runner "
                               "sets it for agents with uses_oracle = True; simulator=prochouse has a house)")
        self.oracle, self.house, self.target = oracle, house, context.target
        self.to_world = None
        holding = {o.region_id for o in house.objects if o.category == self.target}
        self.room_value = {r.id: (float(r.id in holding) if self.label_value is None
                                  else float(self.label_value(r.label, self.target))) for r in house.regions}

    def observe(self, pose: Pose2D) -> None:
        """At the first step of an episode: the episode frame → world transform, from the
        simulator's ground-truth pose and the agent's episode-frame pose."""
        if self.to_world is None:
            world = self.oracle.agent_pose()
            inv = Pose2D(0.0, 0.0, -pose.yaw).compose(Pose2D(-pose.x, -pose.y, 0.0))
            self.to_world = world.compose(inv)

    def room(self, point: np.ndarray, direction: np.ndarray) -> Any:
        """The ground-truth region a frontier at ``point`` (episode frame) leads into, or ``None``."""
        assert self.to_world is not None
        steps = (1.0, 0.5, 2.0) if np.linalg.norm(direction) > 0 else ()
        for k in steps:
            r = self.house.region_at(self.to_world.to_parent(point + k * self.lookahead_m * direction))
            if r is not None:
                return r
        return self.house.region_at(self.to_world.to_parent(point))

    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        if self.to_world is None:
            return np.zeros(len(points_xy))
        out = np.zeros(len(points_xy))
        for i, (p, d) in enumerate(zip(np.asarray(points_xy, dtype=np.float64), np.asarray(directions_xy, dtype=np.float64))):
            r = self.room(p, d)
            out[i] = self.room_value.get(r.id, 0.0) if r is not None else 0.0
        return out


def category_table(houses: list[Any], categories: list[str] | None = None) -> dict[str, dict[str, float]]:
    """``table[label][target]`` = the fraction of the rooms of ``label`` in ``houses`` that hold
    at least one instance of ``target`` (categories: every one that occurs)."""
    rooms: dict[str, int] = {}
    holding: dict[str, dict[str, int]] = {}
    cats = set(categories or ())
    for h in houses:
        by_region: dict[int, set[str]] = {}
        for o in h.objects:
            by_region.setdefault(o.region_id, set()).add(o.category)
            if categories is None:
                cats.add(o.category)
        for r in h.regions:
            rooms[r.label] = rooms.get(r.label, 0) + 1
            for c in by_region.get(r.id, ()):
                holding.setdefault(r.label, {}).setdefault(c, 0)
                holding[r.label][c] += 1
    return {lab: {c: holding.get(lab, {}).get(c, 0) / n for c in sorted(cats)} for lab, n in sorted(rooms.items())}


def load_category_table(data_dir: str, cache_dir: str, split: str, houses: int | None, episodes_per_house: int,
                        grammar: str) -> dict[str, dict[str, float]]:
    """The category table of a split's houses (generated on first use, as ``revolt-eval``
    would), cached as ``<cache_dir>/category_oracle/<split>_<manifest digest>.json``."""
    import hashlib

    from revolt.scenes.dataset import ensure_split, split_houses
    from revolt.scenes.house import House

    path = ensure_split(Path(data_dir).expanduser(), split, split_houses(split, houses), int(episodes_per_house),
                        grammar=grammar)
    folder = Path(path).parent
    manifest = (folder / "manifest.json").read_bytes() if (folder / "manifest.json").is_file() else b""
    digest = hashlib.sha256(manifest).hexdigest()[:16]
    cache = Path(cache_dir).expanduser() / "category_oracle" / f"{split}_{digest}.json"
    if cache.is_file():
        return json.loads(cache.read_text())
    hs = [House.load(p) for p in sorted((folder / "houses").glob("*.json"))]
    if not hs:
        raise ConfigError("the split has no house files", file=str(folder / "houses"), field="value.table.split",
                          value=split)
    table = category_table(hs)
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = cache.with_suffix(".tmp")
    tmp.write_text(json.dumps(table, indent=1, sort_keys=True))
    tmp.replace(cache)
    log.info("category oracle: p(target | label) from %d %s houses -> %s", len(hs), split, cache)
    return table


@VALUES.register("subtree_oracle")
class SubtreeOracleValue(RoomOracleValue):
    """``value=subtree_oracle``: :math:`P_f = 1` if the target category has an instance in
    ``house.subtree(r0, entered)``, else 0 (module docstring): ``r0`` the room the frontier
    leads into (:meth:`RoomOracleValue.room`), ``entered`` the regions the agent's ground-truth
    position has been in this episode (tracked in :meth:`observe`).

    Args:
        lookahead_m: as :class:`RoomOracleValue`'s, metres (default 0.5).
    """

    def __init__(self, lookahead_m: float = 0.5) -> None:
        super().__init__(lookahead_m)

    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        self.holding = {o.region_id for o in self.house.objects if o.category == self.target}
        #: the regions the agent has been in this episode (ground truth)
        self.entered: set[int] = set()
        self._memo: dict[tuple[int, frozenset[int]], float] = {}

    def observe(self, pose: Pose2D) -> None:
        """The episode-frame → world transform (first step), then the region the agent is in."""
        super().observe(pose)
        assert self.to_world is not None
        r = self.house.region_at(self.to_world.to_parent(np.array([pose.x, pose.y], dtype=np.float64)))
        if r is not None:
            self.entered.add(int(r.id))

    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        if self.to_world is None:
            return np.zeros(len(points_xy))
        out = np.zeros(len(points_xy))
        key_entered = frozenset(self.entered)
        for i, (p, d) in enumerate(zip(np.asarray(points_xy, dtype=np.float64).reshape(-1, 2),
                                       np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2))):
            r = self.room(p, d)
            if r is None:
                continue
            key = (int(r.id), key_entered)
            v = self._memo.get(key)
            if v is None:
                v = self._memo[key] = float(bool(self.house.subtree(int(r.id), key_entered) & self.holding))
            out[i] = v
        return out


@VALUES.register("category_oracle")
class CategoryOracleValue(RoomOracleValue):
    """``value=category_oracle``: :math:`P_f = p(\\text{target} \\mid \\text{label})` of the room the
    frontier leads into (module docstring). Its defaults equal ``conf/value/category_oracle.yaml``
    but ``table``, which that file takes from the dataset config.

    Args:
        table: where ``p(target | label)`` is estimated: ``data_dir``, ``cache_dir``, ``split``
            (``train``), ``houses``, ``episodes_per_house``, ``grammar`` (as ``revolt-eval``'s
            ``dataset`` keys, so the split is the one ``revolt-eval split=train`` uses).
        lookahead_m: as :class:`RoomOracleValue`'s, metres (default 0.5).
    """

    def __init__(self, table: dict[str, Any] | None = None, lookahead_m: float = 0.5) -> None:
        need = ("data_dir", "cache_dir", "split", "houses", "episodes_per_house", "grammar")
        missing = [k for k in need if k not in (table or {})]
        extra = [k for k in (table or {}) if k not in need]
        if missing or extra:
            raise ConfigError(f"needs exactly the keys {', '.join(need)}", field="value.table",
                              value=sorted(table or {}))
        assert table is not None
        self.table = load_category_table(**{k: table[k] for k in need})
        super().__init__(lookahead_m, self.p_target)

    def p_target(self, label: str, target: str) -> float:
        """``p(target | label)``; a label the training houses never had counts as 0."""
        return float(self.table.get(label, {}).get(target, 0.0))
