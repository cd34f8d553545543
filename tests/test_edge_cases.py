"""Geometry edge cases, each with its outcome: repeated, collinear and reversed vertices,
closed and open rings, tiny and huge fields, radii at the inradius, slivers, the
antimeridian and the poles."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pymavlink import mavwp
from shapely.geometry import box

import sprayplan
from sprayplan.core.field import Field
from sprayplan.errors import FieldError, FootprintTooLargeError, InputError
from sprayplan.evaluate import evaluate
from sprayplan.geometry.geodesy import GeodeticPoint
from sprayplan.io import read_field
from sprayplan.io.export import export
from sprayplan.io.geojson import field_to_geojson
from sprayplan.vehicle.autopilot import mission_path
from sprayplan.vehicle.mission import MissionOptions, mission_holds

SQUARE = [(0.0, 0.0), (30.0, 0.0), (30.0, 20.0), (0.0, 20.0)]


def _figures(polygon, radius=2.0, **kwargs):
    plan = sprayplan.plan(polygon, radius=radius, **kwargs)
    figures = evaluate(plan)
    assert figures.excursion_outside_eroded_m <= 1e-3
    return plan, figures


@pytest.mark.parametrize(
    "ring",
    [
        SQUARE[:2] + [SQUARE[1]] + SQUARE[2:],  # a repeated vertex
        [SQUARE[0], (15.0, 0.0), *SQUARE[1:]],  # a vertex on an edge
        [SQUARE[0], (15.0, 1e-4), *SQUARE[1:]],  # an outward bump of 0.1 mm stays a vertex
        SQUARE[::-1],  # clockwise
        [*SQUARE, SQUARE[0]],  # closed
    ],
)
def test_sloppy_rings_plan_like_the_clean_one(ring):
    _, clean = _figures(SQUARE)
    field = Field.from_local(ring)
    assert field.polygon.area == pytest.approx(600.0, abs=0.01)
    _, figures = _figures(ring)
    assert figures.coverage_reachable >= 0.9999
    assert figures.path_length_m == pytest.approx(clean.path_length_m, rel=0.02)


def test_an_inward_dent_below_a_millimetre_is_smoothed_and_a_deeper_one_is_not():
    shallow = Field.from_local([SQUARE[0], (15.0, 5e-4), *SQUARE[1:]])
    deep = Field.from_local([SQUARE[0], (15.0, 0.5), *SQUARE[1:]])
    assert shallow.is_convex and len(shallow.vertices) == 4
    assert not deep.is_convex


def test_a_half_metre_field_is_refused_and_a_one_metre_one_plans():
    with pytest.raises(FieldError, match="too small"):
        Field.from_local([(0, 0), (0.5, 0), (0.5, 0.5), (0, 0.5)])
    plan, figures = _figures([(0, 0), (1, 0), (1, 1), (0, 1)], radius=0.3)
    assert not plan.hover and figures.coverage_reachable >= 0.999


def _commanded(plan) -> np.ndarray:
    """The points the plan's mission commands (held corners after a stop short of them)."""
    holds = mission_holds(plan, MissionOptions())
    return mission_path(plan.waypoints, plan.spray, plan.altitudes, plan.speed, holds).points


def test_a_ten_kilometre_field_plans_and_its_mission_is_centimetre_exact(tmp_path):
    field = Field.from_local(box(0, 0, 10_000, 10_000), GeodeticPoint(19.4, -99.1))
    plan, figures = _figures(field, radius=25.0)
    assert figures.coverage_reachable >= 0.9999
    loader = mavwp.MAVWPLoader()
    loader.load(str(export(plan, tmp_path / "big.waypoints")))
    navs = [loader.wp(i) for i in range(loader.count()) if loader.wp(i).command == 16]
    back = field.to_local(np.array([[w.x, w.y] for w in navs]))
    # 8 decimals of a degree is 1.1 mm; the tangent plane adds nothing measurable at 7 km
    assert max(np.min(np.hypot(*(_commanded(plan) - b).T)) for b in back) < 0.01


