"""The ReVoLT agent: detector → Voronoi local graph → topological graph + reasoner → controller.

Paper §III-F (Fig. 1 and 6). The agent shares the navigation machinery of the
:class:`~revolt.agents.frontier.FrontierAgent` — target memory, the drive to a detected
target and the STOP rule, the look-around at the start, the collision / dithering watchdog
with its recovery, and the controller — and differs in the one thing the paper is about:
**where to explore next**.

* Every step the frame is integrated into the ``planner``'s window (the paper's online
  Voronoi local graph; :class:`revolt.planners.voronoi.VoronoiPlanner` by default).
* Whenever a new exploration goal is due (every ``replan_steps``, or when the controller
  reached or failed the current one) the planner builds its local graph, its black ghosts
  (unexplored directions) are replaced by the occupancy grid's frontier clusters
  (``ghosts=frontier``), the multi-layer topological graph fuses it
  (:class:`revolt.reasoners.graph.TopoGraph`), and the ``reasoner`` (UCT by default, with ω
  from the ``prior`` and path lengths on the occupancy grid as ``L_dis``) picks a node of the
  ``subgoal_types`` (black ghosts by default; cliques are viewed from the planner's next-best
  view). Its position is the controller's goal. The current node is kept unless a new one's
  value beats it by ``switch_margin``; reaching a node counts an arrival (``n_i``), failing
  counts a failure; a reached node with ``ω >= look_value`` gets a look-around.
* When the reasoner has no candidate left the agent falls back to the frontier choice on its
  own occupancy grid, and with no frontier either to the places of the graph not reached in
  this episode (``revisit_types``); only then does it STOP without a target.

The occupancy grid the base class keeps (``grid`` keys) serves the frontiers, the path
lengths, the watchdog and the fallback. In continuous mode (``reset(new_house=False)``) the
topological graph, the map and the remembered objects are kept, so a target seen in an
earlier episode of the house is driven to at once. The choices and their measured effect:
``docs/reasoner.md`` and ``docs/results.md``.
"""
from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

import revolt.planners  # noqa: F401  (registers the built-in components this agent builds)
import revolt.priors  # noqa: F401
import revolt.reasoners  # noqa: F401
from revolt.agents.frontier import FrontierAgent
from revolt.core import ControlStatus
from revolt.planners.graph_types import Ghost
from revolt.reasoners.graph import LEVEL1_TYPES, NodeType, TopoGraph
from revolt.registries import AGENTS, PLANNERS, PRIORS, REASONERS
from revolt.types import AgentContext, Detection, Observations, Pose2D

log = logging.getLogger(__name__)


