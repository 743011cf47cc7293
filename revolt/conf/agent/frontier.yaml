# The Frontier baseline: distance-weighted frontier exploration on an occupancy grid from depth,
# drive to the target once detected, STOP near it (revolt/agents/frontier.py).
#   revolt-eval agent=frontier
# It uses the detector and controller groups; planner=grid configures its map, any other
# planner is ignored (the `grid` keys below are used instead).
type: frontier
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
