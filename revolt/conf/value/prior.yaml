# P_f from the relation prior group (revolt/values/prior.py, docs/reasoner.md "Per-frontier value"):
# P_f = sum_l p(l | evidence at f) p(target | l), the objects the agent detected around / beyond the
# frontier, door gap or not. agent=semantic_frontier's default value.
#   revolt-eval agent=semantic_frontier prior=cooccurrence
#   revolt-eval agent=revolt value=prior prior=uniform          (ablation=no_priors)
type: prior
beyond_radius_m: 3.0        # B_f: remembered objects this close on the frontier's unknown side, metres
around_radius_m: 3.0        # A_f: remembered objects this close on its free side, metres
door_width_m: 1.4           # a frontier is a door gap if walls on both sides are at most this far apart, metres
open_new_region: 0.3        # pi_f: probability that a frontier that is no door gap opens into a new region
