# @package _global_
# ReVoLT with the counting prior instead of the learnt networks, for omega and for each black ghost's
# P_f (value=prior: the counting prior's P_f instead of the trained head).
#   revolt-eval ablation=cooccurrence
defaults:
  - override /agent: revolt
  - override /value: prior          # each black ghost's P_f from the prior group, not the trained head
  - override /prior: cooccurrence
  - override /reasoner: uct
