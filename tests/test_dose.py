"""The dose judge: what each point of the ground receives from a plan or a flown track."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Polygon, box

import sprayplan
from sprayplan.core.field import Field
from sprayplan.core.pattern import LateralPattern, effective_swath, overlap_cv, uniform_pattern
from sprayplan.core.plan import Plan
from sprayplan.core.track import Track
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.dose import DoseMap, deposit, dose_figures, plan_dose, track_dose
from sprayplan.experiments.fields import star_with_holes
from sprayplan.geometry.footprint import GroundFootprint

from .conftest import convex_polygons

RADIUS = 2.5


def _plan(field, waypoints, spray, radius=RADIUS, **kwargs) -> Plan:
    return Plan(
        np.asarray(waypoints, float),
        np.asarray(spray, bool),
        Field.from_local(field),
        radius,
        5.0,
        2.0,
        "test",
        **kwargs,
    )


def test_the_dose_of_one_pass_integrates_to_the_liquid_sprayed():
    # a track at 2 m/s, pump on for 12 s of it: the liquid (flow x time) is what lands
    speed, flow = 2.0, 0.01  # m/s, L/s: 0.005 L per metre of track (the pump follows speed)
    time = np.arange(0.0, 20.0, 0.1)
    points = np.column_stack([5.0 + speed * time, np.full(len(time), 20.0)])
    pumping = (time >= 3.0) & (time <= 15.0)
    field = box(0, 0, 60, 40)
    plan = _plan(field, [[5, 20], [45, 20]], [True])
    track = Track(time, points, np.full(len(time), 5.0), pumping)
    dose = track_dose(plan, [track], resolution=0.1)
    litres_per_metre = flow / speed
    landed = dose.values.sum() * dose.resolution**2 * litres_per_metre / dose.spacing  # relative x target
    pumped = flow * (time[pumping][-1] - time[pumping][0])
    assert landed == pytest.approx(pumped, rel=2e-3)
    figures = dose_figures(plan, dose)
    assert figures.off_target_liquid == 0.0


@settings(deadline=None, max_examples=60)
@given(st.integers(0, 2**32 - 1), st.integers(5, 12), st.floats(0.2, 3.0), st.floats(-3.0, 3.0))
def test_a_dose_maps_region_mask_holds_the_cells_whose_centre_is_in_the_region(
    seed, vertices, resolution, shift
):
    region = star_with_holes(np.random.default_rng(seed), vertices=vertices, radius=25.0)
    shape = (math.ceil(60.0 / resolution), math.ceil(60.0 / resolution))
    dose = DoseMap(-30.0 + shift, -30.0 - shift / 2, resolution, np.zeros(shape), 5.0)
    x, y = np.meshgrid(*dose.centres)
    expected = shapely.contains_xy(region, x, y)
    on_edge = shapely.distance(region.boundary, shapely.points(x, y)) < 1e-9
    mask = dose.inside(region)
    assert not np.any((mask != expected) & ~on_edge)
    assert not dose.inside(Polygon()).any()


def test_a_finely_sampled_track_gives_the_dose_of_its_path():
    # a pass, a half-circle turn of radius 3 m and a pass back, sampled every 2 cm as
    # telemetry is, against the same path drawn with a vertex every 5 degrees of the turn
    def path(step_m: float) -> np.ndarray:
        along = np.linspace(0.0, 40.0, round(40.0 / step_m) + 1)
        turn = np.linspace(-math.pi / 2, math.pi / 2, max(3, round(3.0 * math.pi / step_m)))
        return np.vstack(
            [
                np.column_stack([5.0 + along, np.full(len(along), 10.0)]),
                np.column_stack([45.0 + 3.0 * np.cos(turn), 13.0 + 3.0 * np.sin(turn)])[1:-1],
                np.column_stack([45.0 - along, np.full(len(along), 16.0)]),
            ]
        )

    field = box(0, 0, 55, 26)
    coarse = path(0.2618)  # 36 chords round the turn
    plan = _plan(field, coarse, np.ones(len(coarse) - 1, bool))
    fine = path(0.02)
    time = np.arange(len(fine)) * 0.01
    track = Track(time, fine, np.full(len(fine), 5.0), np.ones(len(fine), bool))
    flown, drawn = track_dose(plan, [track], resolution=0.1), plan_dose(plan, resolution=0.1)
    x, _ = flown.centres
    straight = x < 40.0  # the turn's own chords differ from the fine samples by millimetres
    np.testing.assert_allclose(flown.values[:, straight], drawn.values[:, straight], atol=1e-6)
    assert flown.values.sum() == pytest.approx(drawn.values.sum(), rel=2e-3)


def test_a_long_pass_deposits_the_footprints_chord_across_it():
    # uniform ellipse, 3 m across and 2 m along: at offset d, chord 2 a sqrt(1 - d^2/b^2) over pi a b
    footprint = GroundFootprint(2.0, 3.0, 0.0)  # nose east (along the pass), 3 m across
    xs, ys = np.array([50.0]), np.linspace(-3.2, 3.2, 33)
    values = deposit(
        [(np.array([[0.0, 0.0], [100.0, 0.0]]), np.array([True]), None)],
        footprint,
        5.0,
        (49.95, -3.25, 50.05, 3.25),
        0.1,
        1.0,
    ).values[:, 0]
    centres = -3.25 + (np.arange(len(values)) + 0.5) * 0.1
    expected = (2.0 / (math.pi * 3.0)) * np.sqrt(np.clip(1.0 - (centres / 3.0) ** 2, 0.0, None))
    assert values == pytest.approx(expected, abs=1e-9)
    assert xs.size and ys.size


def test_a_measured_pattern_is_laid_across_a_long_pass():
    offsets = np.linspace(-3.0, 3.0, 121)
    skewed = LateralPattern(offsets, np.clip(1.0 - ((offsets - 0.6) / 2.4) ** 2, 0.0, None))
    # a pass flown west: its left is south, so the drift to the left lands south of the track
    steps = [(np.array([[100.0, 0.0], [0.0, 0.0]]), np.array([True]), None)]
    dose = deposit(steps, GroundFootprint.circle(3.0), 5.0, (49.95, -3.0, 50.05, 3.0), 0.05, 1.0, skewed)
    centres = -3.0 + (np.arange(dose.values.shape[0]) + 0.5) * 0.05
    assert dose.values[:, 0] == pytest.approx(skewed(-centres), abs=1e-3)


def test_parallel_passes_at_the_footprint_width_give_the_patterns_cv():
    # two independent computations: the 2-D raster of straight passes and the 1-D overlap sum
    lines = []
    for k, y in enumerate(np.arange(-40.0, 40.01, 2.0 * RADIUS)):
        a, b = ([-60.0, y], [60.0, y]) if k % 2 == 0 else ([60.0, y], [-60.0, y])
        lines += [a, b]
    points = np.array(lines)
    spray = np.ones(len(points) - 1, bool)
    spray[1::2] = False  # the joins off: only the passes
    plan = _plan(box(-70, -50, 70, 50), points, spray)
    dose = plan_dose(plan, resolution=0.05)
    x, y = dose.centres
    middle = dose.values[np.ix_(np.abs(y) < 10.0, np.abs(x) < 10.0)]
    assert middle.std() / middle.mean() == pytest.approx(
        overlap_cv(uniform_pattern(RADIUS), 2.0 * RADIUS)[0], abs=0.01
    )
    assert middle.mean() == pytest.approx(1.0, abs=0.01)  # the target dose, at the plan's spacing


@settings(deadline=None, max_examples=15)
@given(convex_polygons(min_size=20.0, max_size=60.0), st.floats(1.0, 3.0))
def test_dose_maps_of_mirrored_fields_mirror(polygon, radius):
    plan = sprayplan.plan(polygon, radius=radius)
    mirror = affinity.scale(polygon, xfact=-1.0, origin=(0, 0))
    flipped = _plan(mirror, plan.waypoints * [-1.0, 1.0], plan.spray, radius, spacing=plan.spacing)
    x_min, _, x_max, _ = plan.field.polygon.bounds
    resolution = (x_max - x_min + 2.0 * radius) / 200  # whole cells across: the grids mirror too
    a, b = plan_dose(plan, resolution), plan_dose(flipped, resolution)
    assert a.values.shape == b.values.shape
    np.testing.assert_allclose(a.values, b.values[:, ::-1], atol=1e-9 * max(1.0, a.values.max()))


def test_spray_lands_nothing_off_target_and_the_baselines_do():
    field = Polygon([(0, 0), (50, 0), (56, 30), (4, 36)])
    spray = evaluate(sprayplan.plan(field, radius=3.0), dose=True).dose
    torres = evaluate(sprayplan.plan(field, radius=3.0, method="torres"), dose=True).dose
    assert spray.off_target_liquid <= 1e-9  # floating point's share, at the field's edge
    assert torres.off_target_liquid > 0.02  # its turns overhang the field's edge
    assert 1.0 <= spray.mean_relative <= 1.25  # lines spread evenly, at most the spacing apart


def test_a_hover_point_has_no_dose():
    plan = sprayplan.plan(box(0, 0, 4, 4), radius=3.0)
    assert plan.hover and evaluate(plan, dose=True).dose is None


def test_the_default_spacing_is_the_effective_swath_and_narrower_is_more_even():
    field = box(0, 0, 100, 60)
    swath = effective_swath(uniform_pattern(RADIUS)).effective_swath
    default = sprayplan.plan(field, radius=RADIUS)
    assert default.spacing == pytest.approx(swath) and default.spacing < 2.0 * RADIUS
    wide = sprayplan.plan(field, radius=RADIUS, spacing=2.0 * RADIUS)
    narrow = sprayplan.plan(field, radius=RADIUS, spacing=1.7 * RADIUS)
    cv = {
        name: evaluate(p, dose=True).dose.cv_interior
        for name, p in (("wide", wide), ("default", default), ("narrow", narrow))
    }
    assert cv["narrow"] < cv["default"] < cv["wide"]
    assert evaluate(default).coverage_reachable >= 0.9999
    assert evaluate(narrow).path_length_m > evaluate(default).path_length_m > evaluate(wide).path_length_m
    paper = sprayplan.plan(field, radius=RADIUS, method="paper")
    assert paper.spacing == 2.0 * RADIUS


def test_a_measured_pattern_sets_the_spacing_and_a_wide_one_is_capped_with_a_note():
    offsets = np.linspace(-2.0, 2.0, 81)
    peaked = LateralPattern(offsets, np.clip(1.0 - (offsets / 2.0) ** 2, 0.0, None) ** 2)
    field = box(0, 0, 60, 40)
    plan = sprayplan.plan(field, radius=RADIUS, pattern=peaked)
    assert plan.spacing == pytest.approx(effective_swath(peaked).effective_swath) and plan.pattern is peaked
    assert evaluate(plan, dose=True).dose.spacing_m == pytest.approx(plan.spacing)
    wide = LateralPattern(offsets * 4.0, np.ones(len(offsets)))
    capped = sprayplan.plan(field, radius=RADIUS, pattern=wide)
    assert capped.spacing == 2.0 * RADIUS and any("wider than the footprint" in n for n in capped.notes)


def test_an_elliptical_sprinkler_takes_the_swath_across_its_long_axis():
    sprinkler = sprayplan.Paraboloid(0.5, 0.6)
    plan = sprayplan.plan(box(0, 0, 40, 25), sprinkler=sprinkler, altitude=3.0)
    long_axis = 2.0 * math.sqrt(3.0 / 0.5)
    assert plan.spacing == pytest.approx(
        effective_swath(uniform_pattern(1.0)).effective_swath / 2.0 * long_axis
    )
    figures = evaluate(plan, dose=True)
    assert figures.coverage_reachable >= 0.999 and figures.dose.off_target_liquid <= 1e-9
    with pytest.raises(sprayplan.InputError, match="round footprint"):
        offsets = np.linspace(-2.0, 2.0, 11)
        plan_dose(
            sprayplan.plan(
                box(0, 0, 40, 25),
                sprinkler=sprinkler,
                altitude=3.0,
                pattern=LateralPattern(offsets, np.ones(11)),
            )
        )
