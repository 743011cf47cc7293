"""The ReVoLT agent: detector → mapper/planner → topological graph + reasoner → controller.

Paper §III-F (Fig. 1 and 6). Every step the agent

1. reads its pose from GPS + compass (episode frame) and detects objects;
2. integrates the frame into the planner's window; every ``graph_every_steps`` steps
   (and whenever it needs a new sub-goal) the planner rebuilds its local Voronoi graph
   and the topological graph fuses it (:class:`revolt.reasoners.graph.TopoGraph`);
3. if the target category has been detected, goes to it and calls STOP within
   ``stop_distance_m`` of the nearest observed point of the object (habitat's success
   needs a view point: a navigable position within 1.0 m of the object, from which it
   is visible — the agent stands where it saw it from, so a stop at ≤ 1 m counts);
4. otherwise follows the reasoner's semantic sub-goal (a vertex, a black ghost, or an
   object / clique seen from the planner's next-best view), converted to a metric point
   for the controller; it re-plans when the sub-goal is reached, fails, disappears (an
   explored ghost), takes too long, or a clearly better node appears
   (``switch_margin`` on the reasoner's score).

The episode starts with a look-around (``initial_turns`` left turns: 12 × 30° = 360°),
which costs steps but no path length. In continuous mode (``reset(new_house=False)``)
the topological graph is kept: target objects seen in an earlier episode of the house
are gone to directly.
"""
from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from revolt.core import Agent, ControlStatus
from revolt.reasoners.graph import NodeType, TopoGraph
from revolt.registries import AGENTS, CONTROLLERS, DETECTORS, PLANNERS, PRIORS, REASONERS
from revolt.types import Action, AgentContext, Detection, Observations, Pose2D

log = logging.getLogger(__name__)


def _need(cfg: dict[str, Any] | None, group: str) -> dict[str, Any]:
    if not cfg:
        raise ValueError(f"agent revolt: the config group '{group}' must be set (e.g. {group}=...)")
    return dict(cfg)


