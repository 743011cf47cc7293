"""The Oracle baseline: the simulator's shortest path to the nearest view point, then STOP.

The upper bound of every table: it reads the ground truth through ``AgentContext.oracle``
(which the runner sets only for ``agent=oracle`` and ``controller=oracle``).

With discrete actions (forward ``s`` metres, turns of ``Δθ``) a shortest path cannot be
followed exactly; the oracle therefore plans in the lattice of poses the actions reach,
:math:`(x, y, k)` with heading :math:`\\theta_0 + k\\,\\Delta\\theta`, by A* with

.. math::
    g = \\sum \\text{forward distance} + \\epsilon\\,\\#\\text{turns},\\qquad
    h(x, y) = \\gamma\\, D(x, y),\\qquad \\gamma = 1,

where :math:`D` is the navigation grid's geodesic distance field to the episode's view points
(an 8-connected upper bound of the true geodesic, at most 8 % above it). A lattice pose is a
goal when the simulator's own success test holds there (geodesic distance to a view point
below the success distance; asked only where :math:`D` says it may). The path length of
the plan is therefore the shortest the action set allows (SPL close to 1). Moves that would
collide are never planned. The plan is followed open-loop while the simulator's pose matches
it and re-planned when it does not (actuation noise). Without a navigation grid (a simulator
that only answers shortest-path queries) the oracle turns towards the next way-point of
``shortest_path`` and steps forward.
"""
from __future__ import annotations

import heapq
import math
from typing import Any

import numpy as np

from revolt.core import Agent
from revolt.registries import AGENTS
from revolt.types import Action, AgentContext, Observations, Pose2D, wrap_angle


class OracleError(RuntimeError):
    """The oracle was not given the simulator, or the simulator cannot answer its queries."""


def _episode_view_points(oracle: Any, target: str) -> np.ndarray:
    ep = getattr(oracle, "episode", None)
    if ep is not None and len(getattr(ep, "view_points", [])):
        return np.asarray(ep.view_points, dtype=np.float64).reshape(-1, 2)
    raise OracleError(f"the oracle needs the current episode's view points (oracle.episode.view_points) for "
                      f"target {target!r}; the runner's OracleView provides them")


