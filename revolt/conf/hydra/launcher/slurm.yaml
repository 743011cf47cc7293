# @package hydra.launcher
# SLURM through submitit (pip install 'revolt[slurm]'): one sweep = one SLURM job array.
#   revolt-eval -m hydra/launcher=slurm hydra.launcher.partition=cpu agent=revolt ablation=full,no_priors
#   revolt-eval -m hydra/launcher=slurm eval.shard=0/4,1/4,2/4,3/4     # a sharded evaluation
# Every key of hydra/launcher=submitit_slurm can be overridden (docs/scale-out.md).
defaults:
  - submitit_slurm
timeout_min: 240                  # wall-clock limit of one job, minutes
cpus_per_task: 2                  # CPUs of one job (eval.workers episodes in parallel + 1)
mem_gb: 8                         # memory of one job, GB
tasks_per_node: 1                 # one revolt-eval process per job
nodes: 1                          # jobs are single-node
partition: null                   # your cluster's partition (null = its default)
array_parallelism: 64             # array tasks running at once
setup: []                         # shell lines before srun, e.g. ["source .venv/bin/activate"]
submitit_folder: ${hydra.sweep.dir}/.submitit/%j  # submitit's pickles and SLURM logs
