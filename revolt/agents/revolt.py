"""The ReVoLT agent: detector → mapper → planner → reasoner → controller (paper §III-F).

Every step (:meth:`ReVoLTAgent.act`, Fig. 1 and 6 of the paper):

1. **detector**: the frame's object detections;
2. **mapper**: the frame into the agent's occupancy grid (frontiers, path lengths, watchdog);
3. **planner**: the frame into the planner's window (the paper's online Voronoi local graph;
   :class:`revolt.planners.voronoi.VoronoiPlanner` by default) — cheap, the graph itself is
   built only when a new sub-goal is due;
4. **navigation core** (:class:`~revolt.agents.navigation.NavigationCore`, shared with the
   frontier baseline): target memory, the drive to a detected target and the STOP rule, the
   look-around, the collision / dithering watchdog; whenever a new exploration goal is due
   (every ``replan_steps``, or when the controller reached or failed the current one) it asks
   the :class:`~revolt.agents.exploration.GraphExploration` strategy, which builds the
   planner's local graph, replaces its black ghosts by the occupancy grid's frontier clusters
   (``ghosts=frontier``), fuses it into the multi-layer topological graph
   (:class:`revolt.topograph.TopoGraph`) and lets the **reasoner** (UCT by default, ω
   from the ``prior``, path lengths on the grid as ``L_dis``) pick a node of the
   ``subgoal_types`` (black ghosts by default; cliques are viewed from the planner's next-best
   view). The current node is kept unless a new one's score beats it by ``switch_margin``;
   reaching a node counts an arrival (``n_i``), failing counts a failure; a reached node with
   ``ω >= look_value`` gets a look-around;
5. **controller**: the chosen point → an action.

When the reasoner has no candidate left the strategy falls back to the frontier choice on the
occupancy grid, and with no frontier either to the places of the graph not reached in this
episode (``revisit_types``); only then does the agent STOP without a target. In continuous
mode (``reset(new_house=False)``) the topological graph, the map and the remembered objects
are kept. The choices and their measured effect: ``docs/reasoner.md`` and ``docs/results.md``.
"""
from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import revolt.planners  # noqa: F401  (registers the built-in components this agent builds)
import revolt.priors  # noqa: F401
import revolt.reasoners  # noqa: F401
from revolt.agents.exploration import FrontierExploration, GraphExploration
from revolt.agents.frontier import build_controller, build_detector
from revolt.agents.tracks import build_tracks
from revolt.agents.navigation import CoreState, NavigationCore, core_options
from revolt.core import Agent, FrontierValueProvider
from revolt.errors import ConfigError
from revolt.planners.grid import GridPlanner
from revolt.topograph import LEVEL1_TYPES, NodeType, TopoGraph
from revolt.registries import AGENTS, PLANNERS, PRIORS, REASONERS
from revolt.types import AgentContext, Observations
from revolt.values import build_value, value_type

log = logging.getLogger(__name__)


