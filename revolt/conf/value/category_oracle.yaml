# Ceiling value "category oracle" (revolt/values/oracle.py, docs/values.md): P_f = the true
# p(target | room label) of the room a frontier leads into - the best any category prior can do.
# p(target | label) = the fraction of the rooms of that label, over the training split's houses, that hold
# at least one target instance (computed once, cached under paths.cache_dir/category_oracle/).
# Ground truth only through AgentContext.oracle (uses_oracle).
#   revolt-eval agent=category_oracle        (= agent=frontier value=category_oracle)
type: category_oracle
lookahead_m: 0.5            # the room a frontier leads into: the region this far beyond it into the unknown, metres
table:                      # where p(target | label) is estimated (the split revolt-eval split=train uses)
  split: train
  houses: ${dataset.houses}
  episodes_per_house: ${dataset.episodes_per_house}
  grammar: ${simulator.grammar}
  data_dir: ${paths.data_dir}
  cache_dir: ${paths.cache_dir}
