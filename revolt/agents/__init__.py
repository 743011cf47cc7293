"""Built-in agents; importing this package registers them."""
from revolt.agents import random  # noqa: F401  (random baseline)
from revolt.agents import oracle  # noqa: F401  (shortest-path oracle, the upper bound)
from revolt.agents import revolt  # noqa: F401  (the ReVoLT hierarchy)
from revolt.agents import frontier  # noqa: F401  (distance-weighted frontier exploration baseline)
from revolt.agents import ceiling  # noqa: F401  (room_oracle, category_oracle: frontier + ground-truth P_f)
from revolt.agents import ppo  # noqa: F401  (end-to-end RGB-D PPO baseline, needs the rl extra at run time)
from revolt.agents import semantic_frontier  # noqa: F401  (frontier + the prior's per-frontier P_f)
from revolt.agents import semexp  # noqa: F401  (SemExp-style goal policy on the semantic map, needs the rl extra)
