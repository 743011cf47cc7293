"""Demonstrations through the Gymnasium environment, behaviour cloning (feed-forward and recurrent),
and agent=ppo acting with a recurrent (RecurrentPPO) checkpoint."""
from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

from revolt.agents.ppo import PPOAgent  # noqa: E402
from revolt.errors import ConfigError  # noqa: E402
from revolt.rl.bc import action_weights, behaviour_clone  # noqa: E402
from revolt.rl.demos import Demos, cache_path, collect, record  # noqa: E402
from revolt.rl.env import ACTIONS, ObsSpec, policy_observation  # noqa: E402
from revolt.rl.train import BC_NAME, FINAL_NAME, make_vec_env, ppo_model, train_ppo  # noqa: E402
from revolt.simulators.gym_env import ProcHouseEnv  # noqa: E402
from revolt.types import Action, AgentContext  # noqa: E402

ENV = {"grammar": "default", "houses": 2, "n_rooms": 3, "max_steps": 40, "simulator": {"width": 64, "height": 48}}
DEMO_ENV = {"grammar": "default", "houses": 2, "house_seed": 6100000, "n_rooms": 3, "max_geodesic_m": 8.0}
SPEC = ObsSpec(40, 36)


def rl_cfg(**over):
    cfg = {"steps": 0, "n_envs": 1, "vec_env": "dummy", "lr": 3e-4, "n_steps": 32, "batch_size": 32, "n_epochs": 1,
           "seed": 0, "checkpoint_every": 0, "threads": 1, "device": "cpu", "tensorboard": False,
           "algo": "recurrent_ppo", "env": ENV, "obs": {"width": 40, "height": 36}}
    cfg.update(over)
    return cfg


@pytest.fixture(scope="module")
def demos():
    return record(["agent=frontier"], DEMO_ENV, SPEC, 3, seed=0, max_steps=30)


def test_recording_holds_the_experts_steps_at_the_policys_resolution(demos):
    d = demos
    assert len(d.episodes) == 3 and len(d) == sum(e["steps"] for e in d.episodes)
    assert d.rgbd.shape == (len(d), 36, 40, 4) and d.rgbd.dtype == np.uint8 and d.state.shape == (len(d), 25)
    assert [s.start for s in d.episode_slices()] == [e["first"] for e in d.episodes]
    assert set(np.unique(d.action)) <= set(range(len(ACTIONS)))
    for e, s in zip(d.episodes, d.episode_slices()):
        assert 1 <= e["steps"] <= 30 and s.stop - s.start == e["steps"]
        # the goal one-hot is the episode's target, on every step
        assert (d.state[s, 4:].argmax(1) == d.state[s.start, 4:].argmax()).all()
        # an episode ends at the expert's STOP or at the step budget
        assert e["stopped"] == (int(d.action[s.stop - 1]) == ACTIONS.index(Action.STOP))
        assert e["stopped"] or e["steps"] == 30
    # the first frame is what the environment shows at reset, seen through the policy's preprocessing
    from revolt.eval.pool import compose_eval

    sim = {k: v for k, v in compose_eval(["agent=frontier"])["simulator"].items() if k not in ("type", "faults")}
    env = ProcHouseEnv(simulator=sim, max_steps=30, **DEMO_ENV)
    obs, _ = env.reset(seed=0)
    x = policy_observation(obs, env.episode.object_category, SPEC)
    first_id = env.episode.episode_id
    env.close()
    assert np.array_equal(x["rgbd"], d.rgbd[0]) and np.array_equal(x["state"], d.state[0])
    assert d.episodes[0]["id"] == first_id


