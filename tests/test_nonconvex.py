"""Non-convex fields, obstacles and no-spray zones: the planner's guarantees and the edge
cases the issue names (a hole larger than the field, one that cuts it in two, one touching
the border, a field narrower than a footprint)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

import sprayplan
from sprayplan.core.field import Field
from sprayplan.errors import FieldError, FootprintTooLargeError
from sprayplan.evaluate import evaluate
from sprayplan.experiments.fields import catalogue, star_with_holes
from sprayplan.geometry.coverage import sprayed_region
from sprayplan.geometry.region import erode

EXCURSION_LIMIT_M = 1e-3


def _judge(plan):
    figures = evaluate(plan)
    assert figures.excursion_outside_eroded_m <= EXCURSION_LIMIT_M
    assert figures.excursion_outside_field_m <= EXCURSION_LIMIT_M
    return figures


def _wet(plan):
    return shapely.union_all(
        [sprayed_region(m.waypoints, m.spray, m.footprint, m.altitudes, m.altitude) for m in plan.missions]
    )


def test_path_around_an_obstacle_stays_in_the_free_region_and_never_sprays_the_obstacle():
    obstacle = box(12, 6, 16, 9)
    field = Polygon(box(0, 0, 28, 15).exterior.coords, [obstacle.exterior.coords])
    plan = sprayplan.plan(field, radius=1.5)
    figures = _judge(plan)
    assert figures.coverage_reachable >= 0.995
    assert figures.off_target_area_m2 <= 1e-3
    assert _wet(plan).intersection(obstacle).area <= 1e-3
    # the vehicle itself keeps its footprint off the obstacle, sprayer on or off
    assert LineString(plan.waypoints).distance(obstacle) >= 1.5 - EXCURSION_LIMIT_M


def test_no_spray_zone_is_flown_over_but_never_sprayed():
    zone = box(0, 18, 60, 24)  # a strip across the whole field: the far side is reached over it
    plan = sprayplan.plan(box(0, 0, 60, 40), radius=2.5, no_spray=[zone])
    figures = _judge(plan)
    assert not plan.pieces  # one mission: the strip may be crossed with the sprayer off
    assert figures.coverage_reachable >= 0.995
    assert _wet(plan).intersection(zone).area <= 1e-3
    crossing = [
        LineString(plan.waypoints[k : k + 2]).intersects(zone.buffer(-1e-6)) for k in range(len(plan.spray))
    ]
    assert any(crossing) and not np.any(plan.spray[np.array(crossing)])


def test_hole_cutting_the_field_in_two_gives_a_mission_per_piece():
    field = Polygon([(0, 0), (40, 0), (40, 20), (0, 20)], [box(18, -1, 22, 21).exterior.coords])
    plan = sprayplan.plan(field, radius=2.0)  # takes off in the part of the first vertex
    assert len(plan.pieces) == 1
    assert any("cannot be reached from the start" in note for note in plan.notes)
    figures = _judge(plan)
    assert figures.coverage_reachable >= 0.995
    left, right = box(0, 0, 18, 20), box(22, 0, 40, 20)
    assert shapely.covers(left, shapely.points(plan.waypoints)).all()
    assert shapely.covers(right, shapely.points(plan.pieces[0].waypoints)).all()


def test_hole_larger_than_the_field_is_refused():
    field = Polygon(box(0, 0, 20, 20).exterior.coords, [box(-5, -5, 25, 25).exterior.coords])
    with pytest.raises(FieldError, match="holes cover the whole field"):
        Field.from_local(field)


def test_hole_outside_the_field_is_refused():
    with pytest.raises(FieldError, match="hole 1 lies entirely outside the field"):
        Field.from_local(box(0, 0, 20, 20), holes=[box(30, 30, 32, 32)])


def test_hole_touching_the_border_becomes_a_notch():
    field = Field.from_local(box(0, 0, 30, 20), holes=[box(10, 15, 20, 20)])
    assert not field.polygon.interiors and not field.is_convex
    assert field.polygon.area == pytest.approx(600 - 50)
    plan = sprayplan.plan(field, radius=2.0)
    figures = _judge(plan)
    assert figures.coverage_reachable >= 0.995


def test_field_narrower_than_a_footprint_hovers_or_refuses():
    corridor = Polygon([(0, 0), (30, 0), (30, 3), (3, 3), (3, 20), (0, 20)])  # 3 m wide L
    # the widest spot is the corner: a circle touching both outer walls and the inner vertex
    widest = 3.0 * math.sqrt(2.0) / (1.0 + math.sqrt(2.0))
    with pytest.raises(FootprintTooLargeError, match=f"largest radius that fits is {widest:.3f} m"):
        sprayplan.plan(corridor, radius=2.0, allow_hover=False)
    plan = sprayplan.plan(corridor, radius=2.0)
    assert plan.hover and any("hover" in note for note in plan.notes)


def test_part_narrower_than_a_footprint_splits_the_free_region():
    # two squares joined by a corridor too narrow to fly through with the footprint inside
    dumbbell = shapely.union_all([box(0, 0, 15, 15), box(15, 6, 25, 9), box(25, 0, 40, 15)])
    plan = sprayplan.plan(dumbbell, radius=2.0)
    assert len(plan.pieces) == 1
    assert _judge(plan).coverage_reachable >= 0.995


def test_no_spray_zones_covering_the_field_are_refused():
    with pytest.raises(FieldError, match="no-spray zones cover the whole field"):
        sprayplan.plan(box(0, 0, 10, 10), radius=1.0, no_spray=[box(-1, -1, 11, 11)])


@pytest.mark.parametrize("method", ["paper", "torres", "choset"])
def test_convex_planners_refuse_obstacles_and_zones(method):
    with pytest.raises(FieldError, match=f"method {method} needs a convex field"):
        sprayplan.plan(box(0, 0, 20, 20), radius=1.0, method=method, no_spray=[box(5, 5, 8, 8)])


def test_convex_field_takes_the_convex_planner_and_the_general_one_agrees():
    field = box(0, 0, 40, 25)
    convex = evaluate(sprayplan.plan(field, radius=2.5))
    general = evaluate(sprayplan.plan(field, radius=2.5, method="pieces"))
    assert general.coverage_reachable >= 0.995
    assert general.path_length_m <= 1.10 * convex.path_length_m


def test_elliptical_footprint_on_a_non_convex_field():
    sprinkler = sprayplan.Paraboloid(0.15, 0.4)  # 4.5 x 2.7 m ellipse at 3 m
    field = Polygon([(0, 0), (40, 0), (40, 15), (15, 15), (15, 40), (0, 40)])
    plan = sprayplan.plan(field, sprinkler=sprinkler, altitude=3.0)
    assert not plan.footprint.is_circle
    figures = _judge(plan)
    assert figures.coverage_reachable >= 0.995
    assert figures.off_target_area_m2 <= 1e-2


def test_every_catalogue_field_meets_the_bounds():
    for test_field in catalogue(random_fields=2):
        plan = sprayplan.plan(test_field.polygon, radius=2.5, no_spray=test_field.no_spray)
        figures = _judge(plan)
        assert figures.coverage_reachable >= 0.995, test_field.name
        assert figures.off_target_area_m2 <= 1e-2, test_field.name


@st.composite
def fields_with_holes(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    vertices = draw(st.integers(6, 12))
    return star_with_holes(np.random.default_rng(seed), vertices=vertices, radius=25.0)


@settings(deadline=None)
@given(fields_with_holes(), st.floats(1.0, 3.0))
def test_random_fields_with_holes_are_covered_without_leaving_the_free_region(polygon, radius):
    plan = sprayplan.plan(polygon, radius=radius)
    figures = _judge(plan)
    assert figures.off_target_area_m2 <= 1e-2, (polygon.wkt, radius)
    assert figures.coverage_reachable >= 0.995, (polygon.wkt, radius)
    free = erode(Field.from_local(polygon).polygon, radius)
    for mission in plan.missions:
        inside = free.buffer(EXCURSION_LIMIT_M)
        assert inside.covers(LineString(mission.waypoints))


@settings(deadline=None, max_examples=20)
@given(fields_with_holes(), st.floats(1.0, 3.0), st.floats(0.5, 1.0))
def test_fields_with_holes_at_any_spacing_are_covered_inside_the_free_region(polygon, radius, share):
    plan = sprayplan.plan(polygon, radius=radius, spacing=2.0 * radius * share)
    figures = _judge(plan)
    assert figures.coverage_reachable >= 0.995, (polygon.wkt, radius, share)
    free = erode(Field.from_local(polygon).polygon, radius)
    for mission in plan.missions:
        assert free.buffer(EXCURSION_LIMIT_M).covers(LineString(mission.waypoints))


@settings(deadline=None, max_examples=10)
@given(fields_with_holes(), st.floats(1.0, 3.0))
def test_the_shortest_objective_on_fields_with_holes_is_never_longer(polygon, radius):
    fastest = sprayplan.plan(polygon, radius=radius)
    shortest = sprayplan.plan(polygon, radius=radius, objective="length")
    figures = _judge(shortest)
    assert figures.coverage_reachable >= 0.995, (polygon.wkt, radius)
    free = erode(Field.from_local(polygon).polygon, radius)
    for mission in shortest.missions:
        assert free.buffer(EXCURSION_LIMIT_M).covers(LineString(mission.waypoints))
    length = sum(evaluate(plan).path_length_m for plan in (shortest, *shortest.pieces))
    assert length <= sum(evaluate(plan).path_length_m for plan in (fastest, *fastest.pieces)) * (1 + 1e-9)


@settings(deadline=None, max_examples=30)
@given(fields_with_holes(), st.floats(-0.3, 0.3))
def test_random_fields_with_holes_and_a_no_spray_strip_are_planned(polygon, where):
    # 8 of 200 such fields raised "no path inside the region joins these points": the
    # erosion of the field minus the strip stuck out of the eroded field by millimetres
    x0, y0, x1, y1 = polygon.bounds
    middle = (y0 + y1) / 2.0 + where * (y1 - y0)
    zone = box(x0, middle - 2.0, x1, middle + 2.0)
    plan = sprayplan.plan(polygon, radius=2.5, no_spray=[zone])
    figures = _judge(plan)
    assert figures.coverage_reachable >= 0.995, (polygon.wkt, where)
    assert _wet(plan).intersection(zone).area <= 1e-3


def test_start_outside_the_free_region_is_noted_and_joined():
    field = Polygon(box(0, 0, 30, 30).exterior.coords, [box(10, 10, 20, 20).exterior.coords])
    plan = sprayplan.plan(field, radius=2.0, start=(1.0, 1.0), end=(1.0, 1.0))
    assert np.allclose(plan.start, (1.0, 1.0)) and np.allclose(plan.end, (1.0, 1.0))
    assert any("outside the eroded field" in note for note in plan.notes)
    assert evaluate(plan).coverage_reachable >= 0.995
    assert Point(plan.waypoints[1]).distance(erode(Field.from_local(field).polygon, 2.0)) <= 1e-6
    assert math.isclose(plan.waypoints[1][0], plan.waypoints[1][1], abs_tol=1e-6)  # nearest point


@pytest.mark.parametrize(
    "seed,vertices,radius,coverage",
    [
        # GEOS raised a TopologyException merging two cells: they stay separate cells
        (136, 6, 1.4119069498969905, 0.995),
        # GEOS raised a TopologyException clipping a rotated cell to its strips: clipped on a grid
        (5987547, 5, 2.9999999999999996, 0.995),
        # a covering segment's overhang, meant to wet its strip's corners, crossed a dent of the
        # free region (3 m outside it, 0.7 m off the field): cut, and the stretch beyond the
        # dent flown on its own (only cut back, the corner stayed dry: coverage 0.991)
        (1570730029, 11, 2.3612583793049007, 0.999),
        # a line piece clipped to S grown by 1e-7 m ended 1.03e-7 m outside F, which no path
        # inside F reaches: "no path inside the region joins these points" (found at the
        # effective swath's spacing)
        (0, 9, 1.0625, 0.999),
    ],
)
def test_fields_the_property_run_broke_are_planned_safely(seed, vertices, radius, coverage):
    polygon = star_with_holes(np.random.default_rng(seed), vertices=vertices, radius=25.0)
    figures = evaluate(sprayplan.plan(polygon, radius=radius))
    assert figures.excursion_outside_eroded_m <= 1e-3
    assert figures.off_target_area_m2 <= 1e-6
    assert figures.coverage_reachable >= coverage


def test_a_line_cut_by_a_grown_obstacle_is_flown_on_both_sides():
    # found by CI: the line ran past the obstacle's grown ring; only the stretch on one side
    # was kept and a 16 m² triangle on the other stayed dry (reachable coverage 0.982)
    polygon = shapely.from_wkt(
        "POLYGON ((23.078 5.039, 13.911 5.455, -5.033 15.932, -15.301 7.41, -21.955 6.82, "
        "-20.246 5.749, -17.163 -3.803, -4.23 -17.953, -1.103 -23.995, 2.217 -19.358, "
        "17.97 -17.272, 14.141 -8.658, 23.078 5.039), "
        "(-4.461 8.069, -7.538 1.937, -4.557 0.441, -1.48 6.573, -4.461 8.069))"
    )
    plan = sprayplan.plan(polygon, radius=1.5869393385148252)
    figures = evaluate(plan)
    assert plan.details["design"] == "cells"
    assert figures.coverage_reachable >= 0.999
    assert figures.excursion_outside_eroded_m <= 1e-3 and figures.off_target_area_m2 <= 1e-6
