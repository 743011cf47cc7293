# The scene-graph value (revolt/values/scene_graph.py, docs/priors.md "Scene-graph value"): P(target in the
# subtree first reached through f) from the scene-graph model on the agent's whole partial scene graph
# (regions segmented from its occupancy grid, its tracks, one stub per frontier), trained on agent
# rollouts (revolt-train task=scene_graph); expected_cost_m from its extra-path head.
#   revolt-eval agent=revolt value=scene_graph
#   revolt-eval agent=semantic_frontier value=scene_graph
type: scene_graph
checkpoint: null            # the scene-graph checkpoint (null = revolt/assets/priors/scene_graph.pt)
prior_checkpoint: null      # the prior=revolt checkpoint of its node features (null = the shipped one, as trained)
door_width_m: 1.4           # a stub is a door gap if walls on both sides are at most this far apart, metres
around_radius_m: 3.0        # A_f radius, metres
beyond_radius_m: 3.0        # B_f radius (categories glimpsed beyond a frontier), metres
visit_spacing_m: 0.25       # where the robot has been is remembered every this many metres
