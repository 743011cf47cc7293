# A uniformly random vertex / clique / black ghost (plugin revolt-example).
type: example_random
seed: 0          # re-seeded at every episode reset
