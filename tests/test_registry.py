"""Registry behaviour and its error texts."""
from __future__ import annotations

import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from revolt.core import Planner
from revolt.errors import ConfigError
from revolt.registries import ALL, PLANNERS
from revolt.registry import Registry, RegistryError, constructor_keys


class Base:
    pass


def make_registry() -> Registry:
    reg: Registry = Registry("planner", Base)

    @reg.register("voronoi")
    class Voronoi(Base):
        def __init__(self, window_steps: int = 30, radius_m: float = 0.18) -> None:
            self.window_steps = window_steps
            self.radius_m = radius_m

    @reg.register("grid")
    class Grid(Base):
        def __init__(self, sizes: list | None = None, opts: dict | None = None) -> None:
            self.kwargs = {"sizes": sizes, "opts": opts}

    @reg.register("grid_plus")
    class GridPlus(Grid):  # forwards **kwargs to its base: the base's keys are accepted too
        def __init__(self, extra: int = 0, **kwargs: object) -> None:
            super().__init__(**kwargs)  # type: ignore[arg-type]
            self.extra = extra

    @reg.register("needs")
    class Needs(Base):
        def __init__(self, path: str, n: int = 1) -> None:
            self.path, self.n = path, n

    return reg


def test_register_get_contains_names():
    reg = make_registry()
    assert "voronoi" in reg and "nope" not in reg
    assert reg.names() == ["grid", "grid_plus", "needs", "voronoi"]
    assert len(reg) == 4 and list(reg) == ["grid", "grid_plus", "needs", "voronoi"]
    assert reg.get("voronoi").__name__ == "Voronoi"


def test_build_pops_type_and_passes_kwargs_with_defaults():
    reg = make_registry()
    obj = reg.build({"type": "voronoi", "window_steps": 10}, radius_m=0.2)
    assert (obj.window_steps, obj.radius_m) == (10, 0.2)
    # the config wins over defaults
    obj = reg.build({"type": "voronoi", "radius_m": 0.3}, radius_m=0.2)
    assert obj.radius_m == 0.3


def test_build_converts_omegaconf_values_to_plain_python():
    reg = make_registry()
    cfg = OmegaConf.create({"type": "grid", "sizes": [1, 2], "opts": {"a": 1}})
    obj = reg.build(cfg)
    assert obj.kwargs == {"sizes": [1, 2], "opts": {"a": 1}}
    assert type(obj.kwargs["sizes"]) is list and type(obj.kwargs["opts"]) is dict


def test_unknown_name_suggests_close_matches_and_lists_registered():
    reg = make_registry()
    with pytest.raises(
        RegistryError,
        match=r"Unknown planner 'voronio' \(config key planner\.type\)\. Did you mean 'voronoi'\? "
        r"Registered: grid, grid_plus, needs, voronoi\.",
    ):
        reg.get("voronio")
    with pytest.raises(RegistryError, match=r"Unknown planner 'zzz' .*Registered: grid, grid_plus, needs, voronoi\.$"):
        reg.build({"type": "zzz"})


def test_missing_type_is_an_error():
    with pytest.raises(RegistryError, match="planner config has no 'type'.*grid, grid_plus, needs, voronoi"):
        make_registry().build({"window_steps": 3})


def test_misspelt_key_names_key_component_and_close_matches():
    with pytest.raises(ConfigError) as e:
        make_registry().build({"type": "voronoi", "windw_steps": 3})
    assert str(e.value) == (
        "planner.windw_steps: unknown key building planner 'voronoi' from config "
        "(test_registry.make_registry.<locals>.Voronoi); did you mean 'window_steps'? "
        "its keys: radius_m, window_steps (got 3)"
    )
    assert (e.value.field, e.value.value) == ("planner.windw_steps", 3)
    assert isinstance(e.value, TypeError)  # as the constructor call would have raised


def test_kwargs_reaching_no_base_opt_out_of_the_key_check():
    reg: Registry = Registry("planner", Base)

    @reg.register("anything")
    class Anything(Base):  # a test double: takes every key
        def __init__(self, seed: int = 0, **unused: object) -> None:
            self.seed, self.unused = seed, unused

    obj = reg.build({"type": "anything", "whatever": 1}, seed=3, radius_m=0.2)
    assert (obj.seed, obj.unused) == (3, {"whatever": 1, "radius_m": 0.2})


