"""``revolt-train task=ppo``: train the end-to-end PPO baseline (Stable-Baselines3).

Config: the ``rl`` block of ``conf/train.yaml`` (``conf/rl/ppo.yaml``). Writes into the run
directory: ``ppo_objectnav.zip`` (the final policy, what ``agent=ppo`` loads),
``checkpoints/ppo_<steps>_steps.zip`` every ``rl.checkpoint_every`` env steps, ``tb/``
(TensorBoard: ``rollout/ep_rew_mean``, ``rollout/success_rate``, losses) and
``curve.csv`` (one row per rollout: env steps, wall s, the last episodes' reward / length /
success means) and ``metrics.json`` (steps trained, wall and CPU time, env steps/s, final
reward and success means). ``rl.resume=PATH`` continues a saved run (its step counter and
optimiser state); ``rl.max_minutes`` stops (and saves) after that much wall time.
"""
from __future__ import annotations

import csv
import json
import logging
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from revolt.errors import ConfigError
from revolt.priors.checkpoint import CheckpointError
from revolt.rl.env import ObjectNavReward, ObsSpec, make_env_fn

log = logging.getLogger(__name__)

#: File name of the final policy in the run directory.
FINAL_NAME = "ppo_objectnav.zip"
#: File name of the behaviour-cloned policy (before RL fine-tuning), with ``rl.bc``.
BC_NAME = "bc_policy.zip"


def _require_sb3() -> Any:
    try:
        import stable_baselines3
    except ImportError as e:  # pragma: no cover - the rl extra is installed by make venv
        raise ImportError("task=ppo needs Stable-Baselines3: pip install -e '.[rl]' "
                          "(stable-baselines3==2.9.2)") from e
    return stable_baselines3


def specs_from_config(rl: dict[str, Any]) -> tuple[dict[str, Any], ObsSpec, ObjectNavReward]:
    """``rl`` config → (ProcHouseEnv kwargs, observation spec, reward)."""
    env = dict(rl.get("env") or {})
    o = dict(rl.get("obs") or {})
    obs = ObsSpec(int(o.get("width", 80)), int(o.get("height", 60)), float(o.get("max_depth_m", 5.0)),
                  float(o.get("gps_scale_m", 10.0)))
    r = dict(rl.get("reward") or {})
    reward = ObjectNavReward(float(r.get("success", 2.5)), float(r.get("slack", -0.01)),
                             float(r.get("distance_weight", 1.0)), float(r.get("failed_stop", 0.0)))
    return env, obs, reward


def make_vec_env(rl: dict[str, Any], n_envs: int | None = None, seed: int | None = None) -> Any:
    """The ``n_envs`` training envs, ``DummyVecEnv`` (one process) or ``SubprocVecEnv`` (``rl.vec_env``)."""
    _require_sb3()
    env_kwargs, obs, reward = specs_from_config(rl)
    n = int(rl.get("n_envs", 1) if n_envs is None else n_envs)
    base = int(rl.get("seed", 0) if seed is None else seed)
    fns = [make_env_fn(env_kwargs, obs, reward, base + 1000 * i) for i in range(n)]
    return vec_env_of(fns, str(rl.get("vec_env", "dummy")), "rl.vec_env")


def vec_env_of(fns: list[Any], kind: str, field: str) -> Any:
    """``DummyVecEnv`` (``kind`` dummy: one process) or ``SubprocVecEnv`` (subproc) of the env factories."""
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if kind == "dummy":
        return DummyVecEnv(fns)
    if kind == "subproc":
        return SubprocVecEnv(fns, start_method="forkserver")
    raise ConfigError("must be dummy or subproc", field=field, value=kind)


