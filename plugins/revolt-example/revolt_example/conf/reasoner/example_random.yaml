# A uniformly random candidate sub-goal (plugin revolt-example).
type: example_random
seed: ${seed}    # re-seeded at every episode reset