@AGENTS.register("revolt")
class ReVoLTAgent(CoreState, Agent):
    """The hierarchical ReVoLT agent (see the module docstring).

    Every default below equals ``conf/agent/revolt.yaml``: the shipped ReVoLT-i, the best measured
    configuration (``value=scene_graph`` by default, chosen on val over ``value=head``: every black
    ghost valued by the subtree probability of its frontier; ``commit=frontier``). The paper-literal configuration is ``value=none
    agent.commit=reached`` (``table_row=revolt_paper``).

    Args:
        detector, prior, reasoner, planner, controller: component configs
            (``{"type": name, **kwargs}``), built through the registries.
        seed: seed of every random choice (reasoner draws, detector noise).
        graph: keyword arguments of :class:`~revolt.topograph.TopoGraph`.
        switch_margin: a newly selected node replaces the current sub-goal only if its
            reasoner score is higher by this much (no "fluctuating thoughts").
        subgoal_types: node types the reasoner may pick as sub-goals (passed to every
            ``select`` as ``candidate_types``); ``None`` keeps the reasoner's own.
        distance: ``geodesic``: the reasoner's ``L_dis`` is the path length on this agent's
            occupancy grid, around walls and furniture (passed to ``select`` as
            ``distance_fn``); ``None``: the reasoner's own ``distance`` mode.
        ghosts: where the topological graph's black ghosts (unexplored directions) come
            from: ``frontier``: one per frontier cluster of this agent's occupancy grid (free
            cells next to unknown ones), at its nearest reachable cell, hung on the nearest
            local-graph vertex; ``planner``: the local graph's own ghosts (Voronoi edges
            leaving the observed window).
        ghost_cost: ``path``: a black ghost's distance is the path length; ``frontier`` (with
            ``ghosts=frontier`` and ``distance=geodesic``): its frontier's cost as in the
            frontier baseline, path length ``- size_weight · min(length, size_cap_m) +
            turn_weight_m · |Δθ|/π``.
        look_value: a sub-goal whose ω is at least this, once reached (or explored on the way),
            gets a look-around of ``look_turns`` turns in place (free in path length: SPL
            counts metres, not turns), at most one within ``look_radius_m`` per episode;
            ``None``: never.
        revisit_types: node types the reasoner picks from when no black ghost and no frontier
            is left (e.g. ``[clique, vertex]``); empty: STOP then, as the frontier baseline.
        value: the ``value`` group's config (:mod:`revolt.values`; ``None`` = :attr:`default_value`,
            ``scene_graph``, the scene-graph value on the agent's whole partial scene graph;
            ``{"type": "none"}`` = no value). With a
            value every black ghost's ω is the :math:`P_f` of its own frontier (from this agent's
            remembered objects and occupancy grid; needs ``ghosts=frontier``; a ghost without a
            frontier value takes the region value); without one, the paper's ghost value (the
            value of the objects of the region the ghost opens from, the c-GraphRNN rollout of the
            tree path's regions where that region has none; :class:`~revolt.topograph.TopoGraph`).
        commit: how long a sub-goal is kept (:class:`~revolt.agents.exploration.GraphExploration`):
            ``reached`` (until the controller reaches or fails it) or ``frontier`` (while its
            frontier is there and no node's score beats its current score by ``switch_margin``).
        follow_radius_m: ``commit: frontier``: the black ghost this close to the goal point
            continues it after its frontier cluster changed, metres.
        grid: keyword arguments of the agent's own grid planner (its occupancy grid).
        size_weight, size_cap_m, turn_weight_m: the fallback frontier choice's cost terms
            (as ``agent=frontier``; also ``ghost_cost=frontier``).
        initial_turns, replan_steps, min_frontier_cells, switch_margin_m, goal_tolerance_m,
            blacklist_radius_m, min_score, min_detections, stop_distance_m, give_up_distance_m,
            max_target_failures, retry_after_steps, watch_steps, unknown_cost,
            target_patience_steps: the navigation core's
            (:class:`~revolt.agents.navigation.NavigationCore`).
        tracks: the target tracks' keys (:class:`~revolt.agents.tracks.TargetTracks`: fusion,
            posterior, verification before STOP); ``None``: its defaults.
    """

    name = "revolt"
    #: the value built when the ``value`` group is ``null``: the scene-graph value (chosen on val over
    #: ``head``: 40 paired episodes, SPL 1.13x; docs/results.md, "Relational reasoning")
    default_value = "scene_graph"

    def __init__(
        self,
        detector: dict[str, Any] | None = None,
        prior: dict[str, Any] | None = None,
        reasoner: dict[str, Any] | None = None,
        planner: dict[str, Any] | None = None,
        controller: dict[str, Any] | None = None,
        seed: int = 0,
        graph: dict[str, Any] | None = None,
        switch_margin: float = 0.1,
        subgoal_types: Sequence[str] | None = ("black_ghost",),
        distance: str | None = "geodesic",
        ghosts: str = "frontier",
        ghost_cost: str = "path",
        look_value: float | None = 0.5,
        look_turns: int = 12,
        look_radius_m: float = 1.5,
        revisit_types: Sequence[str] | None = ("clique", "vertex"),
        value: dict[str, Any] | None = None,
        commit: str = "frontier",
        follow_radius_m: float = 0.5,
        grid: dict[str, Any] | None = None,
        size_weight: float = 0.5,
        size_cap_m: float = 3.0,
        turn_weight_m: float = 1.0,
        initial_turns: int = 12,
        replan_steps: int = 4,
        min_frontier_cells: int = 5,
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
    ) -> None:
        if not planner:
            raise ConfigError("agent revolt needs a planner (e.g. planner=voronoi)", field="planner", value=planner)
        if not reasoner:
            raise ConfigError("agent revolt needs a reasoner (e.g. reasoner=uct)", field="reasoner", value=reasoner)
        if ghosts not in ("frontier", "planner"):
            raise ConfigError("must be 'frontier' or 'planner'", field="agent.ghosts", value=ghosts)
        if ghost_cost not in ("frontier", "path"):
            raise ConfigError("must be 'frontier' or 'path'", field="agent.ghost_cost", value=ghost_cost)
        if distance not in ("geodesic", None):
            raise ConfigError("must be 'geodesic' or null (other distance modes: reasoner.distance)",
                              field="agent.distance", value=distance)
        names = [t.value for t in LEVEL1_TYPES]
        bad = [t for t in (revisit_types or ()) if t not in names]
        if bad:
            raise ConfigError(f"must be among {', '.join(names)}", field="agent.revisit_types", value=bad[0])
        self.seed_value = int(seed)
        self.detector = build_detector(detector, self.name, self.seed_value)
        self.controller = build_controller(controller, self.name)
        self.grid_planner = GridPlanner(**dict(grid or {}))   # the mapper's occupancy grid
        self.planner = PLANNERS.build(dict(planner))            # the paper's local graph
        self.reasoner = REASONERS.build(dict(reasoner), seed=self.seed_value)
        self.prior = PRIORS.build(dict(prior)) if prior else None
        #: the frontier value (``None``: the paper's ghost values)
        self.value_provider: FrontierValueProvider | None = build_value(value, self.default_value, prior=self.prior)
        if self.value_provider is not None and ghosts != "frontier":
            raise ConfigError(f"a value (value={value_type(value, self.default_value)}) values each black ghost by its "
                              "frontier: it needs agent.ghosts=frontier, or value=none", field="agent.ghosts",
                              value=ghosts)
        #: the runner gives ``AgentContext.oracle`` to an agent whose value reads ground truth
        self.uses_oracle = bool(getattr(self.value_provider, "uses_oracle", False))
        self.exploration = GraphExploration(
            self.planner, self.reasoner, self.prior, FrontierExploration(size_weight, size_cap_m, turn_weight_m),
            graph_kwargs=dict(graph or {}), switch_margin=switch_margin,
            subgoal_types=None if subgoal_types is None else list(subgoal_types),
            geodesic=distance == "geodesic", ghosts=ghosts, ghost_cost=ghost_cost, look_value=look_value,
            look_turns=look_turns, look_radius_m=look_radius_m,
            revisit_types=tuple(NodeType(t) for t in (revisit_types or ())), value=self.value_provider,
            commit=commit, follow_radius_m=follow_radius_m)
        tracks = build_tracks(tracks)  # a collaborator of the core: the hypotheses and their check
        self.core = NavigationCore(self.detector, self.controller, self.grid_planner, self.exploration,
                                   name=self.name, **core_options(locals()))

    # ------------------------------------------------------------------ the Agent contract
    def seed(self, seed: int) -> None:
        """The runner's per-episode seed: detector noise, controller, planner, reasoner draws."""
        self.core.seed(seed)

    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        self.exploration.carry_over(new_house)
        self.core.reset(context, new_house)

    def act(self, obs: Observations) -> int:
        obs, pose = self.core.sense(obs)                  # sanitised frame, episode-frame pose
        dets = self.detector.detect(obs, 0.0)             # detector
        self.core.map(obs, pose)                          # mapper: occupancy grid
        self.planner.integrate(obs, pose, dets, 0.0)      # planner: local-graph window
        # target approach / look-around / watchdog; when a sub-goal is due:
        # planner.build_graph → TopoGraph.update → reasoner.select; then the controller
        return self.core.step(obs, pose, dets)

    # ------------------------------------------------------------------ state
    @property
    def graph(self) -> TopoGraph | None:
        return self.exploration.graph

    @property
    def goal_node(self) -> int | None:
        return self.exploration.goal_node

    @property
    def looks(self) -> int:
        return self.exploration.looks
