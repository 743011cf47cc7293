# The end-to-end RGB-D PPO baseline (the paper's "RGBD + DD-PPO" row; docs/learned.md).
#   revolt-eval agent=ppo                                   the shipped policy (revolt/assets/ppo/)
#   revolt-train task=ppo                                   train one (writes RUN/ppo_objectnav.zip)
#   revolt-eval agent=ppo agent.checkpoint=RUN/ppo_objectnav.zip
type: ppo
checkpoint: null            # the .zip of revolt-train task=ppo; null = the shipped one (revolt/assets/ppo/, loaded when the agent is built)
deterministic: true         # most probable action (false: sample the policy)
device: cpu                 # torch device of the policy
stop_threshold: null        # null: the policy's own STOP; p in (0, 1]: STOP exactly when P(STOP) >= p, else the best move
                            # (a clone rarely puts its argmax on STOP; chosen on val: docs/learned.md)
