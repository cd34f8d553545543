"""The pieces under the non-convex planner: monotone cells, shortest paths inside a region,
and the task-order solver."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import shapely
import shapely.affinity
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon, box

from sprayplan.experiments.fields import star_with_holes
from sprayplan.geometry.coverage import robust
from sprayplan.geometry.decompose import is_monotone, monotone_cells, monotone_directions
from sprayplan.geometry.paths import ShortestPaths
from sprayplan.geometry.region import erode
from sprayplan.geometry.ring import Ring
from sprayplan.geometry.sweep import SweepFrame
from sprayplan.geometry.tour import (
    EXACT_TASKS,
    WHOLE_ORDERS_TASKS,
    Variant,
    _Costs,
    _greedy,
    _moves,
    order_tasks,
    stretch_move_costs,
)
from sprayplan.planners.cells import strip_segments

COMB = Polygon(
    [(0, 0), (50, 0), (50, 30), (45, 30), (45, 10), (35, 10), (35, 30), (25, 30), (25, 10)]
    + [(15, 10), (15, 30), (5, 30), (5, 10), (0, 10)]
)


def _crossings(polygon, angle: float, count: int = 200) -> int:
    """Most intervals any line of direction ``angle`` cuts from ``polygon``."""
    frame = SweepFrame((0.0, 0.0), angle)
    v = frame.to_frame(shapely.get_coordinates(polygon))[:, 1]
    worst = 0
    for c in np.linspace(v.min(), v.max(), count + 2)[1:-1]:
        ends = frame.from_frame(np.array([[-1e4, c], [1e4, c]]))
        worst = max(worst, len(getattr(shapely.intersection(polygon, LineString(ends)), "geoms", [0])))
    return worst


@pytest.mark.parametrize(
    "polygon,angle,cells",
    [
        (COMB, 0.0, 4),  # the base and three teeth
        (COMB, math.pi / 2, 1),  # vertical lines cross the comb once
        (box(0, 0, 50, 50).difference(box(20, 20, 30, 30)), 0.0, 4),  # round a hole
        (Polygon([(0, 0), (40, 0), (40, 15), (15, 15), (15, 40), (0, 40)]), 0.0, 1),  # L
    ],
)
def test_known_decompositions(polygon, angle, cells):
    found = monotone_cells(polygon, angle)
    assert len(found) == cells
    assert sum(c.area for c in found) == pytest.approx(polygon.area, rel=1e-9)
    assert all(is_monotone(c, angle) for c in found)


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, math.pi))
def test_cells_tile_the_region_and_are_monotone(seed, angle):
    region = star_with_holes(np.random.default_rng(seed), vertices=10, radius=25.0)
    region = shapely.make_valid(region)
    cells = monotone_cells(region, angle)
    assert sum(c.area for c in cells) == pytest.approx(region.area, rel=1e-7)
    # GEOS 3.14's floating-point overlay has been seen to get this wrong (68 m^2 of a union
    # 4e-15 m from the region): checked against snap rounding, as the judge's overlays are
    gap = robust(shapely.symmetric_difference, shapely.union_all(cells), region)
    assert gap.area <= 1e-6 * region.area
    for cell in cells:
        assert _crossings(cell, angle) == 1


@given(st.integers(0, 2**32 - 1), st.lists(st.floats(0.0, math.pi), min_size=1, max_size=6))
def test_monotone_test_agrees_with_line_crossings(seed, directions):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * math.pi, int(rng.integers(4, 10))))
    radii = rng.uniform(3, 10, len(angles))
    polygon = Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    if not polygon.is_valid:
        return
    # all directions are judged in one pass; sampled lines can only miss a second crossing:
    # a monotone verdict must survive a coarse sample, a non-monotone one be confirmed by a
    # fine one
    for angle, monotone in zip(directions, monotone_directions(polygon, directions), strict=True):
        if monotone:
            assert _crossings(polygon, angle, 400) == 1
        else:
            assert _crossings(polygon, angle, 20000) >= 2


def _farthest(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance (m) from ``points`` to the segment ``ab`` (a point where ``a == b``)."""
    segment = LineString([a, b]) if not np.array_equal(a, b) else shapely.Point(a)
    return float(shapely.distance(shapely.points(points), segment).max())


