# All paths in one place. REVOLT_HOME moves every cache (default: ~/.cache/revolt).
root_dir: ${oc.env:REVOLT_HOME,${oc.env:HOME}/.cache/revolt}
data_dir: ${paths.root_dir}/data        # generated splits: <data_dir>/<split>/{houses,episodes.json.gz}
cache_dir: ${paths.root_dir}/cache      # other derived data (scene-graph datasets, ...)
checkpoint: null                        # priors checkpoint; null = the one shipped in the package
output_dir: ${hydra:runtime.output_dir} # this run's directory (Hydra's run dir)
