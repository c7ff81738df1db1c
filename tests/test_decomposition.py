"""Compliant cell decompositions: labels, diameters, the boundary rule, lookups, neighbours, errors."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

from mitlplan.abstraction import Box, GeometryError, Region, decompose

REGIONS = [
    Region([(-9, -7), (-9, -6)], {"green"}, name="g"),
    Region([(0, 0), (3, 1), (1, 4)], {"orange"}, name="o"),
    Region([(5, 9), (5, 9)], {"black", "charge"}, name="b"),
]


@pytest.fixture(scope="module")
def dec():
    return decompose([(-10, 10), (-10, 10)], REGIONS, dmax=1.3)


def test_cells_cover_the_workspace_and_have_one_label(dec):
    assert sum(c.geometry.area for c in dec.cells) == pytest.approx(400)
    assert dec.max_diameter <= 1.3
    for c in dec.cells:
        assert c.diameter <= 1.3 + 1e-12
        assert c.geometry.contains(Point(c.centre))
        inside = [r for r in REGIONS if r.geometry.intersection(c.geometry).area > 1e-9]
        assert c.labels == (inside[0].services if inside else frozenset())
        assert len(inside) <= 1


def test_region_areas_are_exact(dec):
    for r in REGIONS:
        area = sum(c.geometry.area for c in dec.cells if c.labels == r.services)
        assert area == pytest.approx(r.geometry.area)


def test_labels_for_restricts_to_the_agents_services(dec):
    c = dec.cell_at((7, 7))
    assert dec.labels(c) == {"black", "charge"}
    assert dec.labels_for(c, {"charge", "green"}) == {"charge"}
    assert dec.cells_with("green") == {c.id for c in dec.cells if "green" in c.labels}


@given(st.floats(-10, 10), st.floats(-10, 10))
def test_every_point_is_in_exactly_the_cell_cell_at_returns(x, y):
    d = _DEC
    c = d.cell_at((x, y))
    # the grid box comes from floor arithmetic, so a point within rounding of a box edge may sit on its far side
    assert d.cell(c).geometry.distance(Point(x, y)) <= 1e-9 * max(d.h)
    assert d.cells_at([(x, y)])[0] == c


_DEC = decompose([(-10, 10), (-10, 10)], REGIONS, dmax=1.3)


def test_boundary_rule_on_grid_lines_and_region_boundaries():
    d = decompose([(0, 4), (0, 2)], [Region([(0, 1), (0, 1)], {"green"})], cell_size=1)
    # half-open boxes: (1, 1) belongs to the box [1, 2) x [1, 2); the upper face to the last box
    assert d.cell(d.cell_at((1.0, 1.0))).grid_index == (1, 1)
    assert d.cell(d.cell_at((4.0, 2.0))).grid_index == (3, 1)
    assert d.cell(d.cell_at((0.0, 0.0))).grid_index == (0, 0)
    # a region boundary through the middle of a box: the region piece comes first
    d2 = decompose([(0, 2), (0, 2)], [Region([(0, 0.5), (0, 2)], {"a"})], cell_size=1)
    c = d2.cell_at((0.5, 0.25))
    assert d2.labels(c) == {"a"}
    assert d2.labels(d2.cell_at((0.5000001, 0.25))) == frozenset()
    with pytest.raises(GeometryError, match="outside the workspace"):
        d2.cell_at((3, 0))
    # inside one cut box, pieces follow the label sets in the order they first occur (docs/abstraction.md):
    # with [C {b}, A {a}, B {b}], the side shared by A and B goes to B's piece, as {b} occurs first
    a, b, c = Region([(0, 1), (0, 1)], {"a"}), Region([(1, 2), (0, 1)], {"b"}), Region([(3, 4), (0, 1)], {"b"})
    for regions, expected in (([a, b], {"a"}), ([c, a, b], {"b"})):
        d3 = decompose([(0, 4), (0, 1)], regions, cell_size=4)
        assert d3.labels(d3.cell_at((1, 0.5))) == expected
    # other dimensions: sub-boxes in C order, a shared face goes to the lower one whatever the labels
    a3, b3 = Region(Box((0, 1), (0, 1), (0, 1)), {"a"}), Region(Box((1, 2), (0, 1), (0, 1)), {"b"})
    r3 = Region(Box((2, 4), (0, 1), (0, 1)), {"r"})
    for regions, point, expected in (([b3, a3], (1, 0.5, 0.5), {"a"}), ([r3], (2, 0.5, 0.5), frozenset())):
        d4 = decompose(Box((0, 4), (0, 1), (0, 1)), regions, cell_size=4)
        assert d4.labels(d4.cell_at(point)) == expected
    assert d2.find_cell((3, 0)) is None and d2.cells_at([(3, 0)])[0] == -1


def test_polygon_workspace():
    ws = Polygon([(0, 0), (4, 0), (4, 4), (2, 2), (0, 4)])
    d = decompose(ws, [], cell_size=0.5)
    assert sum(c.geometry.area for c in d.cells) == pytest.approx(ws.area)
    assert d.find_cell((2, 3.5)) is None
    assert d.cell(d.cell_at((0.1, 3.8))).geometry.covers(Point(0.1, 3.8))


_NOTCHED = [
    Polygon([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]),  # an L: its inner edges run along grid lines
    Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (6, 4), (6, 6), (4, 6)]]),  # a hole on grid lines
    Polygon([(0, 0), (4, 0), (4, 4), (3, 4), (3, 1), (1, 1), (1, 4), (0, 4)]),  # a U
]


@given(st.sampled_from(_NOTCHED), st.integers(0, 10**6), st.sampled_from([None, 0, 1]))
def test_every_boundary_point_of_a_polygonal_workspace_is_in_a_cell(ws, t, ring):
    """Points on a polygonal workspace's boundary along grid lines, where the half-open rule's box lies outside
    the workspace, belong to a cell of the box on the other side; ``find_cell`` and ``cells_at`` agree."""
    d = decompose(ws, [], cell_size=1)
    rings = [ws.exterior, *ws.interiors]
    line = rings[0 if ring is None else ring % len(rings)]
    point = line.interpolate(t / 10**6, normalized=True)
    p = (round(point.x, 6), round(point.y, 6))  # grid lines and corners are hit exactly
    found = d.find_cell(p)
    assert found is not None, p
    assert d.cell(found).geometry.distance(Point(p)) <= 1e-9
    assert d.cells_at([p]).tolist() == [found]


def test_boundary_points_along_grid_lines_of_an_l_shaped_workspace():
    d = decompose(_NOTCHED[0], [], cell_size=1)
    assert [d.find_cell(p) for p in [(1.5, 1.0), (1.0, 1.5), (1.0, 1.0), (0.5, 2.0), (2.0, 0.5)]] == [2, 1, 0, 1, 2]
    assert d.cells_at([(1.5, 1.0), (1.0, 1.5), (1.5, 1.5)]).tolist() == [2, 1, -1]  # the last: outside the L
    assert d.find_cell((1.5, 1.5)) is None


def test_cells_at_rejects_points_of_the_wrong_dimension():
    d = decompose([(0, 4), (0, 2)], cell_size=1)
    with pytest.raises(GeometryError, match=r"shape \(m, 2\) or one point of 2 coordinates, got shape \(1, 4\)"):
        d.cells_at([[0.5, 0.5, 3.5, 1.5]])
    with pytest.raises(GeometryError, match=r"shape \(m, 2\) or one point of 2 coordinates, got shape \(3,\)"):
        d.cells_at([0.5, 0.5, 1.0])
    assert d.cells_at([]).tolist() == []
    assert d.cells_at([3.5, 1.5]).tolist() == [7]  # one point


def test_neighbors_are_symmetric_and_touch(dec):
    rng = np.random.default_rng(3)
    for c in rng.choice(dec.n_cells, 40, replace=False):
        nb = dec.neighbors(int(c))
        assert int(c) not in nb and nb
        for o in nb:
            assert int(c) in dec.neighbors(o)
            assert dec.cell(int(c)).geometry.intersects(dec.cell(o).geometry)


@pytest.mark.parametrize("dmax", [1.3, 0.4])  # windows of more than 256 boxes take the vectorised path
def test_cells_in_ball_against_brute_force(dmax):
    dec = decompose([(-10, 10), (-10, 10)], REGIONS, dmax=dmax)
    geoms = [c.geometry for c in dec.cells]
    rng = np.random.default_rng(5)
    # small disks (box loop), large ones (vectorised over the window) and ones holding the whole grid
    for low, high in ((0.05, 3), (3, 16), (16, 40)):
        for _ in range(20):
            p = rng.uniform(-11, 11, 2)
            r = float(rng.uniform(low, high))
            brute = {k for k, g in enumerate(geoms) if g.distance(Point(p)) < r - dec.ball_margin}
            assert dec.cells_in_ball(p, r) == brute


@pytest.mark.parametrize("dmax", [1.3, 0.4])
def test_cells_in_disks_is_the_union_of_cells_in_ball(dmax):
    dec = decompose([(-10, 10), (-10, 10)], REGIONS, dmax=dmax)
    rng = np.random.default_rng(11)
    for count, high in ((1, 3), (5, 2), (40, 1.5), (300, 4), (60, 30)):
        centres = rng.uniform(-11, 11, (count, 2))
        r = float(rng.uniform(0.05, high))
        expected = frozenset().union(*(dec.cells_in_ball(c, r) for c in centres))
        assert dec.cells_in_disks(centres, r) == expected


def test_cells_in_disks_agrees_with_cells_in_ball_at_floating_point_ties():
    """Radii a margin away from a grid distance: the batched query decides ties as the single one does."""
    dec = decompose([(0, 10), (0, 10)], cell_size=1.0)
    p, r = (0.5, 3.5), 0.5000000010000001
    assert dec.cells_in_disks(np.array([p, p]), r) == dec.cells_in_ball(p, r) == {2, 3, 4, 13}
    dec = decompose([(0, 1), (0, 1)], cell_size=0.1)
    p, r = (-0.05, 0.35000000000000003), 0.07071067821865475
    assert dec.cells_in_disks(np.array([p, p]), r) == dec.cells_in_ball(p, r)
    rng = np.random.default_rng(2)
    dec = decompose([(0, 10), (0, 10)], cell_size=1.0)
    for _ in range(300):
        p = rng.integers(-2, 24, 2) / 2
        r = float(np.hypot(*rng.integers(0, 8, 2))) + float(rng.choice([-1, 0, 1])) * dec.ball_margin
        if r > 0:
            assert dec.cells_in_disks(np.array([p, p]), r) == dec.cells_in_ball(p, r)


@pytest.mark.parametrize("dmax", [1.0, 0.45])
def test_cells_in_disks_each_equals_cells_in_ball_per_centre(dmax):
    """One set per centre, equal to the single query, for small, large and whole-grid disks, cut boxes included."""
    dec = decompose([(-10, 10), (-10, 10)], REGIONS, dmax=dmax)
    rng = np.random.default_rng(5)
    for count, high in ((2, 3), (40, 1.5), (120, 6), (60, 14), (30, 40), (200, 9)):
        centres = rng.uniform(-11, 11, (count, 2))
        r = float(rng.uniform(0.05, high)) if high != 9 else 9.0  # 9: windows of more than 256 boxes, batched
        assert dec.cells_in_disks_each(centres, r) == [dec.cells_in_ball(c, r) for c in centres]


@pytest.mark.parametrize("dmax", [1.0, 0.45])
def test_cells_in_disks_pairs_list_each_centres_cells_in_order(dmax):
    """The (centre, cell) pairs, sorted by centre then cell, list exactly each centre's single query."""
    dec = decompose([(-10, 10), (-10, 10)], REGIONS, dmax=dmax)
    rng = np.random.default_rng(7)
    for count, r in ((1, 0.3), (50, 0.7), (80, 2.5), (40, 9.0), (20, 30.0), (30, 1e-12), (30, 0.0)):
        centres = rng.uniform(-11, 11, (count, 2))
        centres = np.concatenate([centres, [[1e19, 0.5], [-1e300, -1e300]]])  # far outside: no cell, no overflow
        owner, cells = dec.cells_in_disks_pairs(centres, r)
        assert list(zip(owner.tolist(), cells.tolist(), strict=True)) == [
            (m, c) for m, p in enumerate(centres) for c in sorted(dec.cells_in_ball(p, r))]