@settings(deadline=None, max_examples=30)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, math.pi), st.floats(0.0, math.pi))
def test_strip_segments_are_the_shortest_that_cover_their_strips(seed, cut, angle):
    """Each segment's swept disc reaches every vertex of the cell clipped to its strip (so
    the whole clipped cell, the swept disc being convex), and moving either end 1 cm inwards
    leaves one out of reach, unless one point of the line alone reaches them all; the
    segments are at most ``2r`` apart."""
    radius = 2.5
    region = shapely.make_valid(star_with_holes(np.random.default_rng(seed), vertices=10, radius=25.0))
    cell = max(monotone_cells(region, cut), key=lambda c: c.area)
    assume(monotone_directions(cell, [angle])[0])
    lo, hi = strip_segments(cell, angle, radius, 2.0 * radius)
    frame = SweepFrame((0.0, 0.0), angle)
    v = frame.to_frame(lo)[:, 1]
    assert np.all(np.diff(v) <= 2.0 * radius + 1e-9)
    cell_v = frame.to_frame(shapely.get_coordinates(cell))[:, 1]
    half = (cell_v.max() - cell_v.min()) / len(v) / 2.0
    for a, b, c in zip(lo, hi, v, strict=True):
        corners = [[-1e3, c - half], [1e3, c - half], [1e3, c + half], [-1e3, c + half]]
        band = frame.from_frame(np.array(corners))
        clipped = shapely.get_coordinates(cell.intersection(Polygon(band)))
        assert _farthest(clipped, a, b) <= radius + 1e-9
        if _farthest(clipped, (a + b) / 2.0, (a + b) / 2.0) > radius:
            step = 0.01 * (b - a) / np.hypot(*(b - a))
            assert _farthest(clipped, a + step, b) > radius
            assert _farthest(clipped, a, b - step) > radius


def test_shortest_path_round_a_square_obstacle():
    region = box(0, 0, 30, 30).difference(box(10, 10, 20, 20))
    paths = ShortestPaths(region)
    path = paths.path(np.array([5.0, 15.0]), np.array([25.0, 15.0]))
    # round one corner pair: (5,15) -> (10,20) -> (20,20) -> (25,15)
    assert LineString(path).length == pytest.approx(2 * math.hypot(5, 5) + 10)
    assert region.buffer(1e-6).covers(LineString(path))
    straight = paths.path(np.array([1.0, 1.0]), np.array([29.0, 1.0]))
    assert len(straight) == 2


def _points_inside(region, rng, count: int = 6) -> np.ndarray:
    points = []
    while len(points) < count:
        p = rng.uniform(-25, 25, 2)
        if region.contains(shapely.Point(p)):
            points.append(p)
    return np.array(points)


@settings(deadline=None, max_examples=20)
@given(st.integers(0, 2**32 - 1))
def test_shortest_paths_stay_inside_and_are_no_longer_than_any_detour(seed):
    rng = np.random.default_rng(seed)
    region = shapely.make_valid(star_with_holes(rng, vertices=10, radius=25.0))
    region = max(getattr(region, "geoms", [region]), key=lambda p: p.area)
    paths = ShortestPaths(region)
    points = _points_inside(region, rng)
    table = paths.pairwise(points)
    for i, j in itertools.combinations(range(len(points)), 2):
        path = paths.path(points[i], points[j])
        assert region.buffer(1e-6).covers(LineString(path))
        assert LineString(path).length == pytest.approx(table[i, j], rel=1e-9)
        assert table[i, j] >= np.hypot(*(points[i] - points[j])) - 1e-9
        for k in range(len(points)):  # triangle inequality: no detour via a third point is shorter
            assert table[i, j] <= table[i, k] + table[k, j] + 1e-6


@settings(deadline=None, max_examples=20)
@given(st.integers(0, 2**32 - 1))
@example(42396)  # a point on an arc saw no coarse vertex ahead: its path backed up 0.5 m
def test_coarse_arcs_give_paths_inside_and_barely_longer(seed):
    """With arcs of the eroded region stood for by a few vertices (5 cm), paths stay inside
    the region itself, are as long as the table says and never shorter than the exact
    ones, and at most 0.3 m longer."""
    rng = np.random.default_rng(seed)
    field = shapely.make_valid(star_with_holes(rng, vertices=10, radius=25.0))
    region = erode(max(getattr(field, "geoms", [field]), key=lambda p: p.area), 2.5)
    region = max(getattr(region, "geoms", [region]), key=lambda p: p.area)
    assume(region.area > 50.0)
    exact, coarse = ShortestPaths(region), ShortestPaths(region, 0.05)
    assert len(coarse.nodes) <= len(exact.nodes)
    # points inside, and on the boundary as a ring's entries are (between an arc and the
    # vertices standing for it)
    rings = [region.exterior, *region.interiors]
    on = [
        np.asarray(r.interpolate(rng.uniform(), normalized=True).coords[0]) for r in rings for _ in range(2)
    ]
    points = np.vstack([_points_inside(region, rng, 4), on])
    fine, rough = exact.pairwise(points), coarse.pairwise(points)
    assert np.all(rough >= fine - 1e-9)
    assert np.all(rough <= fine + 0.3)
    for i, j in itertools.combinations(range(len(points)), 2):
        path = LineString(coarse.path(points[i], points[j]))
        assert region.buffer(1e-6).covers(path)
        assert path.length == pytest.approx(rough[i, j], rel=1e-9)


