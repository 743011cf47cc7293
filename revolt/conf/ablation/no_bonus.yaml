# @package _global_
# ReVoLT w/o UCT bonus: a node reached more than twice is no longer selected.
defaults:
  - override /prior: revolt
  - override /reasoner: uct_no_bonus

# as the shipped ReVoLT-i (experiment=revolt_i): each black ghost's ω = P_f of its frontier, sub-goals
# kept while their frontier is there
agent:
  graph:
    ghost_value: frontier
  value: head
  commit: frontier