def test_cells_in_disks_each_at_floating_point_ties():
    """Centres on half-integer points and radii a margin away from grid distances: per-centre sets decide ties as
    the single query does (on a plain grid and on one with cut pieces)."""
    rng = np.random.default_rng(3)
    for dec in (decompose([(0, 30), (0, 30)], cell_size=1.0), decompose([(-10, 10), (-10, 10)], REGIONS, dmax=1.0)):
        for _ in range(150):
            centres = rng.integers(-4, 64, (6, 2)) / 2 + (0 if dec.shape == (30, 30) else -10)
            r = float(np.hypot(*rng.integers(0, 16, 2))) + float(rng.choice([-1, 0, 1])) * dec.ball_margin
            if r > 0:
                assert dec.cells_in_disks_each(centres, r) == [dec.cells_in_ball(c, r) for c in centres]


def test_cells_on_segment_in_order(dec):
    cells = dec.cells_on_segment((-9.5, -9.5), (8.7, 3.1))
    line = shapely.LineString([(-9.5, -9.5), (8.7, 3.1)])
    assert set(cells) == {c.id for c in dec.cells if c.geometry.intersects(line)}
    assert cells[0] == dec.cell_at((-9.5, -9.5))
    assert dec.cell_at((8.7, 3.1)) in cells


