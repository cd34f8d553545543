"""The autopilot model: rounded corners, speed through turns, the sprayer's pauses."""

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

import sprayplan
from sprayplan.core.field import Field
from sprayplan.core.plan import Plan
from sprayplan.evaluate import evaluate
from sprayplan.geometry.coverage import excursion
from sprayplan.geometry.region import erode
from sprayplan.vehicle.autopilot import (
    AutopilotModel,
    corner_stops,
    flown_figures,
    fly,
    recommend_spray_speed_min,
)

FIELD = Field.from_local([(0, 0), (60, 0), (60, 40), (0, 40)])


def _plan(points, spray=None, altitudes=None):
    points = np.asarray(points, float)
    spray = np.ones(len(points) - 1, bool) if spray is None else np.asarray(spray)
    return Plan(points, spray, FIELD, 2.0, 4.0, 2.0, "test", altitudes=altitudes)


def test_straight_leg_accelerates_cruises_and_brakes():
    flown = fly(_plan([(5, 5), (55, 5)]))
    assert flown.speed.max() == pytest.approx(2.0)
    assert flown.speed[0] == 0 and flown.speed[-1] == 0
    assert flown.time[-1] == pytest.approx(50 / 2 + 2 / 1, rel=1e-3)  # trapezoid: d/v + v/a


def test_right_angle_is_cut_by_half_a_metre_at_two_metres_per_second():
    flown = fly(_plan([(5, 5), (30, 5), (30, 30)]))
    distance = np.min(np.hypot(*(flown.points - [30, 5]).T))
    assert distance == pytest.approx(0.5, abs=0.02)
    assert flown.corner_cut == pytest.approx(0.5, abs=1e-6)
    # the turn keeps cruise speed: lateral acceleration allows it
    assert flown.speed[np.argmin(np.hypot(*(flown.points - [30, 5]).T))] > 1.9


def test_a_hold_makes_the_vehicle_pass_over_the_corner():
    plan = _plan([(5, 5), (30, 5), (30, 30)])
    stops = corner_stops(plan)
    assert stops.tolist() == [False, True, False]
    flown = fly(plan, stops=stops, hold=1.0)
    assert np.min(np.hypot(*(flown.points - [30, 5]).T)) < 1e-9
    assert flown.time[-1] > fly(plan).time[-1] + 1.0


def test_holds_a_few_centimetres_apart_take_seconds_not_days():
    # two sharp sprayed corners 3 cm apart, both held: the vehicle stands at each
    plan = _plan([(5, 5), (30, 5), (30, 5.03), (5, 5.03)])
    stops = corner_stops(plan)
    assert stops.tolist() == [False, True, True, False]
    flown = fly(plan, stops=stops, hold=1.0)
    rest_to_rest = 2.0 * math.sqrt(0.03 / 1.0)
    assert flown.time[-1] <= 2 * (25 / 2 + 2 / 1) + 2 * 1.0 + rest_to_rest + 0.1


def test_pump_pauses_when_the_vehicle_reverses():
    plan = _plan([(5, 5), (30, 5), (5, 5.2)])  # nearly a U-turn on the spot
    default = flown_figures(plan, model=AutopilotModel(spray_speed_min=1.0))
    eager = flown_figures(plan, model=AutopilotModel(spray_speed_min=0.0))
    assert default.pump_paused_m > 0.5 and eager.pump_paused_m < 0.2
    assert default.coverage_field <= eager.coverage_field


def test_sprayer_commands_gate_the_pump():
    plan = _plan([(5, 5), (30, 5), (55, 5)], spray=[False, True])
    flown = fly(plan)
    assert not flown.pumping[flown.points[:, 0] < 29].any()
    assert flown.pumping[(flown.points[:, 0] > 32) & (flown.points[:, 0] < 50)].all()


def test_flown_path_stays_in_the_convex_eroded_field():
    field = Polygon([(0, 0), (50, 0), (56, 30), (4, 36)])
    plan = sprayplan.plan(field, radius=3.0)
    flown = fly(plan)
    assert excursion(flown.points, erode(field, 3.0)) <= 1e-6


def test_flown_coverage_recovers_with_corner_holds():
    plan = sprayplan.plan(Polygon([(0, 0), (40, 0), (14, 33)]), radius=4.0)
    through = flown_figures(plan)
    held = flown_figures(plan, stops=corner_stops(plan, 30.0), hold=1.0)
    assert through.coverage_reachable < evaluate(plan).coverage_reachable - 1e-3
    assert held.coverage_reachable > through.coverage_reachable


def test_recommended_spray_speed_min_is_a_valid_setting():
    plan = sprayplan.plan(Polygon([(0, 0), (40, 0), (40, 30), (0, 30)]), radius=3.0)
    value, figures = recommend_spray_speed_min(plan, stops=corner_stops(plan), hold=1.0)
    assert 0.0 <= value <= 1.0
    best = flown_figures(plan, model=AutopilotModel(spray_speed_min=0.0), stops=corner_stops(plan), hold=1.0)
    assert figures.coverage_reachable >= best.coverage_reachable - 1e-3


def test_altitude_changes_stop_the_vehicle():
    plan = _plan([(5, 5), (20, 5), (20, 5), (35, 5)], spray=[True, False, True], altitudes=[4, 4, 2, 2])
    flown = fly(plan)
    at = np.flatnonzero(np.isclose(flown.points[:, 0], 20))
    assert flown.speed[at].min() == 0.0
    assert math.isclose(flown.altitudes[-1], 2.0)


def test_margin_keeps_the_path_further_in():
    field = Polygon([(0, 0), (40, 0), (40, 25), (0, 25)])
    plain = sprayplan.plan(field, radius=3.0)
    safe = sprayplan.plan(field, radius=3.0, margin=0.5)
    assert excursion(safe.waypoints, erode(field, 3.5)) <= 1e-6
    assert evaluate(safe).coverage_reachable < evaluate(plain).coverage_reachable
    assert safe.details["margin"] == 0.5
    with pytest.raises(sprayplan.InputError, match="margin"):
        sprayplan.plan(field, radius=3.0, margin=-1)
    with pytest.raises(sprayplan.FieldError, match="margin"):
        sprayplan.plan(field, radius=3.0, margin=13)
