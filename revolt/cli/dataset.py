"""``revolt-dataset``: generate houses and ObjectNav episodes for a split.

Example::

    revolt-dataset out=/tmp/ds split=val houses=10 episodes_per_house=5
"""
from __future__ import annotations

from omegaconf import DictConfig

from revolt.cli.common import hydra_app


@hydra_app("dataset")
def main(cfg: DictConfig) -> dict:
    """Write houses (JSON) and episodes (habitat ObjectNav json.gz) for ``cfg.split``."""
    from revolt.scenes.dataset import run_from_config

    return run_from_config(cfg)


if __name__ == "__main__":
    main()
