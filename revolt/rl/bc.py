"""Behaviour cloning of an SB3 policy on recorded demonstrations (PIRLNav's first stage).

:func:`behaviour_clone` maximises the log-likelihood of the expert's actions under the policy, on
whole episodes: a recurrent policy (sb3-contrib's ``RecurrentActorCriticPolicy``, the LSTM of
``algo: recurrent_ppo``) runs each episode from a zero LSTM state, as it does when it acts, so what
it learns to remember is what it can remember at test time; a feed-forward policy (``algo: ppo``)
sees single frames. Episodes of a batch are padded to the longest and the padding is masked out of
the loss. A few episodes are held out; the epoch whose held-out loss is lowest is kept.

The loss can weight the actions by the inverse of their frequency (``balance``): a frontier expert
moves forward about half of the time and stops once per episode, and an unweighted clone that
never stops has a low loss but never succeeds.

**STOP relabelling** (``relabel_stop``, :func:`stop_relabelled`): the label of every recorded step
from which a STOP would have been a success is STOP, whatever the expert did there, and the
expert's own STOPs away from every goal are left out of the loss. The expert becomes "frontier's
search, with STOP as soon as it would succeed": the frontier expert stops once per episode, after its
own confirmation, so its recording holds a few dozen STOPs, far too few to learn when a target is
close enough. The label is privileged (it reads the goal), as the reward of RL is; the policy still
acts on its own observations only.
"""
from __future__ import annotations

import copy
import logging
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from revolt.errors import ConfigError
from revolt.rl.demos import Demos
from revolt.rl.env import ACTIONS
from revolt.types import Action

log = logging.getLogger(__name__)


def is_recurrent(policy: Any) -> bool:
    """Whether ``policy`` is sb3-contrib's recurrent actor-critic (it carries an LSTM state)."""
    return hasattr(policy, "lstm_actor")


def action_weights(actions: np.ndarray, balance: float, n_actions: int = len(ACTIONS)) -> np.ndarray:
    r"""Per-action loss weights :math:`w_a \propto (n / (K n_a))^{balance}` over the ``K`` actions
    the expert took, normalised so that the mean weight over the demonstrations is 1 (``balance`` 0:
    every action weighs 1; an action the expert never took weighs 0)."""
    n = np.bincount(np.asarray(actions, np.int64), minlength=int(n_actions)).astype(np.float64)
    K = max(int((n > 0).sum()), 1)
    w = np.where(n > 0, (n.sum() / (K * np.maximum(n, 1))) ** float(balance), 0.0)
    mean = float((w * n).sum() / max(n.sum(), 1))
    return w / mean if mean > 0 else w


def dagger_rounds(bc: dict[str, Any], block: str) -> int:
    """``<block>.rounds`` (``bc["dagger"]``) checked with its ``episodes`` and ``beta``; a bad value is
    a ConfigError naming the field."""
    dg = dict(bc.get("dagger") or {})
    r, n, beta = dg.get("rounds", 0), dg.get("episodes", 100), dg.get("beta", 0.0)
    if not isinstance(r, int) or isinstance(r, bool) or r < 0:
        raise ConfigError("must be an integer >= 0", field=f"{block}.rounds", value=r)
    if r and (not isinstance(n, int) or isinstance(n, bool) or n < 1):
        raise ConfigError("must be an integer >= 1", field=f"{block}.episodes", value=n)
    if not isinstance(beta, (int, float)) or isinstance(beta, bool) or not 0.0 <= float(beta) <= 1.0:
        raise ConfigError("must be in [0, 1]", field=f"{block}.beta", value=beta)
    return int(r)


