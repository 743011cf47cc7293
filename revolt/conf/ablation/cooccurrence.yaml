# @package _global_
# ReVoLT with the counting prior instead of the learnt networks.
defaults:
  - override /prior: cooccurrence
  - override /reasoner: uct

# the shipped ReVoLT-i ghost value (experiment=revolt_i): each black ghost's ω = P_f of its frontier
agent:
  graph:
    ghost_value: frontier
