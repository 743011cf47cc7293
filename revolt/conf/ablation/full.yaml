# @package _global_
# Full ReVoLT: learnt priors + UCT bonus + distance penalty.
defaults:
  - override /prior: revolt
  - override /reasoner: uct

# the shipped ReVoLT-i ghost value (experiment=revolt_i): each black ghost's ω = P_f of its frontier (the
# trained head; no_priors and cooccurrence take their prior's P_f), sub-goals kept while their frontier is there
agent:
  graph:
    ghost_value: frontier
  value: head
  commit: frontier
