# P_f from the trained frontier-value head (revolt/values/head.py, docs/priors.md): calibrated
# P(target beyond f | evidence at f). agent=revolt's default value (the shipped ReVoLT-i).
#   revolt-eval agent=semantic_frontier value=head              (table_row=sf_head)
# No open_new_region: the head learned pi_f from data.
type: head
checkpoint: null            # the head checkpoint (null = revolt/assets/priors/frontier_head.pt)
beyond_radius_m: 3.0        # B_f radius, metres (the shipped head's training radii)
around_radius_m: 3.0        # A_f radius, metres
door_width_m: 1.4           # widest door gap, metres
