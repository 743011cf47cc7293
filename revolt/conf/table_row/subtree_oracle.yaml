# @package _global_
# Row subtree_oracle of docs/results.md's main test table: the subtree oracle (a ceiling: ground truth through AgentContext.oracle, the target anywhere behind a frontier's room).
# The same as `revolt-eval agent=subtree_oracle name=subtree_oracle` (the split and episode count: sweep=results_table).
#   revolt-eval table_row=subtree_oracle
defaults:
  - override /agent: subtree_oracle

name: subtree_oracle
