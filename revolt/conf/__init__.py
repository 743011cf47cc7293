"""Hydra configs of revolt (also reachable as ``pkg://revolt.conf``)."""
