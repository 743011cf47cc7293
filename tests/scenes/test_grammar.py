"""Scene grammar: the default file's content and the validation errors of bad grammars."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from revolt.scenes.grammar import (
    GRAMMAR_DIR,
    Grammar,
    GrammarError,
    available_grammars,
    load_grammar,
    parse_grammar,
)
from revolt.types import OBJECTNAV_CATEGORIES

MP3D_LABELS = ["bathroom", "bedroom", "kitchen", "living room", "dining room", "hallway", "office",
               "laundry room", "closet", "tv room", "entryway", "toilet", "family room"]


@pytest.fixture(scope="module")
def default_data() -> dict:
    return yaml.load((GRAMMAR_DIR / "default.yaml").read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def write(tmp_path: Path, data: dict, name: str = "g.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.dump(data, sort_keys=False, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper)))
    return p


def test_default_grammar_loads_by_name_and_by_path():
    g = load_grammar()
    assert isinstance(g, Grammar)
    assert g.name == "default"
    assert Path(g.source) == GRAMMAR_DIR / "default.yaml"
    by_path = load_grammar(GRAMMAR_DIR / "default.yaml")
    assert by_path.digest == g.digest and by_path.name == "default"
    assert load_grammar(g) is g
    assert "default" in available_grammars()


def test_default_grammar_vocabulary():
    g = load_grammar("default")
    for label in MP3D_LABELS:
        assert label in g.region_labels
    assert set(g.categories) == set(OBJECTNAV_CATEGORIES)
    assert g.categories == tuple(c for c in OBJECTNAV_CATEGORIES)  # ObjectNav order
    assert "rug" in g.distractors and "lamp" in g.distractors
    assert set(g.all_categories) - set(g.categories) <= set(g.distractors)
    assert g.house.n_rooms[0] >= 3 and g.max_rooms() >= 20


def _labels_with(g: Grammar, cat: str, min_p: float = 0.0) -> set[str]:
    return {l for l, r in g.regions.items() for o in r.objects if o.category == cat and o.p > min_p}


def test_default_statistics_are_plausible():
    g = load_grammar()
    # strong, near-exclusive memberships
    assert _labels_with(g, "toilet") == {"bathroom", "toilet"}
    assert _labels_with(g, "bed") == {"bedroom"}
    assert _labels_with(g, "shower") <= {"bathroom"} and _labels_with(g, "bathtub") <= {"bathroom"}
    assert "kitchen" in _labels_with(g, "counter", 0.9) and "kitchen" in _labels_with(g, "sink", 0.9)
    assert "gym" in _labels_with(g, "gym_equipment", 0.9) and "family room" in _labels_with(g, "gym_equipment")
    assert {"living room", "family room", "tv room"} <= _labels_with(g, "sofa", 0.8)
    # shared categories are spread over many labels (membership informative, not trivial)
    for cat in ("chair", "picture", "plant", "cabinet", "table"):
        assert len(_labels_with(g, cat)) >= 5, cat
    # kitchens like dining rooms best; hallways join bedrooms more than anything else does
    kitchen_w = {b: g.neighbour_weight("kitchen", b) for b in g.region_labels}
    assert max(kitchen_w, key=kitchen_w.get) == "dining room"
    assert g.neighbour_weight("hallway", "bedroom") == max(g.neighbour_weight(a, "bedroom") for a in g.region_labels)
    assert g.neighbour_weight("kitchen", "bathroom") == 0.0
    assert g.neighbour_weight("dining room", "kitchen") == g.neighbour_weight("kitchen", "dining room")
    # wall-mounted pictures hang above the robot's height (not obstacles at floor level)
    for r in g.regions.values():
        for o in r.objects:
            if o.category == "picture":
                assert o.placement == "wall_mounted" and o.height_m[0] >= 0.9


def test_mapping_input(default_data):
    g = load_grammar(default_data)
    assert g.source == "<dict>" and g.name == "default"


def test_unknown_name_suggests():
    with pytest.raises(FileNotFoundError, match=r"Unknown grammar 'defualt'.*Did you mean 'default'"):
        load_grammar("defualt")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_grammar("/nonexistent/dir/g.yaml")


def _bad(default_data: dict, edit) -> dict:
    d = copy.deepcopy(default_data)
    edit(d)
    return d


@pytest.mark.parametrize(
    "edit,match",
    [
        (lambda d: d["regions"]["bedroom"]["objects"].update(sofa_bed={"p": 0.5, "placement": "wall",
                                                                       "size": [[1, 2], [1, 2], [0.4, 0.5]]}),
         r"key 'regions\.bedroom\.objects\.sofa_bed': unknown category 'sofa_bed'.*Did you mean 'sofa'"),
        (lambda d: d["regions"]["bedroom"]["objects"]["bed"].update(size=[[-1.0, 1.8], [1.9, 2.1], [0.4, 0.6]]),
         r"key 'regions\.bedroom\.objects\.bed\.size\[0\]'.*negative or zero size"),
        (lambda d: d["regions"]["kitchen"].update(area_m2=[18, 8]),
         r"key 'regions\.kitchen\.area_m2': ill-ordered range: min 18.0 > max 8.0"),
        (lambda d: d["regions"]["bathroom"]["objects"]["toilet"].update(p=1.5),
         r"key 'regions\.bathroom\.objects\.toilet\.p': probability must be in \[0, 1\], got 1.5"),
        (lambda d: d["house"].update(extra_door_p=-0.1), r"key 'house\.extra_door_p': probability"),
        (lambda d: d["required"].append("garage"), r"key 'required\[4\]': required label 'garage' is not defined"),
        (lambda d: d.pop("regions"), r"key 'regions': required key missing"),
        (lambda d: d["regions"]["office"]["objects"]["desk"].update(placement="floating"),
         r"key 'regions\.office\.objects\.desk\.placement': must be one of"),
        (lambda d: d["regions"]["office"]["objects"]["chair"].update(support=["throne"]),
         r"key 'regions\.office\.objects\.chair\.support': unknown support category 'throne'"),
        (lambda d: d["neighbours"]["kitchen"].update(garage=2), r"key 'neighbours\.kitchen\.garage': unknown region label"),
        (lambda d: d["neighbours"]["kitchen"].update({"dining room": -1}), r"key 'neighbours\.kitchen\.dining room': must be >= 0"),
        (lambda d: d["regions"]["closet"].update(colour="red"), r"key 'regions\.closet\.colour': unknown key"),
        (lambda d: d["house"].update(n_rooms=[3, 200]), None),  # fine to load; generation bounds it
    ],
)
def test_bad_grammar_errors_name_file_key_reason(tmp_path, default_data, edit, match):
    p = write(tmp_path, _bad(default_data, edit))
    if match is None:
        load_grammar(p)
        return
    with pytest.raises(GrammarError, match=match) as e:
        load_grammar(p)
    assert str(p) in str(e.value)


def test_label_that_can_neighbour_nothing(tmp_path, default_data):
    def edit(d):
        d["regions"]["attic"] = {"area_m2": [5, 10], "count": [0, 1], "weight": 1, "objects": {}}

    p = write(tmp_path, _bad(default_data, edit))
    with pytest.raises(GrammarError, match=r"key 'neighbours\.attic': label 'attic' can neighbour nothing"):
        load_grammar(p)


def test_disconnected_label_groups(tmp_path):
    data = {
        "house": {"n_rooms": [2, 4]},
        "neighbours": {"bedroom": {"bedroom": 1}, "kitchen": {"kitchen": 1}},
        "regions": {
            "bedroom": {"area_m2": [9, 12], "count": [0, 3], "min_side_m": 2.5},
            "kitchen": {"area_m2": [9, 12], "count": [0, 3], "min_side_m": 2.5},
        },
    }
    with pytest.raises(GrammarError, match=r"cannot be reached from 'bedroom'"):
        load_grammar(write(tmp_path, data))


def test_unquoted_on_is_explained(tmp_path):
    text = """
