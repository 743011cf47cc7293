# Where runs write: outputs/<task>/<date_time> (single run), multirun/<task>/<date_time>/<job>.
run:
  dir: outputs/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: multirun/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}_${hydra.job.override_dirname}
job:
  chdir: false
  config:
    override_dirname:
      # values that are paths would become nested folders: keep them out of job dir names
      exclude_keys: [experiment, sweep, paths.data_dir, paths.root_dir, paths.checkpoint, paths.cache_dir,
                     episodes_path, houses_dir, eval.shard, out, checkpoint, prior.checkpoint]
