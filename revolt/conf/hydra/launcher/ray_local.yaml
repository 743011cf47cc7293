# @package hydra.launcher
# Hydra's Ray launcher on a Ray instance started on this machine (pip install 'revolt[ray]').
#   revolt-eval -m hydra/launcher=ray_local agent=revolt ablation=full,no_priors,no_bonus,no_distance,cooccurrence
#   revolt-eval -m hydra/launcher=ray_local hydra.launcher.ray.init.num_cpus=8 reasoner=uct,greedy
# For a running cluster use hydra/launcher=ray with hydra.launcher.ray.init.address=auto (docs/scale-out.md).
defaults:
  - ray
ray:
  init:
    address: null                 # null = start a local Ray instance; "auto" = join the running one
    num_cpus: 2                   # CPUs Ray may use; each sweep job takes one (see remote)
    include_dashboard: false      # no dashboard process / port
    _temp_dir: ${oc.env:RAY_TMPDIR,/tmp/ray}  # Ray's sockets and logs (short path: AF_UNIX limit)
  remote:
    num_cpus: 1                   # CPUs reserved per sweep job (raise with eval.workers)