@AGENTS.register("revolt")
class ReVoLTAgent(FrontierAgent):
    """The hierarchical ReVoLT agent (see the module docstring).

    Args:
        detector, prior, reasoner, planner, controller: component configs
            (``{"type": name, **kwargs}``), built through the registries.
        seed: seed of every random choice (reasoner draws, detector noise).
        graph: keyword arguments of :class:`~revolt.reasoners.graph.TopoGraph`.
        switch_margin: a newly selected node replaces the current sub-goal only if its
            reasoner score is higher by this much (no "fluctuating thoughts").
        subgoal_types: node types the reasoner may pick as sub-goals (overrides the reasoner's
            ``candidate_types``); ``None`` keeps the reasoner's own.
        distance: the reasoner's distance mode (overrides its ``distance``; ``None`` keeps
            it): ``geodesic`` (default) gives it path lengths on this agent's occupancy grid,
            around walls and furniture, instead of straight lines through them.
        ghosts: where the topological graph's black ghosts (unexplored directions) come
            from: ``frontier`` (default): one per frontier cluster of this agent's occupancy
            grid (free cells next to unknown ones), at its nearest reachable cell, hung on the
            nearest local-graph vertex; ``planner``: the local graph's own ghosts (Voronoi
            edges leaving the observed window).
        ghost_cost: ``path`` (default): a black ghost's distance is the path length;
            ``frontier`` (with ``ghosts=frontier`` and ``distance=geodesic``): its frontier's
            cost as in the frontier baseline, path length
            ``- size_weight · min(length, size_cap_m) + turn_weight_m · |Δθ|/π``.
        look_value: a sub-goal whose ω is at least this, once reached (or explored on the way),
            gets a look-around of ``look_turns`` turns in place (free in path length: SPL
            counts metres, not turns), at most one within ``look_radius_m`` per episode;
            ``None``: never.
        revisit_types: node types the reasoner picks from when no black ghost and no frontier
            is left (e.g. ``[clique, vertex]``: objects seen from another side, places not
            reached in this episode; vital in continuous mode, where the house is mapped
            already); ``None`` or empty: STOP then, as the frontier baseline does.
        grid, initial_turns, replan_steps, goal_tolerance_m, stop_distance_m, ...: as
            :class:`~revolt.agents.frontier.FrontierAgent` (the shared navigation machinery).
    """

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
        subgoal_types: list[str] | None = None,
        distance: str | None = "geodesic",
        ghosts: str = "frontier",
        ghost_cost: str = "path",
        look_value: float | None = 0.5,
        look_turns: int = 12,
        look_radius_m: float = 1.5,
        revisit_types: Sequence[str] | None = ("clique", "vertex"),
        **kwargs: Any,
    ) -> None:
        # the base class keeps its own occupancy grid (``grid`` keys) for the watchdog and the
        # fallback; the paper's planner (voronoi by default) is built here
        super().__init__(detector=detector, planner=None, controller=controller, seed=seed, **kwargs)
        if not planner:
            raise ValueError("agent revolt: the config group 'planner' must be set (e.g. planner=voronoi)")
        if not reasoner:
            raise ValueError("agent revolt: the config group 'reasoner' must be set (e.g. reasoner=uct)")
        self.local_planner = PLANNERS.build(planner)
        reasoner = dict(reasoner)
        graph_reasoner = reasoner.get("type") in REASONERS and hasattr(REASONERS.get(reasoner["type"]), "candidates")
        if subgoal_types is not None and graph_reasoner:
            reasoner["candidate_types"] = list(subgoal_types)
        if distance is not None and graph_reasoner:
            reasoner["distance"] = str(distance)
        self.reasoner = REASONERS.build(reasoner, seed=int(seed))
        self.prior = PRIORS.build(prior) if prior else None
        if ghosts not in ("frontier", "planner"):
            raise ValueError(f"agent revolt: ghosts must be 'frontier' or 'planner'; got {ghosts!r}")
        self.ghost_source = ghosts
        if ghost_cost not in ("frontier", "path"):
            raise ValueError(f"agent revolt: ghost_cost must be 'frontier' or 'path'; got {ghost_cost!r}")
        self.ghost_cost = ghost_cost
        self._ghost_extra: dict[tuple[int, int], float] = {}
        names = [t.value for t in LEVEL1_TYPES]
        bad = [t for t in (revisit_types or ()) if t not in names]
        if bad:
            raise ValueError(f"agent revolt: revisit_types must be among {', '.join(names)}; got {bad[0]!r}")
        self.revisit_types = tuple(NodeType(t) for t in (revisit_types or ()))
        self.look_value = None if look_value is None else float(look_value)
        self.look_turns = int(look_turns)
        self.look_radius_m = float(look_radius_m)
        #: a sub-goal that vanished from the graph within this of the robot counts as reached
        self.look_reach_m = 0.75
        self.graph_kwargs = dict(graph or {})
        self.switch_margin = float(switch_margin)
        self.graph: TopoGraph | None = None
        self.goal_node: int | None = None
        self.goal_score = -math.inf

    # ------------------------------------------------------------------ episode
    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        keep = not new_house and self.graph is not None
        if keep and self._recent:  # fuse what was seen since the last sub-goal choice (e.g. the target)
            _, x, y, yaw = self._recent[-1]
            self.graph.update(self._local_graph(), Pose2D(x, y, yaw), self._steps_total)  # type: ignore[union-attr]
        super().reset(context, new_house)
        self.reasoner.reset(self.target, self.prior)
        if keep:
            self.local_planner.context = context
            self.graph.clear_arrivals()  # type: ignore[union-attr]
        else:
            self.local_planner.reset(context)
            self.graph = TopoGraph(**self.graph_kwargs)
        self.goal_node = None
        self.goal_score = -math.inf
        self.goal_omega: float | None = None
        self._looks: list[np.ndarray] = []
        #: look-arounds made this episode
        self.looks = 0

    # ------------------------------------------------------------------ acting
    def _perceive(self, obs: Observations, pose: Pose2D) -> list[Detection]:
        dets = super()._perceive(obs, pose)
        integrate = getattr(self.local_planner, "integrate", None)
        if integrate is not None:  # cheap: the graph itself is built only when a goal is due
            integrate(obs, pose, dets, 0.0)
        else:
            self.local_planner.update(obs, pose, dets, 0.0)
        return dets

    def _local_graph(self) -> Any:
        build = getattr(self.local_planner, "build_graph", None)
        return build() if build is not None else self.local_planner.graph

    def _goal_point(self, node_id: int, pose: Pose2D) -> np.ndarray:
        assert self.graph is not None
        nd = self.graph.node(node_id)
        if nd.type in (NodeType.OBJECT, NodeType.CLIQUE):
            clique_id = nd.parent if nd.type is NodeType.OBJECT else nd.id
            nbv = getattr(self.local_planner, "next_best_view", None)
            if nbv is not None and clique_id in self.graph:
                view = nbv(self.graph.as_clique(clique_id), pose)
                return np.array([view.x, view.y], dtype=np.float64)
        return np.asarray(nd.position, dtype=np.float64)[:2].copy()

    def _settle_goal(self, pose: Pose2D) -> None:
        """Count the outcome of the node being left: an arrival or a failure; a promising
        place reached gets a look-around (``look_value``)."""
        assert self.graph is not None
        if self.goal_node is None:
            return
        st = self.controller.status
        near = self.goal is not None and float(np.linalg.norm(self.goal - pose.xy)) <= self.look_reach_m
        if st is ControlStatus.REACHED or (self.goal_node not in self.graph and near):
            if self.goal_node in self.graph:
                self.graph.mark_arrival(self.goal_node)
            self._maybe_look_around(pose)
        elif st is ControlStatus.FAILED and self.goal_node in self.graph:
            self.graph.mark_failure(self.goal_node)

    def _revisit(self, pose: Pose2D) -> int | None:
        """With no frontier left (continuous mode: the house was mapped in earlier episodes; or a
        target not detected on the first pass), let the reasoner pick among ``revisit_types``
        (places not reached in this episode, by value): ``None`` when there is none."""
        if not self.revisit_types or not hasattr(self.reasoner, "candidate_types"):
            return None
        own = self.reasoner.candidate_types
        self.reasoner.candidate_types = self.revisit_types
        try:
            return self.reasoner.select(self.graph, pose.xy)
        finally:
            self.reasoner.candidate_types = own

    def _maybe_look_around(self, pose: Pose2D) -> None:
        if self.look_value is None or self.goal_omega is None or self.goal_omega < self.look_value:
            return
        if any(float(np.linalg.norm(pose.xy - p)) < self.look_radius_m for p in self._looks):
            return
        self._looks.append(pose.xy.copy())
        self.turns_left = max(self.turns_left, self.look_turns)
        self.looks += 1

    # The three hooks of FrontierAgent._explore: where to go, is the goal still valid, its cost.
    def _choose_frontier(self, pose: Pose2D, dist: np.ndarray | None = None) -> tuple[np.ndarray | None, float]:
        assert self.graph is not None
        self._settle_goal(pose)
        geodesic = getattr(self.reasoner, "distance", None) == "geodesic"
        fresh = geodesic or self.ghost_source == "frontier"
        if fresh:
            self._dist = self._distances(pose)
        local = self._local_graph()
        if self.ghost_source == "frontier":
            local.ghosts = self._frontier_ghosts(local.vertices, pose)
        self.graph.update(local, pose, self._steps_total)
        if self.ghost_source == "frontier":
            self._drop_stale_ghosts(local.ghosts)
        if geodesic:
            self.reasoner.distance_fn = self._map_distances
        node = self.reasoner.select(self.graph, pose.xy)
        if node is None:  # no sub-goal in the graph: the frontier choice, else a place to revisit
            point, cost = super()._choose_frontier(pose, self._dist if fresh else None)
            node = self._revisit(pose) if point is None else None
            if node is None:
                self.goal_node = None
                return point, cost
        dec = getattr(self.reasoner, "last_decision", None)
        score = float(dec.score) if dec is not None and np.isfinite(dec.score) else 0.0
        point = self._goal_point(node, pose)
        if self._blacklisted(point):
            self.graph.mark_failure(node)
            self.goal_node = None
            return super()._choose_frontier(pose)
        keep = (self.goal is not None and self.goal_node is not None and self.goal_node in self.graph
                and node != self.goal_node and self.controller.status is ControlStatus.RUNNING
                and score <= self.goal_score + self.switch_margin)
        if keep:
            assert self.goal is not None
            self.frontier_goals = [self.goal]
            return self.goal, -self.goal_score
        self.goal_node, self.goal_score = node, score
        self.goal_omega = self.graph.omega(node)
        self.frontier_goals = [point]
        return point, -score

    def _frontier_ghosts(self, vertices: np.ndarray, pose: Pose2D) -> list[Ghost]:
        """Black ghosts from the occupancy grid's frontier clusters (see ``ghosts``)."""
        self._ghost_extra = {}
        V = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
        out: list[Ghost] = []
        for point, d, length in self._frontier_points(pose, self._dist):
            v = int(np.argmin(np.sum((V - point) ** 2, axis=1))) if len(V) else -1
            out.append(Ghost(position=np.asarray(point, dtype=np.float64), vertex=v))
            if self.ghost_cost == "frontier":  # the frontier baseline's cost J, less the path length
                self._ghost_extra[self._ghost_key(point)] = self._frontier_cost(pose, point, d, length) - d
        return out

    @staticmethod
    def _ghost_key(xy: np.ndarray) -> tuple[int, int]:
        return int(round(float(xy[0]) * 1000)), int(round(float(xy[1]) * 1000))

    def _drop_stale_ghosts(self, current: list[Ghost]) -> None:
        """Remove the black ghosts that are no longer at a frontier (the area was seen)."""
        assert self.graph is not None
        P = np.array([gh.position for gh in current]).reshape(-1, 2)
        for gid in self.graph.ids(NodeType.BLACK_GHOST):
            xy = self.graph.node(gid).position
            if not len(P) or float(np.min(np.sum((P - xy) ** 2, axis=1))) > 1e-12:
                self.graph.remove(gid, explored=False)

    #: a node off the map's free space takes the path length of the best cell this close, metres
    snap_radius_m = 0.3

    def _map_distances(self, xy: np.ndarray) -> np.ndarray:
        """Path lengths (metres) from the robot to points ``(k, 2)`` on the occupancy grid of
        the last :meth:`_distances` (``inf`` where there is no path)."""
        dist, g = self._dist, self.planner.grid
        out = np.full(len(xy), np.inf)
        if dist is None:
            return out
        r = int(round(self.snap_radius_m / g.resolution_m))
        H, W = dist.shape
        for k, (i, j) in enumerate(g.world_to_cell(np.asarray(xy, dtype=np.float64).reshape(-1, 2))):
            i0, i1, j0, j1 = max(int(i) - r, 0), min(int(i) + r + 1, H), max(int(j) - r, 0), min(int(j) + r + 1, W)
            if i0 < i1 and j0 < j1:
                out[k] = float(dist[i0:i1, j0:j1].min())
        if self._ghost_extra:
            out += np.array([self._ghost_extra.get(self._ghost_key(p), 0.0) for p in np.asarray(xy).reshape(-1, 2)])
        return out

    def _current_goal_still_frontier(self) -> bool:
        if self.goal_node is None:
            return super()._current_goal_still_frontier()
        return self.graph is not None and self.goal_node in self.graph

    def _goal_cost_now(self) -> float:
        if self.goal_node is None:
            return super()._goal_cost_now()
        return -self.goal_score

    def debug_state(self) -> dict[str, Any]:
        """The topological graph in the overlay format of ``docs/evaluation.md`` (episode frame):
        nodes by type (grey ghosts left out: they are edges), tree edges, the chosen sub-goal."""
        out = super().debug_state()
        if self.graph is None:
            return out
        kinds = {NodeType.VERTEX: "vertex", NodeType.CLIQUE: "clique", NodeType.OBJECT: "object",
                 NodeType.BLACK_GHOST: "ghost"}
        nodes: list[dict[str, Any]] = []
        row: dict[int, int] = {}
        for nd in self.graph:
            if nd.type in kinds:
                row[nd.id] = len(nodes)
                item: dict[str, Any] = {"xy": [float(nd.position[0]), float(nd.position[1])], "type": kinds[nd.type]}
                if nd.type is NodeType.OBJECT:
                    item["label"] = nd.category
                nodes.append(item)
        edges = [[row[nd.parent], row[nd.id]] for nd in self.graph if nd.id in row and nd.parent in row]
        graph: dict[str, Any] = {"nodes": nodes, "edges": edges}
        if getattr(self, "goal", None) is not None:
            graph["subgoal"] = [float(self.goal[0]), float(self.goal[1])]
        out["graph"] = graph
        out["goal_node"] = self.goal_node
        return out
