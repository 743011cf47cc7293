"""Built-in component import and third-party plugin discovery.

Built-ins register when their kind's package is imported. Third-party plugins are
distributions exposing an entry point in the group ``revolt.plugins``; the entry
point is a callable (or module) that registers its classes into
:mod:`revolt.registries`. The CLI calls :func:`load_plugins` once at start-up
(never at ``import revolt``). A plugin whose entry point raises is reported with its
name and error, and the others still load.
"""
from __future__ import annotations

import importlib
import logging
import traceback
from dataclasses import dataclass
from importlib.metadata import entry_points

log = logging.getLogger(__name__)

ENTRY_POINT_GROUP = "revolt.plugins"

BUILTIN_PACKAGES = (
    "revolt.simulators",
    "revolt.detectors",
    "revolt.priors",
    "revolt.reasoners",
    "revolt.planners",
    "revolt.controllers",
    "revolt.agents",
)


@dataclass
class PluginReport:
    name: str
    value: str
    ok: bool
    error: str = ""


_loaded: list[PluginReport] | None = None


def import_builtins() -> None:
    """Import every built-in kind package so their ``register`` decorators run."""
    for pkg in BUILTIN_PACKAGES:
        importlib.import_module(pkg)


def load_plugins(force: bool = False) -> list[PluginReport]:
    """Import built-ins and run every ``revolt.plugins`` entry point (once per process)."""
    global _loaded
    if _loaded is not None and not force:
        return _loaded
    import_builtins()
    reports: list[PluginReport] = []
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        try:
            obj = ep.load()
            if callable(obj):
                obj()
            reports.append(PluginReport(ep.name, ep.value, True))
        except Exception as e:  # a broken plugin must not take the others down
            msg = f"{type(e).__name__}: {e}"
            log.error("revolt plugin %r (%s) failed to load: %s", ep.name, ep.value, msg)
            log.debug("%s", traceback.format_exc())
            reports.append(PluginReport(ep.name, ep.value, False, msg))
    _loaded = reports
    return reports
