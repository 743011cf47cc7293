"""Agent contract: observations in, discrete actions out."""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

from revolt.types import AgentContext, Observations


class Agent(ABC):
    """An ObjectNav policy.

    The runner calls ``reset(context, new_house=...)`` at the start of every episode
    and ``act(obs)`` every step until the agent returns ``Action.STOP`` or the step
    budget is spent. In continuous mode (``new_house=False``) the agent keeps what it
    learnt about the house; the new start pose arrives as the first GPS/compass
    reading, already in the frame of the *first* episode of that house.
    """

    def seed(self, seed: int) -> None:
        """Reseed every random choice; the runner calls it before every episode with the
        episode's seed. Default: nothing to seed."""

    @abstractmethod
    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        """Start an episode."""

    @abstractmethod
    def act(self, obs: Observations) -> int:
        """Choose the next action (an ``int`` of :class:`revolt.types.Action`)."""

    def debug_state(self) -> dict[str, Any]:
        """Optional state for visualisation (e.g. the topological graph); default none."""
        return {}

    def episode_metrics(self) -> dict[str, float]:
        """Optional statistics of the episode just run (numbers by name), written to its record
        as ``agent_metrics`` and averaged by ``revolt-report``; the runner calls it after the
        last step. Default: none."""
        return {}