@settings(deadline=None, max_examples=10)
@given(st.integers(0, 2**32 - 1))
def test_points_on_the_coarse_ring_far_from_the_origin_reach_every_point(seed):
    """A point on an edge next to a coarse vertex, on a field a kilometre from the origin
    (where rounding puts it 1e-10 m off the edge), still finds its way: as long as the exact
    one, at most 0.3 m longer."""
    rng = np.random.default_rng(seed)
    field = shapely.make_valid(star_with_holes(rng, vertices=10, radius=25.0))
    field = shapely.affinity.translate(max(getattr(field, "geoms", [field]), key=lambda p: p.area), 900, 230)
    region = erode(field, 2.5)
    region = max(getattr(region, "geoms", [region]), key=lambda p: p.area)
    assume(region.area > 50.0)
    exact, coarse = ShortestPaths(region), ShortestPaths(region, 0.05)
    along = coarse._before - coarse.nodes
    near = coarse.nodes + 0.1 * along / np.hypot(*along.T)[:, None]
    points = np.vstack(
        [_points_inside(shapely.affinity.translate(region, -900, -230), rng, 3) + (900, 230), near]
    )
    points = points[shapely.intersects_xy(region.buffer(1e-9), points[:, 0], points[:, 1])]
    fine, rough = exact.pairwise(points), coarse.pairwise(points)
    assert np.array_equal(np.isfinite(fine), np.isfinite(rough))
    assert np.all(rough[np.isfinite(fine)] <= fine[np.isfinite(fine)] + 0.3)


@settings(deadline=None, max_examples=15)
@given(st.integers(0, 2**32 - 1))
def test_paths_found_together_are_those_found_one_at_a_time(seed):
    """Batched queries (every pair's straight leg, way through the nodes and steps onto the
    coarse ring found together) give each pair the path a fresh query gives it, and None
    between the pieces of a region cut in two."""
    rng = np.random.default_rng(seed)
    field = shapely.make_valid(star_with_holes(rng, vertices=10, radius=25.0))
    region = erode(max(getattr(field, "geoms", [field]), key=lambda p: p.area), 2.5)
    region = max(getattr(region, "geoms", [region]), key=lambda p: p.area)
    assume(region.area > 50.0)
    far = shapely.affinity.translate(box(0, 0, 5, 5), region.bounds[2] + 10.0, 0.0)
    rings = [region.exterior, *region.interiors]
    on = [np.asarray(r.interpolate(rng.uniform(), normalized=True).coords[0]) for r in rings]
    points = np.vstack([_points_inside(region, rng, 4), on, [far.centroid.coords[0]]])
    i, j = (np.array(k) for k in zip(*itertools.permutations(range(len(points)), 2), strict=True))
    together = ShortestPaths(shapely.union_all([region, far]), 0.05).paths(points[i], points[j])
    alone = ShortestPaths(shapely.union_all([region, far]), 0.05)
    for a, b, found in zip(points[i], points[j], together, strict=True):
        try:
            expected = alone.path(a, b)
        except ValueError:
            expected = None
        assert (found is None) == (expected is None)
        if found is not None:
            assert np.array_equal(found, expected)
    assert sum(found is None for found in together) == 2 * (len(points) - 1)  # to and from the far piece


def test_separate_pieces_have_no_path():
    region = shapely.union_all([box(0, 0, 5, 5), box(10, 0, 15, 5)])
    with pytest.raises(ValueError, match="no path"):
        ShortestPaths(region).path(np.array([1.0, 1.0]), np.array([12.0, 1.0]))


def _brute_force(tasks, distance, start, end):
    best = math.inf
    for order in itertools.permutations(range(len(tasks))):
        for choice in itertools.product(*[range(len(tasks[t])) for t in order]):
            here, cost = start, 0.0
            for t, c in zip(order, choice, strict=True):
                v = tasks[t][c]
                cost += distance[here, v.entry] + v.cost
                here = v.exit
            best = min(best, cost + distance[here, end])
    return best


