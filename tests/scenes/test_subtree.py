"""House.subtree: the regions first reached through a doorway (issue 26, the subtree oracle's
and the scene-graph value's label)."""
from __future__ import annotations

from revolt.scenes.house import Door, House, Region


def _chain_house() -> House:
    #   0 - 1 - 2 - 3      a corridor of rooms, with 4 off room 1 and 5 off room 3
    #       |       |
    #       4       5
    sq = lambda x, y: [(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)]  # noqa: E731
    regions = [Region(i, "room", sq(i, 0)) for i in range(4)] + [Region(4, "closet", sq(1, -1)),
                                                                   Region(5, "closet", sq(3, -1))]
    pairs = [(0, 1), (1, 2), (2, 3), (1, 4), (3, 5)]
    doors = [Door(k, (0.0, 0.0), 0.9, "x", p) for k, p in enumerate(pairs)]
    return House("chain", regions, doors, [], [], (0.0, -1.0, 4.0, 1.0))


def test_subtree_stops_at_entered_regions():
    h = _chain_house()
    assert h.subtree(2, entered={0, 1}) == {2, 3, 5}
    assert h.subtree(4, entered={0, 1}) == {4}
    # nothing entered: the whole connected house
    assert h.subtree(2) == {0, 1, 2, 3, 4, 5}
    # a start that was entered is still its own subtree, and its entered neighbours are not crossed
    assert h.subtree(1, entered={0, 1, 2}) == {1, 4}
