"""``value=prior``: :math:`P_f` from the relation prior (docs/reasoner.md, "Per-frontier value").

.. math::
    P_f = \\sum_l p(l \\mid E_f)\\, p(t \\mid l)

over the evidence :math:`E_f` (the objects the agent remembers around and beyond the frontier,
whether it is a door gap on its occupancy grid); the maths is :mod:`revolt.priors.frontier_value`'s.
``agent=semantic_frontier``'s default value.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from revolt.core import FrontierValueProvider, Prior
from revolt.errors import ConfigError
from revolt.priors.frontier_value import door_gap, frontier_evidence, frontier_value, target_given_label
from revolt.registries import PRIORS, VALUES
from revolt.types import AgentContext
from revolt.values.memory import grid_of, objects_of


@VALUES.register("prior")
class PriorFrontierValue(FrontierValueProvider):
    """:math:`P_f` of the module docstring as a frontier-value provider (``agent=semantic_frontier``).

    It reads the bound core's memory (:meth:`bind`): ``core.objects`` → the remembered objects with
    ``category`` and ``position`` (``(2,)`` episode frame), and ``core.grid`` → the occupancy grid
    (:class:`revolt.planners.grid.OccupancyGrid`, or ``None``: no door test, :math:`\\pi_f` =
    ``open_new_region`` everywhere).

    Args:
        prior: the relation prior: its config (the ``prior`` group, ``{"type": ..., **kwargs}``:
            ``revolt``, ``cooccurrence``, ``uniform``), built here, or an already built
            :class:`~revolt.core.Prior` (``agent=revolt`` shares its own).
        beyond_radius_m, around_radius_m: the radii of :math:`B_f` and :math:`A_f`, metres.
        door_width_m: widest door gap, metres.
        open_new_region: :math:`\\pi_f` of a frontier that is not a door gap.
    """

    def __init__(self, prior: Prior | dict[str, Any] | None = None, beyond_radius_m: float = 3.0, around_radius_m: float = 3.0,
                 door_width_m: float = 1.4, open_new_region: float = 0.3) -> None:
        for field, v in (("value.beyond_radius_m", beyond_radius_m), ("value.around_radius_m", around_radius_m),
                         ("value.door_width_m", door_width_m)):
            if not float(v) > 0:
                raise ConfigError("must be > 0", field=field, value=v)
        if not 0.0 <= float(open_new_region) <= 1.0:
            raise ConfigError("must be in [0, 1]", field="value.open_new_region", value=open_new_region)
        if not prior:
            raise ConfigError("value prior needs a relation prior (the prior group, e.g. prior=revolt)", field="prior",
                              value=prior)
        self.prior: Prior = PRIORS.build(dict(prior)) if isinstance(prior, dict) else prior
        self.beyond_radius_m = float(beyond_radius_m)
        self.around_radius_m = float(around_radius_m)
        self.door_width_m = float(door_width_m)
        self.open_new_region = float(open_new_region)
        self.target: str | None = None
        self._ptl: np.ndarray | None = None
        #: the last call's evidence per frontier (tests, overlays): (around, beyond, door, P_f)
        self.last: list[tuple[tuple[str, ...], tuple[str, ...], bool, float]] = []
        #: P_f per evidence ``(A_f, B_f, door)`` for the current target (the prior is deterministic)
        self._memo: dict[tuple[tuple[str, ...], tuple[str, ...], bool], float] = {}

    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        self.target = context.target
        self._ptl = target_given_label(self.prior, context.target)
        self.last = []
        self._memo = {}

    def evidence(self, point: np.ndarray, direction: np.ndarray, objs: Sequence[tuple[str, np.ndarray]]
                 ) -> tuple[list[str], list[str]]:
        """``(A_f, B_f)``: the categories around and beyond the frontier (:func:`frontier_evidence`)."""
        return frontier_evidence(point, direction, objs, self.around_radius_m, self.beyond_radius_m)

    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        if self.target is None or self._ptl is None:
            raise RuntimeError("PriorFrontierValue.value before reset(context)")
        objs = [(o.category, np.asarray(o.position, dtype=np.float64)[:2]) for o in objects_of(self.core)]
        grid = grid_of(self.core)
        occ = grid.occupied if grid is not None else None
        out = np.zeros(len(points_xy))
        self.last = []
        for i, (p, d) in enumerate(zip(np.asarray(points_xy, dtype=np.float64).reshape(-1, 2),
                                       np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2))):
            around, beyond = self.evidence(p, d, objs)
            door = occ is not None and door_gap(occ, grid.world_to_cell, grid.resolution_m, p, d, self.door_width_m)
            key = (tuple(sorted(set(around))), tuple(sorted(set(beyond))), bool(door))
            v = self._memo.get(key)
            if v is None:
                pi = 1.0 if door else self.open_new_region
                v = self._memo[key] = frontier_value(self.prior, self.target, around, beyond, pi, self._ptl)
            out[i] = v
            self.last.append((*key, float(v)))
        return out
