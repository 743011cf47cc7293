"""The navigation core every map-based agent shares, and the exploration-strategy interface.

:class:`NavigationCore` is what ``agent=frontier``, ``agent=revolt`` and the ceiling agents
have in common (docs/agents.md):

* **sensing**: a sanitised frame (non-finite depth pixels become 0, i.e. invalid) and the
  episode-frame pose from GPS + compass (a non-finite reading keeps the last valid pose);
* **mapping**: every frame goes into the ``grid`` planner's occupancy grid
  (:class:`revolt.planners.grid.OccupancyGrid`, episode frame); path distances and frontier
  clusters come from it;
* **target memory**: detections are fused into object hypotheses with a posterior P(real) by the
  ``tracks`` collaborator (:class:`revolt.agents.tracks.TargetTracks`); once a hypothesis of the
  target category (score ≥ ``min_score``, seen in at least ``min_detections`` frames, not
  rejected) is known the robot drives to it and, within ``stop_distance_m`` of it (or, when it
  gets no closer, within ``give_up_distance_m``), **verifies before STOP**: it stops only when
  the posterior is above the tracks' ``stop_threshold``; otherwise it looks again from another
  viewpoint, and rejects the hypothesis for good when the posterior stays low;
* **look-around**: ``initial_turns`` turns in place at the start of an episode (and whenever a
  strategy asks for more, :attr:`NavigationCore.turns_left`);
* **stuck watchdog**: no net motion over ``watch_steps`` steps triggers a recovery manoeuvre;
* **controller**: the ``controller`` component turns a goal point into actions.

*Where to explore next* is the :class:`ExplorationStrategy`'s: the core asks it for a goal
point whenever one is due (every ``replan_steps`` steps, or when the controller reached or
failed the current one). The strategies are in :mod:`revolt.agents.exploration`.
"""
from __future__ import annotations

import inspect
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from revolt.core import ControlStatus, Controller, Detector
from revolt.errors import ConfigError
from revolt.agents.tracks import TargetTracks, Track
from revolt.planners.grid import GridPlanner, OccupancyGrid
from revolt.types import Action, AgentContext, Detection, Observations, Pose2D


#: The core's remembered object: a target-track hypothesis (:class:`revolt.agents.tracks.Track`).
SeenObject = Track


@dataclass
class FrontierPoint:
    """A reachable frontier cluster, as the core hands it to the strategies.

    Args:
        point: ``(2,)`` the cluster's cell nearest to the robot by path (episode frame, metres).
        distance_m: path distance to ``point``, metres.
        length_m: the cluster's length (cells × cell size), metres.
        direction: ``(2,)`` unit vector from the free side into the unknown (or zeros).
    """

    point: np.ndarray
    distance_m: float
    length_m: float
    direction: np.ndarray


class ExplorationStrategy(ABC):
    """Where to explore next, for a :class:`NavigationCore`.

    The core calls :meth:`reset` at every episode, :meth:`choose` when a new exploration goal
    is due, :meth:`goal_still_valid` / :meth:`goal_cost_now` to decide whether the current goal
    is kept (it is, unless the new one is cheaper by the agent's ``switch_margin_m``), and
    :meth:`debug_state` for overlays. Costs are metres (lower is better).
    """

    core: "NavigationCore"
    #: ``True``: the core keeps its current goal while :meth:`goal_still_valid` and the new
    #: choice is not cheaper by ``switch_margin_m`` (costs in metres); ``False``: the strategy's
    #: :meth:`choose` applies its own hysteresis and the core takes what it returns.
    core_hysteresis: bool = True

    def bind(self, core: "NavigationCore") -> None:
        """Attach to the core whose map, goal and black-list this strategy reads."""
        self.core = core

    def seed(self, seed: int) -> None:
        """Reseed any random choice (default: nothing to seed)."""

    def reset(self, context: AgentContext, new_house: bool) -> None:
        """Start an episode (after the core's reset)."""

    def observe(self, pose: Pose2D) -> None:
        """This step's episode-frame pose (default: ignored)."""

    @abstractmethod
    def choose(self, pose: Pose2D, dist: np.ndarray | None = None) -> tuple[np.ndarray | None, float]:
        """``(goal point (2,), cost)`` of the next exploration goal (episode frame, metres), or
        ``(None, inf)`` when nothing is left. ``dist``: this step's path distances
        (:meth:`NavigationCore.distances`) if already computed."""

    @abstractmethod
    def goal_still_valid(self) -> bool:
        """Whether the core's current exploration goal is still worth going to."""

    @abstractmethod
    def goal_cost_now(self) -> float:
        """The current goal's cost now (compared with a new choice's)."""

    def debug_state(self, out: dict[str, Any]) -> dict[str, Any]:
        """Add the strategy's state to the core's :meth:`NavigationCore.debug_state`."""
        return out

    def episode_metrics(self) -> dict[str, float]:
        """The strategy's statistics of the episode (:meth:`revolt.core.Agent.episode_metrics`);
        default none."""
        return {}