def _validate(rl: dict[str, Any]) -> None:
    for key in ("steps", "n_envs", "n_steps", "batch_size", "n_epochs"):
        v = rl.get(key)
        if not isinstance(v, int) or v < (0 if key == "steps" else 1):
            raise ConfigError("must be an integer >= 0" if key == "steps" else "must be an integer > 0",
                              field=f"rl.{key}", value=v)
    if rl["steps"] == 0 and not int((rl.get("bc") or {}).get("epochs", 0) or 0):
        raise ConfigError("0 trains nothing: give rl.bc.epochs > 0 to clone demonstrations only", field="rl.steps",
                          value=0)
    algo_class(rl)
    if not float(rl.get("lr", 0)) > 0:
        raise ConfigError("must be > 0", field="rl.lr", value=rl.get("lr"))
    if (rl["n_steps"] * rl["n_envs"]) % rl["batch_size"]:
        raise ConfigError(f"rl.n_steps x rl.n_envs ({rl['n_steps'] * rl['n_envs']}) must be a multiple of it",
                          field="rl.batch_size", value=rl["batch_size"])
    check_max_minutes(rl, "rl")


def check_max_minutes(rl: dict[str, Any], block: str) -> float | None:
    """``<block>.max_minutes`` as a float (``None``: no limit); a value that is not > 0 is a ConfigError."""
    mm = rl.get("max_minutes")
    if mm is None:
        return None
    try:
        ok = float(mm) > 0
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ConfigError("must be > 0 (or null)", field=f"{block}.max_minutes", value=mm)
    return float(mm)


def curve_callback(path: Path, max_minutes: float | None = None, low_steps_of: Any = None) -> Any:
    """An SB3 callback writing one ``curve.csv`` row per rollout (steps, [low-level env steps,]
    wall s, the info buffer's reward / length / success means, episodes in it) and stopping the
    run after ``max_minutes`` of wall time (``.stopped_early`` says whether it did).
    ``low_steps_of``: a vec env whose ``low_steps`` attribute counts low-level steps (the goal env)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Curve(BaseCallback):
        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()
            self.stopped_early = False
            new = not path.exists()
            self.f = path.open("a", newline="")
            self.w = csv.writer(self.f)
            if new:
                head = ["decisions", "env_steps"] if low_steps_of is not None else ["env_steps"]
                self.w.writerow(head + ["wall_s", "ep_rew_mean", "ep_len_mean", "success_rate", "episodes"])

        def _on_rollout_end(self) -> None:
            eps = list(self.model.ep_info_buffer)
            succ = list(self.model.ep_success_buffer)
            row: list[Any] = [self.num_timesteps]
            if low_steps_of is not None:
                row.append(int(sum(low_steps_of.get_attr("low_steps"))))
            self.w.writerow(row + [round(time.perf_counter() - self.t0, 1),
                                   round(float(np.mean([e["r"] for e in eps])), 4) if eps else "",
                                   round(float(np.mean([e["l"] for e in eps])), 2) if eps else "",
                                   round(float(np.mean(succ)), 4) if succ else "", len(eps)])
            self.f.flush()

        def _on_step(self) -> bool:
            if max_minutes is not None and time.perf_counter() - self.t0 > 60.0 * max_minutes:
                self.stopped_early = True
                return False
            return True

        def _on_training_end(self) -> None:
            self.f.close()

    return Curve()


def build_model(rl: dict[str, Any], env: Any, out_dir: Path) -> Any:
    """A new model of ``rl.algo`` or, with ``rl.resume``, the saved one on ``env``."""
    _require_sb3()
    _, obs, _ = specs_from_config(rl)
    model, resumed = ppo_model(rl, env, out_dir, "rl")
    if not resumed:
        # the policy's observation spec travels inside the checkpoint (agent=ppo reads it back)
        model.revolt_obs = {"width": obs.width, "height": obs.height, "max_depth_m": obs.max_depth_m,
                            "gps_scale_m": obs.gps_scale_m}
    return model


#: ``rl.algo``: the SB3 class and its policy for the ``Dict`` observation
ALGOS = ("ppo", "recurrent_ppo")


def algo_class(rl: dict[str, Any], block: str = "rl") -> tuple[Any, str]:
    """``(class, policy name)`` of ``<block>.algo``: ``ppo`` (SB3's PPO, the feed-forward
    ``MultiInputPolicy``) or ``recurrent_ppo`` (sb3-contrib's RecurrentPPO, ``MultiInputLstmPolicy``:
    an LSTM after the same NatureCNN + MLP features, the memory an end-to-end ObjectNav agent needs)."""
    algo = str(rl.get("algo", "ppo"))
    if algo == "ppo":
        from stable_baselines3 import PPO

        return PPO, "MultiInputPolicy"
    if algo == "recurrent_ppo":
        try:
            from sb3_contrib import RecurrentPPO
        except ImportError as e:  # pragma: no cover - the rl extra is installed by make venv
            raise ImportError(f"{block}.algo=recurrent_ppo needs sb3-contrib: pip install -e '.[rl]' "
                              "(sb3-contrib==2.9.2)") from e
        return RecurrentPPO, "MultiInputLstmPolicy"
    raise ConfigError(f"must be one of {', '.join(ALGOS)}", field=f"{block}.algo", value=algo)


def ppo_model(rl: dict[str, Any], env: Any, out_dir: Path, block: str, algo: str | None = None) -> tuple[Any, bool]:
    """``(model, resumed)``: the saved model of ``<block>.resume`` on ``env``, or a new one of
    ``algo`` (default ``<block>.algo``) with the block's hyper-parameters (TensorBoard under ``out_dir/tb``)."""

    tb = str(out_dir / "tb") if rl.get("tensorboard", True) else None
    cls, policy = algo_class({"algo": algo or rl.get("algo", "ppo")}, block)
    resume = rl.get("resume")
    if resume:
        path = Path(str(resume))
        if not path.is_file():
            raise CheckpointError("no such checkpoint to resume", field=f"{block}.resume", value=str(path))
        return cls.load(str(path), env=env, device=rl.get("device", "auto"), tensorboard_log=tb), True
    return cls(
        policy, env, learning_rate=float(rl["lr"]), n_steps=int(rl["n_steps"]),
        batch_size=int(rl["batch_size"]), n_epochs=int(rl["n_epochs"]), gamma=float(rl.get("gamma", 0.99)),
        gae_lambda=float(rl.get("gae_lambda", 0.95)), clip_range=float(rl.get("clip_range", 0.2)),
        ent_coef=float(rl.get("ent_coef", 0.01)), vf_coef=float(rl.get("vf_coef", 0.5)),
        max_grad_norm=float(rl.get("max_grad_norm", 0.5)), tensorboard_log=tb, seed=int(rl.get("seed", 0)),
        device=rl.get("device", "auto"), verbose=0,
    ), False


