"""Properties of the seed paper's planner over random convex fields."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.geometry.coverage import excursion
from sprayplan.geometry.polyline import dedupe, path_length
from sprayplan.geometry.region import convex_ring, erode
from sprayplan.geometry.sweep import edge_frame, frontier_body, frontier_sweeps, spaced_offsets, sweep_body
from sprayplan.vehicle.flight import turn_cost

from .conftest import fields_and_radii, inradius


@given(fields_and_radii(max_lines=150))
def test_paper_path_stays_inside_eroded_field_and_covers_reachable(case):
    polygon, radius = case
    plan = sprayplan.plan(polygon, radius=radius, method="paper")
    eroded = erode(polygon, radius)
    assert excursion(plan.waypoints, eroded) <= 1e-6, (shapely.to_wkt(polygon, rounding_precision=-1), radius)
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.999
    assert figures.off_target_area_m2 <= 1e-6 * polygon.area
    assert np.all(np.isfinite(plan.waypoints))


@given(
    fields_and_radii(max_lines=60),
    st.integers(0, 1000),
    st.floats(0, 1),
    st.integers(0, 1000),
    st.floats(0, 1),
)
def test_start_and_end_are_honoured(case, i, a, j, b):
    polygon, radius = case
    eroded = erode(polygon, radius)
    ring = convex_ring(eroded)
    centre = ring.mean(axis=0)
    # points between the centre and a vertex lie inside the convex eroded field
    start = centre + a * (ring[i % len(ring)] - centre)
    end = centre + b * (ring[j % len(ring)] - centre)
    plan = sprayplan.plan(polygon, radius=radius, start=start, end=end, method="paper")
    np.testing.assert_allclose(plan.waypoints[0], start)
    np.testing.assert_allclose(plan.waypoints[-1], end)
    assert excursion(plan.waypoints, eroded) <= 1e-6, (shapely.to_wkt(polygon, rounding_precision=-1), radius)


def test_take_off_and_landing_legs_fly_with_the_sprayer_off(rectangle):
    plan = sprayplan.plan(rectangle, radius=2.5, start=(20, 12), end=(21, 12), method="paper")
    assert not plan.spray[0] and not plan.spray[-1]
    assert plan.spray[1:-1].all()


def test_default_start_is_eroded_point_nearest_first_vertex(rectangle):
    plan = sprayplan.plan(rectangle, radius=5.0, method="paper")
    np.testing.assert_allclose(plan.start, (5.0, 5.0))
    np.testing.assert_allclose(plan.end, (5.0, 5.0))


def test_lines_are_two_radii_apart_and_parallel_to_an_edge(rectangle):
    plan = sprayplan.plan(rectangle, radius=2.5, method="paper")
    # a 30 x 15 eroded rectangle: the cheapest RCPP lines run along the long side, at
    # offsets 2.5, 7.5, 12.5 from the bottom edge of M' (y = 2.5)
    pairs = zip(plan.waypoints[:-1], plan.waypoints[1:], strict=True)
    horizontal = {round(y, 9) for (x0, y), (x1, y1) in pairs if abs(y - y1) < 1e-9 and abs(x1 - x0) > 20}
    assert {5.0, 10.0, 15.0} <= horizontal


def test_closing_tour_flies_the_whole_frontier(rectangle):
    plan = sprayplan.plan(rectangle, radius=2.5, method="paper")
    sprayed = shapely.MultiLineString(
        [plan.waypoints[k : k + 2] for k in range(len(plan.spray)) if plan.spray[k]]
    )
    frontier = erode(rectangle, 2.5).exterior
    assert frontier.difference(sprayed.buffer(1e-6)).length < 1e-6


def test_chosen_candidate_minimises_time_cost_among_rotations():
    field = Polygon([(0, 0), (60, 0), (60, 12), (0, 12)])
    plan = sprayplan.plan(field, radius=2.0, method="paper")
    cost = turn_cost(plan.waypoints, 2.0, math.radians(90))
    rotated = sprayplan.plan(shapely.affinity.rotate(field, 33, origin=(0, 0)), radius=2.0, method="paper")
    assert turn_cost(rotated.waypoints, 2.0, math.radians(90)) == pytest.approx(cost, rel=1e-6)
    # the long lines are flown along the 60 m side, not across it
    assert plan.details["direction_edge"] in (0, 2)


def test_thin_eroded_field_is_flown_by_its_frontier():
    field = Polygon([(0, 0), (50, 0), (50, 10.2), (0, 10.2)])
    plan = sprayplan.plan(field, radius=5.0, method="paper")
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.999
    assert figures.excursion_outside_eroded_m <= 1e-6


def test_hover_plan_when_footprint_does_not_fit():
    field = Polygon([(0, 0), (8, 0), (8, 8), (0, 8)])
    plan = sprayplan.plan(field, radius=5.0, method="paper")
    assert plan.hover
    assert any("hover" in note for note in plan.notes)
    np.testing.assert_allclose(plan.waypoints, [[4, 4], [4, 4]], atol=1e-3)
    assert plan.spray.tolist() == [True]
    with pytest.raises(sprayplan.FootprintTooLargeError) as info:
        sprayplan.plan(field, radius=5.0, allow_hover=False)
    assert info.value.max_radius == pytest.approx(4.0, rel=1e-4)


@pytest.mark.parametrize("radius", [0.0, -1.0, math.nan, math.inf, "x"])
def test_bad_radius_is_refused(rectangle, radius):
    with pytest.raises(sprayplan.InputError, match="radius"):
        sprayplan.plan(rectangle, radius=radius)


def test_bad_start_is_refused(rectangle):
    with pytest.raises(sprayplan.InputError, match="start"):
        sprayplan.plan(rectangle, radius=2.0, start=(math.nan, 1.0))


def test_unknown_method_lists_the_known_ones(rectangle):
    with pytest.raises(sprayplan.InputError, match="choset"):
        sprayplan.plan(rectangle, radius=2.0, method="nope")


def test_r_just_below_inradius_is_planned_and_covered():
    field = Polygon([(0, 0), (30, 0), (15, 20)])
    r = 0.999 * inradius(field)
    plan = sprayplan.plan(field, radius=r, method="paper")
    assert not plan.hover
    assert evaluate(plan).excursion_outside_eroded_m <= 1e-6


def _every_candidate(vertices, radius, s, e, speed, yaw_rate, cost=None):
    """The paper's planner the slow way: build every candidate route and cost it (by the
    paper's cost, or by ``cost(points)``)."""
    from sprayplan.geometry.calipers import edge_antipodes, edge_heights
    from sprayplan.geometry.polyline import dedupe
    from sprayplan.geometry.ring import Ring
    from sprayplan.geometry.sweep import edge_frame, frontier_body, spaced_offsets
    from sprayplan.planners.paper import closed_tour

    ring = Ring(vertices)
    best = math.inf
    for edge, apex in enumerate(edge_antipodes(vertices)):
        offsets = spaced_offsets(float(edge_heights(vertices, edge, apex)), 2.0 * radius)
        if len(offsets) == 0:
            continue
        for first_forward in (True, False):
            body = dedupe(frontier_body(vertices, edge_frame(vertices, edge), offsets, first_forward))
            for b in (body, body[::-1]):
                for ccw in (True, False):
                    tour = closed_tour(ring, ring.nearest(b[-1])[0], ccw)
                    route = np.vstack([s, b, tour, e])
                    best = min(best, cost(route) if cost else turn_cost(route, speed, yaw_rate))
    return best


