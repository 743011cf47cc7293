# The Oracle baseline (upper bound): the simulator's shortest path to the nearest view point, then STOP.
#   revolt-eval agent=oracle
type: oracle
turn_cost_m: 0.002          # A* cost of a turn in metres of path (tie-break: shortest path first)
heuristic_weight: 1.0       # A* heuristic = this x the grid's geodesic distance to the view points
max_expansions: 250000      # A* budget per plan; beyond it the way-point follower is used (60000 was too
                            # few for a 32 m episode through narrow doors: test_000036_0000)
key_resolution_m: 0.05      # lattice poses closer than this (same heading) are merged, metres
