# @package _global_
# ReVoLT w/o relation priors: every omega is the same constant (prior=uniform).
defaults:
  - override /prior: uniform
  - override /reasoner: uct

# the shipped ReVoLT-i ghost value (experiment=revolt_i): each black ghost's ω = P_f of its frontier
agent:
  graph:
    ghost_value: frontier
