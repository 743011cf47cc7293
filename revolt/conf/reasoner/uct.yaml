# UCT over the topological graph (paper §III-D):
#   V(t|i) = mean ω of i's descendants + c1·sqrt(ln N_i / n_i) − c2·distance/distance_scale_m
# See docs/reasoner.md.  revolt-eval reasoner=uct
type: uct
c1: 1.0                   # weight of the UCT bonus sqrt(ln N_i / n_i) (paper: 1)
c2: 0.5                   # weight of the distance penalty L_dis (paper: 0.5)
distance_scale_m: 5.0     # L_dis = distance / distance_scale_m (metres per unit of penalty; 5 m measured
                          # better than 10 m with the ReVoLT agent, docs/results.md)
distance: euclidean       # euclidean | graph (shortest path over grey-ghost edges, never below euclidean)
                          # | geodesic (the caller's map; agent=revolt sets it with agent.distance)
bonus: ucb                # ucb (paper) | threshold (the "w/o bonus" ablation)
unvisited_bonus: 100.0    # bonus factor of a node never reached (n_i = 0): such nodes go first
max_arrivals: 2           # threshold mode only: a node reached this often is no longer selected
selection: additive       # additive (paper: mean + bonus - c2 L_dis) | expected_cost (mean * d0/(d + d0) + bonus:
                          # the target probability per metre; c2 unused), docs/reasoner.md
ghost_visits: own         # n_i, N_i of a black ghost: own (paper; a ghost vanishes when reached, so n = 0 and
                          # the bonus is unvisited_bonus for every ghost) | branch = the counts of the branch it
                          # opens from, n = N_v of its vertex v, N = N_u of v's parent u (docs/reasoner.md)
include_self: false       # false: mean over descendants (paper; a leaf uses its own ω); true: node + descendants
empty_value: null         # ω of a clique/vertex without objects; null = no evidence (left out of the means)
candidate_types: [vertex, clique, black_ghost]  # node types that can be vertex/clique-level sub-goals
reached_radius_m: 0.5     # candidates this close to the agent are already reached (skipped), metres
max_failures: 2           # nodes the agent failed to reach this often are skipped
switch_margin: 0.0        # keep the previous pick unless the new best beats its V by this (0: paper)
