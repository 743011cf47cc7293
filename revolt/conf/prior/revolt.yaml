# ReVoLT relation priors (paper §III-A..C): GraphSAGE object, GCN region and c-GraphRNN rollout nets.
type: revolt
checkpoint: ${paths.checkpoint}  # priors checkpoint written by revolt-train; null = the one shipped in the package
categories: null                 # categories the checkpoint must know (e.g. the episode targets); null = no check
