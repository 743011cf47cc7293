"""Ceiling agents: the frontier agent with a ground-truth frontier-value provider (issue 12).

They answer "how much could knowing where the target is likely to be buy the frontier agent?"
and bound what any prior can give:

* ``room_oracle``: :math:`P_f = 1` if the room the frontier leads into holds an instance of the
  target category, else 0;
* ``category_oracle``: :math:`P_f = p(\\text{target} \\mid \\text{label})` of the room the frontier
  leads into: the frequency, over the training split's houses, of rooms of that label holding at
  least one target instance (the best any category prior can do; it knows labels, not houses).

Both choose the frontier of least :math:`J'(f) = J(f) + w\\,(1 - P_f)` (``w`` =
``value_weight_m``, metres; :class:`~revolt.agents.exploration.FrontierExploration`).

**The room a frontier leads into** is the ground-truth region holding the unknown cells just
beyond it: the region containing the point ``lookahead_m`` beyond the frontier's goal cell along
the cluster's direction into the unknown (then ``lookahead_m / 2`` and ``2 lookahead_m``, the
first that lies in a region; then the goal cell itself). A frontier whose point lies in no
region (outside the house) gets :math:`P_f = 0`.

**Ground truth channel**: these agents declare ``uses_oracle = True``, so the runner hands them
``AgentContext.oracle`` (the simulator's :class:`~revolt.eval.runner.OracleView`: its house,
its ground-truth pose, the episode); nothing else reaches them, and no other agent but
``oracle`` gets it (docs/agents.md). They need a simulator with a ``house`` (``prochouse``).
"""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np

from revolt.agents.frontier import FrontierAgent
from revolt.core import FrontierValueProvider
from revolt.errors import ConfigError
from revolt.registries import AGENTS
from revolt.types import AgentContext, Pose2D

log = logging.getLogger(__name__)


class RoomProvider(FrontierValueProvider):
    """Ground-truth :math:`P_f` from the room each frontier leads into (module docstring).

    Args:
        lookahead_m: how far beyond the frontier the room is looked up, metres.
        label_value: ``None``: :math:`P_f` = 1 if the room holds the target, else 0 (room oracle);
            else a function ``(label, target) -> P`` (category oracle).
    """

    uses_oracle = True

    def __init__(self, lookahead_m: float, label_value: Any = None) -> None:
        if not float(lookahead_m) > 0:
            raise ConfigError("must be > 0", field="agent.lookahead_m", value=lookahead_m)
        self.lookahead_m = float(lookahead_m)
        self.label_value = label_value
        self.to_world: Pose2D | None = None

    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        oracle = context.oracle
        house = getattr(oracle, "house", None) if oracle is not None else None
        if house is None:
            raise RuntimeError("the ceiling agents need AgentContext.oracle with the simulator's house (the runner "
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
        raise ConfigError("the split has no house files", file=str(folder / "houses"), field="agent.table.split",
                          value=split)
    table = category_table(hs)
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = cache.with_suffix(".tmp")
    tmp.write_text(json.dumps(table, indent=1, sort_keys=True))
    tmp.replace(cache)
    log.info("category oracle: p(target | label) from %d %s houses -> %s", len(hs), split, cache)
    return table


@AGENTS.register("room_oracle")
class RoomOracleAgent(FrontierAgent):
    """``agent=room_oracle`` (module docstring). Every default equals ``conf/agent/room_oracle.yaml``.

    Args:
        value_weight_m: ``w``, metres added to the cost of a frontier into a room without the target.
        lookahead_m: how far beyond the frontier its room is looked up, metres.
        **frontier: every argument of :class:`~revolt.agents.frontier.FrontierAgent`.
    """

    #: The runner gives ``AgentContext.oracle`` only to agents that declare this.
    uses_oracle = True
    name = "room_oracle"

    def __init__(self, value_weight_m: float = 5.0, lookahead_m: float = 0.5, **frontier: Any) -> None:
        if not float(value_weight_m) >= 0:
            raise ConfigError("must be >= 0", field="agent.value_weight_m", value=value_weight_m)
        self.value_weight_m = float(value_weight_m)
        self.lookahead_m = float(lookahead_m)
        super().__init__(**frontier)

    def _provider(self) -> tuple[FrontierValueProvider | None, float]:
        return RoomProvider(self.lookahead_m), self.value_weight_m


@AGENTS.register("category_oracle")
class CategoryOracleAgent(RoomOracleAgent):
    """``agent=category_oracle`` (module docstring). Every default equals
    ``conf/agent/category_oracle.yaml``.

    Args:
        table: where ``p(target | label)`` is estimated: ``data_dir``, ``cache_dir``, ``split``
            (``train``), ``houses``, ``episodes_per_house``, ``grammar`` (as ``revolt-eval``'s
            ``dataset`` keys, so the split is the one ``revolt-eval split=train`` uses).
        value_weight_m, lookahead_m: as :class:`RoomOracleAgent`.
        **frontier: every argument of :class:`~revolt.agents.frontier.FrontierAgent`.
    """

    name = "category_oracle"

    def __init__(self, table: dict[str, Any], value_weight_m: float = 5.0, lookahead_m: float = 0.5,
                 **frontier: Any) -> None:
        need = ("data_dir", "cache_dir", "split", "houses", "episodes_per_house", "grammar")
        missing = [k for k in need if k not in (table or {})]
        extra = [k for k in (table or {}) if k not in need]
        if missing or extra:
            raise ConfigError(f"needs exactly the keys {', '.join(need)}", field="agent.table",
                              value=sorted(table or {}))
        self.table = load_category_table(**{k: table[k] for k in need})
        super().__init__(value_weight_m=value_weight_m, lookahead_m=lookahead_m, **frontier)

    def p_target(self, label: str, target: str) -> float:
        """``p(target | label)``; a label the training houses never had counts as 0."""
        return float(self.table.get(label, {}).get(target, 0.0))

    def _provider(self) -> tuple[FrontierValueProvider | None, float]:
        return RoomProvider(self.lookahead_m, self.p_target), self.value_weight_m
