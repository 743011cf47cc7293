"""Target tracks: detections fused across frames into object hypotheses with a posterior, and the
check that comes before every STOP (the navigation core's collaborator; docs/agents.md, "Target
tracks and verification").

**Fusion.** A detection (category :math:`c`, centre and nearest point from depth, score
:math:`s`) joins the nearest hypothesis of category :math:`c` whose centre lies within
``merge_radius_m`` of it (episode frame), else starts a new one. Instance ids are not used:
a real detector has none.

**Evidence per view cell.** A detector's errors repeat while the view stays similar, so frames
from one view are one piece of evidence, not many. Views are binned into cells (bearing from the
hypothesis to the camera in sectors of ``sector_deg``, floor distance in bands ``band_edges_m``).
A cell is a **hit** when the hypothesis was detected from it (best calibrated score :math:`c_j`),
a **miss** when in ``miss_frames`` frames from it the hypothesis *should* have been seen and was
not: its centre inside the image (``fov_margin`` of the half field of view), its floor distance in
``view_range_m``, and the depth image at its projection not closer than it by more than
``occlusion_tol_m`` (not occluded).

**Posterior.** With :math:`\\rho` = ``base_rate`` (the fraction of all detections that are
correct, in whose population the calibration was measured), :math:`c = \\kappa(s)` the
calibration (``calibration`` knots, P(correct | score), piecewise linear), :math:`h_r` =
``p_hit_real`` (P(a real object is detected from a view cell it is plainly visible from)) and
:math:`h_f` = ``p_hit_false`` (P(a false detection repeats from another such cell)), the log-odds
of "a real object of category :math:`c`" after hit cells :math:`H` and miss cells :math:`M`:

.. math::
    L = \\operatorname{logit}\\rho + \\sum_{j \\in H} \\left[\\operatorname{logit} c_j - \\operatorname{logit}\\rho\\right]
        + (|H| - 1) \\log\\frac{h_r}{h_f} + |M| \\log\\frac{1 - h_r}{1 - h_f},
    \\qquad P = \\sigma(L).

One hit gives :math:`P = c_1` (the calibrated score); every further hit cell multiplies the
odds by the score's likelihood ratio and by :math:`h_r / h_f`; every miss cell by
:math:`(1 - h_r)/(1 - h_f)`.

**Verification before STOP** (``verify: true``). When the core would STOP at a hypothesis it
asks :meth:`TargetTracks.stop_decision`: ``stop`` when :math:`P \\ge` ``stop_threshold``;
``reject`` when :math:`P <` ``reject_threshold`` or after ``max_looks`` looks; else ``look``: the
core drives to a viewpoint ``verify_distance_m`` from the object, ``look_angle_deg`` round it
from the robot's side (a new view cell), turns to face it and decides again. A rejected
hypothesis is never chased again (later detections at its place join it and stay rejected).
With ``verify: false`` the core stops as before (after ``min_detections`` frames).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from revolt.errors import ConfigError
from revolt.types import Detection, Pose2D

#: P(correct | score) knots of ``detector=realistic``, measured by ``revolt-bench only=[reliability]``
#: (docs/perception.md, "Reliability").
DEFAULT_CALIBRATION = ((0.15, 0.0), (0.35, 0.036), (0.45, 0.429), (0.55, 0.625), (0.65, 0.71), (0.75, 0.886), (0.85, 0.955), (0.95, 0.993))


def logit(p: float) -> float:
    p = min(max(float(p), 1e-6), 1 - 1e-6)
    return math.log(p / (1 - p))


@dataclass(eq=False)
class Track:
    """An object hypothesis (episode frame); the core's remembered object.

    Args:
        category: detected category.
        nearest: ``(2,)`` its depth point nearest to the robot at the last sighting, metres.
        position: ``(2,)`` running mean of its detected centres, metres.
        instance_id: kept for overlays only (-1); fusion never uses it.
        count: frames it was detected in.
        score: best detection score.
        last_step: step of the last sighting.
        z: mean height of its detected centres, metres.
        hits: view cell → best calibrated score from it.
        miss_frames: view cell → frames it should have been seen from it and was not.
        rejected: verification rejected it (never chased again).
        verified: verification accepted it.
        looks: verification looks taken.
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
    z: float = 0.5
    hits: dict[tuple[int, int], float] = field(default_factory=dict)
    miss_frames: dict[tuple[int, int], int] = field(default_factory=dict)
    rejected: bool = False
    verified: bool = False
    looks: int = 0
    posterior: float = 0.5


