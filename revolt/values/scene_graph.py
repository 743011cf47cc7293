"""``value=scene_graph``: P(target in the subtree beyond each frontier) and the expected extra
path, from the scene-graph model (:mod:`revolt.priors.scene_graph_model`) on the agent's whole
partial scene graph (:mod:`revolt.priors.scene_graph`).

At every valuation the provider segments the agent's occupancy grid into regions (cached while
the grid is unchanged), attaches the remembered tracks and the frontiers being valued, runs the
network once for all of them and returns, per frontier, its ``subtree`` probability of the
episode's target (1 for a frontier with the target glimpsed beyond it, as the other values do);
:meth:`SceneGraphValue.expected_cost_m` returns the ``dist`` head's metres from the same pass.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch

from revolt.core.exploration import FrontierValueProvider
from revolt.errors import ConfigError
from revolt.priors.scene_graph import build_partial_graph, segment_regions
from revolt.priors.scene_graph_model import Featurizer, load_model, to_batch
from revolt.registries import VALUES
from revolt.types import AgentContext, Pose2D
from revolt.values.memory import grid_of, objects_of

__all__ = ["SceneGraphValue"]


@VALUES.register("scene_graph")
class SceneGraphValue(FrontierValueProvider):
    """The scene-graph value (module docstring); it reads the bound core's ``grid`` and ``objects``.

    Args:
        checkpoint: the scene-graph checkpoint (``None`` = ``revolt/assets/priors/scene_graph.pt``).
        prior_checkpoint: the ``prior=revolt`` checkpoint whose nets make the node features
            (``None`` = the shipped one; it must be the one the model was trained with).
        door_width_m, around_radius_m, beyond_radius_m: the stubs' door test and evidence radii.
        visit_spacing_m: where the robot has been is remembered every this many metres.
    """

    def __init__(self, checkpoint: str | None = None, prior_checkpoint: str | None = None, door_width_m: float = 1.4,
                 around_radius_m: float = 3.0, beyond_radius_m: float = 3.0, visit_spacing_m: float = 0.25) -> None:
        import revolt.priors  # noqa: F401
        from revolt.registries import PRIORS

        for field, v in (("value.door_width_m", door_width_m), ("value.around_radius_m", around_radius_m),
                         ("value.beyond_radius_m", beyond_radius_m), ("value.visit_spacing_m", visit_spacing_m)):
            if not float(v) > 0:
                raise ConfigError("must be > 0", field=field, value=v)
        self.net, self.ckpt = load_model(checkpoint)
        self.prior = PRIORS.build({"type": "revolt", "checkpoint": prior_checkpoint})
        if list(self.prior.categories) != list(self.ckpt["categories"]):
            raise ConfigError("the scene-graph checkpoint's vocabulary is not the prior checkpoint's",
                              file=self.ckpt["path"], field="categories", value=len(self.ckpt["categories"]))
        self.fz = Featurizer(self.prior)
        self.segment = dict(self.ckpt["segment"])
        self.door_width_m, self.around_radius_m = float(door_width_m), float(around_radius_m)
        self.beyond_radius_m, self.visit_spacing_m = float(beyond_radius_m), float(visit_spacing_m)
        self.core: Any = None
        self.target_index: int | None = None
        self._seg_key: Any = None
        self._seg: Any = None
        self._last_key: Any = None
        self._last: dict[str, np.ndarray] = {}

    # -- wiring -----------------------------------------------------------------------------
    def bind(self, core: Any) -> None:
        """The navigation core whose ``grid`` and ``objects`` are read."""
        self.core = core

    def _memory(self) -> tuple[Any, Any]:
        return grid_of(self.core), list(objects_of(self.core))

    # -- the contract -------------------------------------------------------------------------
    def reset(self, context: AgentContext) -> None:
        super().reset(context)
        if context.target not in self.fz.categories:
            raise KeyError(f"scene-graph value: target {context.target!r} is not in its vocabulary {self.fz.categories}")
        self.target_index = self.fz.categories.index(context.target)
        self.visited: list[np.ndarray] = []
        self.pose: Pose2D | None = None
        self.step = 0
        self._seg_key, self._seg, self._last_key, self._last = None, None, None, {}

    def observe(self, pose: Pose2D) -> None:
        self.pose = pose
        self.step += 1
        if not self.visited or float(np.hypot(*(self.visited[-1] - pose.xy))) > self.visit_spacing_m:
            self.visited.append(pose.xy.copy())

    def _forward(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> dict[str, np.ndarray]:
        pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        dirs = np.asarray(directions_xy, dtype=np.float64).reshape(-1, 2)
        grid, objects = self._memory()
        if grid is None:  # not bound to a core (no map): nothing is known, every frontier alike
            return {"p": np.full(len(pts), 0.5), "cost": np.zeros(len(pts))}
        key = (pts.tobytes(), dirs.tobytes(), self.step, getattr(grid, "_version", None), len(objects))
        if key == self._last_key:
            return self._last
        if self.target_index is None:
            raise RuntimeError("SceneGraphValue.value before reset(context)")
        n = len(pts)
        if n == 0:
            return {"p": np.zeros(0), "cost": np.zeros(0)}
        seg_key = (id(grid), getattr(grid, "_version", None), tuple(grid.shape))
        if seg_key != self._seg_key or self._seg is None:
            self._seg = segment_regions(grid, self.segment["coarse_m"], self.segment["core_m"],
                                        int(self.segment["min_core_cells"]))
            self._seg_key = seg_key
        robot = self.pose.xy if self.pose is not None else np.zeros(2)
        visited = np.array(self.visited) if self.visited else robot.reshape(1, 2)
        g = build_partial_graph(grid, objects, pts, dirs, robot, visited, self.fz.categories, step=self.step,
                                door_width_m=self.door_width_m, around_radius_m=self.around_radius_m,
                                beyond_radius_m=self.beyond_radius_m, segment=self.segment, seg=self._seg)
        with torch.inference_mode():
            out = self.net(**to_batch([self.fz(g)]))
        t = self.target_index
        p = torch.sigmoid(out["subtree"][:, t]).double().numpy()
        cost = np.maximum(torch.expm1(out["dist"][:, t]).double().numpy(), 0.0)
        glimpsed = g.stub_beyond[:, t]
        p = np.where(glimpsed, 1.0, p)
        self._last_key, self._last = key, {"p": p, "cost": np.where(glimpsed, 0.0, cost), "graph": g}
        return self._last

    def value(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        return np.clip(self._forward(points_xy, directions_xy)["p"], 0.0, 1.0)

    def expected_cost_m(self, points_xy: np.ndarray, directions_xy: np.ndarray) -> np.ndarray:
        return self._forward(points_xy, directions_xy)["cost"]
