"""The autopilot model: ArduCopter's S-curve legs, blended corners, holds, take-off and
landing, and the sprayer's pauses. What it must agree with is SITL (tests/test_sitl.py and
benchmarks/sitl_calibration.py); these tests hold it to ArduCopter's rules."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

import sprayplan
from sprayplan.core.field import Field
from sprayplan.core.plan import Plan
from sprayplan.errors import InputError
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.flown import (
    ADVICE_MARGIN,
    ADVICE_TOLERANCE,
    flown_figures,
    flown_report,
    judged,
    recommend_spray_speed_min,
)
from sprayplan.geometry.coverage import excursion
from sprayplan.geometry.region import erode
from sprayplan.vehicle.autopilot import (
    AutopilotModel,
    _chase_filters,
    _filtered,
    corner_stops,
    fly,
    pump,
    schedule,
)
from sprayplan.vehicle.mission import MissionOptions
from sprayplan.vehicle.scurve import CONSTANT, RISE, Limits, profile, snap_limit

FIELD = Field.from_local([(0, 0), (60, 0), (60, 40), (0, 40)])
LIMITS = Limits(2.0, 2.5, 1.0, snap_limit(1.0, 0.15))


def _plan(points, spray=None, altitudes=None, speed=2.0):
    points = np.asarray(points, float)
    spray = np.ones(len(points) - 1, bool) if spray is None else np.asarray(spray)
    return Plan(points, spray, FIELD, 2.0, 4.0, speed, "test", altitudes=altitudes)


@given(length=st.floats(0.05, 200.0), speed=st.floats(0.5, 12.0), accel=st.floats(0.5, 5.0))
@settings(max_examples=200, deadline=None)
def test_an_s_curve_leg_is_a_consistent_rest_to_rest_profile(length, speed, accel):
    leg = profile(length, Limits(speed, accel, 1.0, snap_limit(1.0, 0.15)))
    t = np.linspace(0.0, leg.duration, 4001)
    s, v, a = leg.at(t)
    assert s[0] == 0.0 and s[-1] == pytest.approx(length, rel=1e-9, abs=1e-9)
    assert v[0] == 0.0 and v[-1] == pytest.approx(0.0, abs=1e-9)
    assert v.max() <= speed * (1 + 1e-9) and np.abs(a).max() <= accel * (1 + 1e-6)
    assert np.all(np.diff(s) >= -1e-12)  # never backwards
    dt = t[1] - t[0]
    assert np.allclose(np.diff(s) / dt, (v[1:] + v[:-1]) / 2, atol=1e-3 * max(speed, 1.0))


def test_accelerating_to_two_metres_per_second_takes_what_arducopter_takes():
    # WPNAV_ACCEL 250 cm/s^2, WPNAV_JERK 1 m/s^3, ATC_INPUT_TC 0.15 s: the jerk limit
    # keeps the acceleration below 1.3 m/s^2, and 0 -> 2 m/s takes 3.14 s over 3.14 m
    leg = profile(30.0, LIMITS)
    assert leg.peak_speed == pytest.approx(2.0)
    assert leg.accel_end == pytest.approx(3.144, abs=1e-3)
    assert leg.duration == pytest.approx(30.0 / 2.0 + 3.144, abs=1e-3)
    short = profile(1.0, LIMITS)  # too short to reach the speed: it peaks lower
    assert short.peak_speed < 0.6 and short.duration > 3.5


def test_a_straight_leg_accelerates_cruises_and_brakes():
    flown = fly(_plan([(5, 5), (55, 5)]))
    aloft = flown.altitudes > 3.9
    assert flown.speed.max() == pytest.approx(2.0, rel=1e-3)
    assert flown.speed[0] == 0 and flown.speed[-1] == 0
    model = AutopilotModel()
    horizontal = profile(50.0, LIMITS).duration
    assert flown.time[-1] > horizontal + model.takeoff_delay + 4.0 / model.land_speed
    assert np.all(np.abs(flown.points[aloft, 1] - 5.0) < 1e-9)


def test_a_right_angle_is_blended_within_the_waypoint_radius():
    plan = _plan([(5, 5), (30, 5), (30, 30)])
    flown = fly(plan)
    distance = np.hypot(*(flown.points - [30, 5]).T)
    corner = int(np.argmin(distance))
    cut = distance[corner]
    assert 0.2 < cut < AutopilotModel().wpnav_radius  # rounded, never beyond WPNAV_RADIUS
    assert flown.corner_cut == pytest.approx(cut, abs=1e-6)
    assert 0.3 < flown.speed[corner] < 2.0  # slowed, but not stopped
    # the blended path cuts the corner; chasing its target, the vehicle swings out by
    # centimetres at most (SITL: a few centimetres at 2 m/s)
    assert np.all(flown.points[:, 0] <= 30 + 0.05) and np.all(flown.points[:, 1] >= 5 - 0.05)


def test_a_hold_makes_the_vehicle_pass_over_the_corner_and_wait():
    plan = _plan([(5, 5), (30, 5), (30, 30)])
    holds = np.where(corner_stops(plan), 1.0, 0.0)
    assert holds.tolist() == [0.0, 1.0, 0.0]
    flown = fly(plan, holds=holds)
    # the mission stops it short of the corner by its overshoot; overshooting, it reaches it
    at_corner = np.hypot(*(flown.points - [30, 5]).T) < 0.01
    assert at_corner.any()
    assert np.all(flown.points[:, 0] <= 30 + 0.05)  # swinging out of the turn by centimetres
    assert flown.time[at_corner].max() - flown.time[at_corner].min() >= 0.2
    assert flown.time[-1] > fly(plan).time[-1] + 1.0


def test_a_start_back_the_way_it_came_is_later_than_one_round_a_corner():
    model = AutopilotModel()
    for turn_to, reversal in (((30, 30), 0.5), ((5, 5), 1.0)):
        points = np.array([(5, 5), (30, 5), turn_to], float)
        timing = schedule(points, np.full(3, 4.0), 2.0, np.array([0.0, 1.0, 0.0]), model)
        first, second = timing.legs
        waited = second.start - (first.start + first.profile.duration + 1.0)
        assert waited == pytest.approx(model.restart_delay + model.reversal_delay * reversal**4)


def test_pump_pauses_when_the_vehicle_slows_below_spray_speed_min():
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


def test_flown_path_stays_near_the_convex_eroded_field():
    field = Polygon([(0, 0), (50, 0), (56, 30), (4, 36)])
    plan = sprayplan.plan(field, radius=3.0)
    exact = fly(plan, model=AutopilotModel(tracking_lag=0.0))  # the navigation target
    assert excursion(exact.points, erode(field, 3.0)) <= 1e-6
    flown = fly(plan)  # the vehicle chasing it swings out by centimetres
    assert 0.0 < excursion(flown.points, erode(field, 3.0)) <= 0.1


def test_flown_coverage_recovers_with_corner_holds():
    plan = sprayplan.plan(Polygon([(0, 0), (40, 0), (14, 33)]), radius=4.0)
    through = flown_figures(plan)
    held = flown_figures(plan, holds=np.where(corner_stops(plan, 30.0), 1.0, 0.0))
    assert through.coverage_reachable < evaluate(plan).coverage_reachable - 1e-3
    assert held.coverage_reachable > through.coverage_reachable


def test_recommended_spray_speed_min_is_a_valid_setting():
    plan = sprayplan.plan(Polygon([(0, 0), (40, 0), (40, 30), (0, 30)]), radius=3.0)
    holds = np.where(corner_stops(plan), 1.0, 0.0)
    value, figures = recommend_spray_speed_min(plan, holds=holds)
    assert 0.0 <= value <= 1.0
    best = flown_figures(plan, model=AutopilotModel(spray_speed_min=0.0), holds=holds)
    assert figures.coverage_reachable >= best.coverage_reachable - 1e-3


def test_the_advice_keeps_a_margin_below_the_speed_a_dense_ring_is_crawled_at():
    """A round plaza drawn with 64 vertices: the model crawls its headland ring at about
    0.81 m/s, so 80 cm/s keeps the coverage only at the edge of the pump's threshold; the
    advice is a setting whose flight, and the flight 10 % above it, both keep it."""
    plan = sprayplan.plan(Point(0.0, 0.0).buffer(20.0, quad_segs=16), radius=2.5, speed=4.0)
    flight = fly(plan, model=AutopilotModel(spray_speed_min=0.0))
    best = judged(plan, flight)
    ring = flight.commanded[:-1] & (np.hypot(*flight.points[:-1].T) > 16.0)  # the headland ring
    crawl = float(np.median(np.hypot(*np.diff(flight.points, axis=0).T)[ring] / np.diff(flight.time)[ring]))
    assert 0.8 < crawl < 0.8 * (1.0 + ADVICE_MARGIN)
    value, _ = recommend_spray_speed_min(plan)
    assert value < crawl / (1.0 + ADVICE_MARGIN)
    for setting in (value, value * (1.0 + ADVICE_MARGIN)):
        figures = judged(plan, flight.with_pump(AutopilotModel(spray_speed_min=setting)))
        assert figures.coverage_reachable >= best.coverage_reachable - ADVICE_TOLERANCE


def test_a_descent_between_legs_is_flown_where_the_plan_drops():
    plan = _plan([(5, 5), (20, 5), (20, 5), (35, 5)], spray=[True, False, True], altitudes=[4, 4, 2, 2])
    flown = fly(plan)
    at = np.hypot(*(flown.points - [20, 5]).T) < 1e-9
    assert flown.speed[at].min() <= 1e-6  # the first leg ends at rest before the drop
    first, last = flown.points[:, 0] < 19.0, (flown.points[:, 0] > 21.0) & (flown.time < flown.reached[-1])
    assert np.allclose(flown.altitudes[first & (flown.time > flown.reached[0])], 4.0, atol=0.05)
    assert np.allclose(flown.altitudes[last], 2.0, atol=0.05)
    assert flown.altitudes[-1] == 0.0  # it lands at the end


def test_parameters_come_from_a_vehicle_parameter_list():
    model = AutopilotModel.from_params(
        {"WPNAV_ACCEL": 100, "WPNAV_RADIUS": 50, "SPRAY_SPEED_MIN": 40, "FOO": 3}
    )
    assert model.wpnav_accel == pytest.approx(1.0)
    assert model.wpnav_radius == pytest.approx(0.5)
    assert model.spray_speed_min == pytest.approx(0.4)
    assert model.corner_acceleration == pytest.approx(2.0)
    slow = fly(_plan([(5, 5), (55, 5)]), model=model)
    assert slow.time[-1] > fly(_plan([(5, 5), (55, 5)])).time[-1]
    assert AutopilotModel.from_params({}, tracking_lag=0.3).tracking_lag == 0.3
    with pytest.raises(InputError, match="no setting tracking_lagg"):
        AutopilotModel.from_params({}, tracking_lagg=0.3)


def test_margin_keeps_the_path_further_in():
    field = Polygon([(0, 0), (40, 0), (40, 25), (0, 25)])
    plain = sprayplan.plan(field, radius=3.0)
    safe = sprayplan.plan(field, radius=3.0, margin=0.5)
    assert excursion(safe.waypoints, erode(field, 3.5)) <= 1e-6
    assert evaluate(safe).coverage_reachable < evaluate(plain).coverage_reachable
    assert safe.details["margin"] == 0.5
    with pytest.raises(sprayplan.InputError, match="margin"):
        sprayplan.plan(field, radius=3.0, margin=-1)
    assert math.isfinite(evaluate(safe).flight_time_s)


@settings(deadline=None, max_examples=20)
@given(
    st.floats(0.3, 3.0),
    st.floats(0.5, 6.0),
    st.floats(0.05, 1.0),
    st.floats(0.01, 0.2),
    st.integers(0, 2**32 - 1),
)
@example(1.0, 2.0, 0.2, 0.05, 0)  # the model's defaults: run in the frequency domain
@example(1.0, 1.0, 1.0, 0.1, 0)  # tau kp = 1, undamped: solved in time
def test_tracking_filters_match_scipy_signal(kp, kv, tau, step, seed):
    """The chase filters (discretised and run without scipy.signal) agree with scipy.signal's
    cont2discrete, ss2tf and lfilter, the reference implementation, whether their response
    decays within the samples (divided out in the frequency domain) or not. The
    coefficients are compared with scipy's, and the run with lfilter on the same
    coefficients: a chase with poles near 1 (0.998 at kp 0.375, tau 1, 10 ms steps) or
    outside it (``tau kp > 1``) turns the coefficients' 1e-14 rounding into 2e-9 of its
    output, which says nothing of the run."""
    from scipy import signal

    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-kv * kp / tau, -kv / tau, -1.0 / tau]])
    b = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [kv * kp / tau, kv / tau, 1.0 / tau]])
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, np.array([[1.0, 0.0, 0.0]]), np.zeros((1, 3))), step)
    inputs = np.random.default_rng(seed).normal(size=(3, 2000, 2)).cumsum(axis=1)  # 3 inputs, 2 axes
    filters = _chase_filters(kp, kv, tau, step)
    reference = np.zeros((2000, 2))
    for k, (num, den) in enumerate(filters):
        ref_num, ref_den = signal.ss2tf(ad, bd, cd, dd, input=k)
        assert np.allclose(num, np.ravel(ref_num), atol=1e-12)
        assert np.allclose(den, np.ravel(ref_den), atol=1e-12)
        reference += signal.lfilter(num, den, inputs[k], axis=0)
    found = _filtered(filters, tuple(inputs))
    assert np.allclose(found, reference, rtol=1e-9, atol=1e-9 * np.abs(reference).max())


@pytest.mark.parametrize("step", [0.05, 2.0, 50.0])
@pytest.mark.parametrize("samples", [1, 2, 5])
def test_tracking_filters_on_a_few_samples_match_scipy_signal(step, samples):
    """A flight of a few samples, or steps so long that the response dies within one: the
    frequency-domain run still agrees with scipy.signal.lfilter."""
    from scipy import signal

    filters = _chase_filters(1.0, 2.0, 0.2, step)
    inputs = np.random.default_rng(samples).normal(size=(3, samples, 2))
    reference = sum(signal.lfilter(b, a, u, axis=0) for (b, a), u in zip(filters, inputs, strict=True))
    found = _filtered(filters, tuple(inputs))
    assert np.allclose(found, reference, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("spray_speed_min", [1.0, 0.3])
def test_the_flown_report_is_the_flight_of_the_mission_with_its_holds(spray_speed_min):
    # the report re-runs the pump on the flight that found the holds: it must be the flight
    # a fresh simulation of the mission with those holds gives, sample for sample
    field = Polygon([(0, 0), (30, 0), (30, 10), (10, 10), (10, 30), (0, 30)])
    plan = sprayplan.plan(field, radius=2.5)
    report = flown_report(plan, MissionOptions(), spray_speed_min)
    assert np.count_nonzero(report.holds) > 0  # the needed holds were found by flying it
    fresh = fly(plan, model=AutopilotModel(spray_speed_min=spray_speed_min), holds=report.holds)
    for name in ("points", "altitudes", "speed", "time", "commanded", "pumping", "reached"):
        np.testing.assert_array_equal(getattr(report.flight, name), getattr(fresh, name))
    assert report.flight.corner_cut == fresh.corner_cut
    # and its figures (each run of the pump judged once) are the fresh flight's, judged afresh
    assert report.figures == judged(plan, fresh)
    advised = fly(plan, model=AutopilotModel(spray_speed_min=report.advice), holds=report.holds)
    assert report.advised == judged(plan, advised)


def _segment_reference(kind, s, duration, jerk, a0, v0, p0):
    """One jerk segment ``s`` seconds in, evaluated on its own (constant jerk, or eased in or
    out along half a cosine): the reference for :meth:`Profile.at`."""
    base_a, base_v, base_p = a0, v0 + a0 * s, p0 + v0 * s + 0.5 * a0 * s * s
    if kind == CONSTANT or duration <= 0:
        return base_a + jerk * s, base_v + 0.5 * jerk * s * s, base_p + jerk * s**3 / 6.0
    k, half, sign = duration / math.pi, 0.5 * jerk, -1.0 if kind == RISE else 1.0
    phase = s / k
    return (
        base_a + half * (s + sign * k * np.sin(phase)),
        base_v + half * (0.5 * s * s - sign * k * k * (np.cos(phase) - 1.0)),
        base_p + half * (s**3 / 6.0 + sign * k * k * (s - k * np.sin(phase))),
    )


@settings(deadline=None, max_examples=40)
@given(st.floats(0.01, 300.0), st.floats(0.5, 12.0), st.floats(0.3, 5.0), st.integers(0, 2**32 - 1))
def test_a_leg_sampled_at_once_is_each_sample_in_its_own_segment(length, speed, accel, seed):
    leg = profile(length, Limits(speed, accel, 1.0, snap_limit(1.0, 0.15)))
    t = np.random.default_rng(seed).uniform(-1.0, leg.duration + 1.0, 300)
    position, velocity, acceleration = leg.at(t)
    for k, moment in enumerate(np.clip(t, 0.0, leg.duration)):
        segment = min(int(np.searchsorted(leg.starts, moment, side="right")) - 1, len(leg.kinds) - 1)
        a, v, p = _segment_reference(
            leg.kinds[segment],
            np.array([moment - leg.starts[segment]]),
            leg.durations[segment],
            leg.jerks[segment],
            *leg.states[segment],
        )
        assert (acceleration[k], velocity[k], position[k]) == (a[0], max(v[0], 0.0), min(p[0], leg.length))


def _sprayer_sample_by_sample(speed, time, commanded, model):
    """AC_Sprayer's update, one sample at a time (the reference for :func:`pump`)."""
    on = np.zeros(len(speed), bool)
    spraying, over_since, under_since = False, None, None
    for i in range(len(speed)):
        if not commanded[i]:
            spraying, over_since, under_since = False, None, None
        elif speed[i] >= model.spray_speed_min:
            under_since = None
            if not spraying:
                over_since = time[i] if over_since is None else over_since
                if time[i] - over_since > model.turn_on_delay:
                    spraying, over_since = True, None
        else:
            over_since = None
            if spraying:
                under_since = time[i] if under_since is None else under_since
                if time[i] - under_since > model.shut_off_delay:
                    spraying, under_since = False, None
        on[i] = spraying
    return on


