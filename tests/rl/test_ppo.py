"""agent=ppo end to end: a few hundred PPO steps, checkpoints, resume, and the agent evaluating episodes."""
from __future__ import annotations

import csv
import json
import zipfile

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from revolt.agents.ppo import PPOAgent  # noqa: E402
from revolt.errors import ConfigError  # noqa: E402
from revolt.priors.checkpoint import CheckpointError  # noqa: E402
from revolt.rl.env import ACTIONS  # noqa: E402
from revolt.rl.train import FINAL_NAME, train_ppo  # noqa: E402
from revolt.simulators.gym_env import ProcHouseEnv  # noqa: E402
from revolt.types import AgentContext, Action  # noqa: E402

ENV = {"grammar": "default", "houses": 2, "n_rooms": 3, "max_steps": 40, "simulator": {"width": 64, "height": 48}}


def rl_cfg(**over):
    cfg = {"steps": 128, "n_envs": 2, "vec_env": "dummy", "lr": 3e-4, "n_steps": 32, "batch_size": 32,
           "n_epochs": 2, "seed": 0, "checkpoint_every": 64, "threads": 1, "device": "cpu", "tensorboard": True,
           "env": ENV, "obs": {"width": 40, "height": 36}}
    cfg.update(over)
    return cfg


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo")
    return out, train_ppo(rl_cfg(), out)


def test_training_writes_policy_checkpoints_metrics_and_tensorboard(trained):
    out, m = trained
    assert m["steps_trained"] == m["total_steps"] == 128 and m["n_envs"] == 2
    assert (out / FINAL_NAME).is_file() and zipfile.is_zipfile(out / FINAL_NAME)
    assert sorted(p.name for p in (out / "checkpoints").glob("*.zip")) == ["ppo_128_steps.zip", "ppo_64_steps.zip"]
    assert list((out / "tb").rglob("events.out.tfevents.*"))
    assert json.loads((out / "metrics.json").read_text())["steps_trained"] == 128
    assert m["env_steps_per_cpu_s"] > 0 and m["stopped_at_max_minutes"] is False
    rows = list(csv.DictReader((out / "curve.csv").open()))  # one row per rollout of 32 steps x 2 envs
    assert [int(r["env_steps"]) for r in rows] == [64, 128] and all(float(r["wall_s"]) >= 0 for r in rows)


def test_max_minutes_stops_and_saves_the_policy(tmp_path):
    m = train_ppo(rl_cfg(steps=100_000, max_minutes=1e-6, checkpoint_every=0, tensorboard=False), tmp_path)
    assert m["stopped_at_max_minutes"] is True and 0 < m["steps_trained"] < 100_000
    assert (tmp_path / FINAL_NAME).is_file()


def test_resume_continues_the_step_count(trained, tmp_path):
    out, _ = trained
    m = train_ppo(rl_cfg(steps=64, resume=str(out / "checkpoints" / "ppo_64_steps.zip")), tmp_path)
    assert m["steps_trained"] == 64 and m["total_steps"] == 128


def test_agent_evaluates_episodes_with_the_trained_policy(trained):
    out, _ = trained
    agent = PPOAgent(checkpoint=str(out / FINAL_NAME))
    assert agent.spec.width == 40 and agent.spec.height == 36
    env = ProcHouseEnv(**{**ENV, "simulator": {"width": 80, "height": 60}})  # another resolution than in training
    allowed = {int(a) for a in ACTIONS}
    for ep in range(2):
        obs, info = env.reset(seed=10 + ep)
        sim = env.sim
        agent.seed(ep)
        agent.reset(AgentContext(target=info["object_category"], camera=sim.camera))
        steps, done = 0, False
        while not done:
            a = agent.act(obs)
            assert a in allowed
            obs, _, term, trunc, info = env.step(a)
            steps += 1
            done = term or trunc
        assert 1 <= steps <= ENV["max_steps"]
        assert 0.0 <= info["spl"] <= 1.0
    # deterministic: the same observation, the same action, whatever the seed
    obs, info = env.reset(seed=3)
    agent.reset(AgentContext(target=info["object_category"], camera=env.sim.camera))
    acts = set()
    for s in range(3):
        agent.seed(s)
        acts.add(agent.act(obs))
    assert len(acts) == 1
    env.close()


