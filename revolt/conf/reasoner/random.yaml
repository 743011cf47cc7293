# Random: a uniformly drawn candidate node.  revolt-eval reasoner=random
# Seeded by the agent (REASONERS.build(cfg, seed=seed), or reset(target, prior, seed=...)).
type: random
unvisited_first: true     # draw among never-reached candidates while there are any
candidate_types: [vertex, clique, black_ghost]  # node types that can be vertex/clique-level sub-goals
reached_radius_m: 0.5     # candidates this close to the agent are already reached (skipped), metres
max_failures: 2           # nodes the agent failed to reach this often are skipped
