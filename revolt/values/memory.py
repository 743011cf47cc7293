"""What the built-in values read from the agent's navigation core (bound with ``bind(core)``)."""
from __future__ import annotations

from typing import Any


def objects_of(core: Any) -> Any:
    """The core's remembered objects (``category``, ``position``); none before :meth:`bind`."""
    return () if core is None else core.objects


def grid_of(core: Any) -> Any:
    """The core's occupancy grid, ``None`` before :meth:`bind` (no door test)."""
    return None if core is None else core.grid
