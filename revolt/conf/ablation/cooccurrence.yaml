# @package _global_
# ReVoLT with the counting prior instead of the learnt networks.
defaults:
  - override /prior: cooccurrence
  - override /reasoner: uct
