# @package _global_
# ReVoLT with the counting prior instead of the learnt networks.
defaults:
  - override /prior: cooccurrence
  - override /reasoner: uct

# as the shipped ReVoLT-i (experiment=revolt_i): each black ghost's ω = P_f of its frontier, sub-goals
# kept while their frontier is there
agent:
  graph:
    ghost_value: frontier
  value: prior   # the counting prior's P_f instead of the learnt head
  commit: frontier
