# @package _global_
# ReVoLT w/o distance penalty (c2 = 0).
defaults:
  - override /prior: revolt
  - override /reasoner: uct_no_distance

# as the shipped ReVoLT-i (experiment=revolt_i): each black ghost's ω = P_f of its frontier, sub-goals
# kept while their frontier is there
agent:
  graph:
    ghost_value: frontier
  value: head
  commit: frontier