class NavigationCore:
    """Target memory, approach and STOP, look-around, stuck watchdog and control (module
    docstring), on the occupancy grid of ``grid_planner``; exploration by ``strategy``.

    Args:
        detector: the built detector.
        controller: the built controller.
        grid_planner: the :class:`~revolt.planners.grid.GridPlanner` whose grid is the map.
        strategy: the exploration strategy (bound to this core).
        name: the agent's registered name (for error messages).
        initial_turns: turns in place at the start of an episode (12 × 30° = a full turn).
        replan_steps: ask the strategy for a new goal every this many steps.
        min_frontier_cells: frontier clusters with fewer cells are ignored.
        switch_margin_m: a new exploration goal must be this much cheaper (metres of cost) than
            the current one, while that is still valid, to replace it (no dithering).
        goal_tolerance_m: an exploration goal is reached within this, metres.
        blacklist_radius_m: goals within this of a failed one are skipped, metres.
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
        unknown_cost: path cost factor of unknown cells in the path distances (free = 1).
        target_patience_steps: STOP within ``give_up_distance_m`` of the target once the distance
            has not shrunk (by 5 cm) for this many steps.
        tracks: the :class:`~revolt.agents.tracks.TargetTracks` (hypotheses, posterior, verification).
    """

    #: path distances are searched over the mapped area's bounding box plus this, metres
    search_margin_m = 1.5

    def __init__(
        self,
        detector: Detector,
        controller: Controller,
        grid_planner: GridPlanner,
        strategy: ExplorationStrategy,
        *,
        name: str,
        initial_turns: int,
        replan_steps: int,
        min_frontier_cells: int,
        switch_margin_m: float,
        goal_tolerance_m: float,
        blacklist_radius_m: float,
        min_score: float,
        min_detections: int,
        stop_distance_m: float,
        give_up_distance_m: float,
        max_target_failures: int,
        retry_after_steps: int,
        watch_steps: int,
        unknown_cost: float,
        target_patience_steps: int,
        tracks: TargetTracks,
    ) -> None:
        self.name = name
        self.detector = detector
        self.controller = controller
        self.planner = grid_planner
        if int(initial_turns) < 0:
            raise ConfigError("must be >= 0", field="agent.initial_turns", value=initial_turns)
        if int(replan_steps) < 1:
            raise ConfigError("must be >= 1", field="agent.replan_steps", value=replan_steps)
        if not 0 < float(stop_distance_m) <= float(give_up_distance_m):
            raise ConfigError(f"need 0 < stop_distance_m <= give_up_distance_m (= {give_up_distance_m!r})",
                              field="agent.stop_distance_m", value=stop_distance_m)
        if not float(unknown_cost) >= 1.0:
            raise ConfigError("must be >= 1", field="agent.unknown_cost", value=unknown_cost)
        self.initial_turns = int(initial_turns)
        self.replan_steps = int(replan_steps)
        self.min_frontier_cells = int(min_frontier_cells)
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
        self.unknown_cost = float(unknown_cost)
        self.target_patience_steps = int(target_patience_steps)
        self._target_best, self._target_since = math.inf, 0
        self.tracks = tracks
        self._look: dict[str, Any] | None = None
        self.context: AgentContext | None = None
        self.steps_total: int | None = None
        self._rejected_before: set[int] = set()  # verification counters of the episode (episode_metrics)
        self._approach_steps: dict[int, int] = {}
        self._look_steps = 0
        self.last_pose: Pose2D | None = None
        self.goal: np.ndarray | None = None
        self.goal_kind = "none"
        self.frontier_goals: list[np.ndarray] = []
        self.strategy = strategy
        strategy.bind(self)

    @property
    def grid(self) -> OccupancyGrid:
        return self.planner.grid

    @property
    def objects(self) -> list[Track]:
        """The remembered objects: every hypothesis of the tracks, of every category."""
        return self.tracks.tracks

    @objects.setter
    def objects(self, value: list[Track]) -> None:
        self.tracks.tracks = list(value)

    # -- episode ------------------------------------------------------------------------------
    def seed(self, seed: int) -> None:
        """Reseed the detector's noise, the controller and the strategy."""
        self.detector.seed(int(seed))
        self.controller.seed(int(seed))
        self.strategy.seed(int(seed))

    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        self.context = context
        self.target = context.target
        self.detector.reset(context)
        self.controller.reset(context)
        fresh = new_house or self.steps_total is None
        self.tracks.reset(context.target, context.camera, fresh)
        if fresh:
            self.planner.reset(context)
            self.steps_total = 0
            self.last_pose = None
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
        self._look = None
        # verification's share of the episode (episode_metrics)
        self._rejected_before = {id(t) for t in self.objects if t.rejected}
        self._approach_steps = {}
        self._look_steps = 0
        self.blacklist: list[np.ndarray] = []
        self.frontier_goals: list[np.ndarray] = []
        self._since_choice = 0
        self.dist: Any = None  # the last path distances: an array or a GridPathField, indexed (rows, cols)
        self.recent: list[tuple[int, float, float, float]] = []  # (action, x, y, yaw) of the last steps
        self._queue: list[int] = []  # recovery actions
        self._blocked: list[tuple[float, float, float]] = []  # (x, y, yaw) where a step did not move
        self.recoveries = 0
        self.strategy.reset(context, new_house)

    # -- sensing and mapping ------------------------------------------------------------------
    def sense(self, obs: Observations) -> tuple[Observations, Pose2D]:
        """``(frame, pose)``: the frame with non-finite depth pixels set to 0 (invalid), and the
        episode-frame pose from GPS + compass; a non-finite reading keeps the last valid pose
        (the origin before the first one)."""
        depth = obs.get("depth")
        if depth is not None and not np.isfinite(depth).all():
            obs = dict(obs)
            obs["depth"] = np.where(np.isfinite(depth), depth, 0.0).astype(np.float32)
        gps, compass = obs.get("gps"), obs.get("compass")
        ok = (gps is not None and compass is not None and np.size(gps) >= 2 and np.size(compass) >= 1
              and np.isfinite(np.asarray(gps, dtype=np.float64).reshape(-1)[:2]).all()
              and np.isfinite(np.asarray(compass, dtype=np.float64).reshape(-1)[:1]).all())
        if ok:
            pose = Pose2D.from_gps_compass(obs)
        else:
            pose = self.last_pose if self.last_pose is not None else Pose2D(0.0, 0.0, 0.0)
            obs = dict(obs)
            obs["gps"] = np.array([pose.x, pose.y], dtype=np.float32)
            obs["compass"] = np.array([pose.yaw], dtype=np.float32)
        self.last_pose = pose
        return obs, pose

    def map(self, obs: Observations, pose: Pose2D) -> None:
        """Integrate the frame into the occupancy grid."""
        self.planner.integrate(obs, pose, (), 0.0)

    def detect(self, obs: Observations) -> list[Detection]:
        return self.detector.detect(obs, 0.0)

    def distances(self, pose: Pose2D, targets: np.ndarray | None = None,
                  groups: np.ndarray | None = None) -> np.ndarray:
        """Path distance (metres) from the robot to every cell of the grid
        (:meth:`OccupancyGrid.path_distances`): unknown cells cost ``unknown_cost``, cells
        closer than the radius (less one cell: obstacles in a map from depth come out about a
        cell too thick) to an obstacle are impassable. With ``targets`` (``(K, 2)`` cells) the
        search stops once they are settled and only they hold distances (the rest is ``inf``);
        with ``groups`` once each group's nearest cells are (:meth:`OccupancyGrid.path_distances`)."""
        g = self.grid
        return g.path_distances(pose.xy, max(self.radius_m - g.resolution_m, 0.0), self.unknown_cost,
                                self.search_margin_m, targets=targets, groups=groups)

    def distance_field(self, pose: Pose2D) -> Any:
        """:meth:`distances`' full field as a :class:`~revolt.planners.grid.GridPathField`: indexed
        like the array, searched only as far as it is read (the same values bit for bit)."""
        g = self.grid
        return g.path_field(pose.xy, max(self.radius_m - g.resolution_m, 0.0), self.unknown_cost, self.search_margin_m)

    def blacklisted(self, xy: np.ndarray) -> bool:
        return any(np.linalg.norm(xy - b) < self.blacklist_radius_m for b in self.blacklist)

    def frontier_points(self, pose: Pose2D, dist: np.ndarray | None = None) -> list[FrontierPoint]:
        """Every reachable, not black-listed frontier cluster, at its cell nearest by path. The
        path distances (``dist``, or :meth:`distances` when there are frontiers) are kept in
        :attr:`dist`; those computed here hold only the cells read afterwards (each frontier
        cluster's nearest cells and the current goal's cell, :meth:`path_distance_at`), the rest
        is ``inf``."""
        g = self.grid
        frontiers = g.frontiers(self.min_frontier_cells, radius_m=max(self.radius_m - g.resolution_m, 0.0))
        if not frontiers:
            return []
        cells = [g.world_to_cell(f.cells) for f in frontiers]
        if dist is None:  # each cluster's nearest cells only (a group each), and the goal's cell
            want = cells + ([g.world_to_cell(np.asarray(self.goal, dtype=np.float64))[None]]
                            if self.goal is not None else [])
            groups = np.concatenate([np.full(len(c), k) for k, c in enumerate(want)])
            dist = self.distances(pose, targets=np.concatenate(want, 0), groups=groups)
        self.dist = dist
        out = []
        for f, rc in zip(frontiers, cells):
            ok = g.in_grid(rc)
            if not ok.any():
                continue
            d = dist[rc[ok, 0], rc[ok, 1]]
            if not np.isfinite(d).any():
                continue
            i = int(np.argmin(d))
            point = f.cells[ok][i]
            if not self.blacklisted(point):
                out.append(FrontierPoint(point, float(d[i]), f.size * g.resolution_m,
                                         np.asarray(f.direction, dtype=np.float64)))
        return out

    def goal_at_frontier(self, tolerance_m: float = 0.3) -> bool:
        """Whether the current goal is still (within ``tolerance_m``) one of :attr:`frontier_goals`."""
        return self.goal is not None and any(np.linalg.norm(self.goal - p) < tolerance_m for p in self.frontier_goals)

    def path_distance_at(self, xy: np.ndarray) -> float:
        """The last :attr:`dist` at an episode-frame point (``inf`` off the grid / before any)."""
        g = self.grid
        rc = g.world_to_cell(xy)
        if self.dist is None or not g.in_grid(rc):
            return math.inf
        return float(self.dist[rc[0], rc[1]])

    # -- perception -----------------------------------------------------------------------------
    def remember(self, dets: list[Detection], pose: Pose2D, depth: np.ndarray | None = None) -> list[SeenObject]:
        """Fuse this frame's detections into the tracks (and count the views that should have
        seen a target hypothesis and did not, from ``depth``); return the hypotheses seen now."""
        return self.tracks.update(dets, pose, depth, self.steps_total)

    def _target_failed(self, o: SeenObject) -> None:
        o.failures += 1
        o.retry_step = self.steps + self.retry_after_steps * o.failures

    def targets(self) -> list[SeenObject]:
        return [o for o in self.objects if o.category == self.target and o.score >= self.min_score
                and o.count >= self.min_detections and o.failures < self.max_target_failures
                and self.steps >= o.retry_step and self.tracks.chaseable(o)]

    # -- one step -------------------------------------------------------------------------------
    def step(self, obs: Observations, pose: Pose2D, dets: list[Detection]) -> int:
        """The action for this (sensed and mapped) frame: remember the detections, then the
        recovery queue, the target approach, the look-around or exploration (watchdog on)."""
        seen = self.remember(dets, pose, obs.get("depth"))
        self.strategy.observe(pose)
        self.steps += 1
        self.steps_total += 1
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
                ok = near and self.tracks.stop_decision(self.goal_object) == "stop"
                action = int(Action.STOP) if ok else self._recover(pose)
        if self._look is not None or self.goal_kind == "verify":
            self._look_steps += 1
        elif self.goal_kind == "target" and self.goal_object is not None:
            k = id(self.goal_object)
            self._approach_steps[k] = self._approach_steps.get(k, 0) + 1
        self.recent.append((action, pose.x, pose.y, pose.yaw))
        del self.recent[: -self.watch_steps]
        return int(action)

    def episode_metrics(self) -> dict[str, float]:
        """Verification's share of the episode (``agent_metrics`` of every agent on the core):
        ``verify_look_steps`` (steps of looks: driving to a viewpoint and turning to face the
        hypothesis), ``verify_looks`` (looks taken), ``verify_rejections`` (hypotheses rejected in
        this episode) and ``verify_rejected_approach_steps`` (steps spent going for those)."""
        rejected = [t for t in self.objects if t.rejected and id(t) not in self._rejected_before]
        return {"verify_look_steps": float(self._look_steps),
                "verify_looks": float(sum(t.looks for t in self.objects)),
                "verify_rejections": float(len(rejected)),
                "verify_rejected_approach_steps": float(sum(self._approach_steps.get(id(t), 0) for t in rejected))}

    # -- watchdog ----------------------------------------------------------------------------
    def _check_bump(self, pose: Pose2D) -> bool:
        """Whether the last forward step did not move (an obstacle the depth camera cannot see:
        below its field of view or closer than its minimum range); the heading is remembered as
        blocked at that spot (the map is left alone: a mark there, inflated by the radius, would
        close the narrow passage the robot grazed)."""
        if not self.recent or self.recent[-1][0] != int(Action.MOVE_FORWARD):
            return False
        _, x, y, yaw = self.recent[-1]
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
        rec = self.recent[-(self.watch_steps - 1):] + [(action, pose.x, pose.y, pose.yaw)]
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
        assert self.context is not None
        self.recoveries += 1
        if self.goal is not None and self.goal_kind == "frontier":
            self.blacklist.append(self.goal.copy())
        if self.goal_kind == "target" and self.goal_object is not None:
            self._target_failed(self.goal_object)
        self.goal_kind, self.goal, self.goal_object = "none", None, None
        self._since_choice = self.replan_steps
        g = self.grid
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
        self.recent = []
        return self._queue.pop(0)

    # -- deciding ----------------------------------------------------------------------------
    def _decide(self, obs: Observations, pose: Pose2D, seen: list[SeenObject]) -> int:
        if self._look is not None:
            return self._looking(obs, pose)
        targets = self.targets()
        if targets:
            tgt = min(targets, key=lambda o: float(np.linalg.norm(o.nearest - pose.xy)))
            d = float(np.linalg.norm(tgt.nearest - pose.xy))
            in_view = any(o is tgt for o in seen)
            # out of view only because it is too close to see: seen in the last few steps of
            # *this* episode (a target remembered from an earlier episode of the house may lie
            # behind a wall: only a fresh sighting counts)
            fresh = self.steps_total - tgt.last_step <= 10 and self.steps_total - tgt.last_step < self.steps
            if d <= self.stop_distance_m and (in_view or (fresh and d <= self.stop_distance_m - 0.15)):
                return self._stop_at(tgt, obs, pose)
            self.turns_left = 0
            if self.goal_kind != "target" or self.goal_object is not tgt:
                self.goal_kind, self.goal_object = "target", tgt
                self._target_best, self._target_since = math.inf, 0
            if d < self._target_best - 0.05:
                self._target_best, self._target_since = d, 0
            else:
                self._target_since += 1
            this_episode = self.steps_total - tgt.last_step < self.steps  # seen since this reset
            if this_episode and d <= self.give_up_distance_m and self._target_since >= self.target_patience_steps:
                return self._stop_at(tgt, obs, pose)  # as close as it gets (on or behind furniture)
            self.goal = tgt.nearest.copy()
            a = self.controller.act(obs, pose, self.goal, self.stop_distance_m)
            st = self.controller.status
            if st == ControlStatus.REACHED and not (in_view or this_episode):
                tgt.failures += 1  # reached a remembered point without seeing the object: not it
                self.goal_kind, self.goal_object, self.goal = "none", None, None
                return self._explore(obs, pose)
            if st == ControlStatus.REACHED or (st == ControlStatus.FAILED and this_episode and d <= self.give_up_distance_m):
                return self._stop_at(tgt, obs, pose)
            if st == ControlStatus.FAILED:
                self._target_failed(tgt)
                self.goal_kind, self.goal_object, self.goal = "none", None, None
                return self._explore(obs, pose)
            return int(a)
        if self.turns_left > 0:
            self.turns_left -= 1
            self.controller.observe(obs, pose)  # keep the controller's local map in step
            return self.turn_dir
        return self._explore(obs, pose)

    # -- verification before STOP -------------------------------------------------------------
    def _stop_at(self, tgt: SeenObject, obs: Observations, pose: Pose2D) -> int:
        """The STOP the core is about to make at ``tgt``, checked by the tracks: STOP, a look
        from another viewpoint, or (rejected) on with the exploration."""
        verdict = self.tracks.stop_decision(tgt)
        if verdict == "stop":
            return int(Action.STOP)
        self.goal_kind, self.goal_object, self.goal = "none", None, None
        if verdict == "reject":
            return self._explore(obs, pose)
        tgt.looks += 1
        side = 1 if tgt.looks % 2 else -1
        self._look = {"track": tgt, "point": self.tracks.viewpoint(tgt, pose, side), "stage": "go", "steps": 0}
        return self._looking(obs, pose)

    def _looking(self, obs: Observations, pose: Pose2D) -> int:
        """One step of a look: drive to its viewpoint (``go``; at most 40 steps, a viewpoint the
        controller cannot reach is given up at once), turn to face the hypothesis (``face``), then
        decide again: verified (the approach goes on to STOP), rejected, or one more look."""
        look = self._look
        assert look is not None
        t: SeenObject = look["track"]
        look["steps"] += 1
        if t.rejected:
            self._look = None
            return self._explore(obs, pose)
        if look["stage"] == "go":
            self.goal, self.goal_kind = look["point"], "verify"
            a = self.controller.act(obs, pose, look["point"], self.goal_tolerance_m)
            if self.controller.status == ControlStatus.RUNNING and look["steps"] <= 40:
                return int(a)
            look["stage"] = "face"
        rel = pose.to_local(t.position)
        bearing = math.atan2(float(rel[1]), float(rel[0]))
        half_turn = math.radians(self.context.action_spec.turn_deg) / 2 if self.context is not None else 0.26
        if abs(bearing) > half_turn and look["steps"] <= 52:
            self.controller.observe(obs, pose)
            return int(Action.TURN_LEFT) if bearing > 0 else int(Action.TURN_RIGHT)
        self._look = None
        self.goal_kind, self.goal = "none", None
        verdict = self.tracks.stop_decision(t)
        if verdict == "look":
            t.looks += 1
            side = 1 if t.looks % 2 else -1
            self._look = {"track": t, "point": self.tracks.viewpoint(t, pose, side), "stage": "go", "steps": 0}
            return self._looking(obs, pose)
        return self._decide(obs, pose, [])  # verified: approach on to STOP; rejected: the next target or explore

    def _explore(self, obs: Observations, pose: Pose2D) -> int:
        self._since_choice += 1
        need = (self.goal_kind != "frontier" or self.goal is None or self._since_choice >= self.replan_steps)
        if need:
            self._since_choice = 0
            point, cost = self.strategy.choose(pose)
            keep = (self.strategy.core_hysteresis and self.goal_kind == "frontier"
                    and self.strategy.goal_still_valid())
            if keep and self.dist is not None:
                cur_j = self.strategy.goal_cost_now()
                if point is None or cost > cur_j - self.switch_margin_m:
                    point, cost = self.goal, cur_j
            if point is None:
                if self.blacklist:  # everything left was black-listed: try them once more
                    self.blacklist = []
                    point, cost = self.strategy.choose(pose)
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
            point, cost = self.strategy.choose(pose)
            if point is None:
                return int(Action.STOP) if not self.blacklist else int(self.turn_dir)
            self.goal, self.goal_cost, self.goal_kind = np.asarray(point, dtype=np.float64), cost, "frontier"
            self._since_choice = 0
            a = self.controller.act(obs, pose, self.goal, self.goal_tolerance_m)
            if self.controller.status != ControlStatus.RUNNING:
                self.blacklist.append(self.goal.copy())
                return int(self.turn_dir)
        return int(a)

    def debug_state(self) -> dict[str, Any]:
        """The frontier goals, the remembered target objects and the current goal, in the
        ``graph`` format of ``docs/evaluation.md`` (episode frame); then the strategy's."""
        nodes = [{"xy": [float(p[0]), float(p[1])], "type": "ghost"} for p in self.frontier_goals]
        target = self.context.target if self.context is not None else None
        nodes += [{"xy": [float(o.nearest[0]), float(o.nearest[1])], "type": "object", "label": o.category}
                  for o in self.objects if o.category == target]
        out: dict[str, Any] = {"graph": {"nodes": nodes, "edges": []}, "goal_kind": self.goal_kind}
        if self.goal is not None:
            out["graph"]["subgoal"] = [float(self.goal[0]), float(self.goal[1])]
        return self.strategy.debug_state(out)


class CoreState:
    """The state an agent built on a :class:`NavigationCore` (attribute ``core``) shows to tests and
    overlays: the remembered objects, the look-around turns left, ``debug_state()``."""

    core: NavigationCore

    @property
    def objects(self) -> list[SeenObject]:
        return self.core.objects

    @property
    def turns_left(self) -> int:
        return self.core.turns_left

    @turns_left.setter
    def turns_left(self, v: int) -> None:
        self.core.turns_left = int(v)

    def debug_state(self) -> dict[str, Any]:
        return self.core.debug_state()

    def episode_metrics(self) -> dict[str, float]:
        return {**self.core.episode_metrics(), **self.core.strategy.episode_metrics()}


def core_options(arguments: Mapping[str, Any]) -> dict[str, Any]:
    """The :class:`NavigationCore` keyword options (all but ``name``) picked from an agent
    constructor's arguments (its ``locals()``): the agents name every core option in their own
    signature (strict configs, one YAML key each) and pass them on with this one call."""
    names = [p.name for p in inspect.signature(NavigationCore.__init__).parameters.values()
             if p.kind is inspect.Parameter.KEYWORD_ONLY and p.name != "name"]
    return {k: arguments[k] for k in names}
