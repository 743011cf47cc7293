# @package _global_
# ReVoLT-i: the full agent, independent mode (memory cleared every episode), 21 targets.
#   revolt-eval experiment=revolt_i
defaults:
  - override /agent: revolt
  - override /detector: realistic   # the default, YOLO-like recall (detector=semantic: the oracle detector)
  - override /prior: revolt
  - override /reasoner: uct
  - override /planner: voronoi
  - override /controller: astar

task_name: revolt_i
split: test
episodes: 300                # of the 400 test episodes (dataset.houses null = 40 test houses)
seed: 0
eval:
  mode: independent
agent:
  graph:
    ghost_value: frontier   # each black ghost's ω = P_f of its own frontier (chosen on val, docs/reasoner.md)
  value: head               # ... P_f from the trained frontier-value head (calibrated; docs/priors.md)
  commit: frontier          # a sub-goal is kept while its frontier is there, unless beaten by switch_margin
