# @package _global_
# Row revolt_paper of docs/results.md's main test table: ReVoLT as the paper describes it (the configuration shipped
# before the measured best): no frontier value (value=none: each black ghost's ω is the value of the objects of the
# region it opens from, the rollout where it has none) and a sub-goal kept until the controller reaches or fails it.
# The same as `revolt-eval agent=revolt value=none agent.commit=reached name=revolt_paper` (the split and episode
# count: sweep=results_table).
#   revolt-eval table_row=revolt_paper
defaults:
  - override /agent: revolt
  - override /value: none

name: revolt_paper
agent:
  commit: reached
