# @package _global_
# Row sf_head of docs/results.md's main test table: semantic frontier with the frontier head's P_f (the rival with ReVoLT-i's P_f).
# The same as `revolt-eval agent=semantic_frontier value=head name=sf_head` (the split and episode count: sweep=results_table).
#   revolt-eval table_row=sf_head
defaults:
  - override /agent: semantic_frontier
  - override /value: head

name: sf_head