@AGENTS.register("revolt")
class ReVoLTAgent(Agent):
    """The hierarchical ReVoLT agent (see the module docstring).

    Args:
        detector, prior, reasoner, planner, controller: component configs
            (``{"type": name, **kwargs}``), built through the registries.
        seed: seed of every random choice (reasoner, detector noise).
        graph: keyword arguments of :class:`~revolt.reasoners.graph.TopoGraph`.
        initial_turns: left turns of the look-around at the start of an episode.
        graph_every_steps: rebuild the local graph and re-fuse the topological graph every
            this many steps (the frame is integrated every step).
        replan_every_steps: re-run the reasoner this often while following a sub-goal.
        switch_margin: switch to a newly selected node only if its score beats the current
            sub-goal's by this much (avoids "fluctuating thoughts").
        subgoal_tolerance_m: a sub-goal point counts as reached within this, metres.
        max_subgoal_steps: give up a sub-goal after this many steps, counted as a failure.
        stop_distance_m: STOP when the nearest observed point of the target is this close
            (floor plane), metres.
        target_confirmations: frames the target must be detected in before it is believed.
        target_min_score: detections of the target below this score are ignored.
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
        initial_turns: int = 12,
        graph_every_steps: int = 1,
        replan_every_steps: int = 5,
        switch_margin: float = 0.1,
        subgoal_tolerance_m: float = 0.4,
        max_subgoal_steps: int = 80,
        stop_distance_m: float = 0.8,
        target_confirmations: int = 1,
        target_min_score: float = 0.0,
        **unused: Any,
    ) -> None:
        self.seed = int(seed)
        self.detector = DETECTORS.build(_need(detector, "detector"), seed=self.seed)
        self.planner = PLANNERS.build(_need(planner, "planner"))
        self.controller = CONTROLLERS.build(_need(controller, "controller"))
        self.reasoner = REASONERS.build(_need(reasoner, "reasoner"), seed=self.seed)
        self.prior = PRIORS.build(prior) if prior else None
        self.graph_kwargs = dict(graph or {})
        self.initial_turns = int(initial_turns)
        self.graph_every_steps = max(1, int(graph_every_steps))
        self.replan_every_steps = max(1, int(replan_every_steps))
        self.switch_margin = float(switch_margin)
        self.subgoal_tolerance_m = float(subgoal_tolerance_m)
        self.max_subgoal_steps = int(max_subgoal_steps)
        self.stop_distance_m = float(stop_distance_m)
        self.target_confirmations = max(1, int(target_confirmations))
        self.target_min_score = float(target_min_score)
        self.graph: TopoGraph | None = None
        self.context: AgentContext | None = None
        self._episodes = 0

    # ------------------------------------------------------------------ episode
    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        self.context = context
        self.target = context.target
        self.detector.reset(context)
        self.planner.reset(context)
        self.controller.reset(context)
        self.reasoner.reset(self.target, self.prior)
        if new_house or self.graph is None:
            self.graph = TopoGraph(**self.graph_kwargs)
        else:
            self.graph.clear_arrivals()
        self._episodes += 1
        self.step = 0
        self.pitch = 0.0
        self.turns_left = self.initial_turns
        self.goal_node: int | None = None
        self.goal_xy: np.ndarray | None = None
        self.goal_score = -math.inf
        self.goal_steps = 0
        self.fallback_turns = 0
        self.target_hits = 0
        self.target_xy: np.ndarray | None = None
        self.target_blocked: list[np.ndarray] = []
        self._approaching = False
        self._last_local: Any = None
        if not new_house:
            self._recall_target()

    def _recall_target(self) -> None:
        """Continuous mode: a target object already in the graph is a known goal."""
        assert self.graph is not None
        ids = self.graph.objects(self.target)
        if ids:
            pts = np.array([self.graph.node(i).position[:2] for i in ids])
            self.target_xy = pts[0] if len(pts) == 1 else pts[int(np.argmin(np.linalg.norm(pts, axis=1)))]
            self.target_hits = self.target_confirmations

    # ------------------------------------------------------------------ acting
    def act(self, obs: Observations) -> int:
        assert self.graph is not None and self.context is not None, "call reset() first"
        self.step += 1
        pose = Pose2D.from_gps_compass(obs)
        dets = self.detector.detect(obs, self.pitch)
        self._update_target(dets, pose)
        self._last_local = self.planner.update(obs, pose, dets, self.pitch)
        if self.step % self.graph_every_steps == 0 or self.goal_node is None:
            self.graph.update(self._last_local, pose, self.step)

        if self.target_xy is not None and self.target_hits >= self.target_confirmations:
            a = self._approach_target(obs, pose)
            if a is not None:
                return a
        if self.turns_left > 0:
            self.turns_left -= 1
            observe = getattr(self.controller, "observe", None)
            if observe is not None:
                observe(obs, pose, self.pitch)
            return int(Action.TURN_LEFT)
        return self._explore(obs, pose)

    # -- target --------------------------------------------------------------------
    def _update_target(self, dets: list[Detection], pose: Pose2D) -> None:
        best: np.ndarray | None = None
        best_d = math.inf
        for d in dets:
            if d.category != self.target or d.score < self.target_min_score:
                continue
            p = d.nearest if d.nearest is not None else d.position
            if p is None:
                continue
            xy = pose.to_parent(np.asarray(p, dtype=np.float64)[:2])
            if any(np.linalg.norm(xy - b) < 0.5 for b in self.target_blocked):
                continue
            dist = float(np.linalg.norm(np.asarray(p)[:2]))
            if dist < best_d:
                best, best_d = xy, dist
        if best is not None:
            self.target_hits += 1
            self.target_xy = best

    def _approach_target(self, obs: Observations, pose: Pose2D) -> int | None:
        assert self.target_xy is not None
        dist = float(np.linalg.norm(self.target_xy - pose.xy))
        if dist <= self.stop_distance_m:
            return int(Action.STOP)
        if not self._approaching:
            self._approaching = True
            self.goal_node = None
        a = self.controller.act(obs, pose, self.target_xy, self.stop_distance_m - 0.05, self.pitch)
        if self.controller.status is ControlStatus.RUNNING and a != Action.STOP:
            return int(a)
        if self.controller.status is ControlStatus.REACHED:
            return int(Action.STOP)
        # unreachable from here: stop if already close enough to plausibly be at a view point
        if dist <= 1.0:
            return int(Action.STOP)
        log.debug("target at %s unreachable (%.2f m); exploring on", self.target_xy, dist)
        self.target_blocked.append(self.target_xy.copy())
        self.target_xy = None
        self.target_hits = 0
        self._approaching = False
        self.controller.reset(self.context)  # type: ignore[arg-type]
        return None

    # -- exploration ---------------------------------------------------------------
    def _goal_point(self, node_id: int, pose: Pose2D) -> np.ndarray:
        assert self.graph is not None
        nd = self.graph.node(node_id)
        if nd.type in (NodeType.OBJECT, NodeType.CLIQUE):
            clique_id = nd.parent if nd.type is NodeType.OBJECT else nd.id
            nbv = getattr(self.planner, "next_best_view", None)
            if nbv is not None and clique_id in self.graph:
                view = nbv(self.graph.as_clique(clique_id), pose)
                return np.array([view.x, view.y], dtype=np.float64)
        return np.asarray(nd.position, dtype=np.float64)[:2].copy()

    def _select(self, pose: Pose2D) -> tuple[int | None, float]:
        assert self.graph is not None
        node = self.reasoner.select(self.graph, pose.xy)
        dec = getattr(self.reasoner, "last_decision", None)
        score = float(dec.score) if dec is not None and np.isfinite(dec.score) else 0.0
        return node, score

    def _set_goal(self, node: int | None, score: float, pose: Pose2D) -> None:
        self.goal_node = node
        self.goal_score = score
        self.goal_steps = 0
        self.goal_xy = None if node is None else self._goal_point(node, pose)

    def _finish_goal(self, reached: bool) -> None:
        assert self.graph is not None
        if self.goal_node is not None and self.goal_node in self.graph:
            if reached:
                self.graph.mark_arrival(self.goal_node)
            else:
                self.graph.mark_failure(self.goal_node)
        self.goal_node = None
        self.goal_xy = None

    def _explore(self, obs: Observations, pose: Pose2D) -> int:
        assert self.graph is not None
        self._approaching = False
        for _ in range(3):
            if self.goal_node is not None and self.goal_node not in self.graph:
                self.goal_node = None  # an explored (removed) ghost
            if self.goal_node is None:
                self.graph.update(self._last_local, pose, self.step)
                self._set_goal(*self._select(pose), pose)
            elif self.goal_steps and self.goal_steps % self.replan_every_steps == 0:
                node, score = self._select(pose)
                if node is not None and node != self.goal_node and score > self.goal_score + self.switch_margin:
                    self._set_goal(node, score, pose)
            if self.goal_node is None or self.goal_xy is None:
                return self._fallback(obs, pose)
            if self.goal_steps >= self.max_subgoal_steps:
                self._finish_goal(reached=False)
                continue
            a = self.controller.act(obs, pose, self.goal_xy, self.subgoal_tolerance_m, self.pitch)
            status = self.controller.status
            if status is ControlStatus.REACHED:
                self._finish_goal(reached=True)
                continue
            if status is ControlStatus.FAILED or a == Action.STOP:
                self._finish_goal(reached=False)
                continue
            self.goal_steps += 1
            self.fallback_turns = 0
            return int(a)
        return self._fallback(obs, pose)

    def _fallback(self, obs: Observations, pose: Pose2D) -> int:
        """Nothing to go to: look around, then walk somewhere open."""
        self.fallback_turns += 1
        observe = getattr(self.controller, "observe", None)
        if observe is not None:
            observe(obs, pose, self.pitch)
        if self.fallback_turns % 16 < 12:
            return int(Action.TURN_LEFT)
        return int(Action.MOVE_FORWARD)

    def debug_state(self) -> dict[str, Any]:
        if self.graph is None:
            return {}
        state = {"graph": self.graph.debug_state()}
        if self.goal_xy is not None:
            state["graph"]["subgoal"] = [float(self.goal_xy[0]), float(self.goal_xy[1])]
        if self.target_xy is not None:
            state["target_xy"] = [float(self.target_xy[0]), float(self.target_xy[1])]
        return state
