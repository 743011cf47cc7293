# Point goal -> action on a rolling local occupancy grid from depth (shortest path, collision recovery).
#   revolt-eval controller=astar
type: astar
resolution_m: 0.05        # local grid cell, metres
map_size_m: 16.0          # side of the rolling local grid, metres
radius_m: null            # agent radius for inflation, metres; null = the simulator's
inflation_margin_m: 0.02  # extra obstacle inflation beyond the radius, metres
lookahead_m: 0.75         # way-point look-ahead along the path, metres
turn_tolerance_deg: 15.0  # heading error below which it moves forward (>= half the turn step), degrees
stride: 2                 # depth pixels used, every stride-th in each direction
obstacle_min_z_m: 0.1     # obstacle height band, lower end, metres
obstacle_max_z_m: 0.98    # obstacle height band, upper end, metres
unknown_cost: 1.0         # path cost factor of unknown cells (free = 1)
proximity_m: 0.4          # clearance below which paths pay extra, metres
proximity_cost: 2.0       # extra cost factor at zero clearance
recovery_after: 4         # forward steps in a row that did not move before the stuck recovery
max_collisions: 60        # short forward steps (contacts) towards one goal before status failed
patience_steps: 200       # steps without getting closer before status failed
reuse_steps: 3            # steps a still-valid path is followed before re-planning (0: plan every step)
reuse_off_path_m: 0.3     # a path farther than this from the robot is re-planned, metres
