"""``revolt-train``: train (or evaluate) the relation priors (paper §III-A..C).

Examples::

    revolt-train                                  # all three networks on the default data
    revolt-train nets=[object]                    # one network
    revolt-train mode=eval checkpoint=PATH data.test_dir=DIR
    revolt-train task=ppo rl.steps=200000         # the end-to-end PPO baseline (docs/learned.md)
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
    if task != "priors":
        from revolt.errors import ConfigError

        raise ConfigError("must be priors, ppo or semexp", field="task", value=task)
    from revolt.priors.train import run_from_config

    return run_from_config(cfg)


if __name__ == "__main__":
    main()