def test_recordings_round_trip_and_are_cached(demos, tmp_path):
    p = demos.save(tmp_path / "d.npz")
    e = Demos.load(p)
    assert np.array_equal(e.rgbd, demos.rgbd) and np.array_equal(e.action, demos.action)
    assert e.episodes == demos.episodes and e.meta["expert"] == ["agent=frontier"]
    sub = e.select([2, 0])
    assert [x["id"] for x in sub.episodes] == [demos.episodes[2]["id"], demos.episodes[0]["id"]]
    assert len(sub) == demos.episodes[2]["steps"] + demos.episodes[0]["steps"] and sub.episode_start[0]
    # collect records once, then returns the cached file; another key (seed) is another file
    a = collect(["agent=frontier"], DEMO_ENV, SPEC, 1, 0, 10, tmp_path)
    t = a.stat().st_mtime_ns
    assert collect(["agent=frontier"], DEMO_ENV, SPEC, 1, 0, 10, tmp_path) == a and a.stat().st_mtime_ns == t
    assert cache_path(["agent=frontier"], DEMO_ENV, SPEC, 1, 1, 10, tmp_path) != a
    (tmp_path / "junk.npz").write_bytes(b"nope")
    with pytest.raises(ValueError, match="junk.npz: not a demonstrations file"):
        Demos.load(tmp_path / "junk.npz")


def test_action_weights_follow_the_formula():
    acts = np.array([1] * 6 + [2] * 3 + [0] * 1)  # no turn_right
    w = action_weights(acts, 1.0)
    n = np.array([1, 6, 3, 0])
    raw = np.where(n > 0, 10 / (4 * np.maximum(n, 1)), 0.0)
    assert np.allclose(w, raw / ((raw * n).sum() / 10))
    assert w[3] == 0.0 and w[0] > w[2] > w[1]
    assert np.allclose(action_weights(acts, 0.0)[:3], 1.0)
    assert np.isclose((action_weights(acts, 0.5) * n).sum() / n.sum(), 1.0)  # mean weight 1


def _memory_demos(n_eps: int, length: int, seed: int) -> Demos:
    """The action of every step is given by a cue seen only on the episode's first step (state[4]),
    the frames are blank: only a policy that remembers can do better than the majority."""
    rng = np.random.default_rng(seed)
    rgbd, state, act, start = [], [], [], []
    for _ in range(n_eps):
        cue = int(rng.integers(2))
        for t in range(length):
            rgbd.append(np.zeros((36, 40, 4), np.uint8))
            s = np.zeros(25, np.float32)
            s[4] = (1.0 if cue else -1.0) if t == 0 else 0.0
            state.append(s)
            act.append(ACTIONS.index(Action.TURN_LEFT) if cue else ACTIONS.index(Action.TURN_RIGHT))
            start.append(t == 0)
    return Demos({"rgbd": np.array(rgbd), "state": np.array(state)}, np.array(act), np.array(start),
                 [{} for _ in range(n_eps)], {})


@pytest.mark.parametrize("algo", ["recurrent_ppo", "ppo"])
def test_only_the_recurrent_clone_remembers_what_it_saw_at_the_start(algo, tmp_path):
    env = make_vec_env(rl_cfg(algo=algo))
    try:
        model, _ = ppo_model(rl_cfg(algo=algo), env, tmp_path, "rl")
        d = _memory_demos(48, 6, 0)
        res = behaviour_clone(model.policy, d, epochs=40, lr=1e-3, batch_episodes=8, val_episodes=16, balance=0.0)
    finally:
        env.close()
    assert res["recurrent"] is (algo == "recurrent_ppo")
    assert res["val_majority"] <= 0.7 and res["kept_epoch"] is not None
    if algo == "recurrent_ppo":
        assert res["val_accuracy"] >= 0.95, res["curve"][-3:]
    else:  # a frame-by-frame policy sees the cue on the first step only
        assert res["val_accuracy"] <= 0.8, res["curve"][-3:]


