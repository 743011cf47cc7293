# SemExp-style agent (Chaplot et al. 2020): a learned goal policy picks a long-term goal on the
# semantic map every 25 steps, the astar controller drives there, the core approaches + STOPs at
# a detected target (revolt/agents/semexp.py, docs/learned.md).
#   revolt-eval agent=semexp                               the shipped goal policy
#   revolt-eval agent=semexp agent.checkpoint=RUN/semexp_goal_policy.zip
type: semexp
checkpoint: null            # the .zip of revolt-train task=semexp; null = the shipped one (revolt/assets/semexp/)
deterministic: true         # most probable goal (false: sample the policy)
device: cpu                 # torch device of the goal policy
decision_steps: 25          # low-level steps between goal decisions
load_policy: true           # false: no goal policy (nearest frontier by path; the training env sets goals itself)
grid:                       # occupancy grid (revolt/planners/grid.py) when planner is not grid
  resolution_m: 0.05
  stride: 2
initial_turns: 12           # turns in place at the start (a full look around) before the first decision
replan_steps: 4             # re-snap the frontier nearest the long-term goal every this many steps
min_frontier_cells: 5       # smaller frontier clusters are ignored, cells
unknown_cost: 1.5           # path cost factor of unknown cells (free = 1)
switch_margin_m: 0.5        # a frontier must be this much nearer the long-term goal to replace the current one, metres
goal_tolerance_m: 0.3       # a frontier goal is reached within this, metres
blacklist_radius_m: 0.5     # frontier goals near a failed one are skipped, metres
min_score: 0.5              # target detections below this score are ignored
min_detections: 1           # frames a target must be seen in before going for it
stop_distance_m: 0.8        # STOP within this floor distance of the target's nearest point, metres
give_up_distance_m: 0.95    # STOP here when it cannot get closer, metres
target_patience_steps: 6    # ... i.e. when the distance has not shrunk for this many steps
max_target_failures: 4      # a target the robot failed to reach this often is dropped
retry_after_steps: 20       # after a failure, explore failures x this many steps before trying it again
watch_steps: 10             # no net motion over this many steps triggers a recovery manoeuvre
tracks:                     # target tracks + verification before STOP (revolt/agents/tracks.py, docs/agents.md)
  verify: true              # look again before STOP; STOP only at posterior >= stop_threshold (false: STOP on arrival)
  merge_radius_m: 0.75      # a detection joins a hypothesis of its category within this, metres
  # P(correct | score) of detector=realistic, measured: revolt-bench only=[reliability] (docs/perception.md)
  calibration: [[0.15, 0.0], [0.35, 0.036], [0.45, 0.429], [0.55, 0.625], [0.65, 0.71], [0.75, 0.886], [0.85, 0.955], [0.95, 0.993]]
  base_rate: 0.912          # fraction of detections that are correct (same measurement)
  p_hit_real: 0.917         # P(a real object is detected from a view cell it is plainly visible from) (measured)
  p_hit_false: 0.2          # P(a false detection repeats from another such view cell) (0.016 measured for objects; wall phantoms span views: docs/perception.md)
  sector_deg: 45.0          # evidence counts once per view cell: bearing sector, degrees ...
  band_edges_m: [1.5, 3.0]  # ... x distance band, metres
  view_range_m: [0.6, 2.5]  # a view is a miss only at a floor distance in this range, metres
  fov_margin: 0.8           # ... with the hypothesis inside this fraction of the half field of view
  occlusion_tol_m: 0.3      # ... and the depth there not closer than it by more than this, metres
  miss_frames: 2            # frames from one view cell without a detection that make it a miss
  stop_threshold: 0.97      # STOP only at posterior >= this (chosen on val: docs/agents.md)
  reject_threshold: 0.3     # reject a hypothesis below this (never chased again)
  verify_distance_m: 1.3    # a look is taken this far from the object, metres ...
  look_angle_deg: 60.0      # ... this far round it from the robot's bearing, degrees
  max_looks: 2              # looks before an undecided hypothesis is rejected
