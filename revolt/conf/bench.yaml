# revolt-bench — performance figures as JSON (nothing here asserts a time).
#   revolt-bench                     every benchmark
#   revolt-bench only=[sim]          some of them
defaults:
  - _self_
  - paths: default
  - hydra: default
  - simulator: prochouse

task_name: bench
seed: 0                    # seed of the benchmark scenes and actions
only: []                    # benchmark names; empty = all
one_core: true              # pin the process to one core (the issues' targets are per core)
out: ${hydra:runtime.output_dir}/bench.json
