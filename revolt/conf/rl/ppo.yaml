# revolt-train task=ppo — the end-to-end RGB-D PPO baseline (Stable-Baselines3; docs/learned.md).
#   revolt-train task=ppo rl.steps=200000 rl.n_envs=2          train; run dir: ppo_objectnav.zip, checkpoints/, tb/, curve.csv
#   revolt-train task=ppo rl.resume=RUN/checkpoints/ppo_X_steps.zip rl.steps=100000   continue a run
algo: ppo                   # ppo (SB3 PPO, feed-forward MultiInputPolicy) | recurrent_ppo (sb3-contrib RecurrentPPO, MultiInputLstmPolicy)
steps: 200000               # env steps to train (summed over the envs)
n_envs: 2                   # parallel envs
vec_env: dummy              # dummy (one process) | subproc (one process per env)
lr: 2.5e-4                  # Adam learning rate
n_steps: 128                # rollout length per env between updates
batch_size: 64              # minibatch size (n_steps x n_envs must be a multiple of it)
n_epochs: 4                 # PPO epochs per rollout
gamma: 0.99                 # discount
gae_lambda: 0.95            # GAE lambda
clip_range: 0.2             # PPO clip
ent_coef: 0.01              # entropy bonus
vf_coef: 0.5                # value-loss weight
max_grad_norm: 0.5          # gradient clip
device: auto                # torch device: auto (CUDA if the CUDA torch is installed) | cpu | cuda
threads: 1                  # torch CPU threads (null = torch's default)
seed: 0                     # seed of the policy and of the envs (env i: seed + 1000 i)
checkpoint_every: 20000     # env steps between checkpoints (0 = only the final one)
tensorboard: true           # TensorBoard logs under tb/
max_minutes: null           # stop (and save) after this many minutes of wall time (null = run all steps)
resume: null                # a saved .zip to continue (its step count and optimiser state)
env:                        # revolt.simulators.gym_env.ProcHouseEnv arguments
  grammar: mp3d_floor       # grammar of the generated training houses
  houses: 8                 # training house pool (seeds house_seed .. house_seed + houses - 1; <= simulator.house_cache)
  house_seed: 6000000       # far from the eval splits' seeds
  max_steps: 250            # steps before an episode is truncated
  success_distance_m: 0.1   # success: STOP within this of a view point, metres (as eval.success_distance_m)
  distance: field           # shaping distance: field (the view points' cached 8-connected distance field, a lookup) | geodesic (any-angle every step, ~6 ms); success is judged on the geodesic either way
  min_geodesic_m: 1.0
  max_geodesic_m: 15.0
  simulator:                # ProcHouseSimulator arguments (as conf/simulator/prochouse.yaml)
    width: 160
    height: 120
    house_cache: 8          # houses kept loaded: a pool larger than this rebuilds grids on reset
obs:                        # what the policy sees (stored in the checkpoint; agent=ppo reuses it)
  width: 80                 # frames resized to width x height (>= 36)
  height: 60
  max_depth_m: 5.0          # depth scaled to 0..255 over [0, max_depth_m]
  gps_scale_m: 10.0         # GPS divided by this
reward:                     # habitat-lab's ObjectNav reward, plus a failed-STOP penalty
  success: 2.5              # success bonus
  slack: -0.01              # per step
  distance_weight: 1.0      # x decrease of the geodesic distance to the nearest view point
  failed_stop: -2.5         # added to a STOP away from the goal (habitat: 0, which collapses onto an early STOP; with gamma 0.99 a STOP is put off only if |failed_stop| > 1; docs/learned.md)
bc:                         # behaviour cloning before RL (PIRLNav's recipe; revolt/rl/bc.py, docs/learned.md); epochs 0 = none
  epochs: 0                 # passes over the demonstrations (the epoch with the lowest held-out NLL is kept)
  lr: 1.0e-4                # Adam learning rate (the actor only; the critic is left to RL)
  batch_episodes: 4         # whole episodes per batch (a recurrent policy runs each from a zero LSTM state)
  val_episodes: 8           # episodes held out to choose the epoch
  balance: 0.5              # action weights (n / (K n_a))^balance: 0 = plain NLL, 1 = fully balanced
  relabel_stop: false       # label STOP every step from which a STOP would succeed, leave the expert's failed STOPs out (revolt/rl/bc.py)
  max_minutes: null         # stop cloning after this much wall time (null: all epochs)
  critic_warmup_steps: 0    # with rl.steps > 0: the first env steps of PPO update the critic only (the cloned actor frozen; also after rl.resume=RUN/bc_policy.zip)
  cache_dir: null           # where demonstrations are cached (null: paths.cache_dir)
  dagger:                   # DAgger after the first clone: the clone drives (arg-max), the expert labels every step, clone again on all
    rounds: 0               # 0 = none
    episodes: 100           # episodes recorded per round (seeds demos.seed + round x 1e6 on; saved in the run dir, dagger_round<r>.npz)
    beta: 0.0               # P(the expert's action is the one carried out) at each step of a round
  demos:                    # revolt/rl/demos.py: an expert's episodes through the Gymnasium environment
    path: null              # a recorded .npz to use as is (null: record, or load the cached recording of the keys below)
    expert: [agent=frontier]  # revolt-eval overrides of the expert (agent=oracle sees the goal: the imitation gap, docs/learned.md)
    episodes: 100           # episodes recorded
    houses: 32              # generated training houses (rl.env.grammar), seeds house_seed ..
    house_seed: 6100000     # far from the eval splits and from rl.env's pool
    min_geodesic_m: 1.0     # start-to-goal geodesic bounds of the recorded episodes (the eval splits' range,
    max_geodesic_m: 30.0    #   not rl.env's shorter training episodes)
    seed: 0                 # episode k is drawn with env.reset(seed=seed + k)
    max_steps: 500          # the evaluation's step budget
    force: false            # record again even if cached