def test_radius_just_below_the_inradius_plans_and_just_above_is_refused():
    square = [(0, 0), (10, 0), (10, 10), (0, 10)]
    plan, figures = _figures(square, radius=5.0 - 1e-6, allow_hover=False)
    assert not plan.hover and figures.coverage_reachable >= 0.9999
    with pytest.raises(FootprintTooLargeError, match=r"5\.000001 m does not fit.*5\.000000 m"):
        sprayplan.plan(square, radius=5.0 + 1e-6, allow_hover=False)
    hover = sprayplan.plan(square, radius=5.0 + 1e-6)
    assert hover.hover and np.allclose(hover.waypoints[1], (5.0, 5.0), atol=1e-3)


def test_a_sliver_triangle_is_swept_along_its_length():
    plan, figures = _figures([(0, 0), (100, 0), (50, 0.5)], radius=0.1)
    assert not plan.hover and figures.coverage_reachable >= 0.999


def _square_latlon(lat0: float, lon0: float, metres: float) -> np.ndarray:
    dlat = metres / 111_320.0
    dlon = metres / (111_320.0 * np.cos(np.radians(lat0)))
    return np.array([[lat0, lon0], [lat0, lon0 + dlon], [lat0 + dlat, lon0 + dlon], [lat0 + dlat, lon0]])


@pytest.mark.parametrize(
    "name,latlon",
    [
        ("antimeridian", _square_latlon(-17.0, 179.9998, 40.0)),
        ("north pole", _square_latlon(89.999, 10.0, 30.0)),
        ("south pole", _square_latlon(-89.9993, -60.0, 30.0)),
    ],
)
def test_fields_across_the_antimeridian_and_near_the_poles(tmp_path, name, latlon):
    latlon[:, 1] = (latlon[:, 1] + 180.0) % 360.0 - 180.0  # written as a GIS would, in [-180, 180)
    path = tmp_path / f"{name}.geojson"
    path.write_text(json.dumps(field_to_geojson(latlon)))
    field = read_field(path)
    # sides along meridians keep their length; the parallels shrink with cos(latitude)
    size = 40.0 if name == "antimeridian" else 30.0
    lat0, lat1 = latlon[0, 0], latlon[2, 0]
    shrink = np.cos(np.radians(lat1)) / np.cos(np.radians(lat0))
    ring = np.asarray(field.polygon.exterior.coords)
    sides = np.sort(np.hypot(*np.diff(ring, axis=0).T))
    np.testing.assert_allclose(sides, np.sort([size, size, size, size * shrink]), rtol=0.01)
    plan, figures = _figures(field, radius=2.0)
    assert figures.coverage_reachable >= 0.9999
    loader = mavwp.MAVWPLoader()
    loader.load(str(export(plan, tmp_path / f"{name}.waypoints")))
    points = np.array([[loader.wp(i).x, loader.wp(i).y] for i in range(loader.count())])
    assert np.all(np.abs(points[:, 0]) <= 90.0) and np.all(np.abs(points[:, 1]) <= 180.0)
    navs = [k for k in range(1, loader.count()) if loader.wp(k).command == 16]
    back = field.to_local(points[navs])
    assert max(np.min(np.hypot(*(_commanded(plan) - b).T)) for b in back) < 0.01


def test_a_geojson_with_several_field_polygons_is_refused(tmp_path):
    feature = field_to_geojson(_square_latlon(19.4, -99.1, 30.0))
    path = tmp_path / "two.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature, feature]}))
    with pytest.raises(InputError, match="2 field polygons.*one per file"):
        read_field(path)


@pytest.mark.parametrize(
    ("method", "options", "named"),
    [
        ("spray", {"arc_tolerence": 0.1}, "arc_tolerence"),  # a misspelt option
        ("paper", {"arc_tolerance": 0.1}, "arc_tolerance"),  # another planner's option
        ("torres", {"choset_angle": 0.0}, "choset_angle"),
    ],
)
def test_a_planner_refuses_options_it_does_not_take(method, options, named):
    field = [(0, 0), (40, 0), (40, 30), (0, 30)]
    with pytest.raises(InputError, match=f"the {method} planner takes no option {named}"):
        sprayplan.plan(field, radius=2.5, method=method, **options)
    assert sprayplan.plan(field, radius=2.5, arc_tolerance=0.2).method == "spray"  # a real one is taken
