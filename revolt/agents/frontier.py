"""The Frontier baseline: distance-weighted frontier exploration with its own sensors only.

A classical geometric ObjectNav agent (Yamauchi's frontier exploration, with the
distance-weighted frontier choice of the geometry-only explorers that rival learned methods
on HM3D). It uses depth + GPS/compass + the detector, nothing else:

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
   reach is black-listed (``blacklist_radius_m``) for the episode.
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

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from skimage.graph import MCP_Geometric

import revolt.controllers  # noqa: F401  (registers the built-in controllers this agent builds)
import revolt.detectors  # noqa: F401  (registers the built-in detectors)
from revolt.core import Agent, ControlStatus
from revolt.planners.grid import GridPlanner
from revolt.registries import AGENTS, CONTROLLERS, DETECTORS, PLANNERS
from revolt.types import Action, AgentContext, Detection, Observations, Pose2D


@dataclass
class SeenObject:
    """An object remembered from detections (episode frame).

    Args:
        category: detected category.
        nearest: ``(2,)`` its depth point nearest to the robot at the last sighting, metres.
        position: ``(2,)`` running mean of its detected centres, metres.
        instance_id: the detector's instance id (-1 if unknown).
        count: frames it was detected in.
        score: best detection score.
        last_step: step of the last sighting.
    """

    category: str
    nearest: np.ndarray
    position: np.ndarray
    instance_id: int = -1
    count: int = 1
    score: float = 1.0
    last_step: int = 0
    failures: int = 0
    retry_step: int = 0


def _build(registry: Any, cfg: dict[str, Any] | None, kind: str, **defaults: Any) -> Any:
    if not cfg:
        raise ValueError(f"agent frontier: needs a {kind} config (config group {kind})")
    return registry.build(cfg, **defaults)


@AGENTS.register("frontier")
class FrontierAgent(Agent):
    """Distance-weighted frontier exploration (see the module docstring).

    Args:
        detector: detector config (``detector`` group); its seed becomes the agent's.
        planner: the ``grid`` planner's config if ``planner.type`` is ``grid``; any other
            planner is ignored and a ``grid`` planner with the ``grid`` keys is built.
        controller: controller config (``astar``, or ``oracle`` for an ablation).
        grid: keyword arguments of the grid planner used when ``planner`` is not ``grid``.
        initial_turns: turns in place at the start of an episode (12 × 30° = a full turn).
        replan_steps: re-choose the frontier every this many steps.
        min_frontier_cells: frontier clusters with fewer cells are ignored.
        size_weight: :math:`\\lambda`, metres of distance one metre of frontier is worth.
        size_cap_m: :math:`\\ell_{max}`, metres.
        switch_margin_m: a new frontier must be this much cheaper to replace the current one, metres.
        goal_tolerance_m: a frontier goal is reached within this, metres.
        blacklist_radius_m: frontier goals within this of a failed one are skipped, metres.
        min_score: detections of the target below this score are ignored.
        min_detections: frames a target must be seen in before the robot goes for it.
        stop_distance_m: STOP within this floor distance of the target's nearest point, metres.
        give_up_distance_m: STOP here if the controller cannot get closer, metres.
        max_target_failures: a target the robot failed to reach this often is dropped; after each
            failure it explores for ``retry_after_steps`` × failures steps before trying again.
        retry_after_steps: see ``max_target_failures``.
        watch_steps: no net motion (≤ 0.2 m) over this many steps — dithering turns or forward
            steps into an unseen obstacle — triggers a recovery: turn to the longest free run
            of the robot's own map and step forward twice; the goal is black-listed.
        unknown_cost: path cost factor of unknown cells in the frontier distances (free = 1).
        turn_weight_m: :math:`\\mu`, metres of cost of a frontier straight behind the robot.
        target_patience_steps: STOP within ``give_up_distance_m`` of the target once the distance
            has not shrunk (by 5 cm) for this many steps.
        seed: the agent's seed (also the detector's noise seed).
    """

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
        switch_margin_m: float = 1.0,
        goal_tolerance_m: float = 0.3,
        blacklist_radius_m: float = 0.5,
        min_score: float = 0.5,
        min_detections: int = 1,
        stop_distance_m: float = 0.8,
        give_up_distance_m: float = 0.95,
        max_target_failures: int = 4,
        retry_after_steps: int = 20,
        watch_steps: int = 10,
        unknown_cost: float = 1.5,
        target_patience_steps: int = 6,
        turn_weight_m: float = 1.0,
        seed: int = 0,
        **unused: Any,
    ) -> None:
        self.seed_value = int(seed)
        det_cfg = dict(detector or {})
        if det_cfg:
            det_cfg["seed"] = self.seed_value
        self.detector = _build(DETECTORS, det_cfg, "detector")
        if planner and planner.get("type") == "grid":
            self.planner = PLANNERS.build(planner)
        else:
            self.planner = GridPlanner(**dict(grid or {}))
        self.controller = _build(CONTROLLERS, controller, "controller")
        if int(initial_turns) < 0 or int(replan_steps) < 1:
            raise ValueError(f"agent frontier: initial_turns must be >= 0 and replan_steps >= 1, "
                             f"got {initial_turns!r}, {replan_steps!r}")
        if not 0 < float(stop_distance_m) <= float(give_up_distance_m):
            raise ValueError(f"agent frontier: need 0 < stop_distance_m <= give_up_distance_m, "
                             f"got {stop_distance_m!r}, {give_up_distance_m!r}")
        self.initial_turns = int(initial_turns)
        self.replan_steps = int(replan_steps)
        self.min_frontier_cells = int(min_frontier_cells)
        self.size_weight = float(size_weight)
        self.size_cap_m = float(size_cap_m)
        self.switch_margin_m = float(switch_margin_m)
        self.goal_tolerance_m = float(goal_tolerance_m)
        self.blacklist_radius_m = float(blacklist_radius_m)
        self.min_score = float(min_score)
        self.min_detections = int(min_detections)
        self.stop_distance_m = float(stop_distance_m)
        self.give_up_distance_m = float(give_up_distance_m)
        self.max_target_failures = int(max_target_failures)
        self.retry_after_steps = int(retry_after_steps)
        self.watch_steps = max(int(watch_steps), 3)
        if not float(unknown_cost) >= 1.0:
            raise ValueError(f"agent frontier: unknown_cost must be >= 1, got {unknown_cost!r}")
        self.unknown_cost = float(unknown_cost)
        self.target_patience_steps = int(target_patience_steps)
        self.turn_weight_m = float(turn_weight_m)
        self._target_best, self._target_since = math.inf, 0
        self.objects: list[SeenObject] = []
        self.context: AgentContext | None = None

    # -- episode ------------------------------------------------------------------------------
    def seed(self, seed: int) -> None:
        """Reseed (the runner calls it before every episode). The agent itself is
        deterministic; the seed reaches the detector's noise."""
        if hasattr(self.detector, "seed") and not callable(getattr(self.detector, "seed")):
            self.detector.seed = int(seed)

    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        self.context = context
        self.target = context.target
        self.detector.reset(context)
        self.controller.reset(context)
        if new_house or not hasattr(self, "_steps_total"):
            self.planner.reset(context)
            self.objects = []
            self._steps_total = 0
        else:  # continuous mode: keep the map and the objects; a new planner context only
            self.planner.context = context
        for o in self.objects:
            o.failures, o.retry_step = 0, 0
        self.radius_m = float(context.agent_radius_m)
        self.turn_dir = int(Action.TURN_LEFT)
        self.turns_left = self.initial_turns
        self.steps = 0
        self.goal: np.ndarray | None = None
        self.goal_kind = "none"  # "frontier" | "target" | "none"
        self.goal_cost = math.inf
        self.goal_object: SeenObject | None = None
        self.blacklist: list[np.ndarray] = []
        self.frontier_goals: list[np.ndarray] = []
        self._since_choice = 0
        self._dist: np.ndarray | None = None
        self._recent: list[tuple[int, float, float, float]] = []  # (action, x, y, yaw) of the last steps
        self._queue: list[int] = []  # recovery actions
        self._blocked: list[tuple[float, float, float]] = []  # (x, y, yaw) where a step did not move
        self.recoveries = 0

    # -- perception -----------------------------------------------------------------------------
    def _remember(self, dets: list[Detection], pose: Pose2D) -> list[SeenObject]:
        """Fuse this frame's detections into :attr:`objects`; return those seen now."""
        now = []
        for d in dets:
            if d.nearest is None or d.position is None:
                continue
            near = pose.to_parent(np.asarray(d.nearest, dtype=np.float64)[:2])
            cen = pose.to_parent(np.asarray(d.position, dtype=np.float64)[:2])
            match = None
            for o in self.objects:
                if d.instance_id >= 0 and o.instance_id == d.instance_id:
                    match = o
                    break
                if d.instance_id < 0 and o.instance_id < 0 and o.category == d.category and \
                        np.linalg.norm(o.position - cen) < 0.75:
                    match = o
                    break
            if match is None:
                match = SeenObject(d.category, near, cen, int(d.instance_id), 0, float(d.score), self._steps_total)
                self.objects.append(match)
            match.nearest = near
            match.position = (match.position * match.count + cen) / (match.count + 1)
            match.count += 1
            match.score = max(match.score, float(d.score))
            match.last_step = self._steps_total
            now.append(match)
        return now

    def _target_failed(self, o: SeenObject) -> None:
        o.failures += 1
        o.retry_step = self.steps + self.retry_after_steps * o.failures

    def _targets(self) -> list[SeenObject]:
        return [o for o in self.objects if o.category == self.target and o.score >= self.min_score
                and o.count >= self.min_detections and o.failures < self.max_target_failures
                and self.steps >= o.retry_step]

    # -- frontier choice --------------------------------------------------------------------------
    def _distances(self, pose: Pose2D) -> np.ndarray:
        """Path distance (metres) from the robot to every cell: free cells cost 1 per metre,
        unknown ones ``unknown_cost`` (the map from depth is sparse: free space is only what the
        rays reached, so paths may cross unseen floor), cells closer than the radius to an
        obstacle are impassable (less one cell: obstacles in a map from depth come out about a
        cell too thick)."""
        g = self.planner.grid
        s = g.world_to_cell(pose.xy)
        out = np.full(g.shape, np.inf)
        if not g.in_grid(s):
            return out
        # only the bounding box of the mapped cells (and the robot), plus a margin, is searched:
        # frontiers lie next to mapped cells, and the rest of the grid is unknown
        unknown = g.unknown
        rows, cols = np.nonzero(~unknown)
        m = int(math.ceil(self.search_margin_m / g.resolution_m))
        r0 = max(min(int(rows.min()) if len(rows) else s[0], s[0]) - m, 0)
        r1 = min(max(int(rows.max()) if len(rows) else s[0], s[0]) + m + 1, g.shape[0])
        c0 = max(min(int(cols.min()) if len(cols) else s[1], s[1]) - m, 0)
        c1 = min(max(int(cols.max()) if len(cols) else s[1], s[1]) + m + 1, g.shape[1])
        trav = g.traversable(max(self.radius_m - g.resolution_m, 0.0), unknown_ok=True)[r0:r1, c0:c1]
        cost = np.where(trav, 1.0, np.inf)
        cost[trav & unknown[r0:r1, c0:c1]] = self.unknown_cost
        cost[s[0] - r0, s[1] - c0] = 1.0
        mcp = MCP_Geometric(cost, fully_connected=True)
        cum, _ = mcp.find_costs([(int(s[0] - r0), int(s[1] - c0))])
        out[r0:r1, c0:c1] = cum * g.resolution_m
        return out

    #: path distances are searched over the mapped area's bounding box plus this, metres
    search_margin_m = 1.5

    def _blacklisted(self, xy: np.ndarray) -> bool:
        return any(np.linalg.norm(xy - b) < self.blacklist_radius_m for b in self.blacklist)

    def _frontier_points(self, pose: Pose2D, dist: np.ndarray | None = None) -> list[tuple[np.ndarray, float, float]]:
        """``(point, path distance, length_m)`` of every reachable, not black-listed frontier
        cluster; the point is its cell nearest by path. The path distances (``dist``, or
        :meth:`_distances` when there are frontiers) are kept in ``self._dist``."""
        g = self.planner.grid
        frontiers = g.frontiers(self.min_frontier_cells, radius_m=max(self.radius_m - g.resolution_m, 0.0))
        if not frontiers:
            return []
        if dist is None:
            dist = self._distances(pose)
        self._dist = dist
        out = []
        for f in frontiers:
            rc = g.world_to_cell(f.cells)
            ok = g.in_grid(rc)
            if not ok.any():
                continue
            d = dist[rc[ok, 0], rc[ok, 1]]
            if not np.isfinite(d).any():
                continue
            i = int(np.argmin(d))
            point = f.cells[ok][i]
            if not self._blacklisted(point):
                out.append((point, float(d[i]), f.size * g.resolution_m))
        return out

    def _frontier_cost(self, pose: Pose2D, point: np.ndarray, d: float, length_m: float) -> float:
        """The cost ``J`` of a frontier at ``point``, ``d`` metres away by path (module docstring)."""
        bearing = math.atan2(point[1] - pose.y, point[0] - pose.x)
        turn = abs(math.remainder(bearing - pose.yaw, 2 * math.pi))
        return d - self.size_weight * min(length_m, self.size_cap_m) + self.turn_weight_m * turn / math.pi

    def _choose_frontier(self, pose: Pose2D, dist: np.ndarray | None = None) -> tuple[np.ndarray | None, float]:
        """``(goal point, cost J)`` of the best frontier, or ``(None, inf)`` (``dist``: this
        step's path distances if already computed)."""
        points = self._frontier_points(pose, dist)
        self.frontier_goals = [p for p, _, _ in points]
        best, best_j = None, math.inf
        for point, d, length in points:
            j = self._frontier_cost(pose, point, d, length)
            if j < best_j:
                best, best_j = point, j
        return best, best_j

    def _current_goal_still_frontier(self) -> bool:
        return self.goal is not None and any(np.linalg.norm(self.goal - p) < 0.3 for p in self.frontier_goals)

    # -- acting ------------------------------------------------------------------------------------
    def _perceive(self, obs: Observations, pose: Pose2D) -> list[Detection]:
        """Integrate the frame into the map and detect objects (subclasses sense more)."""
        self.planner.integrate(obs, pose, 0.0)
        return self.detector.detect(obs, 0.0)

    def act(self, obs: Observations) -> int:
        pose = Pose2D.from_gps_compass(obs)
        seen = self._remember(self._perceive(obs, pose), pose)
        self.steps += 1
        self._steps_total += 1
        bumped = self._check_bump(pose)
        if bumped and self._queue:  # a recovery step hit something too: plan the recovery again
            self._queue = []
            action = self._recover(pose)
        elif self._queue and not self._target_close(pose, seen):
            action = self._queue.pop(0)
        else:
            self._queue = []
            action = int(self._decide(obs, pose, seen))
            if action != int(Action.STOP) and self._stuck(pose, action):
                near = self.goal_kind == "target" and self.goal_object is not None and \
                    float(np.linalg.norm(self.goal_object.nearest - pose.xy)) <= self.give_up_distance_m
                action = int(Action.STOP) if near else self._recover(pose)
        self._recent.append((action, pose.x, pose.y, pose.yaw))
        del self._recent[: -self.watch_steps]
        return int(action)

    # -- watchdog ----------------------------------------------------------------------------
    def _check_bump(self, pose: Pose2D) -> bool:
        """Whether the last forward step did not move (an obstacle the depth camera cannot see:
        below its field of view or closer than its minimum range); the heading is remembered as
        blocked at that spot (the map is left alone: a mark there, inflated by the radius, would
        close the narrow passage the robot grazed)."""
        if not self._recent or self._recent[-1][0] != int(Action.MOVE_FORWARD):
            return False
        _, x, y, yaw = self._recent[-1]
        if math.hypot(pose.x - x, pose.y - y) >= 0.05:
            return False
        self._blocked.append((pose.x, pose.y, pose.yaw))
        return True

    def _heading_blocked(self, pose: Pose2D, yaw: float) -> bool:
        return any(math.hypot(pose.x - bx, pose.y - by) < 0.1 and abs(math.remainder(yaw - byaw, 2 * math.pi)) < 0.26
                   for bx, by, byaw in self._blocked)

    def _target_close(self, pose: Pose2D, seen: list[SeenObject]) -> bool:
        return any(o.category == self.target and np.linalg.norm(o.nearest - pose.xy) <= self.stop_distance_m
                   for o in seen)

    def _stuck(self, pose: Pose2D, action: int) -> bool:
        """No net progress over the last ``watch_steps`` steps while not turning round on
        purpose: turns that cancel out (left/right dithering) or forward steps that do not move
        (collisions the controller keeps repeating)."""
        rec = self._recent[-(self.watch_steps - 1):] + [(action, pose.x, pose.y, pose.yaw)]
        if len(rec) < self.watch_steps or self.turns_left > 0:
            return False
        moved = math.hypot(rec[-1][1] - rec[0][1], rec[-1][2] - rec[0][2])
        if moved > 0.2:
            return False
        turns = [a for a, *_ in rec if a in (int(Action.TURN_LEFT), int(Action.TURN_RIGHT))]
        net = sum(1 if a == int(Action.TURN_LEFT) else -1 for a in turns)
        dithering = len(turns) >= self.watch_steps - 2 and abs(net) <= 2
        bumping = len(turns) < len(rec) - 1  # mostly forward steps, yet it did not move
        return dithering or bumping

    def _recover(self, pose: Pose2D) -> int:
        """Turn to the heading with the longest free run in the robot's own map, step forward
        twice; black-list the goal that led here."""
        self.recoveries += 1
        if self.goal is not None and self.goal_kind == "frontier":
            self.blacklist.append(self.goal.copy())
        if self.goal_kind == "target" and self.goal_object is not None:
            self._target_failed(self.goal_object)
        self.goal_kind, self.goal, self.goal_object = "none", None, None
        self._since_choice = self.replan_steps
        g = self.planner.grid
        trav = g.traversable(self.radius_m, unknown_ok=True)
        n_turn = max(int(round(2 * math.pi / math.radians(self.context.action_spec.turn_deg))), 1)
        step = math.radians(self.context.action_spec.turn_deg)
        best_k, best_run = 0, -math.inf
        for k in range(n_turn):
            yaw = pose.yaw + k * step
            if self._heading_blocked(pose, yaw):
                continue
            run = 0.0
            for d in np.arange(g.resolution_m, 2.0, g.resolution_m):
                rc = g.world_to_cell(pose.xy + d * np.array([math.cos(yaw), math.sin(yaw)]))
                if not g.in_grid(rc) or not trav[rc[0], rc[1]]:
                    break
                run = float(d)
            # prefer turning away from where it was heading (k = 0 just failed)
            score = run - (0.5 if k == 0 else 0.0)
            if score > best_run:
                best_k, best_run = k, score
        turns = best_k if best_k <= n_turn // 2 else best_k - n_turn
        act = int(Action.TURN_LEFT) if turns > 0 else int(Action.TURN_RIGHT)
        self._queue = [act] * abs(turns) + [int(Action.MOVE_FORWARD)] * 2
        self._recent = []
        return self._queue.pop(0)

    def _decide(self, obs: Observations, pose: Pose2D, seen: list[SeenObject]) -> int:
        targets = self._targets()
        if targets:
            tgt = min(targets, key=lambda o: float(np.linalg.norm(o.nearest - pose.xy)))
            d = float(np.linalg.norm(tgt.nearest - pose.xy))
            in_view = any(o is tgt for o in seen)
            # out of view only because it is too close to see: seen in the last few steps of
            # *this* episode (a target remembered from an earlier episode of the house may lie
            # behind a wall: only a fresh sighting counts)
            fresh = self._steps_total - tgt.last_step <= 10 and self._steps_total - tgt.last_step < self.steps
            if d <= self.stop_distance_m and (in_view or (fresh and d <= self.stop_distance_m - 0.15)):
                return int(Action.STOP)
            self.turns_left = 0
            if self.goal_kind != "target" or self.goal_object is not tgt:
                self.goal_kind, self.goal_object = "target", tgt
                self._target_best, self._target_since = math.inf, 0
            if d < self._target_best - 0.05:
                self._target_best, self._target_since = d, 0
            else:
                self._target_since += 1
            this_episode = self._steps_total - tgt.last_step < self.steps  # seen since this reset
            if this_episode and d <= self.give_up_distance_m and self._target_since >= self.target_patience_steps:
                return int(Action.STOP)  # as close as it gets (the object stands on or behind furniture)
            self.goal = tgt.nearest.copy()
            a = self.controller.act(obs, pose, self.goal, self.stop_distance_m)
            st = self.controller.status
            if st == ControlStatus.REACHED and not (in_view or this_episode):
                tgt.failures += 1  # reached a remembered point without seeing the object: not it
                self.goal_kind, self.goal_object, self.goal = "none", None, None
                return self._explore(obs, pose)
            if st == ControlStatus.REACHED or (st == ControlStatus.FAILED and this_episode and d <= self.give_up_distance_m):
                return int(Action.STOP)
            if st == ControlStatus.FAILED:
                self._target_failed(tgt)
                self.goal_kind, self.goal_object, self.goal = "none", None, None
                return self._explore(obs, pose)
            return int(a)
        if self.turns_left > 0:
            self.turns_left -= 1
            if hasattr(self.controller, "observe"):  # keep the controller's local map in step
                self.controller.observe(obs, pose)
            return self.turn_dir
        return self._explore(obs, pose)

    def _explore(self, obs: Observations, pose: Pose2D) -> int:
        self._since_choice += 1
        need = (self.goal_kind != "frontier" or self.goal is None or self._since_choice >= self.replan_steps)
        if need:
            self._since_choice = 0
            point, cost = self._choose_frontier(pose)
            keep = self.goal_kind == "frontier" and self._current_goal_still_frontier()
            if keep and self._dist is not None:
                cur_j = self._goal_cost_now()
                if point is None or cost > cur_j - self.switch_margin_m:
                    point, cost = self.goal, cur_j
            if point is None:
                if self.blacklist:  # everything left was black-listed: try them once more
                    self.blacklist = []
                    point, cost = self._choose_frontier(pose)
                if point is None:
                    return int(Action.STOP)  # explored everything reachable; the target is not here
            self.goal, self.goal_cost, self.goal_kind = np.asarray(point, dtype=np.float64), cost, "frontier"
        a = self.controller.act(obs, pose, self.goal, self.goal_tolerance_m)
        st = self.controller.status
        if st != ControlStatus.RUNNING:
            if st == ControlStatus.FAILED:
                self.blacklist.append(self.goal.copy())
            self.goal_kind, self.goal = "none", None
            self._since_choice = self.replan_steps
            point, cost = self._choose_frontier(pose)
            if point is None:
                return int(Action.STOP) if not self.blacklist else int(self.turn_dir)
            self.goal, self.goal_cost, self.goal_kind = np.asarray(point, dtype=np.float64), cost, "frontier"
            self._since_choice = 0
            a = self.controller.act(obs, pose, self.goal, self.goal_tolerance_m)
            if self.controller.status != ControlStatus.RUNNING:
                self.blacklist.append(self.goal.copy())
                return int(self.turn_dir)
        return int(a)

    def _goal_cost_now(self) -> float:
        g = self.planner.grid
        rc = g.world_to_cell(self.goal)
        if self._dist is None or not g.in_grid(rc):
            return math.inf
        return float(self._dist[rc[0], rc[1]])

    def debug_state(self) -> dict[str, Any]:
        """The frontier goals, the remembered target objects and the current goal, in the
        ``graph`` format of ``docs/evaluation.md`` (episode frame)."""
        nodes = [{"xy": [float(p[0]), float(p[1])], "type": "ghost"} for p in self.frontier_goals]
        nodes += [{"xy": [float(o.nearest[0]), float(o.nearest[1])], "type": "object", "label": o.category}
                  for o in self.objects if o.category == getattr(self, "target", None)]
        out: dict[str, Any] = {"graph": {"nodes": nodes, "edges": []}, "goal_kind": getattr(self, "goal_kind", "none")}
        if getattr(self, "goal", None) is not None:
            out["graph"]["subgoal"] = [float(self.goal[0]), float(self.goal[1])]
        return out
