# The Oracle baseline (upper bound): the simulator's shortest path to the nearest view point, then STOP.
#   revolt-eval agent=oracle
type: oracle
turn_cost_m: 0.002          # A* cost of a turn in metres of path (tie-break: shortest path first)
heuristic_weight: 0.93      # A* heuristic = this x grid geodesic distance (≤ 8 % above the true one)
max_expansions: 200000      # A* budget per plan; beyond it the way-point follower is used
