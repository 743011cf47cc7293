# @package _global_
# ReVoLT w/o relation priors: every omega is the same constant (prior=uniform).
defaults:
  - override /prior: uniform
  - override /reasoner: uct