class TargetTracks:
    """The hypotheses of an episode and their posteriors (module docstring).

    Every default equals the ``tracks:`` block of ``conf/agent/frontier.yaml``.

    Args:
        verify: look again before STOP and stop only above ``stop_threshold`` (``false``: stop as
            soon as the core reaches a target seen in ``min_detections`` frames).
        merge_radius_m: a detection joins a hypothesis of its category within this, metres.
        calibration: ``[[score, P(correct)], ...]`` knots, scores increasing, P in [0, 1].
        base_rate: :math:`\\rho`, the fraction of detections that are correct, in (0, 1).
        p_hit_real, p_hit_false: :math:`h_r`, :math:`h_f`, with ``0 < h_f < h_r < 1``.
        sector_deg, band_edges_m: the view cells (degrees; metres, increasing).
        view_range_m: ``[min, max]`` floor distance at which a miss counts, metres.
        fov_margin: a miss counts only within this fraction of the half field of view.
        occlusion_tol_m: the depth at the hypothesis may be this much closer and it is still in sight.
        miss_frames: frames from one cell without a detection that make it a miss cell.
        stop_threshold: STOP only at :math:`P \\ge` this.
        reject_threshold: reject at :math:`P <` this.
        verify_distance_m: the viewpoint of a look is this far from the object, metres.
        look_angle_deg: ... and this far round it from the robot's bearing, degrees.
        max_looks: looks before an undecided hypothesis is rejected.
    """

    def __init__(
        self,
        verify: bool = True,
        merge_radius_m: float = 0.75,
        calibration: Sequence[Sequence[float]] = DEFAULT_CALIBRATION,
        base_rate: float = 0.912,
        p_hit_real: float = 0.917,
        p_hit_false: float = 0.2,
        sector_deg: float = 45.0,
        band_edges_m: Sequence[float] = (1.5, 3.0),
        view_range_m: Sequence[float] = (0.6, 2.5),
        fov_margin: float = 0.8,
        occlusion_tol_m: float = 0.3,
        miss_frames: int = 2,
        stop_threshold: float = 0.97,
        reject_threshold: float = 0.3,
        verify_distance_m: float = 1.3,
        look_angle_deg: float = 60.0,
        max_looks: int = 2,
    ) -> None:
        knots = [tuple(float(v) for v in k) for k in (calibration or [])]
        if len(knots) < 2 or any(len(k) != 2 for k in knots) or any(not 0 <= k[1] <= 1 for k in knots) \
                or any(b[0] <= a[0] for a, b in zip(knots, knots[1:])):
            raise ConfigError("must be at least two [score, P(correct)] pairs, scores increasing, P in [0, 1]",
                              field="agent.tracks.calibration", value=calibration)
        for name, v in (("base_rate", base_rate), ("p_hit_real", p_hit_real), ("p_hit_false", p_hit_false)):
            if not 0 < float(v) < 1:
                raise ConfigError("must be in (0, 1)", field=f"agent.tracks.{name}", value=v)
        if not float(p_hit_false) < float(p_hit_real):
            raise ConfigError(f"must be < p_hit_real (= {p_hit_real!r})", field="agent.tracks.p_hit_false",
                              value=p_hit_false)
        for name, v in (("stop_threshold", stop_threshold), ("reject_threshold", reject_threshold),
                        ("fov_margin", fov_margin)):
            if not 0 <= float(v) <= 1:
                raise ConfigError("must be in [0, 1]", field=f"agent.tracks.{name}", value=v)
        if float(reject_threshold) > float(stop_threshold):
            raise ConfigError(f"must be <= stop_threshold (= {stop_threshold!r})",
                              field="agent.tracks.reject_threshold", value=reject_threshold)
        vr = [float(v) for v in view_range_m]
        if len(vr) != 2 or not 0 <= vr[0] < vr[1]:
            raise ConfigError("must be [min, max] metres, min < max", field="agent.tracks.view_range_m",
                              value=view_range_m)
        edges = [float(e) for e in band_edges_m]
        if any(e <= 0 for e in edges) or any(b <= a for a, b in zip(edges, edges[1:])):
            raise ConfigError("must be increasing distances > 0", field="agent.tracks.band_edges_m", value=band_edges_m)
        if not 0 < float(sector_deg) <= 360:
            raise ConfigError("must be in (0, 360]", field="agent.tracks.sector_deg", value=sector_deg)
        for name, v in (("merge_radius_m", merge_radius_m), ("verify_distance_m", verify_distance_m)):
            if not float(v) > 0:
                raise ConfigError("must be > 0", field=f"agent.tracks.{name}", value=v)
        if int(miss_frames) < 1 or int(max_looks) < 0:
            raise ConfigError("miss_frames must be >= 1 and max_looks >= 0", field="agent.tracks",
                              value={"miss_frames": miss_frames, "max_looks": max_looks})
        self.verify = bool(verify)
        self.merge_radius_m = float(merge_radius_m)
        self.calibration = tuple(knots)
        self._cx = np.array([k[0] for k in knots])
        self._cy = np.array([k[1] for k in knots])
        self.base_rate = float(base_rate)
        self.p_hit_real = float(p_hit_real)
        self.p_hit_false = float(p_hit_false)
        self.sector_rad = math.radians(float(sector_deg))
        self.n_sectors = max(int(round(2 * math.pi / self.sector_rad)), 1)
        self.band_edges_m = np.array(edges)
        self.view_range_m = (vr[0], vr[1])
        self.fov_margin = float(fov_margin)
        self.occlusion_tol_m = float(occlusion_tol_m)
        self.miss_frames = int(miss_frames)
        self.stop_threshold = float(stop_threshold)
        self.reject_threshold = float(reject_threshold)
        self.verify_distance_m = float(verify_distance_m)
        self.look_angle_rad = math.radians(float(look_angle_deg))
        self.max_looks = int(max_looks)
        self.tracks: list[Track] = []
        self.target = ""
        self.camera: Any = None

    # -- the model --------------------------------------------------------------------------
    def calibrated(self, score: float) -> float:
        """:math:`\\kappa(s)`: P(correct | score) from the calibration knots (clamped at the ends)."""
        return float(np.interp(float(score), self._cx, self._cy))

    def posterior(self, t: Track) -> float:
        """:math:`P = \\sigma(L)` of the module docstring, from ``t``'s hit and miss cells."""
        hits = list(t.hits.values())
        n_miss = sum(1 for c, n in t.miss_frames.items() if n >= self.miss_frames and c not in t.hits)
        lr = logit(self.base_rate)
        L = lr + sum(logit(c) - lr for c in hits)
        L += max(len(hits) - 1, 0) * math.log(self.p_hit_real / self.p_hit_false)
        L += n_miss * math.log((1 - self.p_hit_real) / (1 - self.p_hit_false))
        return 1.0 / (1.0 + math.exp(-max(min(L, 50.0), -50.0)))

    def view_cell(self, obj_xy: np.ndarray, pose: Pose2D, dist_m: float) -> tuple[int, int]:
        """``(sector, band)`` of the view of ``obj_xy`` from ``pose`` at floor distance ``dist_m``."""
        bearing = math.atan2(pose.y - float(obj_xy[1]), pose.x - float(obj_xy[0]))
        sector = int(math.floor((bearing + math.pi) / self.sector_rad)) % self.n_sectors
        return sector, int(np.searchsorted(self.band_edges_m, dist_m, side="right"))

    # -- episode ----------------------------------------------------------------------------
    def reset(self, target: str, camera: Any, new_house: bool) -> None:
        """Start an episode; in continuous mode (``new_house=False``) the hypotheses stay, their
        approach failures and verification verdicts are forgotten (a new target, a new check)."""
        self.target, self.camera = str(target), camera
        if new_house:
            self.tracks = []
        for t in self.tracks:
            t.failures, t.retry_step, t.looks, t.verified = 0, 0, 0, False

    # -- one frame --------------------------------------------------------------------------
    def update(self, dets: Sequence[Detection], pose: Pose2D, depth: np.ndarray | None, step: int) -> list[Track]:
        """Fuse this frame's detections; count the misses of the target's hypotheses; return the
        hypotheses detected now."""
        now: list[Track] = []
        for d in dets:
            if d.nearest is None or d.position is None:
                continue
            near = pose.to_parent(np.asarray(d.nearest, dtype=np.float64)[:2])
            cen = pose.to_parent(np.asarray(d.position, dtype=np.float64)[:2])
            if not (np.isfinite(near).all() and np.isfinite(cen).all()):
                continue
            best, best_d = None, self.merge_radius_m
            for t in self.tracks:
                if t.category == d.category:
                    dd = float(np.linalg.norm(t.position - cen))
                    if dd < best_d:
                        best, best_d = t, dd
            if best is None:
                best = Track(d.category, near, cen, -1, 0, float(d.score), step, z=float(d.position[2]))
                self.tracks.append(best)
            if best in now:  # two detections of one hypothesis in a frame: one piece of evidence
                best.score = max(best.score, float(d.score))
                continue
            best.nearest = near
            best.position = (best.position * best.count + cen) / (best.count + 1)
            best.z = (best.z * best.count + float(d.position[2])) / (best.count + 1)
            best.count += 1
            best.score = max(best.score, float(d.score))
            best.last_step = step
            dist = math.hypot(float(d.nearest[0]), float(d.nearest[1]))
            cell = self.view_cell(best.position, pose, dist)
            best.hits[cell] = max(best.hits.get(cell, 0.0), self.calibrated(float(d.score)))
            now.append(best)
        if depth is not None and self.camera is not None:
            for t in self.tracks:
                if t.category == self.target and not t.rejected and t not in now:
                    cell = self.should_see(t, pose, depth)
                    if cell is not None:
                        t.miss_frames[cell] = t.miss_frames.get(cell, 0) + 1
        for t in self.tracks:
            if t.category == self.target:
                t.posterior = self.posterior(t)
        return now

    def should_see(self, t: Track, pose: Pose2D, depth: np.ndarray) -> tuple[int, int] | None:
        """The view cell from which ``t`` should be in sight now (in the image, in range, not
        occluded by depth), or ``None``."""
        p = pose.to_local(t.position)
        x, y = float(p[0]), float(p[1])
        dist = math.hypot(x, y)
        if not (self.view_range_m[0] <= dist <= self.view_range_m[1]) or x <= 0.05:
            return None
        k = self.camera.intrinsics
        if abs(math.atan2(y, x)) > self.fov_margin * math.radians(k.hfov_deg) / 2:
            return None
        u = int(round(k.cx - k.fx * y / x))
        v = int(round(k.cy - k.fy * (t.z - self.camera.height_m) / x))
        h, w = depth.shape[:2]
        if not (0 <= u < w and 0 <= v < h):
            return None
        win = np.asarray(depth[max(v - 2, 0):v + 3, max(u - 2, 0):u + 3], dtype=np.float64)
        win = win[np.isfinite(win) & (win > 0)]
        if win.size == 0 or float(win.max()) < x - self.occlusion_tol_m:
            return None  # no depth there, or something in front of it
        return self.view_cell(t.position, pose, dist)

    # -- verification -------------------------------------------------------------------------
    def stop_decision(self, t: Track) -> str:
        """``stop``, ``look`` or ``reject`` for a STOP the core is about to make at ``t``."""
        if not self.verify or t.verified:
            return "stop"
        t.posterior = self.posterior(t)
        if t.posterior >= self.stop_threshold:
            t.verified = True
            return "stop"
        if t.posterior < self.reject_threshold or t.looks >= self.max_looks:
            t.rejected = True
            return "reject"
        return "look"

    def viewpoint(self, t: Track, pose: Pose2D, side: int) -> np.ndarray:
        """The viewpoint of the next look: ``verify_distance_m`` from ``t``, ``look_angle_deg``
        round it from the robot's bearing, on side ``side`` (+1 / -1)."""
        b = math.atan2(pose.y - float(t.position[1]), pose.x - float(t.position[0])) + side * self.look_angle_rad
        return t.position + self.verify_distance_m * np.array([math.cos(b), math.sin(b)])

    def chaseable(self, t: Track) -> bool:
        """Not rejected, and (verifying) not already below the reject threshold."""
        if t.rejected:
            return False
        if self.verify and t.posterior < self.reject_threshold and t.miss_frames:
            t.rejected = True
            return False
        return True


def build_tracks(cfg: dict[str, Any] | None) -> TargetTracks:
    """The :class:`TargetTracks` of an agent's ``tracks:`` config block (``None``: the defaults)."""
    import inspect

    cfg = dict(cfg or {})
    known = set(inspect.signature(TargetTracks.__init__).parameters) - {"self"}
    unknown = sorted(set(cfg) - known)
    if unknown:
        raise ConfigError(f"unknown key(s) {unknown}; known: {sorted(known)}", field="agent.tracks", value=cfg)
    return TargetTracks(**cfg)
