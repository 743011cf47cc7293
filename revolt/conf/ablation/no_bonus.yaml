# @package _global_
# ReVoLT w/o UCT bonus: a node reached more than twice is no longer selected.
defaults:
  - override /prior: revolt
  - override /reasoner: uct_no_bonus

# the shipped ReVoLT-i ghost value (experiment=revolt_i): each black ghost's ω = P_f of its frontier
agent:
  graph:
    ghost_value: frontier
