# The ReVoLT hierarchy (paper §III-F): detector -> mapper -> planner (Voronoi local graph) -> topological
# graph + reasoner (UCT, priors from the prior group) -> controller (revolt/agents/revolt.py). The
# navigation core (target memory and approach, STOP rule, look-around, stuck recovery) is the frontier
# agent's (revolt/agents/navigation.py); the exploration strategy is the graph one (docs/agents.md).
# These defaults are the shipped ReVoLT-i, the best measured configuration (docs/results.md): each
# black ghost valued by the P_f of its own frontier from the agent's value, by default (value: null)
# the scene-graph value (value=scene_graph: P(target in the subtree beyond f) on the agent's whole
# partial scene graph, chosen on val over value=head; docs/results.md), a sub-goal kept while its frontier is there
# (commit=frontier). With value=none the ghosts take the paper's values (the region a ghost opens
# from; the rollout where it has no objects): the paper-literal configuration is
# `revolt-eval agent=revolt value=none agent.commit=reached` (table_row=revolt_paper).
# Every key below is a constructor parameter and its default there is the value here.
#   revolt-eval agent=revolt reasoner=uct planner=voronoi prior=revolt
#   revolt-eval agent=revolt value=prior                 (each ghost's P_f from the prior group instead)
type: revolt
switch_margin: 0.1          # a new node must beat the current sub-goal's score by this to replace it (commit=frontier:
                            # its score now; commit=reached: its score when chosen)
subgoal_types: [black_ghost]  # node types picked as sub-goals (select's candidate_types; null =
                            # the reasoner's): vertices and cliques stay in the tree as structure and
                            # value; going to them measured worse (docs/results.md)
distance: geodesic          # the reasoner's L_dis: geodesic = path length on the agent's occupancy grid,
                            # around walls (select's distance_fn); null = the reasoner's own reasoner.distance
ghosts: frontier            # black ghosts: frontier = the occupancy grid's frontier clusters (nearest
                            # reachable cell, hung on the nearest Voronoi vertex) | planner = the
                            # Voronoi window's own open edges
ghost_cost: path            # a ghost's distance: path = path length | frontier = the frontier
                            # baseline's cost (path - size bonus + turn cost); path measured better
look_value: 0.5             # a reached sub-goal with ω >= this gets a look-around (free for SPL); null = never
look_turns: 12              # turns of that look-around (12 x 30 deg = a full turn)
look_radius_m: 1.5          # at most one look-around within this distance per episode, metres
revisit_types: [clique, vertex]  # with no frontier left, the reasoner picks places not reached in this
                            # episode among these (continuous mode: the house is mapped already);
                            # [] = STOP then, as the frontier baseline
graph: {}                   # TopoGraph keyword arguments (merge radii, governed cliques, ...)
commit: frontier            # how long a sub-goal is kept: frontier = while its frontier is there (the ghost within
                            # follow_radius_m of the goal continues it) and no node's score beats its current
                            # score by switch_margin | reached = until the controller reaches or fails it
follow_radius_m: 0.5        # commit=frontier: a black ghost this close to the goal point continues it, metres
grid:                       # the agent's own occupancy grid (watchdog + fallback when the graph is empty)
  resolution_m: 0.05        # grid cell, metres
  stride: 2                 # depth pixels used, every stride-th
initial_turns: 12           # turns in place at the start (12 x 30 deg = a full look around)
replan_steps: 4             # re-run the reasoner every this many steps
goal_tolerance_m: 0.3       # a sub-goal point is reached within this, metres
blacklist_radius_m: 0.5     # sub-goals near a failed one are skipped, metres
min_score: 0.5              # target detections below this score are ignored
min_detections: 1           # frames a target must be seen in before going for it
stop_distance_m: 0.8        # STOP within this floor distance of the target's nearest point, metres
give_up_distance_m: 0.95    # STOP here when the controller cannot get closer, metres
max_target_failures: 4      # a target the controller failed to reach this often is dropped (as frontier)
retry_after_steps: 20       # after a failure, explore failures x this many steps before trying it again
target_patience_steps: 6    # STOP within give_up_distance_m once the target distance has not shrunk for this many steps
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
switch_margin_m: 1.0        # the core keeps its goal unless a new one is this much cheaper, metres (commit=frontier:
                            # fallback frontier goals only; the graph strategy applies switch_margin itself)
unknown_cost: 1.5           # path cost factor of unknown cells in the grid's path lengths (free = 1)
min_frontier_cells: 5       # smaller frontier clusters are ignored (black ghosts and the fallback), cells
size_weight: 0.5            # fallback frontier cost (as agent=frontier; also ghost_cost=frontier): metres of
size_cap_m: 3.0             #   distance one metre of frontier is worth, up to size_cap_m metres of frontier,
turn_weight_m: 1.0          #   plus turn_weight_m metres for a frontier straight behind the robot
