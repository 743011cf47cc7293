"""A small hand-written Matterport3D .house file parses; malformed records name the line."""
from __future__ import annotations

import pytest

from revolt.priors.data import GraphParams, build_house_graph, load_houses_dir
from revolt.priors.mp3d import load_mp3d_house
from revolt.scenes.house import House, HouseFormatError

# H name label #images #panoramas #vertices #surfaces #segments #objects #categories #regions #portals #levels
#   0 0 0 0 0  xlo ylo zlo xhi yhi zhi  0 0 0 0 0
HOUSE = """ASCII 1.1
H tiny_house house 0 1 0 0 0 4 3 3 2 1  0 0 0 0 0  0 0 0 9 4 3  0 0 0 0 0
L 0 3 level  4.5 2 1.5  0 0 0 9 4 3  0 0 0 0 0
R 0 0 0 0 a  2 2 1.3  0 0 0 4 4 2.6  2.6 0 0 0 0
R 1 0 0 0 b  6 2 1.3  4 0 0 8 4 2.6  2.6 0 0 0 0
R 2 0 0 0 x  8.5 2 1.3  8 0 0 9 4 2.6  2.6 0 0 0 0
P 0 0 1 door  3.95 1.5 0  4.05 2.5 2.1  0 0 0 0
P 1 1 2 door  7.95 1 0  8.05 2 2.1  0 0 0 0
S 0 0 0 floor 2 2 0  0 0 1  0 0 0 4 4 0  0 0 0 0 0
V 0 0 floor 0 0 0  0 0 1  0 0 0
P 4d8f2a0c3e 0 0 0  2 2 1.5  0 0 0 0 0
C 0 17 toilet 18 toilet 0 0 0 0 0
C 1 3 bed 11 bed 0 0 0 0 0
C 2 1 wall 1 wall 0 0 0 0 0
O 0 0 0  1 1 0.4  1 0 0  0 1 0  0.2 0.35 0.4  0 0 0 0 0 0 0 0
O 1 1 1  6 2 0.3  0 1 0  -1 0 0  1.0 0.8 0.25  0 0 0 0 0 0 0 0
O 2 1 2  4 2 1.3  1 0 0  0 1 0  0.05 2 1.3  0 0 0 0 0 0 0 0
O 3 2 1  8.5 2 0.3  1 0 0  0 1 0  0.5 0.5 0.25  0 0 0 0 0 0 0 0
E 0 0 1000000 0.5  1 1 0.4  0.8 0.6 0 1.2 1.4 0.8  0 0 0 0 0
"""


def test_hand_written_house_parses(tmp_path):
    p = tmp_path / "tiny_house.house"
    p.write_text(HOUSE)
    h = load_mp3d_house(p)
    assert h.house_id == "tiny_house"
    assert h.bounds == (0.0, 0.0, 9.0, 4.0)
    # region 2 is 'x' (outdoor): left out with its object and portal
    assert [(r.id, r.label) for r in h.regions] == [(0, "bathroom"), (1, "bedroom")]
    assert h.regions[1].bbox == (4.0, 0.0, 8.0, 4.0)
    assert len(h.doors) == 1 and h.doors[0].regions == (0, 1)
    assert h.doors[0].position == pytest.approx((4.0, 2.0))
    assert h.doors[0].width_m == pytest.approx(1.0) and h.doors[0].axis == "y"
    # the wall object is structure: skipped; the bed's box is rotated 90 degrees
    assert [(o.id, o.category, o.region_id) for o in h.objects] == [(1, "toilet", 0), (2, "bed", 1)]
    bed = h.objects[1]
    assert bed.size == pytest.approx((1.6, 2.0, 0.5))
    assert bed.center == pytest.approx((6.0, 2.0, 0.3))
    # it round-trips through our JSON format and builds a scene graph
    back = House.from_dict(h.to_dict())
    g = build_house_graph(back, ["toilet", "bed"], ["bathroom", "bedroom"], GraphParams())
    assert g.edge_index.shape == (2, 2) and g.edge_hops.tolist() == [1, 1]
    # a houses_dir may mix .house files with our JSON houses
    assert [x.house_id for x in load_houses_dir(tmp_path)] == ["tiny_house"]


@pytest.mark.parametrize(
    "lineno,bad,match",
    [
        (4, "R 0 0 0 0 a  2 2 1.3  0 0 0 4 4 oops  2.6 0 0 0 0", r":4: R record: field 'xhi yhi zhi\[2\]'"),
        (4, "R 0 0 0 0 q  2 2 1.3  0 0 0 4 4 2.6  2.6 0 0 0 0", r":4: R record: field 'label' has unknown region code 'q'"),
        (15, "O 0 0 0  1 1 0.4  1 0 0", r":15: O record: expected at least 17 fields, got 10"),
        (15, "O 0 7 0  1 1 0.4  1 0 0  0 1 0  0.2 0.35 0.4  0 0 0 0 0 0 0 0", r":15: O record: field 'region_index' names region 7"),
        (12, "Q 1 2 3", r":12: unknown record type 'Q'"),
    ],
)
def test_malformed_record_names_the_line(tmp_path, lineno, bad, match):
    lines = HOUSE.splitlines()
    lines[lineno - 1] = bad
    p = tmp_path / "bad.house"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(HouseFormatError, match=match):
        load_mp3d_house(p)


def test_header_is_checked(tmp_path):
    p = tmp_path / "nohdr.house"
    p.write_text(HOUSE.replace("ASCII 1.1\n", ""))
    with pytest.raises(HouseFormatError, match=r"nohdr.house:1: expected the header 'ASCII 1.1'"):
        load_mp3d_house(p)
