"""The judge against cases with known answers."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate, evaluate_path
from sprayplan.geometry.coverage import SWEPT_PIECE, _straightened, excursion, robust, sprayed_region
from sprayplan.geometry.polyline import path_length
from sprayplan.geometry.region import QUAD_SEGS, convex_ring
from sprayplan.geometry.ring import Ring
from sprayplan.vehicle.flight import (
    Vehicle,
    flight_time,
    flight_times,
    least_flight_time,
    moving_length,
    segment_times,
    trapezoid_time,
)

from .conftest import convex_polygons

FIELD = Polygon([(0, 0), (40, 0), (40, 20), (0, 20)])


def test_straight_sprayed_line_wets_a_stadium():
    wet = sprayed_region(np.array([[10, 10], [30, 10]]), np.array([True]), 2.0)
    assert wet.area == pytest.approx(20 * 4 + math.pi * 4, rel=2e-3)


def test_transit_legs_do_not_wet():
    pts = np.array([[10, 10], [30, 10], [30, 15]])
    wet = sprayed_region(pts, np.array([False, True]), 1.0)
    assert wet.area == pytest.approx(5 * 2 + math.pi, rel=2e-3)


def test_figures_of_a_line_along_the_middle():
    pts = np.array([[5, 10], [35, 10]])
    f = evaluate_path(pts, np.array([True]), FIELD, 5.0)
    assert f.excursion_outside_field_m == 0.0
    assert f.excursion_outside_eroded_m == 0.0
    assert f.off_target_area_m2 == pytest.approx(0.0, abs=1e-9)
    assert f.coverage_field == pytest.approx((30 * 10 + math.pi * 25) / 800, rel=2e-3)
    assert f.path_length_m == 30.0
    assert f.efficiency == pytest.approx(f.coverage_field * 800 / (10 * 30))
    assert f.turns == 0


def test_reachable_region_excludes_sharp_corners():
    pts = np.array([[5, 5], [35, 5], [35, 15], [5, 15], [5, 5], [35, 10]])
    f = evaluate_path(pts, np.ones(5, bool), FIELD, 5.0)
    assert f.coverage_reachable == pytest.approx(1.0, abs=1e-9)
    corner_loss = 4 * (25 - math.pi * 25 / 4)
    assert f.coverage_field == pytest.approx((800 - corner_loss) / 800, rel=1e-3)


def test_excursion_and_off_target_of_a_path_leaving_the_field():
    pts = np.array([[10, 10], [10, 27]])
    assert excursion(pts, FIELD) == pytest.approx(7.0)
    f = evaluate_path(pts, np.array([True]), FIELD, 1.0)
    assert f.excursion_outside_field_m == pytest.approx(7.0)
    assert f.excursion_outside_eroded_m == pytest.approx(8.0)
    assert f.off_target_area_m2 == pytest.approx(7 * 2 + math.pi / 2, rel=2e-3)


def test_excursion_found_between_vertices_of_a_non_convex_region():
    u_shape = Polygon([(0, 0), (30, 0), (30, 20), (20, 20), (20, 5), (10, 5), (10, 20), (0, 20)])
    # a chord across the notch: both ends inside, the middle 15 m deep in the notch's mouth
    pts = np.array([[5, 19.5], [25, 19.5]])
    assert excursion(pts, u_shape) == pytest.approx(5.0, abs=0.006)


def test_turns_count_sharper_than_ten_degrees():
    pts = np.array([[0, 0], [10, 0], [20, 1], [20, 11], [10, 11]])
    f = evaluate_path(pts, np.ones(4, bool), FIELD, 1.0)
    assert f.turns == 2  # 5.7 degrees is not a turn, the two right angles are


def test_trapezoid_profile():
    assert trapezoid_time(np.array([10.0]), 2.0, 1.0)[0] == pytest.approx(10 / 2 + 2)
    # too short to reach cruise speed: accelerate half way, brake half way
    assert trapezoid_time(np.array([1.0]), 2.0, 1.0)[0] == pytest.approx(2 * math.sqrt(1.0))


def test_flight_time_of_a_square_stops_and_yaws_at_each_corner():
    v = Vehicle(speed=2.0, acceleration=1.0, yaw_rate=math.radians(90), vertical_speed=1.0)
    pts = np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]])
    t = flight_time(pts, v, altitude=5.0)
    assert t.horizontal == pytest.approx(4 * 7.0)
    assert t.yaw == pytest.approx(3 * 1.0)
    assert t.vertical == pytest.approx(10.0)
    assert t.total == pytest.approx(41.0)


def test_gentle_bends_are_flown_through():
    v = Vehicle()
    pts = np.array([[0, 0], [10, 0], [20, 0.5], [30, 0.5]])
    assert flight_time(pts, v).yaw == 0.0
    assert flight_time(pts, v).horizontal == pytest.approx(
        trapezoid_time(np.array([np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1])).sum()]), 2.0, 1.0)[0]
    )


def test_judge_survives_a_buffer_vertex_on_a_field_vertex():
    # choset at r = 6.5 m on one of the paper's polygons: a footprint cap touches a field
    # vertex exactly, which GEOS cannot node without snap rounding
    field = Polygon(
        [
            (20.534282957744693, 0.0),
            (-1.3872038095096084, 20.929424692922638),
            (-19.686618785293415, 5.216872231778699),
            (-13.437375375179553, -15.45246308588842),
            (9.681352824139372, -18.260864843196334),
        ]
    )
    pts = np.array(
        [
            [12.302704923806955, -1.1277377361635204],
            [-13.186618785293415, 10.798011909336127],
            [-13.186618785293414, -15.482924331058191],
            [-13.186618785293414, -17.06212983623293],
            [-0.1866187852934143, -17.06212983623293],
            [-0.18661878529341658, 19.783172428257892],
            [12.813381214706583, 19.783172428257892],
            [12.813381214706585, 7.371490506463085],
        ]
    )
    f = evaluate_path(pts, np.array([False] + [True] * 6), field, 6.5)
    assert 0.5 < f.coverage_field <= 1.0
    assert sprayed_region(pts, np.array([False] + [True] * 6), 6.5).is_valid


def test_a_headland_ring_round_an_obstacle_does_not_wet_it():
    # found by the property run: GEOS fills the buffer of this all-but-closed ring (its ends
    # 2e-16 m apart), which would wet the obstacle in the middle of the field
    ring = np.array(
        [
            [17.02564351158757, -1.9571047294342427],
            [16.996292826319554, -1.900148269611826],
            [11.323760269795674, 10.558262949484728],
            [-2.6717207792092776, 13.316813249724468],
            [-16.02121010779562, 8.17494121794929],
            [-19.091225981270913, -7.068752740186335],
            [-13.92901063251987, -10.785914086934058],
            [-11.620072979478659, -10.678431566401008],
            [-11.601337072214065, -10.677692714960589],
            [-5.652881700311019, -10.485418132469244],
            [-5.513077101365008, -10.488309649840327],
            [-5.374362827380816, -10.50597421754522],
            [-5.238295532437312, -10.53821360348726],
            [0.6512132041318522, -12.267781057540851],
            [12.803697821450939, -7.826542089078197],
            [18.947616593535276, -5.286225449774856],
            [17.05499419685559, -2.0140611892566613],
            [17.02564351158757, -1.957104729434243],
        ]
    )
    obstacle = Polygon(
        [
            (-11.865863113124117, 3.5611026369021754),
            (-9.422830277803799, 1.1182690147268843),
            (-7.975987216842094, 2.565230065777607),
            (-10.419020052162413, 5.008063687952897),
        ]
    )
    wet = sprayed_region(ring, np.ones(len(ring) - 1, bool), 1.3184249237610546)
    assert wet.intersection(obstacle).area == 0.0
    assert len(wet.interiors) == 1


@settings(deadline=None, max_examples=5)
@given(st.integers(0, 2**32 - 1))
def test_a_long_track_swept_in_pieces_wets_what_its_segments_do(seed):
    # a flight's track of thousands of samples, its pump run two ways (one pause apart): each
    # wets exactly the union of its sprayed segments' footprints, pieces kept or not
    rng = np.random.default_rng(seed)
    track = np.cumsum(rng.normal(0.0, 0.3, (3 * SWEPT_PIECE + 200, 2)), axis=0)
    pumping = rng.uniform(size=len(track) - 1) > 0.02
    paused = pumping.copy()
    paused[SWEPT_PIECE + 100 : SWEPT_PIECE + 160] = False
    for flags in (pumping, paused, pumping):
        legs = shapely.linestrings(np.stack([track[:-1][flags], track[1:][flags]], axis=1))
        expected = shapely.union_all(shapely.buffer(legs, 1.5, quad_segs=QUAD_SEGS))
        wet = sprayed_region(track, flags, 1.5)
        assert shapely.symmetric_difference(expected, wet).area <= 1e-6 * expected.area


@given(
    st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=2, max_size=8),
    st.integers(2, 40),
    st.floats(0.2, 5.0),
)
def test_a_densely_sampled_path_wets_what_its_corners_do(corners, samples, radius):
    corners = np.array(corners)
    steps = np.hypot(*np.diff(corners, axis=0).T)
    assume(np.all(steps > 1e-3))
    # every leg cut into `samples` collinear steps, as the autopilot model samples a flight
    t = np.arange(samples) / samples
    dense = np.vstack(
        [*(a + t[:, None] * (b - a) for a, b in zip(corners[:-1], corners[1:], strict=True)), corners[-1:]]
    )
    legs = shapely.linestrings(np.stack([corners[:-1], corners[1:]], axis=1))
    expected = shapely.union_all(shapely.buffer(legs, radius, quad_segs=QUAD_SEGS))
    wet = sprayed_region(dense, np.ones(len(dense) - 1, bool), radius)
    scale = max(1.0, float(np.ptp(corners, axis=0).max()))
    assert shapely.symmetric_difference(expected, wet).area <= 1e-9 * scale * scale
    kept = _straightened(dense)  # only the sampled points between corners go
    assert np.all(np.isin(kept.view(complex), corners.view(complex)))


def test_a_path_that_doubles_back_keeps_its_turning_point():
    there_and_back = np.array([[0.0, 0.0], [10.0, 0.0], [4.0, 0.0]])
    assert len(_straightened(there_and_back)) == 3
    wet = sprayed_region(there_and_back, np.array([True, True]), 1.0)
    assert wet.bounds[2] == pytest.approx(11.0)


@given(
    st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=2, max_size=12),
    st.lists(st.sampled_from([2.0, 4.0]), min_size=12, max_size=12),
)
def test_segment_times_add_up_to_the_flight_time(points, levels):
    pts = np.array(points)
    altitudes = np.array(levels[: len(pts)])
    v = Vehicle()
    total = flight_time(pts, v, 4.0, altitudes).total
    ends = (altitudes[0] + altitudes[-1]) / v.vertical_speed
    assert segment_times(pts, v, altitudes).sum() + ends == pytest.approx(total, rel=1e-9, abs=1e-9)
    assert np.all(segment_times(pts, v, altitudes) >= 0)


polylines = st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=1, max_size=10)


@given(st.lists(polylines, min_size=1, max_size=5), st.floats(0.0, 20.0))
def test_many_flight_times_at_once_equal_one_by_one(many, altitude):
    v = Vehicle(speed=3.0, acceleration=0.7)
    points = np.concatenate([np.array(p, float) for p in many])
    groups = np.repeat(np.arange(len(many)), [len(p) for p in many])
    times, lengths = flight_times(points, groups, v, altitude)
    assert times == pytest.approx(
        [flight_time(np.array(p), v, altitude).total for p in many], rel=1e-12, abs=1e-9
    )
    assert lengths == pytest.approx([path_length(np.array(p)) for p in many], rel=1e-12, abs=1e-12)


@given(polylines, st.floats(0.0, 20.0), st.floats(0.5, 10.0), st.floats(0.2, 5.0))
def test_no_path_is_flown_faster_than_its_least_flight_time(points, altitude, speed, acceleration):
    v = Vehicle(speed=speed, acceleration=acceleration)
    pts = np.array(points, float)
    least = least_flight_time(moving_length(pts), v, altitude)
    assert least <= flight_time(pts, v, altitude).total * (1 + 1e-12)


@given(
    convex_polygons(max_vertices=20, max_size=200.0),
    st.floats(0.0, 1.0),
    polylines,
    polylines,
    st.booleans(),
    st.floats(0.0, 20.0),
    st.floats(0.5, 10.0),
    st.floats(0.2, 5.0),
)
def test_no_path_once_round_a_loop_beats_the_loops_least_flight_time(
    polygon, where, before, after, ccw, altitude, speed, acceleration
):
    # any path that joins a loop, flies once round it and leaves it where it joined
    ring = Ring(convex_ring(polygon))
    loop = ring.loops(np.array([where * ring.perimeter]), ccw)[0]
    pts = np.concatenate([np.array(before, float), loop, np.array(after, float)])
    v = Vehicle(speed=speed, acceleration=acceleration)
    least = least_flight_time(moving_length(pts), v, altitude, ring.vertices)
    assert least <= flight_time(pts, v, altitude).total * (1 + 1e-12)


def test_a_loops_sharp_corners_raise_its_least_flight_time():
    square = np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]])
    v = Vehicle()
    path = np.concatenate([square, square[:1]])
    plain = least_flight_time(80.0, v, 5.0)
    # four stops, one of them maybe where the path joins: three yaws of a quarter turn and
    # two whole runs of 20 m (the join's two stretches run on into the path)
    assert least_flight_time(80.0, v, 5.0, square) == pytest.approx(
        plain + 3 * (math.pi / 2) / v.yaw_rate + 2 * v.speed / v.acceleration
    )
    assert least_flight_time(80.0, v, 5.0, square) <= flight_time(path, v, 5.0).total


def test_overlay_of_a_buffer_nearly_touching_the_field_is_right():
    # found by the property run (torres on a small triangle): GEOS returned an empty
    # intersection of this footprint's clockwise-shelled buffer and the field
    field = Polygon(
        [
            (490.16632612674476, -2.250028012743375),
            (491.5807038496583, 2.7513349294884453),
            (493.75121802817563, 0.5075452958915109),
        ]
    )
    path = np.array(
        [
            [491.5132292909859, -0.26150483312951456],
            [490.8927798882933, -2.455468015584376],
            [492.30715761120683, 2.5458949266474438],
            [493.26351996537244, 1.5572462656628743],
            [492.47233909698906, -1.240438264877183],
            [491.5132292909859, -0.26150483312951456],
        ]
    )
    figures = evaluate_path(path, np.array([False, True, True, True, False]), field, 0.754944145242108)
    assert figures.coverage_field == pytest.approx(1.0, abs=1e-9)
    wet = figures.sprayed_area_m2
    assert figures.off_target_area_m2 == pytest.approx(wet - field.area, rel=1e-9)


def test_overlay_checked_against_snap_rounding():
    # found by the property run (torres on a small quadrilateral): GEOS's floating-point
    # overlay of these oriented shells is empty although the footprint covers the field
    field = Polygon(
        [
            (3.3643630468944736, -2.2775781336688485),
            (-0.5574175680094445, -1.008606205889147),
            (1.9674220393402895, 2.7220377968053713),
            (2.378286613074505, 1.9719324774499816),
        ]
    )
    plan = sprayplan.plan(field, radius=1.268031665529307, method="torres")
    wet = shapely.orient_polygons(sprayed_region(plan.waypoints, plan.spray, 1.268031665529307))
    covered = robust(shapely.intersection, wet, shapely.orient_polygons(field)).area
    assert covered == pytest.approx(field.area, rel=1e-6)
    assert evaluate(plan).coverage_field == pytest.approx(1.0, abs=1e-6)
