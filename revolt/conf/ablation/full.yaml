# @package _global_
# Full ReVoLT: learnt priors + UCT bonus + distance penalty.
defaults:
  - override /prior: revolt
  - override /reasoner: uct