@given(fields_and_radii(max_lines=30), st.floats(0, 1), st.floats(0, 1))
def test_closed_form_costs_pick_the_cheapest_built_route(case, a, b):
    polygon, radius = case
    minx, miny, maxx, maxy = polygon.bounds
    start = np.array([minx + a * (maxx - minx), miny + b * (maxy - miny)])
    plan = sprayplan.plan(polygon, radius=radius, method="paper", start=start, end=start)
    vertices = convex_ring(erode(polygon, radius))
    vehicle = sprayplan.Vehicle()
    slow = _every_candidate(vertices, radius, plan.start, plan.end, vehicle.speed, vehicle.yaw_rate)
    if math.isfinite(slow):
        chosen = turn_cost(plan.waypoints, vehicle.speed, vehicle.yaw_rate)
        assert chosen == pytest.approx(slow, rel=1e-9, abs=1e-9)


@given(fields_and_radii(max_lines=30))
def test_bodies_from_the_sweeps_chord_ends_are_the_frontier_bodies(case):
    polygon, radius = case
    vertices = convex_ring(erode(polygon, radius))
    assume(len(vertices) >= 3)
    sweeps = frontier_sweeps(vertices, radius)
    scale = max(1.0, float(np.ptp(vertices, axis=0).max()))
    for row, edge in enumerate(sweeps.edge):
        frame = edge_frame(vertices, int(edge))
        offsets = spaced_offsets(float(frame.to_frame(vertices)[:, 1].max()), 2.0 * radius)
        expected = dedupe(frontier_body(vertices, frame, offsets, bool(sweeps.first_forward[row])))
        body = dedupe(sweep_body(vertices, sweeps, row))
        assert body.shape == expected.shape
        np.testing.assert_allclose(body, expected, atol=1e-9 * scale)
        assert path_length(body) == pytest.approx(float(sweeps.length[row]), rel=1e-9, abs=1e-9 * scale)