@pytest.mark.parametrize("p, q", [((1.0, 0.5), (1.0, 0.6)), ((1.5, 0.5), (1.0, 0.5)), ((0.5, 0.5), (1.0, 0.5)),
                                  ((1.0, 1.0), (1.5, 1.5)), ((0.25, 2.0), (3.75, 2.0)), ((3.0, 3.0), (3.0, 3.0))])
def test_cells_on_segment_include_cells_touched_from_either_side(p, q):
    """Segments along grid lines and from corners: every cell whose closure meets the segment (shapely's
    ``intersects`` on the closed cells), whichever way the segment runs."""
    grid = decompose([(0, 4), (0, 4)], cell_size=1)
    line = shapely.LineString([p, q]) if p != q else shapely.Point(p)
    expected = {c.id for c in grid.cells if c.geometry.intersects(line)}
    assert set(grid.cells_on_segment(p, q)) == expected == set(grid.cells_on_segment(q, p))


@given(st.lists(st.tuples(st.floats(-10.5, 10.5), st.floats(-10.5, 10.5), st.floats(-0.6, 0.6),
                          st.floats(-0.6, 0.6)), min_size=1, max_size=40))  # fmt: skip
def test_short_segments_inside_one_box_as_the_general_walk_finds_them(dec, segments):
    """``cells_on_segment``'s shortcut for a segment well inside one uncut box gives the general walk's answer, on
    the fixture's cells (cut pieces along the regions, boxes of side 0.919) and on segments leaving the workspace,
    crossing box sides or lying on them."""
    side = dec.h[0]
    for x, y, dx, dy in segments:
        for p, q in (((x, y), (x + dx, y + dy)), ((x, y), (x, y)),
                     ((round(x / side) * side, y), (round(x / side) * side, y + dy))):  # on a grid line
            expected = _walk_without_shortcut(dec, p, q)
            assert dec.cells_on_segment(p, q) == expected
            line = shapely.LineString([p, q]) if p != q else shapely.Point(p)
            if abs(p[0]) < 9.9 and abs(p[1]) < 9.9 and abs(q[0]) < 9.9 and abs(q[1]) < 9.9:
                assert set(expected) <= {c.id for c in dec.cells if c.geometry.buffer(1e-9).intersects(line)}


