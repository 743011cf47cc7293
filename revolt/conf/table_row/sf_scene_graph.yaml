# @package _global_
# Row sf_scene_graph of docs/results.md's main test table: semantic frontier with the scene-graph value's P_f
# (the rival with ReVoLT-i's value: what the topological graph and the bandit add over the value alone, issue 26).
# The same as `revolt-eval agent=semantic_frontier value=scene_graph name=sf_scene_graph` (the split and episode count: sweep=results_table).
#   revolt-eval table_row=sf_scene_graph
defaults:
  - override /agent: semantic_frontier
  - override /value: scene_graph

name: sf_scene_graph