house: {n_rooms: [1, 2]}
neighbours: {bedroom: {bedroom: 1}}
regions:
  bedroom:
    area_m2: [9, 12]
    count: [1, 2]
    objects:
      bed: {p: 1, placement: wall, size: [[1, 1.5], [2, 2], [0.5, 0.5]]}
      cushion: {p: 1, placement: on, support: [bed], size: [[0.4, 0.5], [0.3, 0.4], [0.1, 0.2]]}
"""
    p = tmp_path / "on.yaml"
    p.write_text(text)
    with pytest.raises(GrammarError, match=r"unquoted 'on' as true: write 'on_top'"):
        load_grammar(p)


def test_counts_that_cannot_fill_the_house(tmp_path):
    data = {
        "house": {"n_rooms": [5, 6]},
        "neighbours": {"bedroom": {"bedroom": 1}},
        "regions": {"bedroom": {"area_m2": [9, 12], "count": [1, 2], "min_side_m": 2.5}},
    }
    with pytest.raises(GrammarError, match=r"key 'house\.n_rooms': n_rooms min 5 exceeds the 2 rooms"):
        parse_grammar(data, "mem.yaml")


def test_invalid_yaml(tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text("house: [1, 2\nregions: {")
    with pytest.raises(GrammarError, match=r"broken\.yaml: not valid YAML"):
        load_grammar(p)


def test_reload_after_edit(tmp_path, default_data):
    p = write(tmp_path, default_data)
    a = load_grammar(p)
    d = copy.deepcopy(default_data)
    d["regions"]["bedroom"]["objects"]["bed"]["p"] = 0.5
    p.write_text(yaml.safe_dump(d, sort_keys=False) + "\n# edited\n")
    b = load_grammar(p)
    assert a.digest != b.digest
    assert [o.p for o in b.regions["bedroom"].objects if o.category == "bed"] == [0.5]
