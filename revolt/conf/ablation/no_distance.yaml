# @package _global_
# ReVoLT w/o distance penalty (c2 = 0).
defaults:
  - override /prior: revolt
  - override /reasoner: uct_no_distance
