"""``revolt-eval``: evaluate an agent on ObjectNav episodes (the main job).

Examples::

    revolt-eval                                   # ReVoLT on 50 val episodes of prochouse
    revolt-eval agent=frontier episodes=200 split=test
    revolt-eval --multirun reasoner=uct,greedy,random
"""
from __future__ import annotations

from omegaconf import DictConfig

from revolt.cli.common import hydra_app


@hydra_app("eval")
def main(cfg: DictConfig) -> dict:
    """Evaluate ``cfg.agent`` and write episodes.jsonl + results.json into the run dir."""
    from revolt.eval.runner import run_from_config

    return run_from_config(cfg)


if __name__ == "__main__":
    main()
