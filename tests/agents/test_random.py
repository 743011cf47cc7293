"""The Random baseline: uniform actions from its own seeded generator."""
from __future__ import annotations

from collections import Counter

import pytest

from revolt.agents.random import RandomAgent, parse_actions
from revolt.types import Action, AgentContext, CameraIntrinsics, CameraModel


def _ctx() -> AgentContext:
    return AgentContext(target="chair", camera=CameraModel(CameraIntrinsics(160, 120, 79.0)))


def test_actions_are_uniform_over_the_configured_set():
    ag = RandomAgent(seed=3)
    ag.reset(_ctx())
    counts = Counter(ag.act({}) for _ in range(4000))
    assert set(counts) == {int(Action.STOP), int(Action.MOVE_FORWARD), int(Action.TURN_LEFT), int(Action.TURN_RIGHT)}
    assert all(abs(c / 4000 - 0.25) < 0.03 for c in counts.values())


def test_reseeding_repeats_the_episode():
    ag = RandomAgent(actions=["move_forward", "turn_left", 3])
    ag.seed(11)
    a = [ag.act({}) for _ in range(50)]
    ag.seed(11)
    assert [ag.act({}) for _ in range(50)] == a
    ag.seed(12)
    assert [ag.act({}) for _ in range(50)] != a
    assert int(Action.STOP) not in a


def test_bad_actions_name_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown action 'jump'; valid: stop, move_forward"):
        parse_actions(["jump"])
    with pytest.raises(ValueError, match="unknown action 9"):
        parse_actions([9])
    with pytest.raises(ValueError, match="at least one"):
        parse_actions([])
