# @package _global_
# ReVoLT w/o distance penalty (c2 = 0).
defaults:
  - override /prior: revolt
  - override /reasoner: uct_no_distance

# the shipped ReVoLT-i ghost value (experiment=revolt_i): each black ghost's ω = P_f of its frontier
agent:
  graph:
    ghost_value: frontier
