# revolt-train task=semexp — the SemExp-style goal policy (Stable-Baselines3 PPO on the goal-level env; docs/learned.md).
#   revolt-train task=semexp semexp.steps=2000            train; run dir: semexp_goal_policy.zip, checkpoints/, tb/, curve.csv
#   revolt-train task=semexp semexp.resume=RUN/checkpoints/semexp_X_steps.zip semexp.steps=1000   continue a run
# One step here is one goal decision (decision_steps low-level steps of the core, 25 by default).
algo: semexp
steps: 2000                 # goal decisions to train (summed over the envs)
n_envs: 1                   # parallel envs
vec_env: dummy              # dummy (one process) | subproc (one process per env)
lr: 2.5e-4                  # Adam learning rate
n_steps: 64                 # decisions per env between updates
batch_size: 32              # minibatch size (n_steps x n_envs must be a multiple of it)
n_epochs: 4                 # PPO epochs per rollout
gamma: 0.99                 # discount (per decision)
gae_lambda: 0.95            # GAE lambda
clip_range: 0.2             # PPO clip
ent_coef: 0.01              # entropy bonus
vf_coef: 0.5                # value-loss weight
max_grad_norm: 0.5          # gradient clip
device: auto                # torch device: auto | cpu | cuda
threads: 1                  # torch CPU threads (null = torch's default)
seed: 0                     # seed of the policy and of the envs (env i: seed + 1000 i)
checkpoint_every: 500       # decisions between checkpoints (0 = only the final one)
tensorboard: true           # TensorBoard logs under tb/
max_minutes: null           # stop (and save) after this many minutes of wall time (null = run all steps)
resume: null                # a saved .zip to continue (its step count and optimiser state)
map:                        # the goal policy's input and actions (stored in the checkpoint; agent=semexp reuses it)
  cells: 48                 # semantic map window, cells per side (>= 36)
  cell_m: 0.25              # map cell, metres (window 12 m)
  goal_grid: 8              # goal_grid x goal_grid discrete long-term goals over the window
agent:                      # revolt.agents.semexp.SemExpAgent arguments (as conf/agent/semexp.yaml)
  decision_steps: 25        # low-level steps per goal decision (SemExp: 25)
  detector: {type: realistic}   # the eval default detector (conf/detector/realistic.yaml's defaults)
  controller: {type: astar}
  grid: {resolution_m: 0.05, stride: 2}
env:                        # revolt.simulators.gym_env.ProcHouseEnv arguments
  grammar: mp3d_floor       # grammar of the generated training houses
  houses: 8                 # training house pool (seeds house_seed .. house_seed + houses - 1)
  house_seed: 6000000       # far from the eval splits' seeds
  n_rooms: null             # rooms per house (null = the grammar's range)
  max_steps: 500            # low-level steps before an episode is truncated (as eval.max_steps)
  success_distance_m: 0.1   # as eval.success_distance_m
  distance: field           # shaping distance: field (the view points' cached 8-connected distance field, a lookup) | geodesic (any-angle every step, ~6 ms); success is judged on the geodesic either way
  min_geodesic_m: 1.0
  max_geodesic_m: 15.0
  simulator:
    width: 160
    height: 120
    house_cache: 8
reward:                     # summed over a decision's low-level steps
  success: 2.5              # success bonus
  slack: -0.01              # per low-level step
  distance_weight: 1.0      # x decrease of the geodesic distance to the nearest view point
bc:                         # the goal policy cloned from a teacher's goals (demos.teacher) before RL (revolt/rl/semexp.py; epochs 0 = none)
  epochs: 0                 # passes over the teacher's decisions (the epoch with the lowest held-out NLL is kept)
  lr: 3.0e-4                # Adam learning rate (the actor only)
  batch_episodes: 8         # episodes of decisions per batch
  val_episodes: 8           # episodes held out to choose the epoch
  balance: 0.0              # goal-cell weights (n / (K n_a))^balance (0: plain NLL)
  max_minutes: null         # stop cloning after this much wall time
  critic_warmup_steps: 0    # with semexp.steps > 0: the first decisions of PPO update the critic only (the cloned goal policy frozen; also after semexp.resume)
  cache_dir: null           # where teacher decisions are cached (null: paths.cache_dir)
  dagger:                   # DAgger after the first clone: the clone drives, the teacher labels its decisions, clone again on all
    rounds: 0               # 0 = none
    episodes: 100           # episodes recorded per round (seeds demos.seed + round x 1e6 on; saved in the run dir, dagger_round<r>.npz)
    beta: 0.0               # P(the teacher's goal is the one carried out) at each decision of a round
  demos:
    path: null              # a recorded .npz of teacher decisions (null: record, or the cached recording of semexp.env/agent/map + the keys below)
    episodes: 100           # teacher episodes recorded in semexp.env's houses
    teacher: frontier       # whose goals: frontier | room_oracle | subtree_oracle | category_oracle (a ceiling agent's
                            # frontier choice with its ground-truth value; the clone sees only the map)
    seed: 0                 # episode k is drawn with reset(seed=seed + k)
    force: false            # record again even if cached
