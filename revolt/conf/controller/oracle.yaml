# Follow the simulator's geodesic (greedy shortest-path follower; ablation isolating reasoning from control).
#   revolt-eval controller=oracle     (needs AgentContext.oracle: only oracle runs set it)
type: oracle
tie_m: 0.03               # forward wins when within this of the best heading's geodesic distance, metres
max_collisions: 20        # collisions towards one goal before status failed