def test_missing_or_foreign_checkpoints_are_refused(tmp_path):
    with pytest.raises(CheckpointError, match="no such PPO checkpoint"):
        PPOAgent(checkpoint=str(tmp_path / "nope.zip"))
    junk = tmp_path / "junk.zip"
    junk.write_bytes(b"not a zip")
    with pytest.raises(CheckpointError, match="not a Stable-Baselines3 PPO checkpoint"):
        PPOAgent(checkpoint=str(junk))
    # a PPO of another task (a Box observation, 2 actions)
    import gymnasium as gym
    from stable_baselines3 import PPO

    other = PPO("MlpPolicy", gym.make("CartPole-v1"), n_steps=16, batch_size=16, device="cpu")
    other.save(str(tmp_path / "cartpole.zip"))
    with pytest.raises(CheckpointError, match="revolt observation spec"):
        PPOAgent(checkpoint=str(tmp_path / "cartpole.zip"))


def test_the_shipped_policy_is_the_config_default_and_acts():
    from revolt.agents.ppo import shipped_checkpoint
    from revolt.types import CameraIntrinsics, CameraModel

    assert shipped_checkpoint().is_file()
    agent = PPOAgent()  # checkpoint: null = the shipped policy
    assert agent.spec is not None and agent.debug_state()["checkpoint"] == str(shipped_checkpoint())
    agent.reset(AgentContext(target="chair", camera=CameraModel(CameraIntrinsics(64, 48, 79.0))))
    obs = {"rgb": np.zeros((48, 64, 3), np.uint8), "depth": np.full((48, 64), 2.0, np.float32),
           "gps": np.zeros(2, np.float32), "compass": np.zeros(1, np.float32)}
    assert agent.act(obs) in {int(a) for a in ACTIONS}


def test_a_checkpoint_for_another_image_size_is_refused(trained, tmp_path):
    out, _ = trained
    from stable_baselines3 import PPO

    model = PPO.load(str(out / FINAL_NAME), device="cpu")
    model.revolt_obs = {**model.revolt_obs, "width": 64}  # says 64 px wide, the network was built for 40
    model.save(str(tmp_path / "bad.zip"))
    with pytest.raises(CheckpointError, match="observation space"):
        PPOAgent(checkpoint=str(tmp_path / "bad.zip"))


@pytest.mark.parametrize("over,field", [({"steps": 0}, "rl.steps"), ({"batch_size": 48}, "rl.batch_size"),
                                        ({"lr": -1.0}, "rl.lr"), ({"vec_env": "threads"}, "rl.vec_env"),
                                        ({"max_minutes": 0}, "rl.max_minutes"),
                                        ({"max_minutes": "soon"}, "rl.max_minutes")])
def test_bad_training_config_names_the_field(over, field, tmp_path):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        train_ppo(rl_cfg(**over), tmp_path)


def _train_cli(tmp_path, *overrides):
    import os
    import subprocess
    import sys

    env = {**os.environ, "REVOLT_HOME": str(tmp_path / "home"), "MPLCONFIGDIR": str(tmp_path / "mpl")}
    code = "from revolt.cli.train import main; main()"
    return subprocess.run([sys.executable, "-c", code, *overrides, f"hydra.run.dir={tmp_path / 'run'}"],
                          capture_output=True, text=True, env=env, timeout=600)