def test_bc_only_training_writes_a_recurrent_policy_the_agent_acts_with(demos, tmp_path):
    path = demos.save(tmp_path / "demos.npz")
    bad = dict(rl_cfg(), bc={"epochs": 2, "demos": {"path": str(path)}})
    with pytest.raises(ConfigError, match=r"rl\.bc\.demos\.path"):  # recorded at 40x36, the policy sees 48x36
        train_ppo({**bad, "obs": {"width": 48, "height": 36}}, tmp_path / "bad")
    m = train_ppo(dict(rl_cfg(), bc={"epochs": 2, "val_episodes": 1, "demos": {"path": str(path)}}), tmp_path / "run")
    assert m["steps_trained"] == 0 and m["algo"] == "recurrent_ppo"
    bc = m["bc"]
    assert bc["epochs_run"] == 2 and bc["recurrent"] is True and bc["train_episodes"] == 2
    assert json.loads((tmp_path / "run" / "metrics.json").read_text())["bc"]["kept_epoch"] in (1, 2)
    assert (tmp_path / "run" / BC_NAME).is_file() and (tmp_path / "run" / FINAL_NAME).is_file()
    assert len((tmp_path / "run" / "bc_curve.csv").read_text().splitlines()) == 3
    agent = PPOAgent(checkpoint=str(tmp_path / "run" / BC_NAME))
    assert agent.recurrent and agent.debug_state()["recurrent"] is True
    env = ProcHouseEnv(**ENV)
    obs, info = env.reset(seed=1)
    agent.reset(AgentContext(target=info["object_category"], camera=env.sim.camera))
    first = [agent.act(obs) for _ in range(3)]
    state_after = agent._state
    assert state_after is not None and all(a in {int(x) for x in ACTIONS} for a in first)
    agent.reset(AgentContext(target=info["object_category"], camera=env.sim.camera))
    assert agent._state is None and agent._start  # a new episode starts from a zero LSTM state
    assert agent.act(obs) == first[0]  # deterministic, and the same state at the start
    env.close()


def test_a_bad_algo_or_nothing_to_train_names_the_field(tmp_path):
    with pytest.raises(ConfigError, match=r"rl\.algo"):
        train_ppo(rl_cfg(algo="a2c", steps=64), tmp_path)
    with pytest.raises(ConfigError, match=r"rl\.steps"):  # 0 steps and no cloning trains nothing
        train_ppo(rl_cfg(steps=0), tmp_path)


def test_critic_warm_up_leaves_the_cloned_actor_as_it_is_then_ppo_fine_tunes_it(demos, tmp_path):
    import torch

    from revolt.rl.train import freeze_actor

    env = make_vec_env(rl_cfg())
    try:
        model, _ = ppo_model(rl_cfg(), env, tmp_path, "rl")
        before = {n: p.detach().clone() for n, p in model.policy.named_parameters()}
        frozen = freeze_actor(model.policy)
        model.learn(total_timesteps=32)
        for p in frozen:
            p.requires_grad_(True)
        moved = {n for n, p in model.policy.named_parameters() if not torch.equal(p, before[n])}
    finally:
        env.close()
    assert moved and all(n.startswith(("value_net", "lstm_critic", "mlp_extractor.value_net")) for n in moved)
    assert "action_net.weight" not in moved and "lstm_actor.weight_ih_l0" not in moved
    # the whole recipe: clone, warm the critic up for 32 steps, then PPO for the other 32
    path = demos.save(tmp_path / "demos.npz")
    m = train_ppo(dict(rl_cfg(steps=64), bc={"epochs": 1, "val_episodes": 1, "critic_warmup_steps": 32,
                                            "demos": {"path": str(path)}}), tmp_path / "run")
    assert m["total_steps"] == 64 and m["bc"]["epochs_run"] == 1
    assert (tmp_path / "run" / BC_NAME).is_file() and (tmp_path / "run" / FINAL_NAME).is_file()


def test_the_teachers_goal_cell_inverts_goal_point_and_clips_along_the_ray():
    from revolt.agents.semexp import MapSpec
    from revolt.rl.semexp import goal_action

    spec = MapSpec(cells=48, cell_m=0.25, goal_grid=8)
    c = np.array([3.0, -2.0])
    for a in range(spec.n_actions):  # every cell's centre maps back to that cell
        assert goal_action(spec, spec.goal_point(a, c), c) == a
    # a point far outside the window, straight east: the east edge cell of the middle rows
    a = goal_action(spec, c + [100.0, 0.0], c)
    i, j = divmod(a, 8)
    assert j == 7 and i == 4
    a = goal_action(spec, c + [-50.0, -50.0], c)  # far south-west: the corner cell
    assert a == 0


