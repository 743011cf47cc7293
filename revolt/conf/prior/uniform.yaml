# No priors (the paper's "w/o priors" ablation): every value is the same constant.
type: uniform
value: 0.5                       # the constant in [0, 1]
categories: null                 # vocabulary; null = the checkpoint's (unknown targets still fail)
region_labels: null              # region labels; null = the checkpoint's
checkpoint: ${paths.checkpoint}  # where the vocabulary is read from; null = the shipped checkpoint
