# Counting baseline: co-occurrence and door statistics of the same training houses (non-learned).
type: cooccurrence
checkpoint: ${paths.checkpoint}  # checkpoint holding the counts (revolt-train writes them); null = the shipped one
alpha: 1.0                       # Laplace smoothing of every count
categories: null                 # categories the checkpoint must know (e.g. the episode targets); null = no check