def _walk_without_shortcut(dec, p, q):
    shortcut = type(dec)._inside_one_box
    try:
        type(dec)._inside_one_box = lambda self, a, b: None
        return dec.cells_on_segment(p, q)
    finally:
        type(dec)._inside_one_box = shortcut


def test_n_dimensional_boxes():
    d = decompose(Box((0, 1), (0, 1), (0, 1)), [Region(Box((0.1, 0.55), (0, 1), (0, 0.3)), "a")], cell_size=0.25)
    vol = sum(np.prod([hi - lo for lo, hi in c.bounds]) for c in d.cells)
    assert vol == pytest.approx(1.0)
    a_vol = sum(np.prod([hi - lo for lo, hi in c.bounds]) for c in d.cells if c.labels == {"a"})
    assert a_vol == pytest.approx(0.45 * 0.3)
    assert d.labels(d.cell_at((0.3, 0.5, 0.1))) == {"a"}
    assert d.labels(d.cell_at((0.6, 0.5, 0.1))) == frozenset()


def test_grid_from_dmax_is_coarsest_square_grid():
    d = decompose([(0, 10), (0, 10)], [], dmax=math.sqrt(2))
    assert d.shape == (10, 10) and len(d) == 100
    d = decompose([(0, 10), (0, 5)], [], cell_size=(2, 1))
    assert d.shape == (5, 5)


