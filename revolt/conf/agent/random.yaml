# The Random baseline: a uniformly random action every step (habitat's RandomAgent).
#   revolt-eval agent=random
type: random
actions: [stop, move_forward, turn_left, turn_right]  # drawn uniformly; names of revolt.types.Action
