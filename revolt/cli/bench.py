"""``revolt-bench``: print performance figures as JSON.

Examples::

    revolt-bench                      # every benchmark
    revolt-bench only=[sim,voronoi]   # some of them
"""
from __future__ import annotations

from omegaconf import DictConfig

from revolt.cli.common import hydra_app


@hydra_app("bench")
def main(cfg: DictConfig) -> dict:
    """Run the benchmarks named in ``cfg.only`` (all by default); print and save JSON."""
    from revolt.bench import run_from_config

    return run_from_config(cfg)


if __name__ == "__main__":
    main()
