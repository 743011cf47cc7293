"""A small component registry (fvcore's size, mmengine's shape).

A registry maps a name (the ``type`` field of a config) to a class of one
component kind. ``build(cfg)`` pops ``type`` and passes the rest as keyword
arguments::

    @PLANNERS.register("voronoi")
    class VoronoiPlanner(Planner): ...

    planner = PLANNERS.build({"type": "voronoi", "window_steps": 30})
"""
from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable, Iterator, Mapping
from typing import Any, Generic, TypeVar

T = TypeVar("T")


class RegistryError(KeyError):
    """Unknown or ill-formed component name; ``str()`` is the full message."""

    def __str__(self) -> str:  # KeyError quotes its message; we do not want that
        return str(self.args[0]) if self.args else ""


class Registry(Generic[T]):
    """Name → class table for one component kind.

    Args:
        kind: the component kind, used in messages ("planner").
        base: every registered class must subclass it (``TypeError`` otherwise).
        config_key: the config key users set (``planner.type``), for messages.
    """

    def __init__(self, kind: str, base: type | None = None, config_key: str | None = None) -> None:
        self.kind = kind
        self.base = base
        self.config_key = config_key or f"{kind}.type"
        self._classes: dict[str, type] = {}
        self._lazy: dict[str, tuple[str, str]] = {}

    # -- registration -------------------------------------------------------------
    def register(self, name: str) -> Callable[[type[T]], type[T]]:
        """Class decorator registering ``cls`` under ``name``."""

        def deco(cls: type[T]) -> type[T]:
            self.add(name, cls)
            return cls

        return deco

    def add(self, name: str, cls: type) -> None:
        if not isinstance(cls, type):
            raise TypeError(f"{self.kind} '{name}': expected a class, got {cls!r}")
        if self.base is not None and not issubclass(cls, self.base):
            raise TypeError(
                f"{self.kind} '{name}': {cls.__module__}.{cls.__qualname__} must subclass "
                f"{self.base.__module__}.{self.base.__qualname__}"
            )
        if name in self._classes and self._classes[name] is not cls:
            holder = self._classes[name].__module__
            raise KeyError(
                f"{self.kind} '{name}' is already registered by module {holder}; "
                f"choose another name for {cls.__module__}.{cls.__qualname__}"
            )
        self._classes[name] = cls
        self._lazy.pop(name, None)

    def add_lazy(self, name: str, module: str, attr: str) -> None:
        """Register ``name`` now, import ``module.attr`` on first use.

        Used for components with optional dependencies: the name stays listed, and
        building it raises the import error (with its install hint) only then.
        """
        if name not in self._classes:
            self._lazy[name] = (module, attr)

    # -- lookup ---------------------------------------------------------------------
    def names(self) -> list[str]:
        return sorted(set(self._classes) | set(self._lazy))

    def __contains__(self, name: object) -> bool:
        return name in self._classes or name in self._lazy

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self.names())

    def get(self, name: str) -> type[T]:
        if name in self._classes:
            return self._classes[name]  # type: ignore[return-value]
        if name in self._lazy:
            module, attr = self._lazy[name]
            importlib.import_module(module)  # its decorator registers the class
            if name not in self._classes:
                self.add(name, getattr(importlib.import_module(module), attr))
            return self._classes[name]  # type: ignore[return-value]
        raise RegistryError(self.unknown_message(name))

    def unknown_message(self, name: Any) -> str:
        names = self.names()
        close = difflib.get_close_matches(str(name), names, n=3, cutoff=0.6)
        hint = f" Did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
        return (
            f"Unknown {self.kind} {name!r} (config key {self.config_key}).{hint} "
            f"Registered: {', '.join(names) or '(none)'}."
        )

    def build(self, cfg: Mapping[str, Any] | None, **defaults: Any) -> T:
        """Instantiate from a config mapping: ``type`` selects, the rest are kwargs.

        ``defaults`` fill keyword arguments the config does not set (e.g. a shared
        ``agent_radius_m``); the config wins where both give a value.
        """
        if cfg is None or "type" not in cfg:
            raise RegistryError(
                f"{self.kind} config has no 'type' (config key {self.config_key}); "
                f"choose one of: {', '.join(self.names())}"
            )
        kwargs = {str(k): _plain(v) for k, v in cfg.items() if k != "type"}
        cls = self.get(str(cfg["type"]))
        merged = {**defaults, **kwargs}
        try:
            return cls(**merged)
        except TypeError as e:
            raise TypeError(f"building {self.kind} {cfg['type']!r} from config: {e}") from e

    def __repr__(self) -> str:
        rows = [f"Registry({self.kind}, {len(self)} entries)"]
        width = max((len(n) for n in self.names()), default=4)
        for n in self.names():
            where = (
                f"{self._classes[n].__module__}.{self._classes[n].__qualname__}"
                if n in self._classes
                else f"{self._lazy[n][0]}.{self._lazy[n][1]} (not imported)"
            )
            rows.append(f"  {n:<{width}}  {where}")
        return "\n".join(rows)


def _plain(v: Any) -> Any:
    """OmegaConf containers → plain Python (components get dicts and lists)."""
    try:
        from omegaconf import DictConfig, ListConfig, OmegaConf
    except ImportError:  # pragma: no cover - hydra is a core dependency
        return v
    if isinstance(v, (DictConfig, ListConfig)):
        return OmegaConf.to_container(v, resolve=True)
    return v
