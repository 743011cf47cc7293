# @package _global_
# ReVoLT-i: the full agent, independent mode (memory cleared every episode), 21 targets.
#   revolt-eval experiment=revolt_i
defaults:
  - override /agent: revolt
  - override /detector: semantic
  - override /prior: revolt
  - override /reasoner: uct
  - override /planner: voronoi
  - override /controller: astar

task_name: revolt_i
split: test
episodes: 200
seed: 0
eval:
  mode: independent
