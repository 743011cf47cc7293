# Detections from the semantic (instance id) sensor; noise-free by default (see detector=semantic_noisy).
#   revolt-eval detector=semantic
type: semantic
categories: null                # report only these; null = every non-structural category seen
min_pixel_area: 1               # smallest mask detected, pixels
max_range_m: null               # farthest object (nearest point, floor plane), metres; null = no limit
miss_prob: 0.0                  # probability of missing a visible object
confusion_prob: 0.0             # probability of reporting another category
confused_score: 0.5             # score factor of a confused detection
false_positives_per_frame: 0.0  # mean Poisson count of spurious detections per frame
fp_box_frac: [0.1, 0.3]         # spurious box side as a fraction of the image side [min, max]
fp_score_min: 0.3               # spurious scores are uniform in [fp_score_min, 1]
stride: 1                       # depth pixels used for positions, every stride-th
seed: 0                         # noise seed (the agent's seed overrides it; reset() mixes in the episode id)
