# Semantic-frontier rival (revolt/agents/semantic_frontier.py, docs/reasoner.md "Per-frontier value"):
# the frontier agent with J'(f) = J(f) + value_weight_m * (1 - P_f); its default value (value: null) is
# value=prior (conf/value/prior.yaml: P_f = sum_l p(l | evidence at f) p(target | l) from the relation
# prior). No topological graph, no UCT, no Voronoi; only its own sensors.
#   revolt-eval agent=semantic_frontier                 (prior=revolt)
#   revolt-eval agent=semantic_frontier prior=cooccurrence
#   revolt-eval agent=semantic_frontier value=head      (P_f from the trained frontier head, docs/priors.md)
# Every key is agent=frontier's (its file is the default below).
defaults:
  - frontier
  - _self_

type: semantic_frontier