def freeze_actor(policy: Any) -> list[Any]:
    """Stop the gradients of everything the action distribution depends on (the features, the
    actor's LSTM and MLP, the action head), so that PPO's updates fit the critic alone; returns
    the parameters frozen (``requires_grad_(True)`` them to thaw)."""
    critic = ("value_net", "lstm_critic", "mlp_extractor.value_net", "critic", "vf_features_extractor")
    out = [p for n, p in policy.named_parameters() if not n.startswith(critic) and p.requires_grad]
    for p in out:
        p.requires_grad_(False)
    return out


def learn_after_clone(model: Any, steps: int, warm: int, callbacks: list[Any], name: str, resume: bool) -> None:
    """Run ``steps`` env steps (goal decisions for SemExp) of PPO; the first ``warm`` of them with the
    actor frozen (:func:`freeze_actor`), so that the critic is fitted to a cloned actor before RL
    moves it (PIRLNav's critic warm-up: a fresh critic's advantages would otherwise undo the
    cloning). ``warm`` 0: plain PPO; ``resume``: the step count goes on from the checkpoint's."""
    warm = min(max(int(warm), 0), int(steps))
    if warm > 0:
        frozen = freeze_actor(model.policy)
        try:
            model.learn(total_timesteps=warm, callback=callbacks, reset_num_timesteps=not resume,
                        tb_log_name=name, progress_bar=False)
        finally:
            for prm in frozen:
                prm.requires_grad_(True)
    if int(steps) - warm > 0:
        model.learn(total_timesteps=int(steps) - warm, callback=callbacks, reset_num_timesteps=not (resume or warm > 0),
                    tb_log_name=name, progress_bar=False)


