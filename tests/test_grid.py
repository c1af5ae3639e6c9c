"""The grid, frames, canonical forms and the paper's geometry (docs/spec.md §1, §2, §7 P2)."""

import itertools

import pytest

from verifier.world.enumerate import fixed_configurations
from verifier.world.grid import (
    AGREEMENT_FRAMES,
    DIRECTIONS,
    FRAMES,
    MOVE_NAMES,
    NE,
    NW,
    OFFSETS,
    SE,
    STAY,
    SW,
    N,
    S,
    bounding_polygon,
    canonical_up_to_mirror,
    depth,
    frame_move,
    frame_view,
    is_connected,
    layers,
    left_edge,
    mirror_cells,
    mirror_packed,
    neighbour,
    normalise,
    pack,
    parse_view_key,
    right_edge,
    top_layer,
    unpack,
    vertical_lines,
    view_key,
    view_of,
    width,
)

# Named fixtures: edge cases a reader would check by hand.
ONE_ROBOT = [(0, 0)]
VERTICAL_LINE = [(0, 0), (0, 2), (0, 4), (0, 6)]
TRIANGLE_UP = [(0, 0), (2, 0), (1, 1)]
ZIGZAG = [(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)]


def test_offsets_are_the_six_unit_neighbours():
    for d in DIRECTIONS:
        dc, dh = OFFSETS[d]
        assert (dc + dh) % 2 == 0
        opposite = OFFSETS[(d + 3) % 6]
        assert (dc + opposite[0], dh + opposite[1]) == (0, 0)
    # Euclidean length 1 with x = c*sqrt(3)/2, y = h/2.
    assert all(abs(dc * dc * 3 / 4 + dh * dh / 4 - 1) < 1e-12 for dc, dh in OFFSETS[:6])
    assert OFFSETS[STAY] == (0, 0) and MOVE_NAMES[STAY] == "stay"


def test_view_bits_follow_spec_order():
    assert view_key(1 << N) == "100000" and view_key(1 << NW) == "000001"
    assert view_of((0, 0), {(1, -1)}) == parse_view_key("001000")
    assert all(parse_view_key(view_key(v)) == v for v in range(64))
    for bad in ["00100", "0010000", "00100x", "", "222222"]:
        with pytest.raises(ValueError):
            parse_view_key(bad)


def test_frames_are_involutions_fixing_the_right_directions():
    for name, perm in FRAMES.items():
        assert sorted(perm) == list(DIRECTIONS)
        assert all(perm[perm[d]] == d for d in DIRECTIONS), name
        assert all(frame_view(name, frame_view(name, v)) == v for v in range(64))
        assert frame_move(name, STAY) == STAY
    assert FRAMES["mirror"][N] == N and FRAMES["mirror"][NE] == NW and FRAMES["mirror"][SE] == SW
    assert FRAMES["flip-y"][N] == S and FRAMES["flip-y"][NE] == SE and FRAMES["flip-y"][NW] == SW
    assert FRAMES["rotate-180"][NE] == SW and FRAMES["rotate-180"][SE] == NW
    assert AGREEMENT_FRAMES["one-axis"] == ("identity", "mirror")


def test_frame_view_matches_geometry():
    """The mirror frame sees the mirror image of the neighbourhood."""
    occupied = {(1, 1), (0, -2)}
    local = frame_view("mirror", view_of((0, 0), occupied))
    assert local == view_of((0, 0), set(mirror_cells(occupied)))


@pytest.mark.parametrize("cells", [ONE_ROBOT, VERTICAL_LINE, TRIANGLE_UP, ZIGZAG])
def test_pack_is_translation_invariant_and_round_trips(cells):
    packed = pack(cells)
    assert unpack(packed) == normalise(cells)
    for dc, dh in [(1, 1), (-3, 5), (10, -20)]:
        assert pack([(c + dc, h + dh) for c, h in cells]) == packed


def test_pack_distinguishes_shapes_and_mirror_is_exact():
    masks = list(fixed_configurations(5))
    assert len(set(masks)) == len(masks)
    for mask in masks:
        assert mirror_packed(mask) == pack(mirror_cells(unpack(mask)))
        assert mirror_packed(mirror_packed(mask)) == mask
        assert canonical_up_to_mirror(unpack(mask)) == min(mask, mirror_packed(mask))


def test_connectivity():
    assert is_connected(ZIGZAG) and is_connected(ONE_ROBOT)
    assert not is_connected([(0, 0), (0, 4)])
    assert not is_connected([(0, 0), (2, 2)])


def test_paper_geometry():
    cells = [(0, 0), (1, 1), (2, 0), (2, 2), (3, 3)]
    assert layers(cells) == [0, 1, 2, 3]
    assert top_layer(cells) == 3
    assert vertical_lines(cells) == [0, 1, 2, 3]
    assert (left_edge(cells), right_edge(cells), width(cells)) == (0, 3, 3)
    assert depth(cells, 0) == 3 and depth(cells, 2) == 3 and depth(cells, 3) == 0
    assert width(VERTICAL_LINE) == 0 and depth(VERTICAL_LINE, 0) == 6


def test_bounding_polygon_is_tight_and_has_the_v_shaped_bottom():
    poly = bounding_polygon(ZIGZAG)  # c 0..4, h 0..1
    assert all(poly.contains(cell) for cell in ZIGZAG)
    assert poly.contains((2, -2))       # the apex P below the middle
    assert not poly.contains((2, -4))   # below the apex
    assert poly.contains((1, -1)) and not poly.contains((0, -2))
    assert not poly.contains((-1, 1)) and not poly.contains((5, 1)) and not poly.contains((2, 2))
    # Every vertex of the polygon lies in the paper's ABPCD: below the rectangle,
    # within the two 30-degree sides from B and C (|dh| <= dc in doubled units).
    for c, h in itertools.product(range(-2, 7), range(-8, 4)):
        if (c + h) % 2 == 0 and poly.contains((c, h)):
            assert 0 <= c <= 4 and h <= 1
            assert h >= 0 - min(c - 0, 4 - c)


def test_neighbour():
    assert neighbour((0, 0), NE) == (1, 1)
    assert neighbour((3, 1), STAY) == (3, 1)
