"""``value=head``: :math:`P_f` from the trained frontier-value head (docs/priors.md).

The head's :math:`P(t \\text{ beyond } f \\mid E_f)` on the same evidence as ``value=prior``
(the network, its training and checkpoint: :mod:`revolt.priors.frontier_head`). ``agent=revolt``'s
default value (the shipped ReVoLT-i). There is no ``open_new_region``: the head learned
:math:`\\pi_f` from data.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from revolt.core import FrontierValueProvider
from revolt.errors import ConfigError
from revolt.priors.frontier_data import encode
from revolt.priors.frontier_head import load_head
from revolt.priors.frontier_value import door_gap, frontier_evidence
from revolt.registries import VALUES
from revolt.types import AgentContext
from revolt.values.memory import grid_of, objects_of


@VALUES.register("head")
class HeadFrontierValue(FrontierValueProvider):
    """:math:`P_f` = the head's :math:`P(t \\text{ beyond } f \\mid E_f)` (``agent=semantic_frontier value=head``).

    Same evidence as :class:`~revolt.values.prior.PriorFrontierValue`, read from the bound core:
    ``core.objects`` (objects with ``category`` and ``position``) and ``core.grid`` (the occupancy
    grid or ``None``: no door test, :math:`g_f = 0`). The evidence radii are the
    agent's (the defaults, 3 m, are the shipped head's training radii, stored in its checkpoint's
    ``evidence``). Categories
    outside the head's vocabulary are ignored as evidence; a target outside it is a
    :class:`ConfigError`.

    Args:
        checkpoint: the head checkpoint (``None`` = shipped).
        beyond_radius_m, around_radius_m, door_width_m: as ``PriorFrontierValue``'s.
    """

    def __init__(self, checkpoint: str | None = None, beyond_radius_m: float = 3.0, around_radius_m: float = 3.0,
                 door_width_m: float = 1.4) -> None:
        for field, v in (("value.beyond_radius_m", beyond_radius_m), ("value.around_radius_m", around_radius_m),
                         ("value.door_width_m", door_width_m)):
            if not float(v) > 0:
                raise ConfigError("must be > 0", field=field, value=v)
        self.net, self.ckpt = load_head(checkpoint)
        # the forward pass in numpy (float64): a few small matrices per call, no torch dispatch
        st = {k: v.detach().double().numpy() for k, v in self.net.state_dict().items()}
        self._w = [(st["body.0.weight"].T, st["body.0.bias"]), (st["body.2.weight"].T, st["body.2.bias"])]
        self._wt, self._bt = st["target.weight"], st["target.bias"]
        self.categories: list[str] = list(self.ckpt["categories"])
        self.cat_ix = {c: i for i, c in enumerate(self.categories)}
        self.beyond_radius_m = float(beyond_radius_m)
        self.around_radius_m = float(around_radius_m)
        self.door_width_m = float(door_width_m)
        self.target: str | None = None
        #: the last call's evidence per frontier (overlays, debug_state): (around, beyond, door, P_f)
        self.last: list[tuple[tuple[str, ...], tuple[str, ...], bool, float]] = []

    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        if context.target not in self.cat_ix:
            raise ConfigError("target category unknown to the frontier head", file=self.ckpt["path"],
                              field="categories", value=context.target)
        self.target = context.target
        self.last = []

    def evidence(self, point: np.ndarray, direction: np.ndarray, objs: Sequence[tuple[str, np.ndarray]]
                 ) -> tuple[list[str], list[str]]:
        """``(A_f, B_f)`` exactly as ``PriorFrontierValue.evidence`` (:func:`frontier_evidence`)."""
        return frontier_evidence(point, direction, objs, self.around_radius_m, self.beyond_radius_m)

    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        if self.target is None:
            raise RuntimeError("HeadFrontierValue.value before reset(context)")
        objs = [(o.category, np.asarray(o.position, dtype=np.float64)[:2]) for o in objects_of(self.core)
                if o.category in self.cat_ix]
        grid = grid_of(self.core)
        occ = grid.occupied if grid is not None else None
        pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        dirs = np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2)
        C = len(self.categories)
        around = np.zeros((len(pts), C), dtype=bool)
        beyond = np.zeros((len(pts), C), dtype=bool)
        door = np.zeros(len(pts), dtype=bool)
        ev = []
        for i, (p, d) in enumerate(zip(pts, dirs)):
            a, b = self.evidence(p, d, objs)
            around[i, [self.cat_ix[c] for c in a]] = True
            beyond[i, [self.cat_ix[c] for c in b]] = True
            door[i] = occ is not None and door_gap(occ, grid.world_to_cell, grid.resolution_m, p, d, self.door_width_m)
            ev.append((tuple(sorted(set(a))), tuple(sorted(set(b)))))
        out = np.zeros(len(pts))
        if len(pts):
            h = encode(around, beyond, door).astype(np.float64)
            for w, b in self._w:
                h = np.maximum(h @ w + b, 0.0)
            t = self.cat_ix[self.target]
            logit = h @ self._wt[t] + self._bt[t]
            pt = 1.0 / (1.0 + np.exp(-np.clip(logit, -60.0, 60.0)))
            out = np.where(beyond[:, t], 1.0, np.clip(pt, 0.0, 1.0))
        self.last = [(a, b, bool(g), float(v)) for (a, b), g, v in zip(ev, door, out)]
        return out