def pretrain(rl: dict[str, Any], model: Any, out: Path) -> dict[str, Any]:
    """PIRLNav's first stage: record (or load from the cache) the ``rl.bc.demos`` demonstrations
    and clone them into ``model.policy`` (:func:`revolt.rl.bc.behaviour_clone`; STOP relabelled with
    ``rl.bc.relabel_stop``); then ``rl.bc.dagger.rounds`` DAgger rounds (the clone drives, the expert
    labels, clone again on every recording so far); writes ``bc_policy.zip`` (the cloned policy,
    loadable by ``agent=ppo``) and ``bc_curve.csv`` (the last clone's).
    Returns the cloning figures (they go into metrics.json under ``bc``)."""
    from revolt.rl.bc import behaviour_clone, dagger_rounds, run_dagger
    from revolt.rl.demos import Demos, collect, record, summary

    bc = dict(rl.get("bc") or {})
    d = dict(bc.get("demos") or {})
    rounds = dagger_rounds(bc, "rl.bc.dagger")
    env_kwargs, spec, _ = specs_from_config(rl)
    demo_env = {"grammar": env_kwargs.get("grammar"), "houses": int(d.get("houses", 32)),
                "house_seed": int(d.get("house_seed", 6_100_000)), "min_geodesic_m": float(d.get("min_geodesic_m", 1.0)),
                "max_geodesic_m": float(d.get("max_geodesic_m", 30.0))}
    expert = [str(x) for x in (d.get("expert") or ["agent=frontier"])]
    path = Path(str(d["path"])) if d.get("path") else collect(
        expert, demo_env, spec, int(d.get("episodes", 100)), int(d.get("seed", 0)), int(d.get("max_steps", 500)),
        str(bc.get("cache_dir") or Path("~/.cache/revolt/cache").expanduser()), force=bool(d.get("force", False)))
    demos = Demos.load(path)
    got = demos.meta.get("obs") or {}
    if [got.get("width"), got.get("height")] != [spec.width, spec.height]:
        raise ConfigError(f"demonstrations at {got.get('width')}x{got.get('height')}, the policy sees "
                          f"{spec.width}x{spec.height}", field="rl.bc.demos.path", value=str(path))
    if bc.get("relabel_stop") and demos.stop_ok is None:
        raise ConfigError(f"{path} has no stop_ok per step (recorded before revolt.rl.demos version 2): record it "
                          "again", field="rl.bc.relabel_stop", value=True)
    log.info("bc: demonstrations %s: %s", path, json.dumps(summary(demos)))

    def clone(data: Demos) -> dict[str, Any]:
        return behaviour_clone(model.policy, data, epochs=int(bc["epochs"]), lr=float(bc.get("lr", 1e-4)),
                               batch_episodes=int(bc.get("batch_episodes", 4)),
                               val_episodes=int(bc.get("val_episodes", 8)), balance=float(bc.get("balance", 0.5)),
                               seed=int(rl.get("seed", 0)), max_minutes=check_max_minutes(bc, "rl.bc"),
                               relabel_stop=bool(bc.get("relabel_stop", False)))

    def drive(r: int, episodes: int, seed: int, beta: float) -> Demos:  # DAgger: the clone drives, the expert labels
        from revolt.agents.ppo import PPOAgent

        model.save(str(out / f"dagger_round{r}_driver.zip"))
        driver = PPOAgent(checkpoint=str(out / f"dagger_round{r}_driver.zip"), deterministic=True)
        return record(expert, demo_env, spec, episodes, seed, int(d.get("max_steps", 500)), driver=driver, beta=beta)

    res, dagger = run_dagger(bc, rounds, demos, clone(demos), int(d.get("seed", 0)), drive, clone, out, "steps")
    with (out / "bc_curve.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(res["curve"][0]) if res["curve"] else ["epoch"])
        w.writeheader()
        w.writerows(res["curve"])
    model.save(str(out / BC_NAME))
    return {**{k: v for k, v in res.items() if k != "curve"}, "demos": str(path), "demos_summary": summary(demos),
            "dagger": dagger, "checkpoint": str(out / BC_NAME)}


def train_ppo(rl: dict[str, Any], out_dir: str | os.PathLike) -> dict[str, Any]:
    """Train (or resume) PPO for ``rl.steps`` env steps; returns the metrics written to metrics.json."""
    _require_sb3()
    import torch
    from stable_baselines3.common.callbacks import CheckpointCallback

    _validate(rl)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if rl.get("threads"):
        torch.set_num_threads(int(rl["threads"]))
    env = make_vec_env(rl)
    try:
        model = build_model(rl, env, out)
        bc = pretrain(rl, model, out) if int((rl.get("bc") or {}).get("epochs", 0) or 0) > 0 and not rl.get("resume") \
            else None
        start = int(model.num_timesteps)
        every = int(rl.get("checkpoint_every", 0) or 0)
        curve = curve_callback(out / "curve.csv", check_max_minutes(rl, "rl"))
        cbs: list[Any] = [curve]
        if every:
            cbs.append(CheckpointCallback(max(every // env.num_envs, 1), str(out / "checkpoints"), name_prefix="ppo"))
        t0, c0 = time.perf_counter(), time.process_time()
        # the critic warm-up follows a clone: this run's, or a resumed one (rl.resume=RUN/bc_policy.zip)
        warm = int((rl.get("bc") or {}).get("critic_warmup_steps", 0) or 0) if bc is not None or rl.get("resume") else 0
        # rl.steps=0 with rl.bc: behaviour cloning only
        learn_after_clone(model, int(rl["steps"]), warm, cbs, "ppo", bool(rl.get("resume")))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        model.save(str(out / FINAL_NAME))
        done = int(model.num_timesteps) - start
        metrics = {
            "task": "ppo", "steps_trained": done, "stopped_at_max_minutes": bool(getattr(curve, "stopped_early", False)),
            "total_steps": int(model.num_timesteps), "n_envs": env.num_envs,
            "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
            "env_steps_per_s": round(done / max(wall, 1e-9), 1),
            "env_steps_per_cpu_s": round(done / max(cpu, 1e-9), 1),
            **buffer_stats(model, "ep_length_mean", 1),
            "algo": str(rl.get("algo", "ppo")), "bc": bc,
            "checkpoint": str(out / FINAL_NAME),
        }
    finally:
        env.close()
    return write_metrics(out, metrics, "ppo")


def buffer_stats(model: Any, length_key: str, length_digits: int) -> dict[str, Any]:
    """The episodes in SB3's info buffer: their count, mean reward, mean length (``length_key``)
    and success rate (``None`` where there are none)."""
    eps = list(model.ep_info_buffer or [])
    succ = list(model.ep_success_buffer or [])
    return {
        "episodes_in_buffer": len(eps),
        "ep_reward_mean": round(float(np.mean([e["r"] for e in eps])), 4) if eps else None,
        length_key: round(float(np.mean([e["l"] for e in eps])), length_digits) if eps else None,
        "success_rate": round(float(np.mean(succ)), 4) if succ else None,
    }


def write_metrics(out: Path, metrics: dict[str, Any], task: str) -> dict[str, Any]:
    """Write ``out/metrics.json``, log it under ``task``; return ``metrics``."""
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    log.info("%s: %s", task, json.dumps(metrics))
    return metrics


def run_from_config(cfg: DictConfig) -> dict[str, Any]:
    rl = OmegaConf.to_container(cfg.rl, resolve=True)
    assert isinstance(rl, dict)
    out = cfg.get("paths", {}).get("output_dir") if cfg.get("paths") else None
    cache = cfg.get("paths", {}).get("cache_dir") if cfg.get("paths") else None
    if isinstance(rl.get("bc"), dict) and not rl["bc"].get("cache_dir") and cache:
        rl["bc"]["cache_dir"] = str(cache)  # demonstrations are cached with the other derived data
    return train_ppo(rl, out or os.getcwd())