@settings(deadline=None, max_examples=200)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(1, 400),
    st.floats(0.0, 2.0),
    st.sampled_from([0.0, 0.1, 0.5]),
    st.sampled_from([0.0, 0.1, 1.0]),
)
def test_the_pump_runs_as_the_sprayers_state_machine(seed, samples, minimum, on_delay, off_delay):
    rng = np.random.default_rng(seed)
    time = np.arange(samples) * 0.05
    speed = np.abs(np.cumsum(rng.normal(0.0, 0.3, samples)))
    commanded = np.cumsum(rng.random(samples) < 0.03) % 2 == 0
    model = AutopilotModel(spray_speed_min=minimum, turn_on_delay=on_delay, shut_off_delay=off_delay)
    expected = _sprayer_sample_by_sample(speed, time, commanded, model)
    np.testing.assert_array_equal(pump(speed, time, commanded, model), expected)


def test_a_stops_overshoot_settles_within_its_window(monkeypatch):
    # each held stop's overshoot is laid only over the samples before it has settled to
    # 1e-19 of itself: the flight is the one with the overshoot laid over every later sample
    import sprayplan.vehicle.autopilot as autopilot

    field = Polygon([(0, 0), (30, 0), (30, 10), (10, 10), (10, 30), (0, 30)])
    plan = sprayplan.plan(field, radius=2.5)
    holds = np.where(corner_stops(plan, 30.0), 1.0, 0.0)
    assert np.count_nonzero(holds) > 3
    windowed = fly(plan, holds=holds)
    monkeypatch.setattr(autopilot, "SETTLED", math.inf)
    everywhere = fly(plan, holds=holds)
    np.testing.assert_array_equal(windowed.points, everywhere.points)