@pytest.mark.parametrize(
    "ws, regions, kw, match",
    [
        ([(0, 4), (0, 4)], [Region([(3, 5), (0, 1)], {"a"}, "r")], {"cell_size": 1}, "outside the workspace"),
        ([(0, 4), (0, 4)], [Region([(0, 2), (0, 2)], {"a"}, "r1"), Region([(1, 3), (1, 3)], {"b"}, "r2")],
         {"cell_size": 1}, "overlap"),
        ([(0, 4), (0, 4)], [], {}, "dmax"),
        ([(0, 4), (0, 4)], [], {"dmax": -1}, "dmax"),
        ([(0, 4), (0, 4)], [], {"cell_size": 2, "dmax": 1}, "diameter"),
        ([(0, 4), (0, 4)], [], {"cell_size": 1e-5}, "max_cells"),
        ([(4, 0), (0, 4)], [], {"cell_size": 1}, "lo < hi"),
        ([(0, 4), (0, 4)], [], {"dmax": [0.5]}, r"dmax must be a finite number > 0, got \[0.5\]"),
        ([(0, 4), (0, 4)], [], {"dmax": "x"}, "dmax must be a finite number > 0, got 'x'"),
    ],
)
def test_errors(ws, regions, kw, match):
    with pytest.raises(GeometryError, match=match):
        decompose(ws, regions, **kw)


def test_bad_polygons():
    with pytest.raises(GeometryError, match="not a valid polygon.*Self-intersection"):
        Region([(0, 0), (2, 2), (2, 0), (0, 2)], {"a"}, name="bowtie")
    with pytest.raises(GeometryError, match=">= 3 vertices"):
        Region([(0, 0), (1, 1), (2, 2, 3)], {"a"})
    with pytest.raises(GeometryError, match="not a valid polygon"):
        Region([(0, 0), (1, 1), (2, 2)], {"a"})  # collinear
    with pytest.raises(GeometryError, match="services must be non-empty strings"):
        Region([(0, 1), (0, 1)], {3})
    with pytest.raises(GeometryError, match="that formulas can name .*got 'Zone-1'"):
        Region([(0, 1), (0, 1)], {"Zone-1"})


def test_same_label_overlaps_merge():
    d = decompose([(0, 4), (0, 4)], [Region([(0, 2), (0, 2)], {"a"}), Region([(1, 3), (1, 3)], {"a"})], cell_size=0.5)
    assert sum(c.geometry.area for c in d.cells if c.labels == {"a"}) == pytest.approx(7)


