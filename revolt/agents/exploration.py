"""Exploration strategies for :class:`~revolt.agents.navigation.NavigationCore`.

* :class:`FrontierExploration` (``agent=frontier``, the ceiling agents): the frontier cluster
  of least cost

  .. math::
      J(f) = d_f - \\lambda \\min(|f|\\, r, \\ell_{max}) + \\mu\\, |\\Delta\\theta_f| / \\pi
             \\;[\\, + w\\,(1 - P_f) \\,]

  :math:`d_f` the path distance to the cluster's nearest cell, :math:`|f| r` its length (metres),
  :math:`\\lambda` = ``size_weight``, :math:`\\ell_{max}` = ``size_cap_m``, :math:`\\Delta\\theta_f`
  the turn from the robot's heading to the frontier's bearing, :math:`\\mu` = ``turn_weight_m``;
  the last term only with a value (:class:`~revolt.core.FrontierValueProvider`, ``value=``:
  ``P_f`` its value, ``w`` = ``value_weight_m``, metres; plus :math:`w_c C_f` where the value's
  ``expected_cost_m`` gives an estimate :math:`C_f`, :math:`w_c` = ``value_cost_weight``).
* :class:`GraphExploration` (``agent=revolt``): the paper's pass — the planner's local graph,
  its black ghosts replaced by the grid's frontier clusters, fused into the topological graph,
  and the reasoner's choice of a node (docs/reasoner.md); the frontier choice as fallback.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from revolt.agents.navigation import ExplorationStrategy, FrontierPoint
from revolt.core import ControlStatus, FrontierValueProvider, Planner, Prior, Reasoner
from revolt.core.reasoner import Decision
from revolt.planners.graph_types import Ghost
from revolt.topograph import NodeType, TopoGraph
from revolt.topograph.values import position_key
from revolt.errors import ConfigError
from revolt.types import AgentContext, Pose2D


class FrontierExploration(ExplorationStrategy):
    """Distance-weighted frontier choice (module docstring).

    Args:
        size_weight: :math:`\\lambda`, metres of distance one metre of frontier is worth.
        size_cap_m: :math:`\\ell_{max}`, metres.
        turn_weight_m: :math:`\\mu`, metres of cost of a frontier straight behind the robot.
        provider: optional frontier value (``P_f``, and ``C_f`` where it has one).
        value_weight_m: ``w``, metres of cost of a frontier with ``P_f = 0`` (used with a provider).
        value_cost_weight: :math:`w_c`, metres of cost per metre of ``C_f`` (used where the provider's
            ``expected_cost_m`` is not ``None``).
    """

    def __init__(self, size_weight: float, size_cap_m: float, turn_weight_m: float,
                 provider: FrontierValueProvider | None = None, value_weight_m: float = 0.0,
                 value_cost_weight: float = 0.0) -> None:
        self.size_weight = float(size_weight)
        self.size_cap_m = float(size_cap_m)
        self.turn_weight_m = float(turn_weight_m)
        self.provider = provider
        self.value_weight_m = float(value_weight_m)
        self.value_cost_weight = float(value_cost_weight)
        self._penalty: dict[tuple[int, int], float] = {}

    def bind(self, core: Any) -> None:
        super().bind(core)
        if self.provider is not None:
            self.provider.bind(core)

    def seed(self, seed: int) -> None:
        if self.provider is not None:
            self.provider.seed(seed)

    def reset(self, context: AgentContext, new_house: bool) -> None:
        self._penalty = {}
        if self.provider is not None:
            self.provider.reset(context)

    def observe(self, pose: Pose2D) -> None:
        if self.provider is not None:
            self.provider.observe(pose)

    def cost(self, pose: Pose2D, f: FrontierPoint) -> float:
        """``J(f)`` without the provider term."""
        bearing = math.atan2(f.point[1] - pose.y, f.point[0] - pose.x)
        turn = abs(math.remainder(bearing - pose.yaw, 2 * math.pi))
        return f.distance_m - self.size_weight * min(f.length_m, self.size_cap_m) + self.turn_weight_m * turn / math.pi

    def penalties(self, points: Sequence[FrontierPoint]) -> np.ndarray:
        """``w (1 - P_f) [+ w_c C_f]`` of every frontier (zeros without a provider); non-finite
        values of ``P_f`` count as 0, values outside ``[0, 1]`` are clipped; ``C_f`` (added only
        where ``expected_cost_m`` is not ``None``) non-finite or negative counts as 0."""
        if self.provider is None or not points:
            return np.zeros(len(points))
        xy = np.array([f.point for f in points], dtype=np.float64).reshape(-1, 2)
        dirs = np.array([f.direction for f in points], dtype=np.float64).reshape(-1, 2)
        p = np.asarray(self.provider.value(xy, dirs), dtype=np.float64).reshape(-1)
        if p.shape != (len(points),):
            raise ValueError(f"frontier-value provider {type(self.provider).__name__}: value() returned "
                             f"{p.shape} for {len(points)} frontiers")
        p = np.clip(np.where(np.isfinite(p), p, 0.0), 0.0, 1.0)
        out = self.value_weight_m * (1.0 - p)
        cost = self.provider.expected_cost_m(xy, dirs)
        if cost is not None:
            c = np.asarray(cost, dtype=np.float64).reshape(-1)
            if c.shape != (len(points),):
                raise ValueError(f"frontier-value provider {type(self.provider).__name__}: expected_cost_m() "
                                 f"returned {c.shape} for {len(points)} frontiers")
            out = out + self.value_cost_weight * np.where(np.isfinite(c) & (c > 0), c, 0.0)
        return out

    def choose(self, pose: Pose2D, dist: np.ndarray | None = None) -> tuple[np.ndarray | None, float]:
        points = self.core.frontier_points(pose, dist)
        self.core.frontier_goals = [f.point for f in points]
        extra = self.penalties(points)
        best, best_j = None, math.inf
        for f, e in zip(points, extra):
            j = self.cost(pose, f)
            if self.provider is not None:
                j += float(e)
                self._penalty[position_key(f.point)] = float(e)
            if j < best_j:
                best, best_j = f.point, j
        return best, best_j

    def goal_still_valid(self) -> bool:
        return self.core.goal_at_frontier()

    def goal_cost_now(self) -> float:
        """The path distance to the current goal now (plus its provider term when it has one)."""
        assert self.core.goal is not None
        return self.core.path_distance_at(self.core.goal) + self._penalty.get(position_key(self.core.goal), 0.0)


#: the counters of :meth:`GraphExploration.episode_metrics` every episode starts with
PICK_COUNTS = ("decisions", "picks_vertex", "picks_clique", "picks_object", "picks_black_ghost", "backtracks",
               "repicks", "picked_arrivals", "fallbacks")

#: how long :class:`GraphExploration` keeps a sub-goal (its ``commit``)
COMMIT_MODES = ("reached", "frontier")


class GraphExploration(ExplorationStrategy):
    """The ReVoLT choice of where to explore (paper §III-F; docs/reasoner.md).

    Whenever a goal is due: the ``planner`` builds its local graph, its black ghosts are
    replaced by the grid's frontier clusters (``ghosts=frontier``), the topological graph fuses
    it, and the ``reasoner`` picks a node (ω from the ``prior``, path lengths on the grid as
    ``L_dis`` with ``distance=geodesic``). With no node left: the ``fallback`` frontier choice,
    then the ``revisit_types``; then STOP. See :class:`revolt.agents.revolt.ReVoLTAgent` for the
    options.

    ``commit`` says how long a sub-goal is kept: ``reached``: until the controller reaches or
    fails it (the core's hysteresis compares the new score with the old in metres, which a
    score never beats); ``frontier``: while its frontier is still there (the black ghost
    nearest the goal within ``follow_radius_m``: a frontier's ghost is re-made whenever its
    cluster changes) and no new node's score beats the goal's score *now*
    (:meth:`Reasoner.score`) by ``switch_margin``; a goal whose frontier was seen is dropped.
    """

    #: a sub-goal that vanished from the graph within this of the robot counts as reached
    look_reach_m = 0.75
    #: a node off the map's free space takes the path length of the best cell this close, metres
    snap_radius_m = 0.3

    def __init__(self, planner: Planner, reasoner: Reasoner, prior: Prior | None, fallback: FrontierExploration, *,
                 graph_kwargs: dict[str, Any], switch_margin: float, subgoal_types: Sequence[str] | None,
                 geodesic: bool, ghosts: str, ghost_cost: str, look_value: float | None, look_turns: int,
                 look_radius_m: float, revisit_types: Sequence[NodeType],
                 value: FrontierValueProvider | None = None, commit: str = "reached",
                 follow_radius_m: float = 0.5) -> None:
        if commit not in COMMIT_MODES:
            raise ConfigError(f"must be one of {', '.join(COMMIT_MODES)}", field="agent.commit", value=commit)
        if not float(follow_radius_m) > 0:
            raise ConfigError("must be > 0", field="agent.follow_radius_m", value=follow_radius_m)
        self.commit = commit
        self.follow_radius_m = float(follow_radius_m)
        self.core_hysteresis = commit == "reached"
        self.planner = planner
        self.reasoner = reasoner
        self.prior = prior
        self.fallback = fallback
        self.graph_kwargs = dict(graph_kwargs)
        self.switch_margin = float(switch_margin)
        self.subgoal_types = None if subgoal_types is None else [str(t) for t in subgoal_types]
        self.geodesic = bool(geodesic)
        self.ghost_source = ghosts
        self.ghost_cost = ghost_cost
        self.look_value = None if look_value is None else float(look_value)
        self.look_turns = int(look_turns)
        self.look_radius_m = float(look_radius_m)
        self.revisit_types = [t.value for t in revisit_types]
        #: the agent's value (``value=``): the :math:`P_f` of its own frontier is each black ghost's ω
        self.value = value
        self._frontiers: list[FrontierPoint] = []
        self._ghost_extra: dict[tuple[int, int], float] = {}
        self._seed: int | None = None
        self.graph: TopoGraph | None = None
        self.goal_node: int | None = None
        self.goal_score = -math.inf

    def bind(self, core: Any) -> None:
        super().bind(core)
        self.fallback.bind(core)
        if self.value is not None:
            self.value.bind(core)

    def observe(self, pose: Pose2D) -> None:
        if self.value is not None:
            self.value.observe(pose)

    # ------------------------------------------------------------------ episode
    def seed(self, seed: int) -> None:
        self._seed = int(seed)
        self.planner.seed(seed)
        if self.value is not None:
            self.value.seed(seed)

    def carry_over(self, new_house: bool) -> None:
        """Before the core's reset in continuous mode: fuse what was seen since the last
        sub-goal choice (e.g. the target) into the graph that is kept."""
        if not new_house and self.graph is not None and self.core.steps_total is not None and self.core.recent:
            _, x, y, yaw = self.core.recent[-1]
            self.graph.update(self.planner.build_graph(), Pose2D(x, y, yaw), self.core.steps_total)

    def reset(self, context: AgentContext, new_house: bool) -> None:
        keep = not new_house and self.graph is not None
        self.fallback.reset(context, new_house)
        if self.value is not None:
            self.value.reset(context)
        self.reasoner.reset(context.target, self.prior, seed=self._seed)
        if keep:
            assert self.graph is not None
            self.planner.context = context
            self.graph.clear_arrivals()
        else:
            self.planner.reset(context)
            self.graph = TopoGraph(**self.graph_kwargs)
        self.goal_node = None
        self.goal_level1: int | None = None
        self.goal_is_ghost = False
        self.goal_score = -math.inf
        self.goal_omega: float | None = None
        self._looks: list[np.ndarray] = []
        #: look-arounds made this episode
        self.looks = 0
        self._picks: dict[str, float] = dict.fromkeys(PICK_COUNTS, 0.0)
        self._picked: set[int] = set()

    # ------------------------------------------------------------------ choosing
    def _goal_point(self, node_id: int, pose: Pose2D) -> np.ndarray:
        assert self.graph is not None
        nd = self.graph.node(node_id)
        if nd.type in (NodeType.OBJECT, NodeType.CLIQUE):
            clique_id = nd.parent if nd.type is NodeType.OBJECT else nd.id
            if clique_id in self.graph:
                view = self.planner.next_best_view(self.graph.as_clique(clique_id), pose)
                if view is not None:
                    return np.array([view.x, view.y], dtype=np.float64)
        return np.asarray(nd.position, dtype=np.float64)[:2].copy()

    def _settle_goal(self, pose: Pose2D) -> None:
        """Count the outcome of the node being left: an arrival or a failure; a promising
        place reached gets a look-around (``look_value``)."""
        assert self.graph is not None
        if self.goal_node is None:
            return
        st = self.core.controller.status
        goal = self.core.goal
        near = goal is not None and float(np.linalg.norm(goal - pose.xy)) <= self.look_reach_m
        if st is ControlStatus.REACHED or (self.goal_node not in self.graph and near):
            if self.goal_node in self.graph:
                self.graph.mark_arrival(self.goal_node)
            self._maybe_look_around(pose)
        elif st is ControlStatus.FAILED and self.goal_node in self.graph:
            self.graph.mark_failure(self.goal_node)

    def _revisit(self, pose: Pose2D) -> Any:
        """With no frontier left (continuous mode: the house was mapped in earlier episodes; or a
        target not detected on the first pass), let the reasoner pick among ``revisit_types``
        (places not reached in this episode, by value): its decision, ``None`` when there is none."""
        if not self.revisit_types:
            return None
        return self.reasoner.select(self.graph, pose.xy, candidate_types=self.revisit_types,
                                    distance_fn=self._map_distances if self.geodesic else None)

    def _maybe_look_around(self, pose: Pose2D) -> None:
        if self.look_value is None or self.goal_omega is None or self.goal_omega < self.look_value:
            return
        if any(float(np.linalg.norm(pose.xy - p)) < self.look_radius_m for p in self._looks):
            return
        self._looks.append(pose.xy.copy())
        self.core.turns_left = max(self.core.turns_left, self.look_turns)
        self.looks += 1

    def choose(self, pose: Pose2D, dist: np.ndarray | None = None) -> tuple[np.ndarray | None, float]:
        """Planner → topological graph → reasoner (the class docstring)."""
        assert self.graph is not None
        core = self.core
        prev = self._current_goal()
        self._settle_goal(pose)
        fresh = self.geodesic or self.ghost_source == "frontier"
        if fresh:  # searched only as far as the frontiers, ghosts and nodes read need
            core.dist = core.distance_field(pose)
        local = self.planner.build_graph()
        if self.ghost_source == "frontier":
            local.ghosts = self._frontier_ghosts(local.vertices, pose)
        self.graph.update(local, pose, core.steps_total)
        if self.ghost_source == "frontier":
            self._drop_stale_ghosts(local.ghosts)
            if self.value is not None:
                self._value_ghosts()
        dist_fn = self._map_distances if self.geodesic else None
        follow = self._follow(prev) if prev is not None else None
        dec = self.reasoner.select(self.graph, pose.xy, candidate_types=self.subgoal_types, distance_fn=dist_fn)
        if follow is not None and (dec is None or dec.level1 != follow):  # commit=frontier: keep it?
            cur = self.reasoner.score(self.graph, follow, pose.xy, distance_fn=dist_fn)
            if cur is not None and (dec is None or not np.isfinite(dec.score) or dec.score < cur + self.switch_margin):
                dec = Decision(follow, follow, cur)
        if dec is None:  # no sub-goal in the graph: the frontier choice, else a place to revisit
            self._picks["fallbacks"] += 1
            point, cost = self.fallback.choose(pose, core.dist if fresh else None)
            dec = self._revisit(pose) if point is None else None
            if dec is None:
                self.goal_node = None
                return point, cost
        node = int(dec.node)
        score = float(dec.score) if np.isfinite(dec.score) else 0.0
        point = self._goal_point(node, pose)
        if core.blacklisted(point):
            self.graph.mark_failure(node)
            self.goal_node = None
            return self.fallback.choose(pose)
        keep = (self.commit == "reached" and core.goal is not None and self.goal_node is not None
                and self.goal_node in self.graph and node != self.goal_node
                and core.controller.status is ControlStatus.RUNNING
                and score <= self.goal_score + self.switch_margin)
        if keep:
            assert core.goal is not None
            core.frontier_goals = [core.goal]
            return core.goal, -self.goal_score
        going = (self.goal_level1 == int(dec.level1) and core.goal is not None
                 and core.controller.status is ControlStatus.RUNNING)  # the same sub-goal chosen again
        if not going and (follow is None or int(dec.level1) != follow):  # a continued sub-goal is no new pick
            self._count_pick(dec)
        self.goal_node, self.goal_score = node, score
        self.goal_level1 = int(dec.level1)
        self.goal_is_ghost = self.graph.node(self.goal_level1).type is NodeType.BLACK_GHOST
        if not self.graph.valued and self.prior is not None:  # a reasoner that never reads ω (random)
            self.graph.refresh_values(self.prior, core.target)
        self.goal_omega = self.graph.omega(node) if self.graph.valued else None
        core.frontier_goals = [point]
        return point, -score

    def _count_pick(self, dec: Decision) -> None:
        """One new sub-goal for :meth:`episode_metrics`: its level-1 type, whether it turns back
        (outside the current vertex's subtree), the arrivals it had, whether it was picked before."""
        assert self.graph is not None
        nd = self.graph.node(int(dec.level1))
        p = self._picks
        p["decisions"] += 1
        p[f"picks_{nd.type.value}"] = p.get(f"picks_{nd.type.value}", 0.0) + 1
        p["backtracks"] += bool(dec.backtrack)
        p["picked_arrivals"] += nd.n
        p["repicks"] += nd.id in self._picked
        self._picked.add(nd.id)

    def episode_metrics(self) -> dict[str, float]:
        """The reasoner's branch statistics of the episode (docs/reasoner.md, "What the bonus
        does"): ``decisions`` (new sub-goals the reasoner chose; a goal kept by the hysteresis is
        none), ``picks_<type>`` of them by level-1 node type, ``backtracks`` (outside the subtree
        of the agent's current vertex), ``repicks`` (a level-1 node picked again after another),
        ``picked_arrivals`` (the arrivals ``n_i`` the picked nodes had, summed), ``fallbacks``
        (no node left: the frontier choice or a revisit), ``looks``; and the tree's arrival
        counts at the end: ``vertices``, ``vertex_arrivals`` (their ``n_i`` summed),
        ``revisited_vertices`` (``n_i`` ≥ 2), ``max_vertex_arrivals``."""
        out = dict(getattr(self, "_picks", dict.fromkeys(PICK_COUNTS, 0.0)))
        out["looks"] = float(self.looks)
        n = [nd.n for nd in self.graph if nd.type is NodeType.VERTEX] if self.graph is not None else []
        out["vertices"] = float(len(n))
        out["vertex_arrivals"] = float(sum(n))
        out["revisited_vertices"] = float(sum(1 for k in n if k >= 2))
        out["max_vertex_arrivals"] = float(max(n, default=0))
        return out

    def _current_goal(self) -> tuple[int, bool, np.ndarray] | None:
        """``commit=frontier``: the sub-goal being driven to (level-1 node, whether it is a black
        ghost, goal point), ``None`` when there is none or it is not the graph's."""
        core = self.core
        if (self.commit != "frontier" or self.goal_level1 is None or core.goal is None
                or core.goal_kind != "frontier" or core.controller.status is not ControlStatus.RUNNING):
            return None
        return self.goal_level1, self.goal_is_ghost, core.goal.copy()

    def _follow(self, prev: tuple[int, bool, np.ndarray]) -> int | None:
        """The node that continues the previous sub-goal in the updated graph: for a black ghost the
        ghost nearest its goal point within ``follow_radius_m`` (``None``: its frontier was seen);
        otherwise the node itself while it is in the graph."""
        assert self.graph is not None
        node, ghost, point = prev
        if not ghost:
            return node if node in self.graph else None
        best, best_d = None, self.follow_radius_m
        for gid in self.graph.ids(NodeType.BLACK_GHOST):
            d = float(np.linalg.norm(np.asarray(self.graph.node(gid).position, dtype=np.float64)[:2] - point))
            if d <= best_d:
                best, best_d = gid, d
        return best

    def _frontier_ghosts(self, vertices: np.ndarray, pose: Pose2D) -> list[Ghost]:
        """Black ghosts from the occupancy grid's frontier clusters (see ``ghosts``)."""
        self._ghost_extra = {}
        V = np.asarray(vertices, dtype=np.float64).reshape(-1, 2)
        out: list[Ghost] = []
        self._frontiers = self.core.frontier_points(pose, self.core.dist)
        for f in self._frontiers:
            v = int(np.argmin(np.sum((V - f.point) ** 2, axis=1))) if len(V) else -1
            out.append(Ghost(position=np.asarray(f.point, dtype=np.float64), vertex=v))
            if self.ghost_cost == "frontier":  # the frontier baseline's cost J, less the path length
                self._ghost_extra[position_key(f.point)] = self.fallback.cost(pose, f) - f.distance_m
        return out

    def _value_ghosts(self) -> None:
        """With a value: each black ghost's ω is the :math:`P_f` of the frontier cluster it stands at
        (after :meth:`_drop_stale_ghosts` every ghost is at one), from the agent's value (``value=``),
        through the graph's values layer (:meth:`revolt.topograph.NodeValues.value_frontiers`)."""
        assert self.graph is not None and self.value is not None
        xy = np.array([f.point for f in self._frontiers], dtype=np.float64).reshape(-1, 2)
        dirs = np.array([f.direction for f in self._frontiers], dtype=np.float64).reshape(-1, 2)
        self.graph.values.value_frontiers(self.value, xy, dirs)

    def _drop_stale_ghosts(self, current: list[Ghost]) -> None:
        """Remove the black ghosts that are no longer at a frontier (the area was seen)."""
        assert self.graph is not None
        P = np.array([gh.position for gh in current]).reshape(-1, 2)
        for gid in self.graph.ids(NodeType.BLACK_GHOST):
            xy = self.graph.node(gid).position
            if not len(P) or float(np.min(np.sum((P - xy) ** 2, axis=1))) > 1e-12:
                self.graph.remove(gid, explored=False)

    def _map_distances(self, xy: np.ndarray) -> np.ndarray:
        """Path lengths (metres) from the robot to points ``(k, 2)`` on the occupancy grid of
        the last :meth:`NavigationCore.distances` (``inf`` where there is no path)."""
        dist, g = self.core.dist, self.core.grid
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
            out += np.array([self._ghost_extra.get(position_key(p), 0.0) for p in np.asarray(xy).reshape(-1, 2)])
        return out

    def goal_still_valid(self) -> bool:
        if self.goal_node is None:
            return self.fallback.goal_still_valid()
        return self.graph is not None and self.goal_node in self.graph

    def goal_cost_now(self) -> float:
        if self.goal_node is None:
            return self.fallback.goal_cost_now()
        return -self.goal_score

    def debug_state(self, out: dict[str, Any]) -> dict[str, Any]:
        """The topological graph in the overlay format of ``docs/evaluation.md`` (episode frame):
        nodes by type (grey ghosts left out: they are edges), tree edges, the chosen sub-goal."""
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
        if self.core.goal is not None:
            graph["subgoal"] = [float(self.core.goal[0]), float(self.core.goal[1])]
        out["graph"] = graph
        out["goal_node"] = self.goal_node
        return out
