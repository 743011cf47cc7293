# No frontier value: plain frontier costs J(f) (agent=frontier's default); agent=revolt with it is the
# paper's ghost values (the region a ghost opens from, the c-GraphRNN rollout where it has no objects).
#   revolt-eval agent=revolt value=none agent.commit=reached      (table_row=revolt_paper)
type: none
