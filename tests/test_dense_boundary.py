"""Dense boundaries (a GNSS track of a field's edge): planned on a copy simplified
conservatively, judged on the real field."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon, box

import sprayplan
from sprayplan.api import DENSE_VERTICES
from sprayplan.core.field import Field
from sprayplan.errors import InputError
from sprayplan.evaluate import evaluate
from sprayplan.geometry.region import erode, simplify_inside, simplify_outside, vertex_count


def _track(vertices: int, seed: int, noise: float = 0.003, hole: bool = False) -> Polygon:
    """A rounded 120 m x 80 m field traced by ``vertices`` noisy fixes (m)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    x = 60.0 * np.sign(np.cos(t)) * np.abs(np.cos(t)) ** 0.4
    y = 40.0 * np.sign(np.sin(t)) * np.abs(np.sin(t)) ** 0.4
    shell = np.column_stack([x, y]) + rng.normal(0.0, noise, (vertices, 2))
    holes = (
        [shapely.Point(rng.uniform(-20, 20), rng.uniform(-10, 10)).buffer(4.0, 64).exterior.coords]
        if hole
        else []
    )
    return Polygon(shell, holes)


@settings(deadline=None, max_examples=8)
@given(st.integers(0, 2**32 - 1), st.integers(2500, 4000), st.floats(0.02, 0.2), st.booleans())
def test_simplified_field_lies_inside_and_loses_at_most_twice_the_tolerance(seed, vertices, tolerance, hole):
    field = _track(vertices, seed, hole=hole)
    assert field.is_valid
    simple, within = simplify_inside(field, tolerance)
    assert vertex_count(simple) < vertex_count(field) / 2
    assert field.covers(simple)
    assert within in (tolerance, 2.0 * tolerance) and simple.buffer(1e-9).covers(erode(field, within))