def test_semexp_goal_policy_cloned_from_the_frontier_teacher_is_what_agent_semexp_loads(tmp_path):
    from omegaconf import OmegaConf

    from revolt.agents.semexp import load_goal_policy
    from revolt.rl.semexp import BC_NAME as SX_BC
    from revolt.rl.semexp import train_semexp

    rl = OmegaConf.to_container(OmegaConf.load("revolt/conf/rl/semexp.yaml"))
    rl.update(steps=0, tensorboard=False, checkpoint_every=0, device="cpu")
    rl["map"].update(cells=36, goal_grid=4)
    rl["env"].update(grammar="default", houses=2, n_rooms=3, max_steps=80, max_geodesic_m=8.0,
                     simulator={"width": 64, "height": 48})
    rl["bc"].update(epochs=2, val_episodes=1, cache_dir=str(tmp_path / "cache"))
    rl["bc"]["demos"].update(episodes=3)
    m = train_semexp(rl, tmp_path / "run")
    bc = m["bc"]
    assert m["decisions_trained"] == 0 and bc["teacher_episodes"] == 3 and bc["teacher_decisions"] >= 3
    assert bc["epochs_run"] == 2 and bc["recurrent"] is False and bc["nll_uniform"] == pytest.approx(np.log(16), abs=1e-4)
    from revolt.rl.demos import Demos

    d = Demos.load(bc["demos"])
    assert set(d.obs) == {"map", "state"} and d.obs["map"].shape[1:] == (len(d.obs["map"][0]), 36, 36)
    assert d.action.max() < 16 and len(d.episodes) == 3
    model, spec = load_goal_policy(tmp_path / "run" / SX_BC)  # what agent=semexp agent.checkpoint=... loads
    assert spec.goal_grid == 4 and spec.cells == 36 and model.action_space.n == 16


def test_a_ceiling_teacher_records_its_goals_with_the_ground_truth_it_needs(tmp_path):
    from omegaconf import OmegaConf

    from revolt.agents.exploration import FrontierExploration
    from revolt.errors import ConfigError
    from revolt.rl.semexp import _teacher_strategy, record_teacher

    t = _teacher_strategy("room_oracle")
    assert isinstance(t, FrontierExploration) and t.provider is not None and t.provider.uses_oracle
    assert t.value_weight_m > 0
    assert _teacher_strategy("frontier").provider is None
    with pytest.raises(ConfigError, match="semexp.bc.demos.teacher"):
        _teacher_strategy("semexp")
    rl = OmegaConf.to_container(OmegaConf.load("revolt/conf/rl/semexp.yaml"))
    rl["map"].update(cells=36, goal_grid=4)
    rl["env"].update(grammar="default", houses=2, n_rooms=3, max_steps=80, max_geodesic_m=8.0,
                     simulator={"width": 64, "height": 48})
    d = record_teacher(rl, 2, seed=0, teacher_name="room_oracle")  # the oracle reset per episode: no error
    assert d.meta["teacher"] == "agent=room_oracle" and len(d.episodes) == 2 and len(d) >= 2
    # the ground truth was read: some decisions went elsewhere than the plain frontier choice
    assert 0 < d.meta["changed_by_value"] <= d.meta["valued_decisions"] <= len(d)
    f = record_teacher(rl, 2, seed=0, teacher_name="frontier")
    assert "changed_by_value" not in f.meta
    assert d.action.min() >= 0 and d.action.max() < 16
    with pytest.raises(ConfigError, match="semexp.bc.demos.teacher"):
        from revolt.rl.semexp import pretrain

        rl["bc"].update(epochs=1, cache_dir=str(tmp_path))
        rl["bc"]["demos"].update(teacher="nobody")
        pretrain(rl, None, tmp_path)


class _ConstantGoal:
    """A goal policy that always picks cell 0 (SB3's ``predict`` signature)."""

    def predict(self, obs, deterministic=True):
        return np.array([0]), None


def _tiny_semexp_rl():
    from omegaconf import OmegaConf

    rl = OmegaConf.to_container(OmegaConf.load("revolt/conf/rl/semexp.yaml"))
    rl.update(steps=0, tensorboard=False, checkpoint_every=0, device="cpu")
    rl["map"].update(cells=36, goal_grid=4)
    rl["env"].update(grammar="default", houses=2, n_rooms=3, max_steps=80, max_geodesic_m=8.0,
                     simulator={"width": 64, "height": 48})
    return rl


