# @package _global_
# Every row of docs/results.md's main test table (conf/table_row/), 300 test episodes each, one job per
# row run one after another (each with eval.workers=auto), into a fixed layout: <hydra.sweep.dir>/<row>/.
# Resumable: the same command again resumes every row's run dir (finished rows only rewrite results.json).
#   revolt-eval -m sweep=results_table
#   revolt-report --table multirun/results_table          (the paired tables; exit 2 if a row is short)
# Some rows:  revolt-eval -m sweep=results_table table_row=frontier,revolt_i
split: test
episodes: 300                # of the 400 test episodes (the 6-category row has 95 in all)
seed: 0
hydra:
  sweep:
    dir: multirun/results_table
    subdir: ${name}
  sweeper:
    params:
      table_row: frontier,room_oracle,subtree_oracle,category_oracle,semantic_frontier,sf_head,sf_scene_graph,revolt_i,revolt_c,frontier_c,revolt_i_small,semexp,ppo,abl_no_priors,abl_no_bonus,abl_no_distance,abl_cooccurrence,revolt_paper,random,oracle