def run_dagger(bc: dict[str, Any], rounds: int, first: Demos, first_result: dict[str, Any], seed: int,
               record_round: Any, clone: Any, out: Any, unit: str) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """DAgger rounds after a first clone (``bc["dagger"]``: ``episodes``, ``beta``): round ``r`` calls
    ``record_round(r, episodes, seed + r 10^6, beta)`` (the current clone drives, the expert labels;
    a :class:`Demos`), saves it to ``out/dagger_round<r>.npz`` and clones again (``clone(demos)``) on
    every recording so far. Returns the last clone's result and a row per round (its size under
    ``unit``: ``steps`` or ``decisions``)."""
    from pathlib import Path

    dg = dict(bc.get("dagger") or {})
    n_eps, beta = int(dg.get("episodes", 100)), float(dg.get("beta", 0.0))
    res, rows, parts = first_result, [], [first]
    for r in range(1, int(rounds) + 1):
        extra = record_round(r, n_eps, int(seed) + r * 1_000_000, beta)
        extra.save(Path(out) / f"dagger_round{r}.npz")  # the run's own: its driver is this run's clone
        parts.append(extra)
        res = clone(Demos.concat(parts))
        succ = [e["success"] for e in extra.episodes]
        row = {"round": r, "episodes": len(extra.episodes), unit: len(extra), "beta": beta,
               "driver_success_rate": round(float(np.mean(succ)), 4) if succ else None}
        if extra.stop_ok is not None:
            row["stop_ok_steps"] = int(extra.stop_ok.sum())
        row.update(val_nll=res["val_nll"], val_accuracy=res["val_accuracy"], kept_epoch=res["kept_epoch"])
        rows.append(row)
        log.info("dagger: %s", row)
    return res, rows


def stop_relabelled(demos: Demos) -> tuple[np.ndarray, np.ndarray]:
    """The labels and the loss mask of STOP relabelling (module docstring): ``labels`` is the
    expert's action, STOP wherever ``demos.stop_ok``; ``valid`` is False at the expert's STOPs from
    which a STOP fails (what it should have done there is not known)."""
    if demos.stop_ok is None:
        raise ValueError("STOP relabelling needs a recording with stop_ok per step (revolt.rl.demos "
                         f"version >= 2); this one has none (expert: {demos.meta.get('expert')})")
    stop = ACTIONS.index(Action.STOP)
    labels = np.where(demos.stop_ok, stop, demos.action).astype(np.int64)
    valid = ~((demos.action == stop) & ~demos.stop_ok)
    return labels, valid


def _batches(slices: Sequence[slice], batch: int, rng: np.random.Generator | None) -> list[list[slice]]:
    order = np.arange(len(slices)) if rng is None else rng.permutation(len(slices))
    return [[slices[i] for i in order[k:k + batch]] for k in range(0, len(order), batch)]


def _episode_loss(policy: Any, demos: Demos, group: list[slice], weights: Any, th: Any, labels: np.ndarray,
                  valid: np.ndarray) -> tuple[Any, int, int, float]:
    """Weighted NLL summed over the real, ``valid`` steps of ``group`` (episodes padded to the
    longest; every step still runs through the LSTM), the number of those steps, the number
    predicted right (arg-max), and the weight sum."""
    L = max(s.stop - s.start for s in group)
    B = len(group)
    rows = np.empty((B, L), np.int64)
    mask = np.zeros((B, L), bool)
    for b, s in enumerate(group):
        n = s.stop - s.start
        rows[b, :n] = np.arange(s.start, s.stop)
        rows[b, n:] = s.stop - 1  # padding repeats the last step, masked out
        mask[b, :n] = valid[s]
    flat = rows.reshape(-1)  # episode-major: sb3-contrib's sequence layout (n_seq, length)
    # SB3's own conversion: images to channel-first where the space is, on the policy's device; the
    # extractor scales them
    obs, _ = policy.obs_to_tensor({k: v[flat] for k, v in demos.obs.items()})
    act = th.as_tensor(labels[flat], device=policy.device)
    m = th.as_tensor(mask.reshape(-1), device=policy.device)
    if is_recurrent(policy):
        # every sequence is one episode from a zero state: no reset inside it (sb3-contrib's fast path)
        starts = np.zeros((B, L), np.float32)
        h = th.zeros(policy.lstm_actor.num_layers, B, policy.lstm_actor.hidden_size, device=policy.device)
        features = policy.extract_features(obs)
        pi_features = features if policy.share_features_extractor else features[0]
        latent, _ = policy._process_sequence(pi_features, (h, h.clone()), th.as_tensor(starts.reshape(-1), device=policy.device),
                                             policy.lstm_actor)
        latent = policy.mlp_extractor.forward_actor(latent)
        dist = policy._get_action_dist_from_latent(latent)
    else:
        dist = policy.get_distribution(obs)
    logp = dist.log_prob(act)
    w = weights[act] * m
    loss = -(logp * w).sum()
    right = int(((dist.distribution.probs.argmax(-1) == act) & m).sum().item())
    return loss, int(m.sum().item()), right, float(w.sum().item())


