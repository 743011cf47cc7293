# Ablation "w/o bonus" (paper §V): the UCT bonus is replaced by a fixed visit threshold:
#   V(t|i) = mean ω of i's descendants − c2·distance/distance_scale_m, and a node reached
#   max_arrivals (2) times is no longer selected.   revolt-eval reasoner=uct_no_bonus
type: uct
c1: 1.0                   # unused in threshold mode (there is no bonus term)
c2: 0.5                   # weight of the distance penalty L_dis (paper: 0.5)
distance_scale_m: 10.0    # L_dis = distance / distance_scale_m (metres per unit of penalty)
distance: euclidean       # euclidean | graph (shortest path over grey-ghost edges, never below euclidean)
bonus: threshold          # the ablation: no bonus term, visit threshold instead
unvisited_bonus: 100.0    # unused in threshold mode
max_arrivals: 2           # a node reached this often is no longer selected (paper: "more than twice")
include_self: false       # false: mean over descendants (paper; a leaf uses its own ω); true: node + descendants
empty_value: null         # ω of a clique/vertex without objects; null = no evidence (left out of the means)
candidate_types: [vertex, clique, black_ghost]  # node types that can be vertex/clique-level sub-goals
reached_radius_m: 0.5     # candidates this close to the agent are already reached (skipped), metres
max_failures: 2           # nodes the agent failed to reach this often are skipped
switch_margin: 0.0        # keep the previous pick unless the new best beats its V by this (0: paper)