def test_dagger_carries_out_the_drivers_goals_and_keeps_the_teachers_labels():
    from revolt.rl.semexp import record_teacher

    rl = _tiny_semexp_rl()
    teacher = record_teacher(rl, 2, seed=3)
    same = record_teacher(rl, 2, seed=3, driver=_ConstantGoal(), beta=1.0)  # the teacher's goal always carried out
    assert np.array_equal(same.action, teacher.action) and np.array_equal(same.obs["map"], teacher.obs["map"])
    driven = record_teacher(rl, 2, seed=3, driver=_ConstantGoal(), beta=0.0)  # the driver's goal always
    assert driven.meta["driver"] and driven.meta["beta"] == 0.0
    assert np.array_equal(driven.obs["map"][0], teacher.obs["map"][0])  # the first decision's state is the same
    assert driven.action.max() > 0  # the labels are the teacher's goals, not the driver's cell 0
    # then the states part ways: the driver's goals were carried out
    assert len(driven) != len(teacher) or not np.array_equal(driven.obs["map"], teacher.obs["map"])


def test_dagger_rounds_clone_again_on_every_decision(tmp_path):
    from revolt.errors import ConfigError
    from revolt.rl.demos import Demos
    from revolt.rl.semexp import train_semexp

    rl = _tiny_semexp_rl()
    rl["bc"].update(epochs=2, val_episodes=1, cache_dir=str(tmp_path / "cache"))
    rl["bc"]["demos"].update(episodes=3)
    rl["bc"]["dagger"].update(rounds=1, episodes=2)
    m = train_semexp(rl, tmp_path / "run")
    bc = m["bc"]
    (r1,) = bc["dagger"]
    extra = Demos.load(tmp_path / "run" / "dagger_round1.npz")
    assert r1["round"] == 1 and r1["episodes"] == 2 == len(extra.episodes) and r1["decisions"] == len(extra)
    assert extra.meta["driver"] and extra.meta["beta"] == 0.0
    # the last clone trained on the first recording and the round together (less its held-out episode)
    assert bc["train_episodes"] + bc["val_episodes"] == 3 + 2
    both = Demos.concat([Demos.load(bc["demos"]), extra])
    assert len(both) == bc["teacher_decisions"] + len(extra) and len(both.episodes) == 5
    rl["bc"]["dagger"].update(rounds=-1)
    with pytest.raises(ConfigError, match="semexp.bc.dagger.rounds"):
        train_semexp(rl, tmp_path / "run2")


def test_semexp_critic_warm_up_moves_only_the_critic_then_rl_fine_tunes_the_clone(tmp_path, monkeypatch):
    import torch

    import revolt.rl.train as train_mod
    from revolt.rl.semexp import BC_NAME as SX_BC
    from revolt.rl.semexp import train_semexp

    seen: list[set[str]] = []
    real = train_mod.learn_after_clone

    def spy(model, steps, warm, callbacks, name, resume):
        learn = model.learn

        def learn_once(*a, **kw):  # what the warm-up phase moved, parameter by parameter
            before = {n: p.detach().clone() for n, p in model.policy.named_parameters()}
            learn(*a, **kw)
            seen.append({n for n, p in model.policy.named_parameters() if not torch.equal(p, before[n])})

        model.learn = learn_once
        try:
            real(model, steps, warm, callbacks, name, resume)
        finally:
            del model.learn  # the model is saved next: no closure in its attributes

    monkeypatch.setattr("revolt.rl.semexp.learn_after_clone", spy)
    rl = _tiny_semexp_rl()
    rl.update(steps=8, n_steps=4, batch_size=4)
    rl["bc"].update(epochs=1, val_episodes=1, critic_warmup_steps=4, cache_dir=str(tmp_path / "cache"))
    rl["bc"]["demos"].update(episodes=2)
    m = train_semexp(rl, tmp_path / "run")
    assert m["total_decisions"] == 8 and m["bc"]["epochs_run"] == 1 and (tmp_path / "run" / SX_BC).is_file()
    warm, rest = seen
    assert warm and all(n.startswith(("value_net", "mlp_extractor.value_net")) for n in warm)
    assert "action_net.weight" in rest  # after the warm-up PPO moves the goal policy itself


