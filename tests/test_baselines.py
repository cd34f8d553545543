"""The paper's baselines: real implementations of their own rules."""

import math

import numpy as np
import shapely
from hypothesis import given
from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.geometry.calipers import min_width_edge
from sprayplan.geometry.region import convex_ring

from .conftest import fields_and_radii


def _long_legs(plan, min_length):
    """Sprayed legs longer than ``min_length`` as vectors."""
    d = np.diff(plan.waypoints, axis=0)[plan.spray]
    return d[np.linalg.norm(d, axis=1) > min_length]


def test_choset_flies_north_south_lines_one_footprint_apart():
    field = Polygon([(0, 0), (40, 0), (40, 30), (0, 30)])
    plan = sprayplan.plan(field, radius=2.5, method="choset")
    legs = _long_legs(plan, 20)
    assert np.allclose(legs[:, 0], 0.0)
    starts = plan.waypoints[:-1][plan.spray]
    vertical = np.abs(np.diff(plan.waypoints, axis=0)[plan.spray][:, 1]) > 20
    lines = np.unique(np.round(starts[vertical, 0], 9))
    assert len(lines) == 8
    assert np.allclose(np.diff(lines), 5.0)
    assert lines[0] == 2.5 and lines[-1] == 37.5


def test_torres_lines_parallel_to_minimum_width_edge():
    field = Polygon([(0, 0), (50, 8), (45, 30), (2, 20)])
    plan = sprayplan.plan(field, radius=2.0, method="torres")
    ring = convex_ring(field)
    edge, _ = min_width_edge(ring)
    direction = ring[(edge + 1) % len(ring)] - ring[edge]
    for leg in _long_legs(plan, 25):
        cross = direction[0] * leg[1] - direction[1] * leg[0]
        assert abs(cross) / (np.linalg.norm(direction) * np.linalg.norm(leg)) < 1e-9


def test_baselines_leave_the_field_on_a_triangle():
    field = Polygon([(0, 0), (40, 0), (28, 34)])
    for method in ("torres", "choset"):
        figures = evaluate(sprayplan.plan(field, radius=5.0, method=method))
        assert figures.excursion_outside_field_m > 1.0
        assert figures.off_target_area_m2 > 100.0


@given(fields_and_radii(max_lines=80))
def test_baselines_cover_the_field_and_return(case):
    polygon, radius = case
    for method in ("torres", "choset"):
        plan = sprayplan.plan(polygon, radius=radius, method=method)
        figures = evaluate(plan)
        assert np.all(np.isfinite(plan.waypoints))
        if method == "torres":
            # camera-style lines cover every strip of the field completely
            assert figures.coverage_field >= 0.999
        else:
            # boustrophedon lines run from boundary to boundary, one footprint apart
            sprayed = np.diff(plan.waypoints, axis=0)[plan.spray]
            starts = plan.waypoints[:-1][plan.spray]
            vertical = (np.abs(sprayed[:, 0]) < 1e-9) & (np.abs(sprayed[:, 1]) > 1e-9)
            xs = np.unique(np.round(starts[vertical, 0], 9))
            if len(xs) > 1:
                assert np.all(np.diff(xs) <= 2 * radius + 1e-9)
            assert xs.min() - polygon.bounds[0] <= radius + 1e-9
            assert polygon.bounds[2] - xs.max() <= radius + 1e-9
        np.testing.assert_allclose(plan.start, plan.end)


def test_rotating_a_field_rotates_the_torres_plan():
    field = Polygon([(0, 0), (50, 8), (45, 30), (2, 20)])
    a = evaluate(sprayplan.plan(field, radius=2.0, method="torres"))
    turned = shapely.affinity.rotate(field, 71, origin=(0, 0))
    b = evaluate(sprayplan.plan(turned, radius=2.0, method="torres"))
    assert math.isclose(a.path_length_m, b.path_length_m, rel_tol=1e-9)
