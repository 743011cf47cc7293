# @package _global_
# ReVoLT-i: the full agent, independent mode (memory cleared every episode), 21 targets, on 300 test
# episodes. The agent is agent=revolt with its defaults, which are the shipped ReVoLT-i
# (value: null = value=scene_graph, every black ghost valued by its frontier's subtree probability; commit=frontier; docs/reasoner.md); another agent runs the
# same experiment: revolt-eval experiment=revolt_i agent=frontier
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
