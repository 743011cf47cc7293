# The ReVoLT hierarchy (paper §III-F): detector -> planner -> topological graph + reasoner ->
# controller; components come from the detector/prior/reasoner/planner/controller groups.
#   revolt-eval agent=revolt reasoner=uct planner=voronoi
type: revolt
initial_turns: 12          # left turns of the start look-around (12 x 30 deg = 360 deg)
graph_every_steps: 1       # rebuild the local graph / fuse the topological graph this often, steps
replan_every_steps: 5      # re-run the reasoner this often while following a sub-goal, steps
switch_margin: 0.1         # a new node must beat the current sub-goal's score by this to switch
subgoal_tolerance_m: 0.4   # a sub-goal point is reached within this, metres
max_subgoal_steps: 80      # a sub-goal not reached in this many steps counts as failed
stop_distance_m: 0.8       # STOP when the target's nearest observed point is this close, metres
target_confirmations: 1    # frames the target must be seen in before the agent believes it
target_min_score: 0.0      # target detections below this score are ignored
graph: {}                  # TopoGraph keyword arguments (merge radii, governed cliques, ...)
