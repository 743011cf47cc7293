# revolt-eval — evaluate an agent on ObjectNav episodes (the main job).
#   revolt-eval                                  ReVoLT-i (agent=revolt's defaults) on `episodes` val episodes of prochouse
#   revolt-eval agent=frontier split=test episodes=300
#   revolt-eval -m reasoner=uct,greedy,random    a sweep, one run dir per job
#   revolt-eval -m sweep=results_table           every row of docs/results.md's test table (revolt-report --table)
# One line per config group; each picks a file in conf/<group>/ (or a plugin's conf/).
defaults:
  - _self_
  - paths: default          # data / cache / checkpoint / output locations
  - hydra: default          # run and sweep directories
  - simulator: prochouse    # the world: prochouse (embedded) | habitat (plugin revolt-habitat)
  - detector: realistic     # frame -> detections: realistic (YOLO-like recall) | semantic (oracle) | semantic_noisy | yolo
  - prior: revolt           # relation priors: revolt | cooccurrence | uniform
  - reasoner: uct           # sub-goal choice: uct | uct_no_bonus | uct_no_distance | greedy | random
  - planner: voronoi        # local graph: voronoi | grid
  - controller: astar       # point goal -> action: astar | oracle
  - agent: revolt           # the policy: revolt (the shipped ReVoLT-i) | frontier | random | oracle | room_oracle | subtree_oracle | category_oracle | semantic_frontier | semexp | ppo
  - value: null             # frontier value P_f (docs/values.md): none | prior | head | room_oracle | subtree_oracle | category_oracle;
                            # null = the agent's own (frontier: none, semantic_frontier: prior, revolt: head, X_oracle: X_oracle)
  - experiment: null        # opt-in presets: experiment=revolt_i (see conf/experiment/)
  - ablation: null          # opt-in ablation variant (after experiment: it wins): full | no_priors | no_bonus | no_distance | cooccurrence
  - table_row: null         # opt-in: one row of docs/results.md's main table (conf/table_row/; -m sweep=results_table runs every row)
  - sweep: null             # opt-in multirun sweeps: -m sweep=seeds | results_table (see conf/sweep/)

task_name: eval
split: val                  # train | val | test (fixed seeds), or a split under paths.data_dir (dataset.new_split)
episodes: null              # how many episodes: N or "all"; null = 50 of a split, every one of an episodes_path
seed: 0                     # seed of the agent and of any sensor noise
episodes_path: null         # an ObjectNav json.gz file (ours or habitat's) instead of a split
houses_dir: null            # the folder each episode's scene_id is resolved against (default: the episode file's folder)
categories: null            # restrict targets, e.g. [chair,sofa,plant,bed,toilet,tv_monitor]
episode_ids: null           # evaluate only these episode ids, e.g. [val_000003_0001] (debugging)
name: null                  # label of this run in revolt-report tables (default: agent + overrides)

eval:
  workers: auto             # episodes in K processes (auto = the usable cores, os.sched_getaffinity); results do not depend on K
  mode: independent         # independent | continuous (keep the agent's memory within a house)
  shard: null               # "i/n", 0 <= i < n: a deterministic 1/n of the episodes (array jobs)
  max_steps: 500            # step budget per episode
  success_distance_m: 0.1   # habitat's success rule: STOP within this of a view point
  save_topdown: 0           # top-down PNGs of the first K episodes
  save_video: 0             # videos of the first K episodes
  progress: true            # tqdm progress bar with running SR / SPL
  start_method: spawn       # worker processes: spawn | fork | forkserver
  retry_errors: false       # on resume, run again the episodes that raised (default: keep them)
  rerun_changed: false      # on resume, run again the records whose inputs changed (episode, house, checkpoint;
                            # default: refuse the resume, naming what changed; docs/evaluation.md)
  video_format: gif         # gif (Pillow) | mp4 (needs imageio-ffmpeg)
  topdown_resolution_m: 0.05  # metres per pixel of the top-down pictures
  save_trajectories: false  # write every step's pose and action to trajectories.jsonl (revolt-report --rescore / --draw)
  save_detections: false    # with save_trajectories: also the objects in view at every step
  validate_houses: true     # check every house of the selection (walls, regions, objects, starts) before running

# How a named split is generated on first use (cached under paths.data_dir/<split>).
dataset:
  houses: null              # houses in the split; null = 40 for test (400 episodes), 20 for the others
  episodes_per_house: 10    # ObjectNav episodes per house
  new_split: false          # allow generating a split of another name than train | val | test
