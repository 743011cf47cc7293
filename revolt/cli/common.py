"""Shared wiring of the Hydra command-line apps (all read ``pkg://revolt.conf``)."""
from __future__ import annotations

import functools
import logging
import os
import sys
from collections.abc import Callable
from typing import Any

import hydra
from omegaconf import DictConfig

CONFIG_PATH = "pkg://revolt.conf"
log = logging.getLogger("revolt")


def hydra_app(config_name: str) -> Callable[[Callable[[DictConfig], Any]], Callable[[], Any]]:
    """Turn ``fn(cfg)`` into a console-script ``main()`` backed by ``conf/<config_name>.yaml``.

    Plugins are loaded once before the task runs; a :class:`revolt.registry.RegistryError`
    or a ``ValueError`` from bad input becomes a one-line error and exit status 2
    (``HYDRA_FULL_ERROR=1`` shows the traceback).
    """

    def deco(fn: Callable[[DictConfig], Any]) -> Callable[[], Any]:
        @functools.wraps(fn)
        def task(cfg: DictConfig) -> Any:
            from revolt.plugins import load_plugins

            from revolt.registry import RegistryError

            for rep in load_plugins():
                if not rep.ok:
                    log.error("plugin %s (%s) failed to load: %s", rep.name, rep.value, rep.error)
            try:
                return fn(cfg)
            except (RegistryError, ImportError) as e:  # a bad name / missing optional backend: one line
                if os.environ.get("HYDRA_FULL_ERROR") == "1":
                    raise
                fail(str(e))

        wrapped = hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name=config_name)(task)

        def main() -> Any:
            os.environ.setdefault("MPLCONFIGDIR", os.path.join(_cache_dir(), "matplotlib"))
            return wrapped()

        main.__doc__ = fn.__doc__
        return main

    return deco


def _cache_dir() -> str:
    return os.environ.get("XDG_CACHE_HOME", os.path.join(os.path.expanduser("~"), ".cache"))


def fail(msg: str, code: int = 2) -> None:
    """Print a one-line error for the user and exit."""
    print(f"error: {msg}", file=sys.stderr)
    raise SystemExit(code)
