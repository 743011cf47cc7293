# Ceiling agent "room oracle" (revolt/agents/ceiling.py, docs/agents.md): the frontier agent told which
# rooms hold the target: its default value (value: null) is value=room_oracle (conf/value/room_oracle.yaml:
# P_f = 1 if the ground-truth room a frontier leads into holds a target instance, else 0); the frontier
# cost becomes J'(f) = J(f) + value_weight_m * (1 - P_f). Ground truth only through AgentContext.oracle.
#   revolt-eval agent=room_oracle            (the same agent: agent=frontier value=room_oracle)
# Every key is agent=frontier's (its file is the default below).
defaults:
  - frontier
  - _self_

type: room_oracle
