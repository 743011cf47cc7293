# @package _global_
# Full ReVoLT: learnt priors + UCT bonus + distance penalty (agent=revolt's defaults: the shipped ReVoLT-i,
# each black ghost's ω = P_f of its frontier from the scene-graph value, value=scene_graph; sub-goals kept while their frontier is there).
#   revolt-eval ablation=full
defaults:
  - override /prior: revolt
  - override /reasoner: uct