def _wavy(vertices: int, seed: int) -> Polygon:
    """A smooth non-convex field (m): a circle of radius 30 m with a few waves of up to
    40 % on its radius, drawn with ``vertices`` points, as a GIS curve is."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    radius = 30.0 * (
        1.0 + sum(rng.uniform(0.0, 0.4 / k) * np.sin(k * t + rng.uniform(0, 6.3)) for k in (2, 3, 5))
    )
    return Polygon(np.column_stack([radius * np.cos(t), radius * np.sin(t)]))


@settings(deadline=None, max_examples=25)
@given(st.integers(0, 2**32 - 1), st.integers(120, 600), st.floats(0.005, 0.1))
def test_a_smooth_field_simplified_on_its_own_vertices_lies_inside_within_the_tolerance(
    seed, vertices, tolerance
):
    """Where the kept vertices' chords lie inside a non-convex field too, the field is
    simplified on them: every point of it deeper than the tolerance is kept."""
    field = _wavy(vertices, seed)
    simple, within = simplify_inside(field, tolerance)
    assert field.covers(simple) and within in (tolerance, 2.0 * tolerance)
    assert simple.buffer(1e-9).covers(erode(field, within))
    if within == tolerance:
        kept = {tuple(p) for p in shapely.get_coordinates(field)}
        assert all(tuple(p) in kept for p in shapely.get_coordinates(simple))


@settings(deadline=None, max_examples=8)
@given(st.integers(0, 2**32 - 1), st.integers(2500, 4000), st.floats(0.02, 0.2))
def test_simplified_convex_field_keeps_its_own_vertices_within_the_tolerance(seed, vertices, tolerance):
    field = shapely.convex_hull(_track(vertices, seed, noise=1e-4))
    simple, within = simplify_inside(field, tolerance)
    assert vertex_count(simple) < vertex_count(field) / 2
    assert field.covers(simple) and within == tolerance
    assert simple.buffer(1e-9).covers(erode(field, tolerance))
    kept = {tuple(p) for p in shapely.get_coordinates(field)}
    assert all(tuple(p) in kept for p in shapely.get_coordinates(simple))


@settings(deadline=None, max_examples=8)
@given(st.integers(0, 2**32 - 1), st.floats(0.02, 0.2))
def test_simplified_zone_lies_round_the_real_one(seed, tolerance):
    zone = _track(3000, seed)  # any dense polygon
    simple = simplify_outside(zone, tolerance)
    assert vertex_count(simple) < vertex_count(zone)
    assert simple.covers(zone)
    assert zone.buffer(2.0 * tolerance).covers(simple)


def test_dense_field_is_planned_on_a_simplified_copy_and_judged_on_the_real_one():
    field = _track(3 * DENSE_VERTICES, seed=4)
    plan = sprayplan.plan(field, radius=2.5)
    assert any("simplified" in note and "inside the field" in note for note in plan.notes)
    assert plan.field.polygon.equals(Field.from_local(field).polygon)  # the real field, judged
    figures = evaluate(plan)  # on the real field
    assert figures.excursion_outside_eroded_m <= 1e-6
    assert figures.coverage_reachable >= 0.995
    assert erode(field, 2.5).buffer(1e-6).covers(LineString(plan.waypoints))


def test_dense_convex_track_is_simplified_too_and_its_mission_flies_as_planned():
    """A smooth track whose cleaned boundary is convex: planned on a simplified copy, so
    its headland ring is not a waypoint per fix, and the ArduCopter model flies it in about
    the planned time (with a waypoint per fix it slowed at every one, taking twice as long)."""
    from sprayplan.evaluate.flown import flown_figures

    field = Field.from_local(_track(6 * DENSE_VERTICES, seed=2, noise=1e-5))
    assert field.is_convex and len(field.vertices) > DENSE_VERTICES
    plan = sprayplan.plan(field, radius=2.5)
    assert any("simplified" in note for note in plan.notes)
    assert len(plan.waypoints) < len(field.vertices) / 4
    figures = evaluate(plan)
    assert figures.coverage_reachable >= 0.995 and figures.excursion_outside_eroded_m <= 1e-6
    assert erode(field.polygon, 2.5).buffer(1e-6).covers(LineString(plan.waypoints))
    flown = flown_figures(plan)
    assert flown.flight_time_s <= 1.1 * figures.flight_time_s


@pytest.mark.parametrize(("shape", "faster"), [("circle", 0.75), ("wavy", 0.9)])
def test_a_round_field_is_simplified_within_a_thousandth_of_its_area_and_flown_faster(shape, faster):
    """A circle as GIS software draws one (256 vertices) and a smooth non-convex field (455
    once cleaned): ArduCopter crawls a ring of half-metre legs, so they are planned on a
    copy that loses at most ROUND_LOSS of the area, and the model flies that plan in at
    most ``faster`` of the time (0.70 and 0.81 when written)."""
    from sprayplan.api import ROUND_LOSS, ROUND_VERTICES
    from sprayplan.evaluate.flown import flown_figures

    polygon = shapely.Point(0.0, 0.0).buffer(20.0, quad_segs=64) if shape == "circle" else _wavy(500, seed=3)
    assert ROUND_VERTICES < vertex_count(polygon) <= DENSE_VERTICES
    exact = sprayplan.plan(polygon, radius=2.5, speed=4.0, simplify=0)
    plan = sprayplan.plan(polygon, radius=2.5, speed=4.0)
    (note,) = [note for note in plan.notes if "simplified" in note]
    within = float(note.split("within ")[1].split(" m")[0])  # two significant digits
    assert within <= float(f"{ROUND_LOSS * polygon.area / polygon.length:.2g}")
    figures, exact_figures = evaluate(plan), evaluate(exact)
    assert figures.excursion_outside_eroded_m <= 1e-6 and figures.off_target_area_m2 <= 1e-6
    assert figures.coverage_reachable >= exact_figures.coverage_reachable - ROUND_LOSS
    assert flown_figures(plan).flight_time_s <= faster * flown_figures(exact).flight_time_s


def test_sparse_fields_are_not_simplified():
    plan = sprayplan.plan(box(0, 0, 40, 30), radius=2.5)
    assert not any("simplified" in note for note in plan.notes)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), "much"])
def test_bad_simplify_tolerance_is_refused(bad):
    with pytest.raises(InputError, match="simplify tolerance"):
        sprayplan.plan(_track(3 * DENSE_VERTICES, seed=1), radius=2.5, simplify=bad)