def behaviour_clone(policy: Any, demos: Demos, epochs: int, lr: float = 1e-4, batch_episodes: int = 4,
                    val_episodes: int = 4, balance: float = 0.5, max_grad_norm: float = 0.5, seed: int = 0,
                    max_minutes: float | None = None, relabel_stop: bool = False) -> dict[str, Any]:
    """Clone ``demos`` into ``policy`` (in place; module docstring). Returns the curve and the
    held-out figures of the kept epoch: ``val_nll`` (mean NLL per step, unweighted), ``val_accuracy``
    (arg-max agrees with the label) and ``val_majority`` (the accuracy of always taking the most
    frequent training label, the floor a clone must beat); with ``relabel_stop`` the labels are
    :func:`stop_relabelled`'s."""
    import torch as th

    if relabel_stop:
        labels, valid = stop_relabelled(demos)
    else:
        labels, valid = demos.action.astype(np.int64), np.ones(len(demos), bool)

    eps = demos.episode_slices()
    if len(eps) < 2:
        raise ValueError(f"behaviour cloning needs at least 2 demonstration episodes; got {len(eps)}")
    rng = np.random.default_rng(seed)
    th.manual_seed(seed)
    nval = min(max(int(val_episodes), 1), len(eps) - 1)
    order = rng.permutation(len(eps))
    val = [eps[i] for i in sorted(order[:nval])]
    train = [eps[i] for i in sorted(order[nval:])]
    train_act = np.concatenate([labels[s][valid[s]] for s in train])
    weights = th.as_tensor(action_weights(train_act, balance, int(policy.action_space.n)), dtype=th.float32,
                           device=policy.device)
    ones = th.ones_like(weights)
    majority = int(np.bincount(train_act).argmax())
    val_act = np.concatenate([labels[s][valid[s]] for s in val])
    n_act = int(policy.action_space.n)
    params = [p for n, p in policy.named_parameters() if "value_net" not in n and "lstm_critic" not in n]
    opt = th.optim.Adam(params, lr=float(lr))
    curve: list[dict[str, Any]] = []
    best: tuple[float, dict[str, Any], dict[str, Any]] | None = None
    t0 = time.perf_counter()
    for epoch in range(1, int(epochs) + 1):
        policy.set_training_mode(True)
        tot, n = 0.0, 0
        for group in _batches(train, int(batch_episodes), rng):
            loss, steps, _, wsum = _episode_loss(policy, demos, group, weights, th, labels, valid)
            opt.zero_grad()
            (loss / max(wsum, 1e-9)).backward()
            th.nn.utils.clip_grad_norm_(params, float(max_grad_norm))
            opt.step()
            tot += float(loss.item())
            n += steps
        policy.set_training_mode(False)
        with th.no_grad():
            vl, vn, vr = 0.0, 0, 0
            for group in _batches(val, int(batch_episodes), None):
                loss, steps, right, _ = _episode_loss(policy, demos, group, ones, th, labels, valid)
                vl += float(loss.item())
                vn += steps
                vr += right
        row = {"epoch": epoch, "train_wnll": round(tot / max(n, 1), 4), "val_nll": round(vl / max(vn, 1), 4),
               "val_accuracy": round(vr / max(vn, 1), 4), "wall_s": round(time.perf_counter() - t0, 1)}
        curve.append(row)
        log.info("bc: %s", row)
        if best is None or row["val_nll"] < best[0]:
            best = (row["val_nll"], copy.deepcopy(policy.state_dict()), row)
        if max_minutes is not None and time.perf_counter() - t0 > 60.0 * float(max_minutes):
            log.info("bc: stopped after %.1f min (max_minutes)", (time.perf_counter() - t0) / 60)
            break
    if best is not None:
        policy.load_state_dict(best[1])
    kept = best[2] if best is not None else {}
    return {"epochs_run": len(curve), "kept_epoch": kept.get("epoch"), "val_nll": kept.get("val_nll"),
            "val_accuracy": kept.get("val_accuracy"),
            "val_majority": round(float(np.mean(val_act == majority)), 4),
            "train_episodes": len(train), "val_episodes": len(val), "train_steps": int(len(train_act)),
            "action_weights": {(ACTIONS[i].name.lower() if n_act == len(ACTIONS) else str(i)): round(float(w), 3)
                               for i, w in enumerate(weights.tolist()) if w > 0},
            "recurrent": is_recurrent(policy), "wall_s": round(time.perf_counter() - t0, 1),
            "curve": curve, "nll_uniform": round(math.log(n_act), 4)}
