"""Shared fixtures and hypothesis strategies."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import MultiPoint, Polygon

import sprayplan.vehicle.mavlink  # noqa: F401  (selects MAVLink 2 before any test imports pymavlink)
from sprayplan.core.field import MIN_FIELD_AREA_M2

# "dev" (the default) draws 40 new cases per test on every run; "ci" (.ci/run) the same 40
# every time, so that CI's verdict is the code's and not the draw's (new cases are the other
# profiles' job); "thorough" and "deep" (HYPOTHESIS_PROFILE=...) search longer
for name, examples, fixed in (
    ("dev", 40, False),
    ("ci", 40, True),
    ("thorough", 400, False),
    ("deep", 4000, False),
):
    settings.register_profile(
        name,
        max_examples=examples,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow],
        **({"derandomize": True, "database": None} if fixed else {}),
    )
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@st.composite
def convex_polygons(
    draw, min_vertices: int = 3, max_vertices: int = 30, min_size: float = 5.0, max_size: float = 500.0
) -> Polygon:
    """Random convex polygons: hulls of points around an ellipse, rotated and scaled so
    that their largest extent is ``min_size``..``max_size`` metres."""
    n = draw(st.integers(min_vertices, max_vertices))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, n))
    aspect = draw(st.floats(0.15, 1.0))
    radii = rng.uniform(0.6, 1.0, n)
    pts = np.column_stack([radii * np.cos(angles), aspect * radii * np.sin(angles)])
    hull = MultiPoint(pts).convex_hull
    if not isinstance(hull, Polygon) or len(hull.exterior.coords) < 4:
        hull = MultiPoint([(1, 0), (-0.5, 0.8), (-0.5, -0.8)]).convex_hull
    theta = draw(st.floats(0.0, 2.0 * math.pi))
    hull = affinity.rotate(hull, theta, origin=(0, 0), use_radians=True)
    size = draw(st.floats(min_size, max_size))
    minx, miny, maxx, maxy = hull.bounds
    scale = size / max(maxx - minx, maxy - miny)
    offset = draw(st.tuples(st.floats(-1000, 1000), st.floats(-1000, 1000)))
    hull = affinity.scale(hull, scale, scale, origin=(0, 0))
    return affinity.translate(hull, *offset)


def inradius(polygon: Polygon) -> float:
    return shapely.maximum_inscribed_circle(polygon, tolerance=1e-6 * math.sqrt(polygon.area)).length


@st.composite
def fields_and_radii(draw, max_lines: float | None = None, **kwargs) -> tuple[Polygon, float]:
    """A convex polygon and a footprint radius from 0.5 m up to 98 % of its inradius
    (optionally no smaller than the size / ``max_lines``, to bound the line count; on a sliver
    whose inradius is below that, from half to 98 % of the inradius)."""
    polygon = draw(convex_polygons(**kwargs))
    assume(polygon.area >= 2.0 * MIN_FIELD_AREA_M2)  # smaller ones are refused, as they should be
    r_max = 0.98 * inradius(polygon)
    r_min = 0.5
    if max_lines is not None:
        minx, miny, maxx, maxy = polygon.bounds
        r_min = max(r_min, max(maxx - minx, maxy - miny) / (2 * max_lines))
        assume(r_max > r_min / 4)  # slivers thinner than that would need too many lines
    if r_max <= r_min:  # a sliver (or a tiny field): the footprint follows its inradius
        r_min = 0.5 * r_max
    u = draw(st.floats(0.0, 1.0))
    return polygon, r_min + u * (r_max - r_min)


@pytest.fixture
def rectangle() -> Polygon:
    return Polygon([(0, 0), (40, 0), (40, 25), (0, 25)])