@given(fields_and_radii(max_lines=30), st.integers(0, 10**6), st.booleans())
def test_frontier_body_flies_its_lines_in_order_joined_along_the_frontier(case, pick, first_forward):
    polygon, radius = case
    vertices = convex_ring(erode(polygon, radius))
    assume(len(vertices) >= 3)
    edge = pick % len(vertices)
    frame = edge_frame(vertices, edge)
    width = float(frame.to_frame(vertices)[:, 1].max())
    offsets = spaced_offsets(width, 2.0 * radius)
    assume(len(offsets) > 0)
    body = frontier_body(vertices, frame, offsets, first_forward)
    v = frame.to_frame(body)[:, 1]
    scale = max(1.0, float(np.ptp(vertices, axis=0).max()))
    frontier = Polygon(vertices).exterior
    assert shapely.distance(shapely.points(body), frontier).max() <= 1e-9 * scale
    assert np.all(np.diff(v) >= -1e-9 * scale)  # the body climbs from line to line
    flat = np.flatnonzero(np.abs(np.diff(v)) <= 1e-9 * scale)
    on_line = np.abs(v[flat][:, None] - offsets[None, :]).min(axis=1) <= 1e-9 * scale
    middles = (body[:-1] + body[1:]) / 2.0
    off_frontier = shapely.distance(shapely.points(middles), frontier) > 1e-7 * scale
    assert np.all(np.isin(np.flatnonzero(off_frontier), flat[on_line]))  # only lines cross the field
    # every line is flown, from its low-u end first when first_forward
    assert np.abs(v[:, None] - offsets[None, :]).min(axis=0).max() <= 1e-9 * scale
    first_u = frame.to_frame(body[:2])[:, 0]
    assume(abs(first_u[1] - first_u[0]) > 1e-9 * scale)
    assert (first_u[1] > first_u[0]) == first_forward


@given(fields_and_radii(max_lines=20), st.floats(0, 1), st.floats(0, 1))
def test_shortest_frontier_route_is_the_shortest_candidate_and_its_length_is_exact(case, a, b):
    from sprayplan.geometry.polyline import path_length
    from sprayplan.planners.paper import ShortestFrontierRoute

    polygon, radius = case
    vertices = convex_ring(erode(polygon, radius))
    assume(len(vertices) >= 3)
    minx, miny, maxx, maxy = polygon.bounds
    s = np.array([minx + a * (maxx - minx), miny + b * (maxy - miny)])
    route = ShortestFrontierRoute(vertices, radius, s, s)
    points, _ = route.build()
    assert route.length == pytest.approx(path_length(points), rel=1e-9)
    shortest = _every_candidate(vertices, radius, s, s, 1.0, 1.0, cost=path_length)
    if math.isfinite(shortest):
        assert route.length <= shortest * (1 + 1e-9)