def test_large_grid_builds():
    d = decompose([(-10, 10), (-10, 10)], REGIONS, cell_size=20 / 200)
    assert len(d) >= 40_000
    assert d.max_diameter <= 0.1 * math.sqrt(2) + 1e-12


def test_points_on_a_region_edge_belong_to_the_region():
    """The boundary rule on edges whose coordinates are not exact in binary: the clipped pieces are rounded, and a
    point of the region's closure (shapely's ``covers``) must still go to the region's cell, not the background."""
    from shapely.geometry import Point
    from shapely.geometry import Polygon as ShapelyPolygon

    corners = [(0.2, 0.2), (1.7, 0.3), (0.9, 1.8)]
    dec = decompose([(0, 2), (0, 2)], [Region(corners, {"a"})], cell_size=1)
    region = ShapelyPolygon(corners)
    rng = np.random.default_rng(7)
    checked = 0
    for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1], strict=True):
        for t in rng.random(300):
            p = (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
            if region.covers(Point(p)):
                checked += 1
                assert "a" in dec.labels(dec.find_cell(p)), p
    assert checked > 150
    assert "a" in dec.labels(dec.find_cell((0.95, 0.25)))  # on the lower edge; the background piece holds it exactly


def test_a_decomposition_pickles_and_copies():
    """Decompositions (and so problems) cross process boundaries, e.g. for parallel parameter sweeps."""
    import copy
    import pickle

    dec = decompose([(0, 4), (0, 2)], [Region([(0.2, 0.2), (1.7, 0.3), (0.9, 1.8)], {"a"})], cell_size=1)
    points = np.random.default_rng(3).random((200, 2)) * [4, 2]
    for twin in (pickle.loads(pickle.dumps(dec)), copy.deepcopy(dec)):
        assert twin.n_cells == dec.n_cells and set(twin.pieces) == set(dec.pieces)
        assert [twin.find_cell(p) for p in points] == [dec.find_cell(p) for p in points]
        with pytest.raises(TypeError, match="read-only"):
            twin.pieces[0] = None


def test_exact_sub_boxes_outside_2d_keep_exact_containment_first():
    """Outside 2-D the pieces are exact sub-boxes in C order (background before the region along an axis): a point
    just inside a region is the region's, a point just outside is not (no widening where nothing is rounded)."""
    dec = decompose(Box((0, 2)), [Region(Box((0.5, 1.1)), {"a"})], cell_size=1)
    for x, labels in ((0.5 + 1e-12, {"a"}), (0.5 + 5e-10, {"a"}), (1.1, {"a"}), (1.1 + 1e-12, set()), (0.5, set())):
        assert set(dec.labels(dec.find_cell((x,)))) == labels, x


def test_three_pairs_read_as_a_polygon_say_how_to_write_a_box():
    hint = r"a box in 3-D is written Box\(\(0, 2\), \(0, 1\), \(0, 1\)\)\)$"  # the values as written
    with pytest.raises(GeometryError, match=r"not a valid polygon: .*" + hint):
        decompose([(0, 2), (0, 1), (0, 1)], cell_size=1)
    with pytest.raises(GeometryError, match=r"not a valid polygon: Self-intersection\[1 1\]$"):  # a bowtie: no hint
        decompose([(0, 0), (2, 2), (2, 0), (0, 2)], cell_size=1)


@pytest.mark.parametrize("band, first, second", [
    ([(0, 1), (0.25, 0.75)], (0.5, 0.1), (0.5, 0.9)),  # across the box: the lower piece first
    ([(0.25, 0.75), (0, 1)], (0.1, 0.5), (0.9, 0.5)),  # up the box: both as low, the left piece first
])
def test_a_part_in_pieces_is_one_cell_per_piece_lowest_then_leftmost_first(band, first, second):
    dec = decompose([(0, 2), (0, 1)], [Region(band, {"b"})], cell_size=1)
    assert dec.n_cells == 4
    assert [sorted(c.labels) for c in dec.cells] == [["b"], [], [], []]
    assert (dec.cell_at(first), dec.cell_at(second), dec.cell_at((1.5, 0.5))) == (1, 2, 3)
