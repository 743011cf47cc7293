# @package _global_
# ReVoLT w/o relation priors: every omega is the same constant (prior=uniform).
defaults:
  - override /prior: uniform
  - override /reasoner: uct

# as the shipped ReVoLT-i (experiment=revolt_i): each black ghost's ω = P_f of its frontier, sub-goals
# kept while their frontier is there
agent:
  graph:
    ghost_value: frontier
  value: prior   # no learnt relation anywhere: P_f of the uniform prior (a constant)
  commit: frontier
