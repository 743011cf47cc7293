# Ceiling agent "category oracle" (revolt/agents/ceiling.py, docs/agents.md): the frontier agent whose
# default value (value: null) is value=category_oracle (conf/value/category_oracle.yaml: the true
# p(target | room label) of the room each frontier leads into, from the training split's houses).
# J'(f) = J(f) + value_weight_m * (1 - P_f). Ground truth only through AgentContext.oracle.
#   revolt-eval agent=category_oracle        (the same agent: agent=frontier value=category_oracle)
# Every key is agent=frontier's (its file is the default below).
defaults:
  - frontier
  - _self_

type: category_oracle
