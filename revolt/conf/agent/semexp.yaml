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