def test_revolt_train_task_ppo_runs_from_the_command_line(tmp_path):
    r = _train_cli(tmp_path, "task=ppo", "rl.steps=64", "rl.n_envs=1", "rl.n_steps=32", "rl.batch_size=32",
                   "rl.n_epochs=1", "rl.checkpoint_every=0", "rl.env.grammar=default", "rl.env.houses=1",
                   "+rl.env.n_rooms=3", "rl.env.simulator.width=64", "rl.env.simulator.height=48",
                   "rl.obs.width=40", "rl.obs.height=36")
    assert r.returncode == 0, r.stderr[-2000:]
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert m["task"] == "ppo" and m["steps_trained"] == 64
    assert (tmp_path / "run" / FINAL_NAME).is_file() and not (tmp_path / "run" / "checkpoints").exists()


def test_revolt_train_refuses_an_unknown_task(tmp_path):
    r = _train_cli(tmp_path, "task=dqn")
    assert r.returncode != 0 and "task" in r.stderr and "dqn" in r.stderr


def test_rl_benchmark_reports_rollout_and_training_rates_for_1_and_2_envs():
    from omegaconf import OmegaConf

    from revolt.simulators.bench import rl_benchmark

    out = rl_benchmark(OmegaConf.create({"seed": 0, "rl_bench": {"steps": 32, "warmup": 5, "houses": 1, "n_envs": [1, 2],
                                                                     "grammar": "default", "n_rooms": 3}}))
    for n in (1, 2):
        r = out[f"n_envs_{n}"]
        assert r["train_steps"] >= 32 and r["rollout_steps"] == 32
        assert r["rollout_steps_per_s_cpu"] > 0 and r["train_steps_per_s_cpu"] > 0


def _episode_observations(n: int):
    env = ProcHouseEnv(**ENV)
    obs, info = env.reset(seed=5)
    out = [obs]
    for a in [int(Action.TURN_LEFT), int(Action.MOVE_FORWARD)] * (n // 2):
        obs, *_ = env.step(a)
        out.append(obs)
    cam = env.sim.camera
    env.close()
    return out, info["object_category"], cam


def test_stop_threshold_reads_the_policys_own_probabilities_with_its_lstm_state():
    """The shipped (recurrent) policy: its probabilities, carried step by step, give the same
    argmax as SB3's own predict over a whole sequence; the threshold rule STOPs exactly when
    P(STOP) reaches it and otherwise takes the best move."""
    observations, target, cam = _episode_observations(12)
    own = PPOAgent()
    thr = PPOAgent(stop_threshold=0.5)
    assert own.recurrent and thr.recurrent
    for ag in (own, thr):
        ag.reset(AgentContext(target=target, camera=cam))
    from revolt.rl.env import policy_observation

    for obs in observations:
        expected = own.act(obs)
        x = policy_observation(obs, target, thr.spec)
        p = thr._probs(x)  # advances thr's LSTM state by one step, as act() would
        assert p.shape == (len(ACTIONS),) and p.sum() == pytest.approx(1.0, abs=1e-5)
        assert int(ACTIONS[int(np.argmax(p))]) == expected
        stop = ACTIONS.index(Action.STOP)
        rule = thr._thresholded(p)
        if p[stop] >= 0.5:
            assert rule == stop
        else:
            q = p.copy()
            q[stop] = -1
            assert rule == int(np.argmax(q)) and rule != stop
    # the rule on hand-made probabilities
    thr.stop_threshold = 0.2
    stop = ACTIONS.index(Action.STOP)
    p = np.zeros(len(ACTIONS))
    p[stop], p[(stop + 1) % len(p)], p[(stop + 2) % len(p)] = 0.19, 0.3, 0.51
    assert thr._thresholded(p) == (stop + 2) % len(p)
    p[stop], p[(stop + 2) % len(p)] = 0.2, 0.5
    assert thr._thresholded(p) == stop


def test_a_stop_threshold_outside_0_1_is_a_config_error():
    with pytest.raises(ConfigError, match="agent.stop_threshold"):
        PPOAgent(stop_threshold=1.5)
    with pytest.raises(ConfigError, match="agent.stop_threshold"):
        PPOAgent(stop_threshold=0.0)