def _instance(seed: int, count: int):
    rng = np.random.default_rng(seed)
    points = rng.uniform(0, 100, (2 + 4 * count, 2))
    distance = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    tasks = []
    for t in range(count):
        a, b, c, d = 2 + 4 * t + np.arange(4)
        length = float(rng.uniform(5, 20))
        tasks.append(
            [Variant(a, b, length), Variant(b, a, length), Variant(c, d, length), Variant(d, c, length)]
        )
    return tasks, distance


@given(st.integers(0, 2**32 - 1), st.integers(1, 4))
def test_small_orders_are_exact(seed, count):
    tasks, distance = _instance(seed, count)
    order, cost = order_tasks(tasks, distance, 0, 1)
    assert sorted(t for t, _ in order) == list(range(count))
    assert cost == pytest.approx(_brute_force(tasks, distance, 0, 1))


@settings(deadline=None, max_examples=15)
@given(st.integers(0, 2**32 - 1), st.integers(5, 7))
def test_dynamic_programme_finds_the_best_of_every_order(seed, count):
    tasks, distance = _instance(seed, count)
    _, cost = order_tasks(tasks, distance, 0, 1)
    costs = _Costs(tasks, distance, 0, 1)
    assert cost == pytest.approx(min(costs.solve(list(o))[0] for o in itertools.permutations(range(count))))


@pytest.mark.parametrize("count", [EXACT_TASKS + 5, WHOLE_ORDERS_TASKS + 6])  # whole orders; stretches
@settings(deadline=None, max_examples=8)
@given(seed=st.integers(0, 2**32 - 1))
def test_large_orders_visit_everything_and_no_move_improves_them(count, seed):
    tasks, distance = _instance(seed, count)
    order, cost = order_tasks(tasks, distance, 0, 1)
    tour = [t for t, _ in order]
    assert sorted(tour) == list(range(count))
    costs = _Costs(tasks, distance, 0, 1)
    assert cost == pytest.approx(costs.solve(tour)[0])
    assert cost <= costs.solve(_greedy(costs, count))[0] + 1e-9
    for i, j in itertools.combinations(range(count), 2):  # 2-opt and or-opt local optimum
        for stretch in (tour[i : j + 1][::-1], tour[i + 1 : j + 1] + [tour[i]], [tour[j]] + tour[i:j]):
            assert costs.solve(tour[:i] + stretch + tour[j + 1 :])[0] >= cost - 1e-6


@settings(deadline=None, max_examples=20)
@given(st.integers(0, 2**32 - 1), st.integers(2, 12), st.booleans())
def test_every_move_is_costed_as_the_order_it_makes(seed, count, uneven):
    tasks, distance = _instance(seed, count)
    if uneven:  # tasks of fewer variants are padded with infinite ones
        tasks = [t[: 1 + k % 4] for k, t in enumerate(tasks)]
    costs = _Costs(tasks, distance, 0, 1)
    order = np.random.default_rng(seed).permutation(count)
    i_of, j_of, spans = _moves(count)
    cost, found = stretch_move_costs(costs, order, i_of, j_of)
    assert cost == pytest.approx(costs.solve(list(order))[0], rel=1e-12)
    for m, span in enumerate(spans):
        moved = order.copy()
        moved[i_of[m] : j_of[m] + 1] = order[span]
        assert found[m] == pytest.approx(costs.solve(list(moved))[0], rel=1e-12)


@given(st.integers(0, 2**32 - 1))
def test_nearest_ring_points_are_nearest_and_on_the_ring(seed):
    rng = np.random.default_rng(seed)
    polygon = shapely.make_valid(star_with_holes(rng, vertices=12, radius=20.0))
    polygon = max(getattr(polygon, "geoms", [polygon]), key=lambda p: p.area)
    ring = Ring(np.asarray(shapely.orient_polygons(polygon).exterior.coords)[:-1])
    points = rng.uniform(-30, 30, (int(rng.integers(1, 9)), 2))
    s, feet = ring.nearest_many(points)
    line = polygon.exterior
    want = shapely.distance(line, shapely.points(points))
    assert np.allclose(np.hypot(*(feet - points).T), want, atol=1e-9)
    assert shapely.distance(line, shapely.points(feet)).max() <= 1e-9
    assert np.allclose([ring.point_at(x) for x in s], feet, atol=1e-9)
    for point, x, foot in zip(points, s, feet, strict=True):
        one = ring.nearest(point)
        assert one[0] == pytest.approx(x, abs=1e-12) and np.allclose(one[1], foot, atol=1e-12)
