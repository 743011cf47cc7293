"""The value contract suite (:class:`revolt.core.FrontierValueProvider`, ``value=``), over every
registered value (plugins' too).

Every value is built from its shipped YAML (``conf/value/<name>.yaml``; ``{"type": name}`` for a
plugin's without one, the ``prior`` group handed over as ``revolt-eval`` does), bound to the navigation
core of a real ``agent=frontier`` that walks a tiny prochouse house, and reset with a real
``AgentContext`` (ground-truth values get the runner's :class:`~revolt.eval.episode.OracleView`).
Then for random frontier points and directions: ``value`` is ``(N,)``, finite, in ``[0, 1]``;
``N = 0`` works; the same seed and the same walk give the same values; ``expected_cost_m`` is
``None`` or ``(N,)``, finite and non-negative.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from revolt.core import FrontierValueProvider
from revolt.testing.contracts import Contract, build_or_skip, shipped_config
from revolt.types import AgentContext, Pose2D


class ValueContract(Contract):
    """Test methods every value must pass; ``name`` runs over every registered value."""

    #: the relation prior handed to a value that names ``prior`` (the counting prior: fast, real)
    prior_config: dict[str, Any] = {"type": "cooccurrence"}
    #: steps the agent walks before the values are asked for (objects seen, a grid, entered rooms)
    walk_steps = 25

    @classmethod
    def registry(cls) -> Any:
        from revolt.registries import VALUES

        return VALUES

    def make_config(self, name: str, tmp_path: Path) -> dict[str, Any]:
        """The shipped config; a ``table`` (the category oracle's) is estimated on a 2-house split
        under ``tmp_path``."""
        cfg = shipped_config("value", name)
        if isinstance(cfg.get("table"), dict):
            cfg["table"] = {**cfg["table"], "houses": 2, "episodes_per_house": 1,
                            "data_dir": str(tmp_path / "data"), "cache_dir": str(tmp_path / "cache")}
        return cfg

    def make_value(self, name: str, tmp_path: Path) -> FrontierValueProvider:
        from revolt.registries import VALUES

        return build_or_skip(VALUES, self.make_config(name, tmp_path), prior=dict(self.prior_config))

    # ------------------------------------------------------------------ a real episode
    def _episode(self, name: str, tmp_path: Path, seed: int = 0) -> tuple[FrontierValueProvider, Any, Any]:
        """The value bound to a walking frontier agent's core; ``(value, agent, sim)`` after the walk."""
        from revolt.eval.episode import OracleView
        from revolt.simulators.prochouse import ProcHouseSimulator
        from revolt.testing.compose import agent_from_yaml
        from revolt.testing.scenes import toy_episode

        value = self.make_value(name, tmp_path)
        assert isinstance(value, FrontierValueProvider)
        agent = agent_from_yaml(["agent=frontier", "value=none", "detector=semantic"])
        value.bind(agent.core)
        sim = ProcHouseSimulator()
        ep = toy_episode(sim, 3, "table", (1.0, 3.0), math.pi, f"value_{name}", key=f"value_toy3_{name}")
        obs = sim.reset(ep)
        ctx = AgentContext(target=ep.object_category, camera=sim.camera, action_spec=sim.action_spec,
                           agent_radius_m=sim.agent_radius_m, semantic_labels=sim.semantic_labels,
                           episode_id=ep.episode_id, scene_id=ep.scene_id,
                           oracle=OracleView(sim, ep) if value.uses_oracle else None)
        agent.seed(seed)
        value.seed(seed)
        agent.reset(ctx)
        value.reset(ctx)
        for _ in range(self.walk_steps):
            value.observe(Pose2D.from_gps_compass(obs))
            obs = sim.step(agent.act(obs))
        value.observe(Pose2D.from_gps_compass(obs))
        return value, agent, sim

    @staticmethod
    def _frontiers(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
        rng = np.random.default_rng(seed)
        pts = rng.uniform(-4.0, 4.0, size=(n, 2))
        ang = rng.uniform(-math.pi, math.pi, size=n)
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        dirs[: max(1, n // 5)] = 0.0  # clusters without a direction occur too
        return pts, dirs

    def test_values_are_probabilities_of_the_right_shape(self, name, tmp_path):
        value, _, sim = self._episode(name, tmp_path)
        try:
            pts, dirs = self._frontiers(40)
            p = np.asarray(value.value(pts, dirs), dtype=np.float64)
            assert p.shape == (40,), p.shape
            assert np.isfinite(p).all() and (p >= 0).all() and (p <= 1).all(), p
            empty = np.asarray(value.value(np.zeros((0, 2)), np.zeros((0, 2))))
            assert empty.shape == (0,)
        finally:
            sim.close()

    def test_expected_cost_is_none_or_non_negative_metres(self, name, tmp_path):
        value, _, sim = self._episode(name, tmp_path)
        try:
            pts, dirs = self._frontiers(25, seed=1)
            c = value.expected_cost_m(pts, dirs)
            if c is not None:
                c = np.asarray(c, dtype=np.float64)
                assert c.shape == (25,) and np.isfinite(c).all() and (c >= 0).all(), c
            c0 = value.expected_cost_m(np.zeros((0, 2)), np.zeros((0, 2)))
            assert c0 is None or np.asarray(c0).shape == (0,)
        finally:
            sim.close()

    def test_same_seed_same_walk_same_values(self, name, tmp_path):
        pts, dirs = self._frontiers(30, seed=2)
        out = []
        for _ in range(2):
            value, _, sim = self._episode(name, tmp_path, seed=7)
            try:
                out.append(np.asarray(value.value(pts, dirs), dtype=np.float64))
            finally:
                sim.close()
        assert np.array_equal(out[0], out[1])

    def test_uses_oracle_is_a_class_attribute(self, name, tmp_path):
        cls = self.registry().get(name)
        assert isinstance(cls.__dict__.get("uses_oracle", cls.uses_oracle), bool)


__all__ = ["ValueContract"]
