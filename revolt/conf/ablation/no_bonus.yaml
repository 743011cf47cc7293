# @package _global_
# ReVoLT w/o UCT bonus: a node reached more than twice is no longer selected.
defaults:
  - override /prior: revolt
  - override /reasoner: uct_no_bonus
