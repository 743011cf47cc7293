"""Small scenes for tests of agents and controllers (used by tests/ and by plugin test suites)."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from revolt.scenes.dataset import toy_house
from revolt.scenes.episodes import Episode, goals_for_house


def toy_episode(sim: Any, rooms: int, target: str, start_xy: Sequence[float], start_yaw: float, eid: str,
                key: str | None = None) -> Episode:
    """An episode in :func:`revolt.scenes.dataset.toy_house` ``(rooms)``, registered in the
    ``prochouse`` simulator ``sim`` under ``key`` (default ``toy<rooms>``), goals with view points."""
    key = key or f"toy{rooms}"
    house = toy_house(rooms, house_id=key)
    sim.add_house(house, key)
    _, grid, _ = sim.load_scene(key)
    goals = goals_for_house(house, grid, [target])[target]
    return Episode(eid, key, np.array([*start_xy, 0.0]), start_yaw, target, goals)
