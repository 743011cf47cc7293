"""Hydra plugins of revolt-example (found by Hydra scanning the hydra_plugins namespace)."""
