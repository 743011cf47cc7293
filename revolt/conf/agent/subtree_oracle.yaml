# Ceiling agent "subtree oracle" (revolt/agents/ceiling.py, docs/agents.md; issue 26 item 4): the frontier
# agent whose default value (value: null) is value=subtree_oracle (conf/value/subtree_oracle.yaml: P_f = 1
# if the target is anywhere in the part of the house first reached through the room a frontier leads
# into, not crossing the rooms already entered). The ceiling of a whole-subtree value, beside room_oracle.
#   revolt-eval agent=subtree_oracle         (the same agent: agent=frontier value=subtree_oracle)
# Every key is agent=frontier's (its file is the default below).
defaults:
  - frontier
  - _self_

type: subtree_oracle
