"""The property run: random fields planned by every planner, each plan held to what its
method guarantees. CI runs ``SPRAYPLAN_PROPERTY_RUNS`` (default 25) fields per planner; the
full run is ten thousand:

    SPRAYPLAN_PROPERTY_RUNS=10000 python -m pytest -m slow -q tests/test_property_run.py
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.experiments.fields import star_with_holes

from .conftest import fields_and_radii

RUNS = int(os.environ.get("SPRAYPLAN_PROPERTY_RUNS", "25"))
RUN = settings(max_examples=RUNS, deadline=None, database=None, suppress_health_check=list(HealthCheck))
SAFE_EXCURSION_M = 1e-3


def _finite(plan, figures) -> None:
    assert np.all(np.isfinite(plan.waypoints)) and np.all(np.isfinite(plan.altitudes))
    assert all(math.isfinite(v) for k, v in figures.as_dict().items() if k != "dose")
    assert len(plan.spray) == len(plan.waypoints) - 1


def _safe(plan, figures, radius: float, coverage: float) -> None:
    """Never outside the eroded field, no spray off the field, the reachable region wet."""
    assert figures.excursion_outside_field_m <= SAFE_EXCURSION_M
    assert figures.excursion_outside_eroded_m <= SAFE_EXCURSION_M
    assert figures.off_target_area_m2 <= 1e-3 * radius * radius
    assert figures.coverage_reachable >= coverage


@pytest.mark.slow
@pytest.mark.parametrize("method", ["spray", "paper", "pieces"])
@RUN
@given(fields_and_radii(max_lines=60))
def test_safe_planners_on_convex_fields(method, case):
    polygon, radius = case
    note(f"exact field: {shapely.to_wkt(polygon, rounding_precision=-1)}, radius {radius!r}")
    plan = sprayplan.plan(polygon, radius=radius, method=method)
    figures = evaluate(plan)
    _finite(plan, figures)
    _safe(plan, figures, radius, coverage=0.999)


@pytest.mark.slow
@RUN
@given(fields_and_radii(max_lines=60))
def test_torres_covers_everything_and_overshoots_at_most_one_radius(case):
    polygon, radius = case
    note(f"exact field: {shapely.to_wkt(polygon, rounding_precision=-1)}, radius {radius!r}")
    plan = sprayplan.plan(polygon, radius=radius, method="torres")
    figures = evaluate(plan)
    _finite(plan, figures)
    # its lines run on until the footprint's strip has left the field: at most r beyond it
    assert figures.excursion_outside_field_m <= radius * (1.0 + 1e-6)
    assert figures.coverage_field >= 0.999


@pytest.mark.slow
@RUN
@given(fields_and_radii(max_lines=60))
def test_choset_turns_within_two_radii_of_the_field(case):
    polygon, radius = case
    note(f"exact field: {shapely.to_wkt(polygon, rounding_precision=-1)}, radius {radius!r}")
    plan = sprayplan.plan(polygon, radius=radius, method="choset")
    figures = evaluate(plan)
    _finite(plan, figures)
    # a lawnmower step runs at the level of the longer neighbour line, 2 r across at most
    assert figures.excursion_outside_field_m <= 2.0 * radius * (1.0 + 1e-6)
    # no coverage bound: at a fixed spacing of 2 r a lawnmower leaves strips of a sliver dry
    # (0.73 of the reachable region on one thin triangle of the full run)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["spray", "pieces"])
@RUN
@given(st.integers(0, 2**32 - 1), st.integers(5, 14), st.floats(0.8, 3.0))
def test_safe_planners_on_fields_with_obstacles(method, seed, vertices, radius):
    polygon = star_with_holes(np.random.default_rng(seed), vertices=vertices, radius=25.0)
    plan = sprayplan.plan(polygon, radius=radius, method=method)
    figures = evaluate(plan)
    for mission in plan.missions:
        _finite(mission, figures)
    # lines cut by S's dents and grown obstacles are flown on every side of the cut, so the
    # bound is the non-convex tests' own (cut back to one stretch, a field got 0.982)
    _safe(plan, figures, radius, coverage=0.995)
