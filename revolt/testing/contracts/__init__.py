"""Contract test suites: what every registered component of a kind must do.

In the manner of Hydra's launcher test suites (``hydra.test_utils.launcher_common``): each
module holds a class of ``test_*`` methods that take the component's registered name as the
fixture ``name``. A test module runs a suite over a registry by subclassing it and
parametrising ``name``::

    import pytest
    from revolt.registries import DETECTORS
    from revolt.testing.contracts.detector import DetectorContract

    @pytest.mark.parametrize("name", DETECTORS.names())
    class TestDetectors(DetectorContract):
        pass

so a new built-in is tested by being registered. A plugin runs the same suite over its own
names and overrides the hooks (``make_config``, ``make_episode``, ``frames``, ...) where its
component needs other inputs than the embedded simulator's tiny houses. A component whose
backend is not installed (habitat-sim, say) is skipped with the import error as the reason.

Suites: :mod:`.simulator`, :mod:`.detector`, :mod:`.prior`, :mod:`.controller` (this module's
siblings). The reasoner, planner, value and agent suites (:mod:`.reasoner`, :mod:`.planner`,
:mod:`.value`, :mod:`.agent`) derive from :class:`Contract`, which parametrises ``name`` itself over the
registry at collection time (its ``pytest_generate_tests``); a plugin subclasses them and sets
``names`` to its components (see ``plugins/revolt-example/tests``). Components are built from
their shipped YAML, as ``revolt-eval`` builds them.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


def shipped_config(group: str, name: str) -> dict[str, Any]:
    """The component config of ``conf/<group>/<name>.yaml`` composed as ``revolt-eval`` would
    (``defaults`` lists and ``${paths.*}`` interpolations resolved); ``{"type": name}`` when the
    group ships no file of that name (a plugin's component, say)."""
    if not (CONF_DIR / group / f"{name}.yaml").is_file():
        return {"type": name}
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    GlobalHydra.instance().clear()
    try:
        with initialize_config_module("revolt.conf", version_base="1.3"):
            cfg = compose("eval", overrides=[f"{group}={name}"])
        node = OmegaConf.to_container(cfg[group], resolve=True)
    finally:
        GlobalHydra.instance().clear()
    assert isinstance(node, dict)
    return node


def build_or_skip(registry: Any, cfg: dict[str, Any], **defaults: Any) -> Any:
    """``registry.build(cfg)``; a missing optional backend skips the test, naming it."""
    try:
        return registry.build(cfg, **defaults)
    except ImportError as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        pytest.skip(f"{registry.kind} {cfg.get('type')!r}: backend not installed here ({first})")


def registered(registry: Any) -> list[str]:
    """The registry's names: the built-ins and every installed plugin's."""
    from revolt.plugins import import_builtins, load_plugins

    import_builtins()
    load_plugins()
    return list(registry.names())


class Contract:
    """Base of the suites: ``name`` runs over :attr:`names` (``None``: every registered name
    of :meth:`registry`, less :attr:`skip`)."""

    #: the component names to test; ``None``: every registered one
    names: list[str] | None = None
    #: registered names this suite leaves out (with the reason in a comment)
    skip: tuple[str, ...] = ()

    @classmethod
    def registry(cls) -> Any:
        raise NotImplementedError

    def pytest_generate_tests(self, metafunc: pytest.Metafunc) -> None:
        if "name" in metafunc.fixturenames:
            names = self.names if self.names is not None else [n for n in registered(self.registry())
                                                                if n not in self.skip]
            metafunc.parametrize("name", names)


__all__ = ["CONF_DIR", "Contract", "build_or_skip", "registered", "shipped_config"]
