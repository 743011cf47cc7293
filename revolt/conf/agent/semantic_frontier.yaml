# Semantic-frontier rival (revolt/agents/semantic_frontier.py, docs/reasoner.md "Per-frontier value"):
# the frontier agent with J'(f) = J(f) + value_weight_m * (1 - P_f), P_f = sum_l p(l | evidence at f) p(target | l)
# from the relation prior (objects detected around / beyond the frontier, door gap or not). No topological
# graph, no UCT, no Voronoi; only its own sensors.
#   revolt-eval agent=semantic_frontier                 (prior=revolt)
#   revolt-eval agent=semantic_frontier prior=cooccurrence
#   revolt-eval agent=semantic_frontier agent.value=head   (P_f from the trained frontier head, docs/priors.md)
# Every frontier key is agent=frontier's (its file is the default below).
defaults:
  - frontier
  - _self_

type: semantic_frontier
value_weight_m: 5.0         # w: metres added to the cost of a frontier with P_f = 0
beyond_radius_m: 3.0        # B_f: remembered objects this close on the frontier's unknown side, metres
around_radius_m: 3.0        # A_f: remembered objects this close on its free side, metres
door_width_m: 1.4           # a frontier is a door gap if walls on both sides are at most this far apart, metres
open_new_region: 0.3        # pi_f: probability that a frontier that is no door gap opens into a new region
value: prior                # P_f from: prior (the relation prior above, PriorFrontierValue) | head (the trained frontier head)
head_checkpoint: null       # value=head: the head checkpoint (null = revolt/assets/priors/frontier_head.pt)
