"""``revolt-train``: train (or evaluate) the relation priors (paper §III-A..C).

Examples::

    revolt-train                                  # all three networks on the default data
    revolt-train nets=[object]                    # one network
    revolt-train mode=eval checkpoint=PATH data.test_dir=DIR
"""
from __future__ import annotations

from omegaconf import DictConfig

from revolt.cli.common import hydra_app


@hydra_app("train")
def main(cfg: DictConfig) -> dict:
    """Train the priors; write the checkpoint, losses and metrics.json into the run dir."""
    from revolt.priors.train import run_from_config

    return run_from_config(cfg)


if __name__ == "__main__":
    main()
