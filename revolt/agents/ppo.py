"""The end-to-end RGB-D PPO baseline (the paper's Table II "RGBD + DD-PPO" row).

A Stable-Baselines3 ``MultiInputPolicy`` (NatureCNN over the RGB-D frame, an MLP over GPS,
compass and the one-hot goal) trained by ``revolt-train task=ppo`` (:mod:`revolt.rl.train`)
maps each observation to one of the four ObjectNav actions (:data:`revolt.rl.env.ACTIONS`). A
checkpoint of ``rl.algo=recurrent_ppo`` (sb3-contrib's RecurrentPPO: an LSTM after the same
features; or ``bc_policy.zip``, the behaviour-cloned one) is recognised from the file, and its LSTM
state is carried through the episode, zero at its start.
The observation preprocessing is :func:`revolt.rl.env.policy_observation` with the spec
stored in the checkpoint, so frames of any resolution are resized to what the policy saw.

The checkpoint is loaded when the agent is built; a missing file or one that is not a
policy of this task raises :class:`CheckpointError`. ``checkpoint: null`` (the config's
default) loads the shipped policy, ``revolt/assets/ppo/ppo_objectnav.zip`` (its training run:
docs/learned.md).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from revolt.core import Agent
from revolt.priors.checkpoint import CheckpointError
from revolt.registries import AGENTS
from revolt.errors import ConfigError
from revolt.types import OBJECTNAV_CATEGORIES, Action, AgentContext, Observations


#: The shipped policy (package asset), used when ``agent.checkpoint`` is null.
SHIPPED = "ppo/ppo_objectnav.zip"


def shipped_checkpoint() -> Path:
    return Path(str(resources.files("revolt") / "assets" / SHIPPED))


def saved_policy_module(path: Path) -> str:
    """The module of the policy class an SB3 ``.zip`` was saved with (``""`` if it does not say):
    ``sb3_contrib...`` for RecurrentPPO, ``stable_baselines3...`` for PPO."""
    import json
    import zipfile

    try:
        with zipfile.ZipFile(path) as z:
            data = json.loads(z.read("data"))
        return str((data.get("policy_class") or {}).get("__module__", ""))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return ""


def load_sb3_ppo(path: str | Path | None, shipped: Path, what: str, task: str, device: str = "cpu") -> tuple[Any, Path]:
    """``(model, file)``: the Stable-Baselines3 PPO saved at ``path`` (``None``: ``shipped``);
    a missing file or one that is not an SB3 PPO raises :class:`CheckpointError` naming
    ``agent.checkpoint`` (``what`` names the policy, ``task`` the ``revolt-train task=`` that writes it)."""
    p = shipped if path in (None, "") else Path(str(path)).expanduser()
    if not p.is_file():
        raise CheckpointError(f"no such {what} checkpoint (train one with `revolt-train task={task}`, "
                              "see docs/learned.md)", field="agent.checkpoint", value=str(p))
    try:
        from stable_baselines3 import PPO
    except ImportError as e:  # pragma: no cover - the rl extra is installed by make venv
        raise ImportError(f"agent={task} needs Stable-Baselines3: pip install -e '.[rl]'") from e
    cls: Any = PPO
    if saved_policy_module(p).startswith("sb3_contrib"):  # rl.algo=recurrent_ppo
        try:
            from sb3_contrib import RecurrentPPO
        except ImportError as e:  # pragma: no cover - the rl extra is installed by make venv
            raise ImportError(f"{p} is a RecurrentPPO policy: pip install -e '.[rl]' (sb3-contrib)") from e
        cls = RecurrentPPO
    try:
        model = cls.load(str(p), device=device)
    except Exception as e:  # a zip that is not an SB3 PPO model
        raise CheckpointError(f"not a Stable-Baselines3 PPO checkpoint ({type(e).__name__}: {e})",
                              file=str(p), field="agent.checkpoint") from None
    return model, p


def load_policy(path: str | Path | None, device: str = "cpu") -> tuple[Any, Any]:
    """``(model, ObsSpec)`` of a ``revolt-train task=ppo`` checkpoint (``None``: the shipped one),
    checked against this task."""
    from revolt.rl.env import ACTIONS, ObsSpec

    model, p = load_sb3_ppo(path, shipped_checkpoint(), "PPO", "ppo", device)
    meta = getattr(model, "revolt_obs", None)
    if not isinstance(meta, dict):
        raise CheckpointError("a PPO model without the revolt observation spec (not trained by revolt-train task=ppo)",
                              file=str(p), field="revolt_obs")
    spec = ObsSpec(**meta)
    want = spec.space()
    got = model.observation_space
    h, w, c = want.spaces["rgbd"].shape  # SB3 stores image spaces channel-first

    def same(k: str) -> bool:
        return got.spaces[k].shape in ((want.spaces[k].shape, (c, h, w)) if k == "rgbd" else (want.spaces[k].shape,))

    if set(getattr(got, "spaces", {})) != set(want.spaces) or not all(same(k) for k in want.spaces):
        raise CheckpointError(f"observation space {got} does not match this task's {want} "
                              f"({len(OBJECTNAV_CATEGORIES)} goal categories)", file=str(p), field="observation_space")
    n = getattr(model.action_space, "n", None)
    if n != len(ACTIONS):
        raise CheckpointError(f"the policy has {n} actions; this task has {len(ACTIONS)}", file=str(p),
                              field="action_space", value=n)
    return model, spec


@AGENTS.register("ppo")
class PPOAgent(Agent):
    """Acts with a trained PPO policy.

    Args:
        checkpoint: the ``.zip`` written by ``revolt-train task=ppo`` (``ppo_objectnav.zip``;
            null: the shipped policy).
        deterministic: take the most probable action (else sample from the policy).
        device: torch device of the policy.
        seed: seed of the sampling (the runner reseeds it per episode).
        stop_threshold: ``None``: the policy's own choice. A number in (0, 1]: STOP exactly
            when the policy's P(STOP) is at least this; otherwise the most probable (or, not
            ``deterministic``, a sampled) move among the other actions. A cloned policy puts
            its mass on STOP rarely (a few expert STOPs among thousands of moves), so its
            argmax almost never stops and its samples stop too early; the threshold is chosen
            on val (docs/learned.md).
    """

    def __init__(self, checkpoint: str | None = None, deterministic: bool = True, device: str = "cpu",
                 seed: int = 0, stop_threshold: float | None = None) -> None:
        if stop_threshold is not None and not 0.0 < float(stop_threshold) <= 1.0:
            raise ConfigError("must be in (0, 1] or null", field="agent.stop_threshold", value=stop_threshold)
        self.stop_threshold = None if stop_threshold is None else float(stop_threshold)
        self.checkpoint = checkpoint
        self.deterministic = bool(deterministic)
        self.device = str(device)
        self._seed = int(seed)
        self._rng = np.random.default_rng(self._seed)
        self.model: Any = None
        self.spec: Any = None
        self.context: AgentContext | None = None
        self._load()

    def seed(self, seed: int) -> None:
        self._seed = int(seed)
        self._rng = np.random.default_rng(self._seed)
        if self.model is not None:
            self.model.set_random_seed(self._seed)

    def _load(self) -> None:
        self.model, self.spec = load_policy(self.checkpoint, self.device)
        self.model.set_random_seed(self._seed)
        #: an LSTM policy (rl.algo=recurrent_ppo): it keeps a state through the episode
        self.recurrent = hasattr(self.model.policy, "lstm_actor")

    def reset(self, context: AgentContext, new_house: bool = True) -> None:
        if self.model is None:
            self._load()
        self.context = context
        self._state: Any = None  # a recurrent policy's LSTM state
        self._start = True
        self._gps = np.zeros(2, np.float32)  # the last finite GPS / compass of the episode
        self._compass = np.zeros(1, np.float32)

    def act(self, obs: Observations) -> int:
        from revolt.rl.env import ACTIONS, policy_observation

        if self.context is None:
            raise RuntimeError("agent ppo: act() before reset()")
        # a NaN / inf GPS or compass reading (a sensor fault) is replaced by the episode's last finite one
        gps = np.asarray(obs["gps"], np.float32).reshape(-1)[:2]
        compass = np.asarray(obs["compass"], np.float32).reshape(-1)[:1]
        if gps.shape == (2,) and np.isfinite(gps).all():
            self._gps = gps
        if compass.shape == (1,) and np.isfinite(compass).all():
            self._compass = compass
        x = policy_observation({**obs, "gps": self._gps, "compass": self._compass}, self.context.target, self.spec)
        if self.stop_threshold is not None:
            return int(ACTIONS[self._thresholded(self._probs(x))])
        if self.recurrent:  # the LSTM state is carried from step to step, zero at the episode's start
            a, self._state = self.model.predict(x, state=self._state, episode_start=np.array([self._start]),
                                                deterministic=self.deterministic)
            self._start = False
        else:
            a, _ = self.model.predict(x, deterministic=self.deterministic)
        return int(ACTIONS[int(np.asarray(a).reshape(-1)[0])])

    def _probs(self, x: dict[str, np.ndarray]) -> np.ndarray:
        """The policy's action probabilities for one observation (the LSTM state carried on)."""
        import torch as th

        policy = self.model.policy
        policy.set_training_mode(False)
        obs, _ = policy.obs_to_tensor(x)
        with th.no_grad():
            if self.recurrent:
                if self._state is None:
                    z = np.zeros(policy.lstm_hidden_state_shape, np.float32)
                    self._state = (z, z)
                h, c = (th.as_tensor(s, dtype=th.float32, device=policy.device) for s in self._state)
                start = th.as_tensor(np.array([self._start], np.float32), device=policy.device)
                dist, (h, c) = policy.get_distribution(obs, (h, c), start)
                self._state = (h.cpu().numpy(), c.cpu().numpy())
                self._start = False
            else:
                dist = policy.get_distribution(obs)
            return dist.distribution.probs.cpu().numpy().reshape(-1).astype(np.float64)

    def _thresholded(self, p: np.ndarray) -> int:
        """``stop_threshold``'s rule on the probabilities ``p`` (policy action indices)."""
        from revolt.rl.env import ACTIONS

        stop = ACTIONS.index(Action.STOP)
        assert self.stop_threshold is not None
        if p[stop] >= self.stop_threshold:
            return stop
        q = p.copy()
        q[stop] = 0.0
        if self.deterministic or q.sum() <= 0:
            return int(np.argmax(q))
        return int(self._rng.choice(len(q), p=q / q.sum()))

    def debug_state(self) -> dict[str, Any]:
        return {"checkpoint": str(self.checkpoint or shipped_checkpoint()), "deterministic": self.deterministic,
                "recurrent": bool(getattr(self, "recurrent", False))}
