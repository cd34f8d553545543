"""The lower bounds on a complete plan's length (sprayplan.evaluate.bounds)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.bounds import (
    area_bound,
    beyond_reach,
    depth_bound,
    normal_cones,
    one_excursion_bound,
)
from sprayplan.geometry.region import convex_offset, erode

from .conftest import convex_polygons, fields_and_radii


@settings(max_examples=30)
@given(
    convex_polygons(max_vertices=12, min_size=5.0, max_size=60.0),
    st.floats(0.0, 1.0),
    st.floats(-80.0, 80.0),
    st.floats(-80.0, 80.0),
)
def test_the_hull_term_is_the_integral_of_how_far_the_polygon_reaches_beyond_the_footprint(
    polygon, share, dx, dy
):
    ring = np.asarray(orient(polygon).exterior.coords)[:-1]
    radius = share * 0.5 * (polygon.bounds[2] - polygon.bounds[0])
    anchor = np.asarray(polygon.centroid.coords[0]) + (dx, dy)
    theta = (np.arange(200_000) + 0.5) * (2.0 * math.pi / 200_000)
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    support = (u @ ring.T).max(axis=1)
    quadrature = np.clip(support - u @ anchor - radius, 0.0, None).mean() * 2.0 * math.pi
    closed_form = beyond_reach(*normal_cones(ring), anchor, radius)
    assert closed_form == pytest.approx(quadrature, rel=1e-4, abs=1e-6 * (1.0 + quadrature))


def test_a_thin_middle_is_bounded_by_the_hand_computed_hull_term():
    # a field 4r + 2e wide: M'' is a sliver of length a along the middle; from the middle of
    # a long side each of its ends adds 2t - 2r atan(t / r), t = a / 2
    r, a, e = 2.0, 8.0, 1e-7
    field = Polygon([(0, 0), (a + 4 * r, 0), (a + 4 * r, 4 * r + 2 * e), (0, 4 * r + 2 * e)])
    frontier = 2 * (a + 2 * r) + 2 * (2 * r + 2 * e)
    hull = 2.0 * a - 4.0 * r * math.atan(a / (2.0 * r))
    assert one_excursion_bound(field, r) == pytest.approx(frontier + hull, abs=1e-5)
    assert depth_bound(field, r) == pytest.approx(frontier, abs=1e-5)


def test_a_field_whose_middle_has_no_area_needs_only_its_frontier():
    r = 2.0
    square = Polygon([(0, 0), (4 * r, 0), (4 * r, 4 * r), (0, 4 * r)])  # M'' is its centre point
    assert one_excursion_bound(square, r) == pytest.approx(8 * r)


@pytest.mark.parametrize("options", [{}, {"design": "contour"}, {"design": "best", "objective": "length"}])
@given(case=fields_and_radii(max_lines=20, max_vertices=12))
def test_no_plan_of_one_excursion_is_shorter_than_the_bounds(options, case):
    # every spray route is one excursion from the frontier and back, so a plan below B1 is
    # a wrong bound (or a route the bound does not cover)
    polygon, radius = case
    plan = sprayplan.plan(polygon, radius=radius, spacing=2.0 * radius, **options)
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.999  # the bounds are for plans that wet everything
    b_depth, b_one = depth_bound(polygon, radius), one_excursion_bound(polygon, radius)
    assert area_bound(polygon, radius) <= b_depth * (1 + 1e-12) and b_depth <= b_one * (1 + 1e-12)
    # the planner flies GEOS's erosion where it is within 1 % of the exact one and inside it,
    # whose frontier may be a little shorter than the exact one the bounds are made with
    flown = erode(polygon, radius).exterior.length
    exact = Polygon(convex_offset(np.asarray(orient(polygon).exterior.coords)[:-1], radius)).exterior.length
    slack = max(exact - flown, 0.0) + 1e-9 * figures.path_length_m
    assert b_one <= figures.path_length_m + slack, (polygon.wkt, radius, b_one, figures.path_length_m)
