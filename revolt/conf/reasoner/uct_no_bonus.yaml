# Ablation "w/o bonus" (paper §V): the UCT bonus is replaced by a fixed visit threshold:
#   V(t|i) = mean ω of i's descendants − c2·distance/distance_scale_m, and a node reached
#   max_arrivals (2) times is no longer selected.   revolt-eval reasoner=uct_no_bonus
# Everything else is reasoner=uct's (its file is the default below).
defaults:
  - uct
  - _self_

bonus: threshold          # the ablation: no bonus term (c1, unvisited_bonus unused), visit threshold instead
max_arrivals: 2           # a node reached this often is no longer selected (paper: "more than twice")
