"""The Frontier baseline: distance-weighted frontier exploration with its own sensors only.

A classical geometric ObjectNav agent (Yamauchi's frontier exploration, with the
distance-weighted frontier choice of the geometry-only explorers that rival learned methods
on HM3D). It uses depth + GPS/compass + the detector, nothing else:

The agent is the shared :class:`~revolt.agents.navigation.NavigationCore` (map, target memory,
approach and STOP, look-around, watchdog, controller) with the
:class:`~revolt.agents.exploration.FrontierExploration` strategy:

1. **Map**: every frame goes into the ``grid`` planner's occupancy grid
   (:class:`revolt.planners.grid.OccupancyGrid`, episode frame, grows with what is seen).
2. **Look around**: the episode starts with ``initial_turns`` turns in place (a full turn by
   default: free for SPL, which counts path length only).
3. **Frontiers**: clusters of free cells next to unknown ones, reachable by the body
   (clearance above the agent radius). One Dijkstra from the robot over the known-free cells
   gives the geodesic distance :math:`d_f` to every frontier cluster :math:`f` (to its
   nearest cell). The goal is the cluster of least cost

   .. math::
       J(f) = d_f - \\lambda \\min(|f|\\, r, \\ell_{max}) + \\mu\\, |\\Delta\\theta_f| / \\pi,

   :math:`|f|` its number of cells of size :math:`r` (so :math:`|f| r` is its length,
   metres), :math:`\\lambda` = ``size_weight``, :math:`\\ell_{max}` = ``size_cap_m``,
   :math:`\\Delta\\theta_f` the turn from the robot's heading to the frontier's bearing and
   :math:`\\mu` = ``turn_weight_m`` (turning round costs steps and favours dithering). The
   current goal is kept while it is still a frontier unless another is better by
   ``switch_margin_m`` (no dithering between two frontiers). A goal the controller fails to
   reach is black-listed (``blacklist_radius_m``) for the episode. With a value (``value=``,
   :class:`revolt.core.FrontierValueProvider`: ``P_f`` and optionally ``C_f``, docs/values.md)
   :math:`J'(f) = J(f) + w\\,(1 - P_f) + w_c C_f`, ``w`` = ``value_weight_m``, :math:`w_c` =
   ``value_cost_weight`` (``agent=semantic_frontier``, the ceiling agents of
   :mod:`revolt.agents.ceiling`, or ``agent=frontier value=<name>``).
4. **Target**: every detection of the target category (score ≥ ``min_score``, seen in at
   least ``min_detections`` frames) is remembered at its nearest depth point (episode
   frame). Once one is known the robot drives to it; it calls **STOP** when the floor
   distance to the object's nearest point is at most ``stop_distance_m`` (below habitat's
   1 m view-point radius, with a margin for depth noise), or when the controller can get no
   closer and it is within ``give_up_distance_m``.
5. **Local planning and control**: the ``controller`` (``astar``: shortest path on a local
   occupancy grid with collision recovery) turns a goal point into actions.

With no frontier left and no target seen the robot stops (the house is explored).
In continuous mode (``reset(new_house=False)``) the map and the remembered objects of every
category are kept, so a target seen in an earlier episode is driven to at once.
"""
from __future__ import annotations

from typing import Any

import revolt.controllers  # noqa: F401  (registers the built-in controllers this agent builds)
import revolt.detectors  # noqa: F401  (registers the built-in detectors)
from revolt.agents.exploration import FrontierExploration
from revolt.agents.tracks import build_tracks
from revolt.agents.navigation import CoreState, NavigationCore, SeenObject, core_options
from revolt.core import Agent, FrontierValueProvider
from revolt.values import build_value
from revolt.errors import ConfigError
from revolt.planners.grid import GridPlanner
from revolt.registries import AGENTS, CONTROLLERS, DETECTORS, PLANNERS
from revolt.types import AgentContext, Observations

__all__ = ["FrontierAgent", "SeenObject", "build_detector", "build_controller", "grid_planner"]


def build_detector(cfg: dict[str, Any] | None, agent: str, seed: int) -> Any:
    """The detector of ``cfg`` (config group ``detector``), its noise seeded with ``seed``."""
    if not cfg:
        raise ConfigError(f"agent {agent} needs a detector", field="detector", value=cfg)
    return DETECTORS.build({**dict(cfg), "seed": int(seed)})


def build_controller(cfg: dict[str, Any] | None, agent: str) -> Any:
    if not cfg:
        raise ConfigError(f"agent {agent} needs a controller", field="controller", value=cfg)
    return CONTROLLERS.build(dict(cfg))


def grid_planner(planner: dict[str, Any] | None, grid: dict[str, Any] | None) -> GridPlanner:
    """The ``planner`` group's grid planner if ``planner.type`` is ``grid``, else a grid planner
    with the agent's ``grid`` keys."""
    if planner and planner.get("type") == "grid":
        return PLANNERS.build(dict(planner))
    return GridPlanner(**dict(grid or {}))


