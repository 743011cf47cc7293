# The semantic detector with a detector-like noise model (a preset; tune any key on the command line).
#   revolt-eval detector=semantic_noisy detector.miss_prob=0.3
type: semantic
categories: null                # report only these; null = every non-structural category seen
min_pixel_area: 100             # smallest mask detected, pixels (~0.5 % of a 160x120 frame)
max_range_m: 4.0                # objects farther than this are not detected, metres
miss_prob: 0.2                  # probability of missing a visible object
confusion_prob: 0.05            # probability of reporting another category
confused_score: 0.5             # score factor of a confused detection
false_positives_per_frame: 0.05 # mean Poisson count of spurious detections per frame
fp_box_frac: [0.1, 0.3]         # spurious box side as a fraction of the image side [min, max]
fp_score_min: 0.3               # spurious scores are uniform in [fp_score_min, 1]
stride: 1                       # depth pixels used for positions, every stride-th
seed: 0                         # noise seed (the agent's seed overrides it; reset() mixes in the episode id)
