# @package _global_
# ReVoLT-c: continuous mode, the topological graph is kept across episodes in the same house.
#   revolt-eval experiment=revolt_c
defaults:
  - revolt_i
  - _self_

task_name: revolt_c
eval:
  mode: continuous
