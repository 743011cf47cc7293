"""``revolt-train``: train (or evaluate) the relation priors (paper §III-A..C).

Examples::

    revolt-train                                  # all three networks on the default data
    revolt-train nets=[object]                    # one network
    revolt-train mode=eval checkpoint=PATH data.test_dir=DIR
    revolt-train task=ppo rl.steps=200000         # the end-to-end PPO baseline (docs/learned.md)
    revolt-train task=frontier_head               # the frontier-value head (docs/priors.md)
    revolt-train task=scene_graph                 # the scene-graph value, from agent rollouts (docs/priors.md)
    revolt-train task=semexp semexp.steps=2000    # the SemExp-style goal policy (docs/learned.md)
"""
from __future__ import annotations

from omegaconf import DictConfig

from revolt.cli.common import hydra_app


@hydra_app("train")
def main(cfg: DictConfig) -> dict:
    """Train the priors (or, with ``task=ppo`` / ``task=semexp``, a learned baseline); write the checkpoint, losses and metrics.json into the run dir."""
    task = str(cfg.get("task", "priors"))
    if task == "ppo":
        from revolt.rl.train import run_from_config as run_ppo

        return run_ppo(cfg)
    if task == "semexp":
        from revolt.rl.semexp import run_from_config as run_semexp

        return run_semexp(cfg)
    # the rl / semexp blocks (defaults entries, task=ppo's / task=semexp's settings) are no keys
    # of the other tasks' strict merge
    from omegaconf import OmegaConf

    cfg = OmegaConf.create({k: v for k, v in OmegaConf.to_container(cfg, resolve=False).items()
                            if k not in ("rl", "semexp")})
    if task == "frontier_head":
        from revolt.priors.frontier_task import run_from_config as run_head

        return run_head(cfg)
    if task == "scene_graph":
        from revolt.priors.scene_graph_task import run_from_config as run_scene_graph

        return run_scene_graph(cfg)
    if task != "priors":
        from revolt.errors import ConfigError

        raise ConfigError("must be priors, ppo, semexp, frontier_head or scene_graph", field="task", value=task)
    from revolt.priors.train import run_from_config

    return run_from_config(cfg)


if __name__ == "__main__":
    main()
