# @package _global_
# ReVoLT-i small: independent mode with the paper's 6 "small" targets (as SemExp).
#   revolt-eval experiment=revolt_i_small
defaults:
  - revolt_i
  - _self_

task_name: revolt_i_small
categories: [chair, sofa, plant, bed, toilet, tv_monitor]
