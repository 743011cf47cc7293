"""Registry behaviour and its error texts."""
from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from revolt.core import Planner
from revolt.registries import ALL, PLANNERS
from revolt.registry import Registry, RegistryError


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
        def __init__(self, **kwargs: object) -> None:
            self.kwargs = kwargs

    return reg


def test_register_get_contains_names():
    reg = make_registry()
    assert "voronoi" in reg and "nope" not in reg
    assert reg.names() == ["grid", "voronoi"]
    assert len(reg) == 2 and list(reg) == ["grid", "voronoi"]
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
        r"Registered: grid, voronoi\.",
    ):
        reg.get("voronio")
    with pytest.raises(RegistryError, match=r"Unknown planner 'zzz' .*Registered: grid, voronoi\.$"):
        reg.build({"type": "zzz"})


def test_missing_type_is_an_error():
    with pytest.raises(RegistryError, match="planner config has no 'type'.*grid, voronoi"):
        make_registry().build({"window_steps": 3})


def test_bad_kwarg_names_the_component():
    with pytest.raises(TypeError, match="building planner 'voronoi' from config: .*unexpected keyword"):
        make_registry().build({"type": "voronoi", "windw_steps": 3})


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
    assert text.splitlines()[0] == "Registry(planner, 2 entries)"
    assert "voronoi" in text and "test_registry" in text


def test_project_registries_check_their_base_class():
    assert set(ALL) == {"simulator", "detector", "prior", "reasoner", "planner", "controller", "agent"}
    assert PLANNERS.base is Planner
    with pytest.raises(TypeError, match="must subclass revolt.core.planner.Planner"):
        PLANNERS.add("not_a_planner", dict)
