# Ceiling value "room oracle" (revolt/values/oracle.py, docs/values.md): P_f = 1 if the ground-truth room
# a frontier leads into holds a target instance, else 0. Ground truth only through AgentContext.oracle
# (uses_oracle: the runner gives it to an agent built with this value). Needs simulator=prochouse.
#   revolt-eval agent=room_oracle            (= agent=frontier value=room_oracle)
type: room_oracle
lookahead_m: 0.5            # the room a frontier leads into: the region this far beyond it into the unknown, metres
