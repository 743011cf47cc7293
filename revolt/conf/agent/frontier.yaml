# The Frontier baseline: distance-weighted frontier exploration on an occupancy grid from depth,
# drive to the target once detected, STOP near it (revolt/agents/frontier.py).
#   revolt-eval agent=frontier
# It uses the detector and controller groups; planner=grid configures its map, any other
# planner is ignored (the `grid` keys below are used instead). It takes a frontier value (value=, none by
# default): J'(f) = J(f) + value_weight_m * (1 - P_f) [+ value_cost_weight * C_f] (docs/values.md).
#   revolt-eval agent=frontier value=room_oracle        (the same agent as agent=room_oracle)
type: frontier
value_weight_m: 5.0         # w: metres added to the cost of a frontier with P_f = 0 (used with a value)
value_cost_weight: 0.0      # w_c: metres per metre of the value's expected extra path C_f (where it gives one)
grid:                       # occupancy grid + frontiers (revolt/planners/grid.py) when planner is not grid
  resolution_m: 0.05        # grid cell, metres
  stride: 2                 # depth pixels used, every stride-th
initial_turns: 12           # turns in place at the start (12 x 30 deg = a full look around)
replan_steps: 4             # re-choose the frontier every this many steps
min_frontier_cells: 5       # smaller frontier clusters are ignored, cells
size_weight: 0.5            # metres of distance one metre of frontier length is worth
size_cap_m: 3.0             # frontier length counted at most, metres
turn_weight_m: 1.0          # cost of a frontier straight behind the robot, metres (less for smaller turns)
unknown_cost: 1.5           # path cost factor of unknown cells in frontier distances (free = 1)
switch_margin_m: 1.0        # a new frontier must be this much cheaper to replace the current one, metres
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