def test_stop_ok_is_the_environments_success_rule_step_by_step(tmp_path):
    # the shortest-path oracle walks to the goal and stops there: its last step is a successful STOP,
    # so stop_ok holds there, and the steps far from the goal are not stop_ok
    d = record(["agent=oracle"], DEMO_ENV, SPEC, 2, seed=0, max_steps=200)
    assert d.stop_ok is not None and d.stop_ok.dtype == bool and len(d.stop_ok) == len(d)
    for e, s in zip(d.episodes, d.episode_slices()):
        assert e["stop_ok_steps"] == int(d.stop_ok[s].sum())
        if e["success"]:
            assert e["stopped"] and d.stop_ok[s.stop - 1]
            assert not d.stop_ok[s.start]  # episodes start >= 1 m from every view point
    assert any(e["success"] for e in d.episodes)
    e = Demos.load(d.save(tmp_path / "d.npz"))
    assert np.array_equal(e.stop_ok, d.stop_ok)
    assert np.array_equal(e.select([1]).stop_ok, d.stop_ok[d.episode_slices()[1]])
    assert np.array_equal(Demos.concat([e, e]).stop_ok, np.concatenate([d.stop_ok, d.stop_ok]))
    env = ProcHouseEnv(**{k: v for k, v in DEMO_ENV.items() if k != "house_seed"})
    with pytest.raises(RuntimeError, match="before reset"):
        env.stop_would_succeed()
    env.close()


def test_stop_relabelling_labels_every_successful_stop_and_masks_the_experts_failed_ones(tmp_path):
    from revolt.rl.bc import stop_relabelled

    S, F, L = ACTIONS.index(Action.STOP), ACTIONS.index(Action.MOVE_FORWARD), ACTIONS.index(Action.TURN_LEFT)
    n = 6
    obs = {"x": np.zeros((n, 1), np.float32)}
    d = Demos(obs, np.array([F, F, S, F, L, S]), np.array([1, 0, 0, 1, 0, 0], bool), meta={"expert": ["x"]},
              stop_ok=np.array([0, 1, 1, 0, 1, 0], bool))
    labels, valid = stop_relabelled(d)
    assert labels.tolist() == [F, S, S, F, S, S]
    assert valid.tolist() == [True, True, True, True, True, False]  # the expert's STOP at 5 failed
    with pytest.raises(ValueError, match="stop_ok"):
        stop_relabelled(Demos(obs, d.action, d.episode_start))
    with pytest.raises(ValueError, match="stop_ok"):
        Demos(obs, d.action, d.episode_start, stop_ok=np.zeros(n - 1, bool))
    # a recording without stop_ok (version 1) and relabel_stop: a one-line error naming the field
    old = Demos({"rgbd": np.zeros((4, 36, 40, 4), np.uint8), "state": np.zeros((4, 25), np.float32)},
                np.array([F, F, F, S]), np.array([1, 0, 1, 0], bool), meta={"obs": {"width": 40, "height": 36}})
    path = old.save(tmp_path / "old.npz")
    with pytest.raises(ConfigError, match=r"rl\.bc\.relabel_stop"):
        train_ppo(dict(rl_cfg(), bc={"epochs": 1, "val_episodes": 1, "relabel_stop": True, "demos": {"path": str(path)}}),
                  tmp_path / "run")


def test_a_relabelled_clone_learns_stop_where_a_stop_succeeds(demos):
    # on a recording whose stop_ok steps are marked by a cue in the frame, the relabelled clone's
    # arg-max is STOP there and not elsewhere
    rng = np.random.default_rng(0)
    d = Demos({k: v.copy() for k, v in demos.obs.items()}, demos.action.copy(), demos.episode_start.copy(),
              list(demos.episodes), dict(demos.meta), rng.random(len(demos)) < 0.2)
    d.obs["rgbd"][d.stop_ok] = 255
    d.obs["rgbd"][~d.stop_ok] = 0
    env = make_vec_env(rl_cfg(algo="ppo"))
    try:
        model, _ = ppo_model(rl_cfg(algo="ppo"), env, None, "rl")
        res = behaviour_clone(model.policy, d, epochs=60, lr=1e-3, batch_episodes=2, val_episodes=1, balance=1.0,
                              relabel_stop=True)
        obs, _ = model.policy.obs_to_tensor(dict(d.obs))
        import torch

        with torch.no_grad():
            pred = model.policy.get_distribution(obs).distribution.probs.argmax(-1).numpy()
    finally:
        env.close()
    S = ACTIONS.index(Action.STOP)
    assert res["epochs_run"] == 60
    assert (pred[d.stop_ok] == S).mean() > 0.9 and (pred[~d.stop_ok] == S).mean() < 0.1


