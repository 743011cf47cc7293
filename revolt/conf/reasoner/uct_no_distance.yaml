# Ablation "w/o distance" (paper §V): UCT without the distance penalty, c2 = 0.
#   revolt-eval reasoner=uct_no_distance
# Everything else is reasoner=uct's (its file is the default below); the distance only breaks ties.
defaults:
  - uct
  - _self_

c2: 0.0                   # the ablation: no distance penalty
