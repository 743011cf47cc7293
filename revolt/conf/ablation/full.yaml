# @package _global_
# Full ReVoLT: learnt priors + UCT bonus + distance penalty.
defaults:
  - override /prior: revolt
  - override /reasoner: uct

# the shipped ReVoLT-i ghost value (experiment=revolt_i): each black ghost's ω = P_f of its frontier
agent:
  graph:
    ghost_value: frontier