def test_kwargs_are_followed_to_the_base_constructor():
    reg = make_registry()
    assert constructor_keys(reg.get("grid_plus")) == ({"extra", "sizes", "opts"}, [])
    obj = reg.build({"type": "grid_plus", "extra": 2, "sizes": [3]})
    assert (obj.extra, obj.kwargs["sizes"]) == (2, [3])
    with pytest.raises(ConfigError, match=r"planner\.size: unknown key .*did you mean 'sizes'"):
        reg.build({"type": "grid_plus", "size": [3]})


def test_required_key_missing_is_a_config_error():
    with pytest.raises(ConfigError, match=r"planner\.path: planner 'needs' .* needs this key"):
        make_registry().build({"type": "needs", "n": 2})
    assert make_registry().build({"type": "needs", "path": "p"}).path == "p"


def test_code_defaults_reach_only_constructors_naming_them():
    reg = make_registry()
    obj = reg.build({"type": "grid"}, radius_m=0.3, seed=4)  # neither is a Grid parameter
    assert obj.kwargs == {"sizes": None, "opts": None}
    assert reg.build({"type": "voronoi"}, radius_m=0.3, seed=4).radius_m == 0.3


def test_base_class_checked_at_registration():
    reg = make_registry()
    with pytest.raises(TypeError, match=r"planner 'bad': .*NotAPlanner must subclass .*Base"):

        @reg.register("bad")
        class NotAPlanner:
            pass


def test_duplicate_names_the_module_holding_it():
    reg = make_registry()
    with pytest.raises(KeyError, match=rf"planner 'voronoi' is already registered by module {__name__}"):

        @reg.register("voronoi")
        class Other(Base):
            pass


def test_lazy_entry_stays_listed_and_raises_import_error_on_use():
    reg = make_registry()
    reg.add_lazy("ghost", "revolt_module_that_does_not_exist", "Ghost")
    assert "ghost" in reg.names()
    with pytest.raises(ModuleNotFoundError):
        reg.get("ghost")


def test_repr_is_a_table():
    text = repr(make_registry())
    assert text.splitlines()[0] == "Registry(planner, 4 entries)"
    assert "voronoi" in text and "test_registry" in text


def test_project_registries_check_their_base_class():
    assert set(ALL) == {"simulator", "detector", "prior", "reasoner", "planner", "controller", "value", "agent"}
    from revolt.core import FrontierValueProvider
    from revolt.registries import VALUES

    assert VALUES.base is FrontierValueProvider
    with pytest.raises(TypeError, match="must subclass revolt.core.exploration.FrontierValueProvider"):
        VALUES.add("not_a_value", dict)
    assert PLANNERS.base is Planner
    with pytest.raises(TypeError, match="must subclass revolt.core.planner.Planner"):
        PLANNERS.add("not_a_planner", dict)


def _fresh(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()


def test_builtins_are_listed_without_importing_the_kind_package():
    out = _fresh(
        "import sys\n"
        "from revolt.registries import PLANNERS\n"
        "print('voronoi' in PLANNERS, 'revolt.planners' in sys.modules)\n"
        "cls = PLANNERS.get('voronoi')\n"
        "print(cls.__name__, 'revolt.planners.voronoi' in sys.modules)\n"
    )
    assert out.splitlines() == ["True False", "VoronoiPlanner True"]


def test_every_lazy_entry_resolves_to_the_class_its_module_registers():
    # a lazy table that drifted from the modules (a renamed class or module) fails here
    out = _fresh(
        "from revolt.registries import ALL\n"
        "tables = {kind: dict(reg._lazy) for kind, reg in ALL.items()}\n"
        "for kind, reg in ALL.items():\n"
        "    for name, (mod, attr) in sorted(tables[kind].items()):\n"
        "        cls = reg.get(name)\n"
        "        print(kind, name, cls.__module__ == mod and cls.__name__ == attr)\n"
    )
    rows = out.splitlines()
    assert len(rows) >= 17 and all(r.endswith(" True") for r in rows), rows


def test_a_name_outside_the_lazy_table_is_found_by_importing_the_package():
    out = _fresh(
        "from revolt.registries import PLANNERS\n"
        "PLANNERS._lazy.pop('grid')\n"
        "print('grid' in PLANNERS, PLANNERS.get('grid').__name__)\n"
    )
    assert out == "True GridPlanner"
