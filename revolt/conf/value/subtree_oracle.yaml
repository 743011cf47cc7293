# Ceiling value "subtree oracle" (revolt/values/oracle.py, docs/values.md): P_f = 1 if the target has an
# instance in the part of the house first reached through the room a frontier leads into
# (House.subtree(room, entered): not crossing the regions the agent has been in this episode), else 0.
# The ceiling for a value of the whole subtree behind a frontier. Ground truth only through
# AgentContext.oracle (uses_oracle). Needs simulator=prochouse.
#   revolt-eval agent=subtree_oracle         (= agent=frontier value=subtree_oracle)
type: subtree_oracle
lookahead_m: 0.5            # the room a frontier leads into: the region this far beyond it into the unknown, metres
