# @package _global_
# ReVoLT w/o relation priors: every omega is the same constant (prior=uniform), and each black ghost's
# P_f is the uniform prior's (value=prior: no learnt relation anywhere, not even the head).
#   revolt-eval ablation=no_priors
defaults:
  - override /agent: revolt
  - override /value: prior          # each black ghost's P_f from the prior group, not the trained head
  - override /prior: uniform
  - override /reasoner: uct
