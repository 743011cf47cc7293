# @package _global_
# Repeat a run over three seeds:  revolt-eval -m sweep=seeds
hydra:
  sweeper:
    params:
      seed: 0,1,2
