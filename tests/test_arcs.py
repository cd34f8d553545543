"""Arcs flown as fewer legs: outside the arc, within the tolerance, inside the allowed region."""

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.geometry.arcs import simplify_arcs
from sprayplan.geometry.coverage import excursion
from sprayplan.geometry.region import QUAD_SEGS, erode


def _ring_round(obstacle: Polygon, radius: float) -> np.ndarray:
    """The path round a grown obstacle, as the eroded field's boundary draws it."""
    grown = shapely.buffer(obstacle, radius, quad_segs=QUAD_SEGS)
    return np.asarray(grown.exterior.coords)


@given(
    width=st.floats(1.0, 20.0),
    height=st.floats(1.0, 20.0),
    angle=st.floats(0.0, 90.0),
    radius=st.floats(1.0, 6.0),
    tolerance=st.floats(0.01, 0.5),
)
@settings(max_examples=60, deadline=None)
def test_the_ring_round_an_obstacle_keeps_its_distance(width, height, angle, radius, tolerance):
    obstacle = shapely.affinity.rotate(box(0, 0, width, height), angle)
    field = shapely.buffer(obstacle, 4 * radius + 10, join_style="mitre")
    free = erode(Polygon(field.exterior.coords, [obstacle.exterior.coords]), radius)
    points = np.asarray(free.interiors[0].coords)  # the ring round the obstacle, as planned
    spray = np.ones(len(points) - 1, bool)
    new, flags, altitudes = simplify_arcs(points, spray, np.zeros(len(points)), tolerance, free.buffer(1e-6))
    # two kept chords' lines may meet within the tolerance when they turn by at most
    # phi = 2 acos(r / (r + tolerance)); each quarter's 16 chords turn by 90/16 deg each
    phi = 2 * np.arccos(radius / (radius + tolerance))
    merged = max(1, int(phi // (np.pi / 2 / QUAD_SEGS)))
    assert len(new) <= 4 * (np.ceil(QUAD_SEGS / merged) + 2) + 2
    assert np.array_equal(new[0], points[0]) and np.array_equal(new[-1], points[-1])
    assert flags.all() and len(flags) == len(new) - 1 and np.all(altitudes == 0)
    old, simplified = LineString(points), LineString(new)
    # never nearer the obstacle than the footprint radius: the drone stays in the free region
    assert obstacle.distance(simplified) >= radius * (1 - 1e-6) - 1e-6
    assert excursion(new, free) <= 1e-6
    # no point of the new path is further than the tolerance from the old one, and the old
    # path's points are no further from the new one (what the footprint misses)
    samples = shapely.points(shapely.get_coordinates(shapely.segmentize(simplified, 0.02)))
    assert shapely.distance(samples, old).max() <= tolerance + 1e-6
    back = shapely.points(shapely.get_coordinates(shapely.segmentize(old, 0.02)))
    assert shapely.distance(back, simplified).max() <= tolerance + 1e-6


def test_a_corner_turn_is_not_an_arc():
    points = np.array([(0, 0), (10, 0), (10, 10), (0, 10)], float)
    new, _, _ = simplify_arcs(points, np.ones(3, bool), np.zeros(4), 0.5)
    assert np.array_equal(new, points)


def test_legs_outside_the_allowed_region_are_not_taken():
    # an arc round a post, hard against a wall: the outer polygon would cross the wall
    post = Point(0, 0).buffer(0.01)
    points = _ring_round(post, 2.0)
    wall = box(-10, -10, 10, 2.05)  # the allowed region ends 5 cm above the arc's top
    new, _, _ = simplify_arcs(points, np.ones(len(points) - 1, bool), np.zeros(len(points)), 0.5, wall)
    assert shapely.covers(wall.buffer(1e-9), LineString(new))


def test_spray_and_altitude_changes_end_an_arc():
    points = _ring_round(box(0, 0, 4, 4), 2.0)
    spray = np.ones(len(points) - 1, bool)
    spray[5:20] = False  # the pump goes off half way round the first quarter
    new, flags, _ = simplify_arcs(points, spray, np.zeros(len(points)), 0.2)
    # the flag changes where it did: at the same two waypoints
    changes_old = points[np.flatnonzero(np.diff(spray.astype(int))) + 1]
    changes_new = new[np.flatnonzero(np.diff(flags.astype(int))) + 1]
    assert np.allclose(changes_old, changes_new)


def test_a_plaza_with_planters_flies_fewer_legs_and_covers_as_much():
    site = Polygon(
        box(0, 0, 80, 50).exterior.coords,
        [b.exterior.coords for b in (box(18, 15, 28, 21), box(50, 28, 60, 34))],
    )
    drawn = sprayplan.plan(site, radius=2.5, arc_tolerance=0.0)
    shaped = sprayplan.plan(site, radius=2.5)
    assert len(shaped.waypoints) < 0.5 * len(drawn.waypoints)
    a, b = evaluate(drawn), evaluate(shaped)
    assert b.coverage_reachable >= a.coverage_reachable - 1e-3
    assert b.excursion_outside_eroded_m <= 1e-3 and b.off_target_area_m2 <= 1e-3
    with pytest.raises(sprayplan.InputError, match="arc tolerance"):
        sprayplan.plan(site, radius=2.5, arc_tolerance=-1)
