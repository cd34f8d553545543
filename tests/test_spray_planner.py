"""The spray planner: safe, complete, even and shorter than the paper's."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

import sprayplan
from sprayplan.core.field import Field
from sprayplan.core.sprinkler import Paraboloid
from sprayplan.evaluate import evaluate
from sprayplan.geometry import sweep
from sprayplan.geometry.coverage import excursion
from sprayplan.geometry.footprint import GroundFootprint
from sprayplan.geometry.footprint import erode as erode_by
from sprayplan.geometry.polyline import path_length
from sprayplan.geometry.region import convex_ring, erode
from sprayplan.planners import spray
from sprayplan.vehicle.flight import Vehicle, flight_time

from .conftest import convex_polygons, fields_and_radii


@given(fields_and_radii(max_lines=100))
def test_spray_stays_inside_eroded_field_and_covers_reachable(case):
    polygon, radius = case
    plan = sprayplan.plan(polygon, radius=radius, method="spray")
    assert excursion(plan.waypoints, erode(polygon, radius)) <= 1e-6, (polygon.wkt, radius)
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.999, (polygon.wkt, radius)
    assert figures.off_target_area_m2 <= 1e-6 * polygon.area


@given(fields_and_radii(max_lines=40), st.floats(0.5, 1.0))
def test_any_spacing_stays_inside_and_covers(case, share):
    # lines closer than the footprint's width: still inside M', still complete, and the
    # lines at most that far apart
    polygon, radius = case
    plan = sprayplan.plan(polygon, radius=radius, spacing=2.0 * radius * share)
    assert excursion(plan.waypoints, erode(polygon, radius)) <= 1e-6, (polygon.wkt, radius, share)
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.999, (polygon.wkt, radius, share)
    if plan.details.get("spacing") is not None:
        assert plan.details["spacing"] <= plan.spacing * (1 + 1e-9)


@given(fields_and_radii(max_lines=60))
def test_spray_is_never_longer_than_paper(case):
    # at the paper's spacing: the default, the sprinkler's effective swath, is narrower
    polygon, radius = case
    spray = evaluate(sprayplan.plan(polygon, radius=radius, method="spray", spacing=2.0 * radius))
    paper = evaluate(sprayplan.plan(polygon, radius=radius, method="paper"))
    assert spray.path_length_m <= paper.path_length_m * (1 + 1e-9), polygon.wkt


@given(fields_and_radii(max_lines=40), st.floats(0.3, 0.9), st.floats(0, math.pi))
def test_elliptical_footprint_stays_inside_and_covers(case, ratio, _):
    polygon, radius = case
    altitude = 4.0
    b = altitude / radius**2  # inscribed circle = the drawn radius
    plan = sprayplan.plan(polygon, sprinkler=Paraboloid(ratio * b, b), altitude=altitude, method="spray")
    assume(not plan.hover)  # the ellipse may fit at no heading where its inscribed circle does
    assert not plan.footprint.is_circle
    # judged with the ellipse itself, at the heading the plan holds
    region = erode_by(polygon, plan.footprint)
    assert excursion(plan.waypoints, region) <= 1e-6, (polygon.wkt, radius, ratio)
    figures = evaluate(plan)
    assert figures.off_target_area_m2 <= 1e-6 * polygon.area
    assert figures.coverage_reachable >= 0.999, (polygon.wkt, radius, ratio)


@pytest.mark.parametrize("spacing", [4.0, 3.0, 2.5])
def test_lines_are_the_fewest_evenly_spaced(spacing):
    field = Polygon([(0, 0), (60, 0), (60, 31), (0, 31)])
    plan = sprayplan.plan(field, radius=2.0, method="spray", start=(30, 15), end=(30, 15), spacing=spacing)
    # M'' = erode by r + s/2; lines run along its long side, the fewest at most s apart
    inset = 2.0 + spacing / 2.0
    width = 31.0 - 2.0 * inset
    count = math.ceil(width / spacing - 1e-9)
    assert plan.details["lines"] == count and plan.spacing == spacing
    assert plan.details["spacing"] == pytest.approx(width / count)
    legs = np.diff(plan.waypoints, axis=0)
    ring_y = {2.0, 29.0}
    ys = sorted(
        {
            round(float(p[1]), 6)
            for p, d in zip(plan.waypoints[:-1], legs, strict=True)
            if abs(d[1]) < 1e-9 and abs(d[0]) > 20
        }
        - ring_y
    )
    assert len(ys) == count
    assert np.allclose(np.diff(ys), width / count)
    assert ys[0] == pytest.approx(inset + width / count / 2.0)


@pytest.mark.parametrize("spacing", [4.0, 3.0])
def test_line_ends_stop_short_of_the_ring(spacing):
    field = Polygon([(0, 0), (60, 0), (60, 31), (0, 31)])
    plan = sprayplan.plan(field, radius=2.0, method="spray", spacing=spacing)
    xs = plan.waypoints[:, 0]
    interior = xs[(xs > 2.0 + 1e-6) & (xs < 58.0 - 1e-6)]
    # lines spread over M eroded by r + s/2, in strips w wide; each need only wet its strip of
    # M'' = erode(M, 2r) (the ring wets the rest): it may end sqrt(r^2 - (w/2)^2) short of
    # M'' (x = 2r from the edges) and still wet the strip's corners
    inset = 2.0 + spacing / 2.0
    width = 31.0 - 2.0 * inset
    strip = width / math.ceil(width / spacing - 1e-9)
    short = math.sqrt(2.0**2 - (strip / 2.0) ** 2)
    assert np.any(np.isclose(interior, 4.0 + short)) and np.any(np.isclose(interior, 56.0 - short))
    assert interior.min() >= 2.0 and interior.max() <= 58.0  # inside M'


def test_close_lines_on_a_small_triangle_stay_inside_the_eroded_field():
    # found by the property run: lines 0.625 x 2r apart were cut to cover the wider region
    # they are spread over, and one ended 0.59 m outside M'
    polygon = Polygon(
        [
            (-7.119308704115304, -6.209080528299721),
            (-1.2981552471038746, 7.7909194717002785),
            (6.636858633948053, 1.3105478258630796),
        ]
    )
    radius = 2.215462059081616
    plan = sprayplan.plan(polygon, radius=radius, spacing=2.0 * radius * 0.625)
    assert excursion(plan.waypoints, erode(polygon, radius)) <= 1e-6
    assert evaluate(plan).coverage_reachable >= 0.999


def test_a_spacing_wider_than_the_footprint_is_refused():
    field = Polygon([(0, 0), (60, 0), (60, 31), (0, 31)])
    with pytest.raises(sprayplan.InputError, match="wider than the footprint"):
        sprayplan.plan(field, radius=2.0, spacing=4.5)
    with pytest.raises(sprayplan.InputError, match="flies its lines 2 r"):
        sprayplan.plan(field, radius=2.0, method="paper", spacing=3.0)
    assert sprayplan.plan(field, radius=2.0, method="paper", spacing=4.0).spacing == 4.0


def test_ellipse_needs_fewer_lines_than_its_inscribed_circle():
    field = Polygon([(0, 0), (80, 0), (80, 40), (0, 40)])
    altitude = 5.0
    b = altitude / 2.0**2
    circle = sprayplan.plan(field, radius=2.0, altitude=altitude, method="spray")
    ellipse = sprayplan.plan(field, sprinkler=Paraboloid(0.5 * b, b), altitude=altitude, method="spray")
    assert ellipse.details["lines"] < circle.details["lines"]
    assert evaluate(ellipse).flight_time_s < evaluate(circle).flight_time_s
    # the long axis (the nose, since A < B) lies across the lines
    direction = ellipse.details["direction"]
    across = abs(math.cos(ellipse.footprint.heading - direction))
    assert across < 1e-9


def test_corner_finishing_reaches_deeper_and_stays_safe():
    triangle = Polygon([(0, 0), (40, 0), (14, 33)])
    plain = sprayplan.plan(triangle, radius=5.0, altitude=6.0)
    finished = sprayplan.plan(triangle, radius=5.0, altitude=6.0, corner_altitude=2.0)
    a, b = evaluate(plain), evaluate(finished)
    assert b.coverage_field > a.coverage_field + 0.03
    assert b.off_target_area_m2 <= 1e-6
    assert b.excursion_outside_eroded_m <= 1e-6  # each leg against the footprint at its altitude
    assert b.excursion_outside_field_m == 0.0
    assert finished.altitudes.min() == pytest.approx(2.0)
    assert set(np.round(finished.altitudes, 9)) == {2.0, 6.0}
    assert finished.details["corner_passes"] == 3
    # climbing and descending cost time, which the judge counts
    assert b.flight_time_s > a.flight_time_s


def test_corner_altitude_must_be_below_flight_altitude():
    with pytest.raises(sprayplan.InputError, match="corner altitude"):
        sprayplan.plan(Polygon([(0, 0), (40, 0), (14, 33)]), radius=5.0, altitude=6.0, corner_altitude=7.0)


@given(fields_and_radii(max_lines=40))
def test_dry_walk_alternative_is_complete_too(case):
    polygon, radius = case
    plan = sprayplan.plan(polygon, radius=radius, completion="dry-walk")
    assert excursion(plan.waypoints, erode(polygon, radius)) <= 1e-6
    assert evaluate(plan).coverage_reachable >= 0.999, (polygon.wkt, radius)


def test_ellipse_that_fits_at_no_heading_hovers_or_is_refused():
    # a 4.2 m square fits a 2 m circle; a 2.2 x 2 m ellipse needs 2.1025 m each way even at 45 degrees
    sliver = Polygon([(0, 0), (4.2, 0), (4.2, 4.2), (0, 4.2)])
    b = 4.0 / 2.0**2
    sprinkler = Paraboloid(b / 1.21, b)
    plan = sprayplan.plan(sliver, sprinkler=sprinkler, altitude=4.0)
    assert plan.hover and any("no heading" in note for note in plan.notes)
    assert not plan.footprint.is_circle
    with pytest.raises(sprayplan.FootprintTooLargeError, match="at no heading"):
        sprayplan.plan(sliver, sprinkler=sprinkler, altitude=4.0, allow_hover=False)


def test_spray_is_the_default_method(rectangle):
    assert sprayplan.plan(rectangle, radius=3.0).method == "spray"


def test_unknown_completion_is_refused(rectangle):
    with pytest.raises(sprayplan.InputError, match="completion"):
        sprayplan.plan(rectangle, radius=3.0, completion="zigzag")


@given(fields_and_radii(max_lines=30))
def test_routes_laid_out_in_one_batch_are_the_built_routes_and_take_their_time(case):
    polygon, radius = case
    field = Field.from_local(polygon)
    regions = spray._regions(field, radius, 2.0 * radius)
    assume(len(regions.m1) >= 3 and len(regions.m2) >= 3)
    angles = spray._unique_angles(spray._edge_angles(regions.m1))[:3]
    plane = spray._plane(GroundFootprint.circle(radius), 0.0)
    s, e = regions.m1[0], regions.m1[len(regions.m1) // 2]
    vehicle = Vehicle()
    timed = spray.timed_ring_routes(regions, angles, s, e, plane, vehicle, 5.0, 2.0 * radius)
    built = list(spray.ring_routes(regions, angles, s, e, {}, spray.Levels(5.0), radius, 2.0 * radius))
    # ring_routes' order: direction, sweep variant, ring first then last, ring direction
    assert len(built) == len(timed.times) == 16 * len(angles)
    for k, (cost, length) in enumerate(zip(timed.times, timed.lengths, strict=True)):
        points, spray_flags, altitudes, details = timed.route(k)
        direction, ccw_index, last_index, variant = np.unravel_index(k, (len(angles), 2, 2, 4))
        expected = built[16 * direction + 4 * variant + 2 * last_index + ccw_index]
        assert details == expected[3]
        assert points.shape == expected[0].shape
        np.testing.assert_allclose(points, expected[0], atol=1e-9 * (1.0 + np.abs(points).max()))
        assert (spray_flags == expected[1]).all() and np.isnan(altitudes).all()
        assert cost == pytest.approx(flight_time(points, vehicle, 5.0).total, rel=1e-9)
        assert length == pytest.approx(path_length(points), rel=1e-9)


@given(convex_polygons(min_vertices=12, max_vertices=60, min_size=40.0, max_size=300.0), st.floats(1.0, 4.0))
def test_ranking_directions_loses_no_time(polygon, radius):
    assume(erode(polygon, 2.5 * radius).area > 0)
    ranked = sprayplan.plan(polygon, radius=radius)
    exhaustive = plan_with_every_direction(polygon, radius)
    assert evaluate(ranked).flight_time_s <= evaluate(exhaustive).flight_time_s * 1.02


def plan_with_every_direction(polygon, radius):
    kept = spray.EXACT_DIRECTIONS, spray.EXACT_POINTS
    spray.EXACT_DIRECTIONS = spray.EXACT_POINTS = 10**9
    try:
        return sprayplan.plan(polygon, radius=radius)
    finally:
        spray.EXACT_DIRECTIONS, spray.EXACT_POINTS = kept


COVERING_CASES = (  # a convex polygon, a radius (m), line directions (rad)
    convex_polygons(max_vertices=30),
    st.floats(0.5, 20.0),
    st.lists(st.floats(0.0, 3.2), min_size=1, max_size=6),
)


@given(*COVERING_CASES)
def test_even_covering_lines_wet_the_whole_polygon_in_every_direction(polygon, radius, angles):
    ring = convex_ring(polygon)
    lo, hi, counts, spacing = sweep.even_covering_lines(ring, np.array(angles), radius)
    assert counts.sum() == len(lo) == len(hi)
    assert np.all(spacing <= 2.0 * radius * (1 + 1e-9))
    first = np.cumsum(counts) - counts
    for a, angle in enumerate(angles):
        rows = slice(first[a], first[a] + counts[a])
        # a buffer's polygon lies inside its disc by at most r (1 - cos(pi / 256)) < 1e-4 r
        ends = zip(lo[rows], hi[rows], strict=True)
        discs = [LineString([p, q]) if np.any(p != q) else Point(p) for p, q in ends]
        wet = shapely.union_all([shapely.buffer(d, radius * (1 + 1e-4), quad_segs=64) for d in discs])
        assert polygon.difference(wet).area <= 1e-9 * polygon.area
        across = lo[rows] @ np.array([-math.sin(angle), math.cos(angle)])
        assert np.allclose(np.diff(across), spacing[a], rtol=1e-9, atol=1e-9 * (1 + np.abs(across).max()))


@given(*COVERING_CASES)
def test_even_covering_lines_do_not_depend_on_how_many_rows_are_held_at_once(polygon, radius, angles):
    ring = convex_ring(polygon)
    at_once = sweep.even_covering_lines(ring, np.array(angles), radius)
    kept = sweep.SPAN_BATCH
    sweep.SPAN_BATCH = len(ring)  # one line at a time
    try:
        one_by_one = sweep.even_covering_lines(ring, np.array(angles), radius)
    finally:
        sweep.SPAN_BATCH = kept
    for x, y in zip(at_once, one_by_one, strict=True):
        assert np.array_equal(x, y)


def test_of_equally_long_routes_the_faster_is_flown():
    from sprayplan.planners.common import pick_route

    mirror = 100.0 * (1 + 1e-15)  # a route and its mirror image: the same length but for rounding
    assert pick_route([(50.0, mirror, "slow"), (49.7, 100.0 * (1 + 3e-15), "fast")])[2] == "fast"
    assert pick_route([(50.0, 99.0, "short"), (49.7, 100.0, "long")])[2] == "short"
    assert pick_route([(60.0, 99.0, "short but slow"), (49.7, 100.0, "long")])[2] == "long"


@pytest.mark.parametrize("design", ["contour", "hybrid", "best"])
@settings(max_examples=25)
@given(case=fields_and_radii(max_lines=30), share=st.sampled_from([1.0, 0.85]))
def test_ring_designs_stay_inside_cover_and_are_never_longer_than_paper(design, case, share):
    polygon, radius = case
    plan = sprayplan.plan(polygon, radius=radius, design=design, spacing=2.0 * radius * share)
    assert excursion(plan.waypoints, erode(polygon, radius)) <= 1e-6, (polygon.wkt, radius, design)
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.999, (polygon.wkt, radius, design)
    assert figures.off_target_area_m2 <= 1e-6 * polygon.area
    if share == 1.0:
        paper = evaluate(sprayplan.plan(polygon, radius=radius, method="paper"))
        assert figures.path_length_m <= paper.path_length_m * (1 + 1e-9)


@pytest.mark.parametrize("design", ["ring", "contour", "best"])
@settings(max_examples=20)
@given(case=fields_and_radii(max_lines=30))
def test_the_shortest_objective_stays_inside_covers_and_is_never_longer(design, case):
    polygon, radius = case
    fastest = sprayplan.plan(polygon, radius=radius, design=design, spacing=2.0 * radius)
    shortest = sprayplan.plan(polygon, radius=radius, design=design, spacing=2.0 * radius, objective="length")
    assert excursion(shortest.waypoints, erode(polygon, radius)) <= 1e-6, (polygon.wkt, radius, design)
    figures = evaluate(shortest)
    assert figures.coverage_reachable >= 0.999, (polygon.wkt, radius, design)
    assert figures.path_length_m <= evaluate(fastest).path_length_m * (1 + 1e-9), (polygon.wkt, radius)


@settings(max_examples=15)
@given(fields_and_radii(max_lines=30), st.floats(0.3, 0.9))
def test_the_shortest_route_of_an_elliptical_footprint_stays_inside_and_covers(case, ratio):
    polygon, radius = case
    altitude = 4.0
    b = altitude / radius**2
    sprinkler = Paraboloid(ratio * b, b)
    plan = sprayplan.plan(polygon, sprinkler=sprinkler, altitude=altitude, design="best", objective="length")
    assume(not plan.hover)
    assert excursion(plan.waypoints, erode_by(polygon, plan.footprint)) <= 1e-6, (polygon.wkt, radius, ratio)
    assert evaluate(plan).coverage_reachable >= 0.999, (polygon.wkt, radius, ratio)


def test_a_split_frontier_steps_in_square_on_and_its_open_rings_wet_as_much(monkeypatch):
    from sprayplan.planners import contours

    radius = 2.5
    triangle = Polygon([(0, 0), (30, 0), (15, 15 * math.sqrt(3))])
    m1 = np.asarray(erode(triangle, radius).exterior.coords)[:-1][::-1]  # counter-clockwise
    rings = contours.inner_rings(m1, radius, 5.0)
    depth = len(rings) * radius * (1.0 + math.sin(math.pi / 6))  # each step from a 60 deg corner
    perimeters = [Polygon(ring).exterior.length for ring in [m1, *rings]]

    def plan():
        return sprayplan.plan(triangle, radius=radius, spacing=5.0, design="contour", objective="length")

    opened = plan()
    with monkeypatch.context() as patch:
        patch.setattr(contours, "_widest_openings", lambda *args: {True: 0.0, False: 0.0})
        closed = plan()
    assert closed.details["split_frontier"] and closed.details["lines"] == 0
    # the frontier and each ring once round, and the steps in and the way out straight across
    # the rings' edges: twice the innermost ring's depth, where a step along the bisector
    # would be twice as long (1 / sin 30 deg)
    assert evaluate(closed).path_length_m == pytest.approx(sum(perimeters) + 2.0 * depth, rel=1e-9)
    # left open where the legs between them and the rings' far sides wet what the arcs did
    assert opened.details["split_frontier"]
    assert evaluate(opened).path_length_m < evaluate(closed).path_length_m - 1.0
    for found in (opened, closed):
        assert evaluate(found).coverage_reachable >= 0.9999
        assert excursion(found.waypoints, erode(triangle, radius)) <= 1e-9
    fastest = sprayplan.plan(triangle, radius=radius, spacing=5.0, design="contour")
    assert evaluate(opened).path_length_m <= evaluate(fastest).path_length_m


@pytest.mark.parametrize("design", ["ring", "best"])
def test_a_small_interior_is_wetted_by_a_spike_from_the_split_headland_ring(design):
    # an equilateral field whose M' is a little deeper than r: M'' is a triangle of inradius
    # rho. From the middle of an edge of M', a leg 3 rho long towards the centre wets it all
    # (its far corner, 3 rho further in than its near side, is then r from the leg's end), so
    # the shortest route is the frontier and that leg there and back: P' + 6 rho, where the
    # headland ring and a line over M'' fly a footprint's width more, twice
    radius, rho = 5.0, 0.2
    side = 2.0 * math.sqrt(3.0) * (2.0 * radius + rho)
    triangle = Polygon([(0, 0), (side, 0), (side / 2, side * math.sqrt(3.0) / 2)])
    frontier = erode(triangle, radius).exterior.length
    plan = sprayplan.plan(triangle, radius=radius, spacing=2 * radius, design=design, objective="length")
    assert plan.details["spike"] and plan.details["split_frontier"] and plan.details["rings"] == 1
    assert evaluate(plan).path_length_m == pytest.approx(frontier + 6.0 * rho, abs=0.02)
    assert evaluate(plan).coverage_reachable >= 0.9999
    assert excursion(plan.waypoints, erode(triangle, radius)) <= 1e-9
    fastest = sprayplan.plan(triangle, radius=radius, spacing=2 * radius, design=design)
    assert evaluate(fastest).path_length_m > frontier + 2.0 * radius


def test_the_shortest_route_plans_where_the_buffer_of_its_excursion_is_invalid():
    # found by hypothesis: GEOS's buffer of this field's opened excursion (a polyline of 19
    # points) self-intersects, and the overlay that tests an opening raised even snapped;
    # the footprint swept segment by segment, as the judge sweeps it, is valid
    pentagon = Polygon(
        [
            (259.26264980517124, -77.4965401658764),
            (164.83691047788147, -44.41240190336998),
            (229.00362135043102, 84.12845983412359),
            (304.32111036972725, 12.325155660450056),
            (312.05079485083576, 1.673547912595202),
        ]
    )
    radius = 4.040625
    shortest = sprayplan.plan(pentagon, radius=radius, spacing=2 * radius, design="best", objective="length")
    assert excursion(shortest.waypoints, erode(pentagon, radius)) <= 1e-6
    assert evaluate(shortest).coverage_reachable >= 0.9999
    fastest = sprayplan.plan(pentagon, radius=radius, spacing=2 * radius, design="best")
    assert evaluate(shortest).path_length_m <= evaluate(fastest).path_length_m


def test_an_inner_ring_whose_band_alone_wets_ground_is_not_left_open():
    from sprayplan.geometry.ring import Ring
    from sprayplan.planners import contours

    # a long rectangle: one ring 2r inside, lines beyond it; what the ring's band wets past
    # the cut nothing else wets, so no opening keeps the coverage
    radius = 2.5
    m1 = np.array([(0.0, 0.0), (60.0, 0.0), (60.0, 30.0), (0.0, 30.0)])
    inner = contours.inner_rings(m1, radius, 5.0)[:1]
    rings = [Ring(m1), Ring(inner[0])]
    cut = np.array([30.0, 0.0])
    feet = [contours._foot(rings[1], cut)]
    m2 = m1 + np.array([[radius, radius], [-radius, radius], [-radius, -radius], [radius, -radius]])
    assert contours._widest_openings(rings, feet, cut, shapely.Polygon(m2), radius) == {True: 0.0, False: 0.0}


def test_an_unknown_objective_is_refused(rectangle):
    with pytest.raises(sprayplan.InputError, match="objective must be one of time, length"):
        sprayplan.plan(rectangle, radius=2.0, objective="fuel")


def test_by_length_the_shortest_route_is_flown():
    from sprayplan.planners.common import pick_route

    candidates = [(60.0, 99.0, "short but slow"), (49.7, 100.0, "long")]
    assert pick_route(candidates, "length")[2] == "short but slow"
    mirror = 100.0 * (1 + 1e-15)
    assert pick_route([(50.0, mirror, "slow"), (49.7, 100.0, "fast")], "length")[2] == "fast"


def test_contour_rings_cover_sharp_corners_and_shorten_a_round_field():
    triangle = Polygon([(0, 0), (60, 0), (22, 45)])
    sharp = sprayplan.plan(triangle, radius=2.5, spacing=5.0, design="contour")
    assert sharp.details["design"] == "contour" and sharp.details["rings"] >= 3
    # the steps in from the 37 deg corner are 1.3 r, not 2 r: nothing between the rings stays dry
    assert evaluate(sharp).coverage_reachable >= 0.9999
    pentagon = Polygon(
        [(30 * math.cos(2 * math.pi * k / 5), 30 * math.sin(2 * math.pi * k / 5)) for k in range(5)]
    )
    contour = sprayplan.plan(pentagon, radius=2.5, spacing=5.0, design="contour")
    ring = sprayplan.plan(pentagon, radius=2.5, spacing=5.0)
    assert evaluate(contour).path_length_m < 0.95 * evaluate(ring).path_length_m
    assert evaluate(contour).coverage_reachable >= 0.9999
    with pytest.raises(sprayplan.InputError, match="design on a convex field"):
        sprayplan.plan(triangle, radius=2.5, design="cells")
