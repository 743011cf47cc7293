# Greedy: the never-reached candidate with the highest ω, the nearest among near-ties.
#   revolt-eval reasoner=greedy
type: greedy
omega_tolerance: 0.05     # ω within this of the best count as ties; the nearest of them wins
distance: euclidean       # euclidean | graph (shortest path over grey-ghost edges)
candidate_types: [vertex, clique, black_ghost]  # node types that can be vertex/clique-level sub-goals
reached_radius_m: 0.5     # candidates this close to the agent are already reached (skipped), metres
max_failures: 2           # nodes the agent failed to reach this often are skipped
switch_margin: 0.0        # keep the previous pick unless the new best beats its ω by this (0: paper)
empty_value: null         # ω of a clique/vertex without objects; null = 0
