# @package _global_
# Row frontier_c of docs/results.md's main test table: frontier in continuous mode (map and detections kept across
# the episodes of a house), beside revolt_c: it splits ReVoLT-c's gain into memory of the house and reasoning (issue 26).
# The same as `revolt-eval agent=frontier eval.mode=continuous name=frontier_c` (the split and episode count: sweep=results_table).
#   revolt-eval table_row=frontier_c
defaults:
  - override /agent: frontier

name: frontier_c
eval:
  mode: continuous