def test_a_resumed_clone_gets_the_critic_warm_up_too(demos, tmp_path):
    import torch

    from revolt.rl.train import algo_class

    path = demos.save(tmp_path / "demos.npz")
    train_ppo(dict(rl_cfg(steps=0), bc={"epochs": 1, "val_episodes": 1, "demos": {"path": str(path)}}), tmp_path / "bc")
    # PPO from the saved clone, every step a warm-up step: the actor is the clone's, the critic moved
    m = train_ppo(dict(rl_cfg(steps=32, resume=str(tmp_path / "bc" / BC_NAME)), bc={"critic_warmup_steps": 32}),
                  tmp_path / "ft")
    assert m["steps_trained"] == 32
    cls, _ = algo_class(rl_cfg())
    a = cls.load(tmp_path / "bc" / BC_NAME, device="cpu").policy.state_dict()
    b = cls.load(tmp_path / "ft" / FINAL_NAME, device="cpu").policy.state_dict()
    moved = {k for k in a if not torch.equal(a[k], b[k])}
    assert moved and all(k.startswith(("value_net", "lstm_critic", "mlp_extractor.value_net")) for k in moved)


class _AlwaysLeft:
    """A driver that only turns left (the agent interface record() drives with)."""

    def reset(self, context, new_house=True):
        self.calls = 0

    def act(self, obs):
        self.calls += 1
        return Action.TURN_LEFT


def test_a_driven_recording_carries_out_the_drivers_actions_and_keeps_the_experts_labels(demos, tmp_path):
    left = _AlwaysLeft()
    d = record(["agent=frontier"], DEMO_ENV, SPEC, 2, seed=0, max_steps=30, driver=left, beta=0.0)
    assert d.meta["driver"] and d.meta["beta"] == 0.0 and d.meta["driven_steps"] == len(d) == 60
    assert all(e["steps"] == 30 and not e["stopped"] for e in d.episodes)  # turning never ends an episode
    # the robot only turned: GPS (state[:, :2]) stays at the start of each episode
    for s in d.episode_slices():
        assert np.allclose(d.state[s, :2], d.state[s.start, :2])
        assert not np.allclose(d.state[s, 2:4], d.state[s.start, 2:4])  # the heading turned
    # the labels are the expert's, who wants to move on: not the driver's left turn everywhere
    assert (d.action != ACTIONS.index(Action.TURN_LEFT)).any()
    assert np.array_equal(d.rgbd[0], demos.rgbd[0])  # the same first frame as the expert's own episode
    same = record(["agent=frontier"], DEMO_ENV, SPEC, 1, seed=0, max_steps=30, driver=_AlwaysLeft(), beta=1.0)
    first = demos.episode_slices()[0]
    assert np.array_equal(same.action, demos.action[first]) and same.meta["driven_steps"] == 0
    # the whole round in train_ppo: the clone drives, the expert labels, clone again on both recordings
    path = demos.save(tmp_path / "demos.npz")
    m = train_ppo(dict(rl_cfg(), bc={"epochs": 1, "val_episodes": 1, "demos": {"path": str(path), "max_steps": 20},
                                     "dagger": {"rounds": 1, "episodes": 2}}), tmp_path / "run")
    (r1,) = m["bc"]["dagger"]
    extra = Demos.load(tmp_path / "run" / "dagger_round1.npz")
    assert r1["episodes"] == 2 == len(extra.episodes) and r1["steps"] == len(extra) and extra.meta["beta"] == 0.0
    assert m["bc"]["train_episodes"] + m["bc"]["val_episodes"] == 3 + 2
    with pytest.raises(ConfigError, match=r"rl\.bc\.dagger\.beta"):
        train_ppo(dict(rl_cfg(), bc={"epochs": 1, "demos": {"path": str(path)}, "dagger": {"rounds": 1, "beta": 2}}),
                  tmp_path / "run2")