@AGENTS.register("oracle")
class OracleAgent(Agent):
    """Shortest-path oracle (SR ≈ 1, SPL ≈ 1).

    Args:
        turn_cost_m: :math:`\\epsilon`, the cost of a turn in metres of path (a tie-break:
            path length first, then fewer turns).
        heuristic_weight: :math:`\\gamma` (1: :math:`D` slightly over-estimates, so the search is
            focused and within a few per cent of the lattice optimum; < 1 searches far more).
        max_expansions: A* budget per plan; beyond it the way-point follower is used (250,000:
            a 32 m episode through two narrow doors needed ~150,000; 60,000 left the agent
            to the follower there).
        key_resolution_m: lattice poses closer than this (same heading) count as one, metres.
        seed: unused (the oracle is deterministic).
    """

    #: The runner gives ``AgentContext.oracle`` only to components that declare this.
    uses_oracle = True

    def __init__(self, turn_cost_m: float = 0.002, heuristic_weight: float = 1.0, max_expansions: int = 250_000,
                 key_resolution_m: float = 0.05, seed: int = 0) -> None:
        self.key_resolution_m = float(key_resolution_m)
        self.turn_cost_m = float(turn_cost_m)
        self.heuristic_weight = float(heuristic_weight)
        self.max_expansions = int(max_expansions)
        self.plan: list[tuple[int, tuple[float, float, float]]] = []
        self.replans = 0

    # -- episode ------------------------------------------------------------------------------
    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        if context.oracle is None:
            raise OracleError("agent=oracle needs AgentContext.oracle (the simulator); the runner sets it for "
                              "agents with uses_oracle = True")
        self.context = context
        self.sim = context.oracle
        self.targets = _episode_view_points(self.sim, context.target)
        self.success_m = float(context.success_distance_m)
        spec = context.action_spec
        self.step_m = float(spec.forward_step_m)
        self.turn_rad = math.radians(float(spec.turn_deg))
        self.n_headings = max(1, int(round(2 * math.pi / self.turn_rad)))
        self.grid = getattr(self.sim, "navgrid", None)
        self.field = self.grid.distance_field(self.targets) if self.grid is not None else None
        if self.grid is not None:
            self._ox, self._oy = float(self.grid.origin[0]), float(self.grid.origin[1])
            self._rows, self._cols = self.field.shape
            self._field_list = self.field.tolist()  # plain floats: fast scalar access in the search
            self._nav_list = np.asarray(self.grid.navigable).tolist()
        self.plan = []
        self.replans = 0
        self._fallback = 0
        self._detour_yaw: float | None = None  # the follower's detour heading while one is under way

    def debug_state(self) -> dict[str, Any]:
        return {"plan_actions": len(self.plan), "replans": self.replans}

    def act(self, obs: Observations) -> int:
        pose = self.sim.agent_pose()
        if self._at_goal(pose):
            return int(Action.STOP)
        if self.grid is None:
            return self._follow_waypoints(pose)
        if self.plan:
            expected = self.plan[0][1]
            if not self._matches(pose, expected):
                self.plan = []
        if not self.plan:
            if self._fallback > 0:  # the last search found nothing: follow way-points a while
                self._fallback -= 1
                return self._follow_waypoints(pose)
            self.plan = self._lattice_plan(pose)
            self.replans += 1
            if not self.plan:
                self._fallback = 10
                return self._follow_waypoints(pose)
        action, _ = self.plan.pop(0)
        return action

    # -- queries ---------------------------------------------------------------------------------
    def _at_goal(self, pose: Pose2D) -> bool:
        return self._at_goal_xy(pose.x, pose.y)

    def _at_goal_xy(self, x: float, y: float) -> bool:
        """The runner's success test: geodesic distance to the nearest view point below the
        success distance. The straight line to the nearest view point is a lower bound of that
        geodesic (a path from here to a view point), so the simulator is asked only when the
        line is shorter than the success distance (plus a float margin); the answer is the
        same, without a shortest-path search from every pose."""
        t = self.targets
        if float(np.min(np.hypot(t[:, 0] - x, t[:, 1] - y))) > self.success_m + 1e-6:
            return False
        return float(self.sim.geodesic_distance(np.array([x, y]), self.targets)) < self.success_m

    @staticmethod
    def _matches(pose: Pose2D, expected: tuple[float, float, float]) -> bool:
        # the plan's pose before its next action vs where the simulator put us
        return (abs(pose.x - expected[0]) < 0.02 and abs(pose.y - expected[1]) < 0.02
                and abs(wrap_angle(pose.yaw - expected[2])) < math.radians(1.0))

    def _field_at(self, x: float, y: float) -> float:
        g = self.grid
        c = int(math.floor((x - self._ox) / g.resolution_m))
        r = int(math.floor((y - self._oy) / g.resolution_m))
        if not (0 <= r < self._rows and 0 <= c < self._cols):
            return math.inf
        return self._field_list[r][c]

    def _free_move(self, x: float, y: float, yaw: float) -> tuple[float, float] | None:
        """The end of a forward step if it does not collide, else ``None``: the simulator's
        ``NavGrid.move`` rule to the last bit (the same samples: their count from the segment's
        float length, which is not always ``forward_step_m`` — ``0.25`` can come out as
        ``0.2500000000000001``, one sample more — and ``numpy.linspace``'s ``i * (1 / (n - 1))``
        fractions), so a step it calls free is never a collision in the simulator."""
        g = self.grid
        bx, by = x + self.step_m * math.cos(yaw), y + self.step_m * math.sin(yaw)
        r = g.resolution_m
        dx, dy = bx - x, by - y
        n = int(math.ceil(math.hypot(dx, dy) / (0.5 * r))) + 1
        frac = 1.0 / (n - 1) if n > 1 else 0.0
        ox, oy, nav, rows, cols = self._ox, self._oy, self._nav_list, self._rows, self._cols
        for i in range(1, n):
            t = 1.0 if i == n - 1 else i * frac
            px, py = x + t * dx, y + t * dy
            ci, ri = int(math.floor((px - ox) / r)), int(math.floor((py - oy) / r))
            if not (0 <= ri < rows and 0 <= ci < cols) or not nav[ri][ci]:
                return None
        return bx, by

    def _lattice_plan(self, pose: Pose2D) -> list[tuple[int, tuple[float, float, float]]]:
        """A* over lattice poses (module docstring): ``[(action, pose before it)]`` up to a goal
        pose (where :meth:`act` then calls STOP); empty when the search finds none."""
        # D <= goal_d guarantees success; goal_d < D <= near_d asks the simulator (exact test)
        goal_d = self.success_m - 0.5 * math.sqrt(2.0) * self.grid.resolution_m - 1e-6
        near_d = self.success_m + 2.0 * self.grid.resolution_m
        w, eps = self.heuristic_weight, self.turn_cost_m
        k_n = self.n_headings
        yaw0 = pose.yaw
        start = (pose.x, pose.y, 0)

        q = self.key_resolution_m

        def key(x: float, y: float, k: int) -> tuple[int, int, int]:
            return int(math.floor(x / q)), int(math.floor(y / q)), k

        h0 = self._field_at(pose.x, pose.y)
        if not math.isfinite(h0):
            return []
        open_: list[tuple[float, float, int, tuple[float, float, int]]] = [(w * h0, 0.0, 0, start)]
        parent: dict[tuple[int, int, int], tuple[tuple[int, int, int] | None, int, tuple[float, float, int]]] = {
            key(*start): (None, -1, start)}
        best_g = {key(*start): 0.0}
        tick = 0
        expansions = 0
        while open_ and expansions < self.max_expansions:
            _, g, _, (x, y, k) = heapq.heappop(open_)
            kk = key(x, y, k)
            if g > best_g.get(kk, math.inf) + 1e-12:
                continue
            expansions += 1
            fv = self._field_at(x, y)
            if fv <= goal_d or (fv <= near_d and self._at_goal_xy(x, y)):
                return self._unwind(parent, kk, yaw0)
            yaw = yaw0 + k * self.turn_rad
            succ = []
            nxt = self._free_move(x, y, yaw)
            if nxt is not None:
                succ.append((int(Action.MOVE_FORWARD), nxt[0], nxt[1], k, self.step_m))
            succ.append((int(Action.TURN_LEFT), x, y, (k + 1) % k_n, eps))
            succ.append((int(Action.TURN_RIGHT), x, y, (k - 1) % k_n, eps))
            for a, nx, ny, nk, c in succ:
                ng = g + c
                nkey = key(nx, ny, nk)
                if ng + 1e-12 < best_g.get(nkey, math.inf):
                    hv = self._field_at(nx, ny)
                    if not math.isfinite(hv):
                        continue
                    best_g[nkey] = ng
                    parent[nkey] = (kk, a, (nx, ny, nk))
                    tick += 1
                    heapq.heappush(open_, (ng + w * hv, ng, tick, (nx, ny, nk)))
        return []

    def _unwind(self, parent: dict, kk: Any, yaw0: float) -> list[tuple[int, tuple[float, float, float]]]:
        steps = []
        while True:
            prev, a, _state = parent[kk]
            if prev is None:
                break
            px, py, pk = parent[prev][2]
            steps.append((a, (px, py, wrap_angle(yaw0 + pk * self.turn_rad))))
            kk = prev
        return steps[::-1]

    # -- fallback: way-point following ------------------------------------------------------------
    def _follow_waypoints(self, pose: Pose2D) -> int:
        if self._detour_yaw is not None:
            return self._detour(pose)
        path = np.asarray(self.sim.shortest_path(pose.xy, self.targets), dtype=np.float64).reshape(-1, 2)
        if len(path) == 0:
            return int(Action.STOP)  # nowhere to go: the episode is lost either way
        nxt = None
        for p in path[1:]:
            if np.linalg.norm(p - pose.xy) > 0.5 * self.step_m:
                nxt = p
                break
        if nxt is None:
            nxt = path[-1]
        bearing = math.atan2(nxt[1] - pose.y, nxt[0] - pose.x)
        err = wrap_angle(bearing - pose.yaw)
        if abs(err) > self.turn_rad / 2:
            return int(Action.TURN_LEFT if err > 0 else Action.TURN_RIGHT)
        if self.grid is not None and self._free_move(pose.x, pose.y, pose.yaw) is None:
            return self._detour(pose)
        return int(Action.MOVE_FORWARD)

    def _detour(self, pose: Pose2D) -> int:
        """Forward would collide (a corner the way-point line cuts): instead of pushing into the
        wall for the rest of the episode, take the lattice heading whose free forward step ends
        lowest in the distance field (turn to it, then one step), then follow again."""
        if self._detour_yaw is None:
            best: tuple[float, float] | None = None
            for k in range(self.n_headings):
                yaw = wrap_angle(pose.yaw + k * self.turn_rad)
                nxt = self._free_move(pose.x, pose.y, yaw)
                if nxt is not None:
                    v = self._field_at(*nxt)
                    if best is None or v < best[0]:
                        best = (v, yaw)
            if best is None:
                return int(Action.TURN_LEFT)
            self._detour_yaw = best[1]
        err = wrap_angle(self._detour_yaw - pose.yaw)
        if abs(err) > self.turn_rad / 2:
            return int(Action.TURN_LEFT if err > 0 else Action.TURN_RIGHT)
        self._detour_yaw = None
        return int(Action.MOVE_FORWARD)