@AGENTS.register("frontier")
class FrontierAgent(CoreState, Agent):
    """Distance-weighted frontier exploration (see the module docstring).

    Every default below equals ``conf/agent/frontier.yaml``.

    Args:
        detector: detector config (``detector`` group); its seed becomes the agent's.
        planner: the ``grid`` planner's config if ``planner.type`` is ``grid``; any other
            planner is ignored and a ``grid`` planner with the ``grid`` keys is built.
        controller: controller config (``astar``, or ``oracle`` for an ablation).
        grid: keyword arguments of the grid planner used when ``planner`` is not ``grid``.
        size_weight: :math:`\\lambda`, metres of distance one metre of frontier is worth.
        size_cap_m: :math:`\\ell_{max}`, metres.
        turn_weight_m: :math:`\\mu`, metres of cost of a frontier straight behind the robot.
        initial_turns, replan_steps, min_frontier_cells, switch_margin_m, goal_tolerance_m,
            blacklist_radius_m, min_score, min_detections, stop_distance_m, give_up_distance_m,
            max_target_failures, retry_after_steps, watch_steps, unknown_cost,
            target_patience_steps: the navigation core's
            (:class:`~revolt.agents.navigation.NavigationCore`).
        tracks: the target tracks' keys (:class:`~revolt.agents.tracks.TargetTracks`: fusion,
            posterior, verification before STOP); ``None``: its defaults.
        prior: the relation prior's config (``prior`` group), handed to a value that names it
            (``value=prior``); unused otherwise.
        value: the ``value`` group's config (:mod:`revolt.values`): ``None`` = this agent's
            :attr:`default_value` (``agent=frontier``: none), ``{"type": "none"}`` = no value.
        value_weight_m: ``w``, metres added to the cost of a frontier with :math:`P_f = 0` (used
            with a value).
        value_cost_weight: :math:`w_c`, metres of cost per metre of the value's expected extra
            path :math:`C_f` (used where the value gives one).
        seed: the agent's seed (also the detector's noise seed).
    """

    #: the value built when the ``value`` group is ``null`` (``None``: no value)
    default_value: str | None = None

    def __init__(
        self,
        detector: dict[str, Any] | None = None,
        planner: dict[str, Any] | None = None,
        controller: dict[str, Any] | None = None,
        grid: dict[str, Any] | None = None,
        initial_turns: int = 12,
        replan_steps: int = 4,
        min_frontier_cells: int = 5,
        size_weight: float = 0.5,
        size_cap_m: float = 3.0,
        turn_weight_m: float = 1.0,
        unknown_cost: float = 1.5,
        switch_margin_m: float = 1.0,
        goal_tolerance_m: float = 0.3,
        blacklist_radius_m: float = 0.5,
        min_score: float = 0.5,
        min_detections: int = 1,
        stop_distance_m: float = 0.8,
        give_up_distance_m: float = 0.95,
        target_patience_steps: int = 6,
        max_target_failures: int = 4,
        retry_after_steps: int = 20,
        watch_steps: int = 10,
        tracks: dict[str, Any] | None = None,
        prior: dict[str, Any] | None = None,
        value: dict[str, Any] | None = None,
        value_weight_m: float = 5.0,
        value_cost_weight: float = 0.0,
        seed: int = 0,
    ) -> None:
        for field, v in (("agent.value_weight_m", value_weight_m), ("agent.value_cost_weight", value_cost_weight)):
            if not float(v) >= 0:
                raise ConfigError("must be >= 0", field=field, value=v)
        self.seed_value = int(seed)
        self.value_weight_m = float(value_weight_m)
        self.value_cost_weight = float(value_cost_weight)
        #: the frontier value (``None``: plain frontier costs)
        self.value_provider: FrontierValueProvider | None = build_value(value, self.default_value, prior=prior)
        #: the runner gives ``AgentContext.oracle`` to an agent whose value reads ground truth
        self.uses_oracle = bool(getattr(self.value_provider, "uses_oracle", False))
        self.detector = build_detector(detector, self.name, self.seed_value)
        self.controller = build_controller(controller, self.name)
        self.planner = grid_planner(planner, grid)
        self.exploration = FrontierExploration(size_weight, size_cap_m, turn_weight_m, self.value_provider,
                                               self.value_weight_m, self.value_cost_weight)
        tracks = build_tracks(tracks)  # a collaborator of the core: the hypotheses and their check
        self.core = NavigationCore(self.detector, self.controller, self.planner, self.exploration,
                                   name=self.name, **core_options(locals()))

    #: the registered name (error messages)
    name = "frontier"

    def debug_state(self) -> dict[str, Any]:
        out = super().debug_state()
        last = getattr(self.value_provider, "last", None)
        if last is not None:  # the evidence behind each P_f (value=prior | head)
            out["frontier_values"] = [{"around": list(a), "beyond": list(b), "door": d, "p": p} for a, b, d, p in last]
        return out

    # -- the Agent contract -------------------------------------------------------------------
    def seed(self, seed: int) -> None:
        """Reseed (the runner calls it before every episode). The agent itself is
        deterministic; the seed reaches the detector's noise."""
        self.core.seed(seed)

    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        self.core.reset(context, new_house)

    def act(self, obs: Observations) -> int:
        obs, pose = self.core.sense(obs)   # sanitised frame, episode-frame pose
        self.core.map(obs, pose)           # occupancy grid
        dets = self.core.detect(obs)       # detector
        return self.core.step(obs, pose, dets)  # target / look-around / frontier choice → controller
