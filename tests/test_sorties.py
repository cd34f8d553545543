"""Sorties: the route cut for tank and battery, resumed exactly where it stopped."""

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import LineString, MultiLineString, Polygon

import sprayplan
from sprayplan.geometry.coverage import spray_runs
from sprayplan.vehicle.sorties import Resources, transit_excursion

HECTARE = Polygon([(0, 0), (100, 0), (100, 100), (0, 100)])


def _sprayed_lines(plan):
    return [LineString(run) for run in spray_runs(plan.waypoints, plan.spray) if len(run) > 1]


def _check_partition(plan):
    """The sorties' spray legs are exactly the plan's: same total, and no stretch twice
    (beyond what the plan itself sprays twice)."""
    legs = _sprayed_lines(plan)
    original = shapely.union_all(legs)
    pieces = [line for s in plan.sorties for line in _sprayed_lines(s.plan)]
    total = sum(p.length for p in pieces)
    assert total == pytest.approx(sum(leg.length for leg in legs), rel=1e-9, abs=1e-6)
    overlap = sum(leg.length for leg in legs) - original.length
    assert total - shapely.union_all(pieces).length == pytest.approx(overlap, abs=1e-6)
    # every piece lies on the original legs (to float noise), so with equal totals they are the legs
    near = shapely.buffer(original, 1e-6)
    assert sum(shapely.difference(p, near).length for p in pieces) < 1e-6
    assert shapely.difference(original, shapely.buffer(MultiLineString(pieces), 1e-6)).length < 1e-6


def test_one_hectare_with_a_ten_litre_tank():
    resources = Resources(tank=10.0, battery=15.0, reserve=2.0, rate=20.0)
    plan = sprayplan.plan(HECTARE, radius=2.5, altitude=3.0, resources=resources)
    assert len(plan.sorties) >= 3  # 20 L/ha over 1 ha and the ring's overlap need three tanks
    _check_partition(plan)
    for sortie in plan.sorties:
        assert sortie.liquid <= 10.0 + 1e-9
        assert sortie.time <= 13 * 60 + 1e-6
        assert transit_excursion(sortie) <= 1e-6
    # every sortie but the first takes off at the refill point; every one but the last lands there
    refill = plan.start
    for k, sortie in enumerate(plan.sorties):
        if k:
            np.testing.assert_allclose(sortie.plan.waypoints[0], refill)
        if k < len(plan.sorties) - 1:
            np.testing.assert_allclose(sortie.plan.waypoints[-1], refill)
    # and each resumes where the previous one stopped
    for a, b in zip(plan.sorties[:-1], plan.sorties[1:], strict=True):
        assert a.route_to == pytest.approx(b.route_from)


def test_transits_go_round_an_obstacle():
    # refill in one corner; the pond in the middle lies across the way to most cut points
    field = Polygon(HECTARE.exterior.coords, [[(30, 30), (70, 30), (70, 70), (30, 70)]])
    resources = Resources(tank=4.0, battery=15.0, reserve=2.0, rate=20.0)
    plan = sprayplan.plan(field, radius=2.5, altitude=3.0, resources=resources)
    assert len(plan.sorties) >= 3
    _check_partition(plan)
    pond = Polygon([(30, 30), (70, 30), (70, 70), (30, 70)])
    for sortie in plan.sorties:
        assert sortie.liquid <= 4.0 + 1e-9
        assert transit_excursion(sortie) <= 1e-3
        assert LineString(sortie.plan.waypoints).distance(pond) >= 2.5 - 1e-3


def test_a_field_that_fits_one_tank_is_one_sortie():
    field = Polygon([(0, 0), (30, 0), (30, 20), (0, 20)])
    plan = sprayplan.plan(field, radius=2.0, resources=Resources(tank=20.0, rate=20.0, battery=20.0))
    assert len(plan.sorties) == 1
    np.testing.assert_allclose(plan.sorties[0].plan.waypoints, plan.waypoints)


def test_battery_alone_limits_sorties():
    plan = sprayplan.plan(HECTARE, radius=2.5, resources=Resources(battery=6.0, reserve=1.0))
    assert len(plan.sorties) >= 4
    assert all(s.time <= 5 * 60 + 1e-6 for s in plan.sorties)
    _check_partition(plan)


def test_fixed_flow_counts_pump_time():
    plan = sprayplan.plan(HECTARE, radius=2.5, resources=Resources(tank=8.0, flow=1.5, battery=30.0))
    for sortie in plan.sorties:
        assert sortie.liquid <= 8.0 + 1e-9
    assert sum(s.liquid for s in plan.sorties) > 8.0


def test_refill_point_elsewhere_inside_the_field():
    plan = sprayplan.plan(HECTARE, radius=2.5, resources=Resources(tank=10.0, rate=20.0), refill=(50, 50))
    for sortie in plan.sorties[1:]:
        np.testing.assert_allclose(sortie.plan.waypoints[0], (50, 50))
    with pytest.raises(sprayplan.InputError, match="outside the field"):
        sprayplan.plan(HECTARE, radius=2.5, resources=Resources(tank=10.0, rate=20.0), refill=(150, 50))


def test_resources_are_checked():
    with pytest.raises(sprayplan.InputError, match="exactly one"):
        Resources(tank=10.0)
    with pytest.raises(sprayplan.InputError, match="reserve"):
        Resources(battery=2.0, reserve=2.0)
    with pytest.raises(sprayplan.InputError, match="positive"):
        Resources(tank=-1.0, rate=10.0)


def test_a_tank_too_small_to_reach_the_route_is_refused():
    with pytest.raises(sprayplan.InputError, match="cannot even reach"):
        sprayplan.plan(HECTARE, radius=2.5, resources=Resources(battery=2.05, reserve=2.0), refill=(2.6, 2.6))


@given(st.floats(1.0, 6.0), st.floats(3.0, 20.0), st.floats(50.0, 300.0), st.floats(20.0, 80.0))
def test_property_partition_and_limits(tank, battery, rate, size):
    resources = Resources(tank=tank, battery=battery, reserve=1.0, rate=rate)
    field = Polygon([(0, 0), (size, 0), (size, 0.6 * size), (0, 0.6 * size)])
    plan = sprayplan.plan(field, radius=3.0, resources=resources)
    _check_partition(plan)
    for sortie in plan.sorties:
        assert sortie.liquid <= tank + 1e-9 and sortie.time <= (battery - 1.0) * 60 + 1e-6
        assert transit_excursion(sortie) <= 1e-6


def test_cli_writes_one_mission_per_sortie(tmp_path, capsys):
    import json

    from sprayplan.cli import main
    from sprayplan.experiments.demo import hectare_latlon
    from sprayplan.io.geojson import field_to_geojson

    field = tmp_path / "hectare.geojson"
    field.write_text(json.dumps(field_to_geojson(hectare_latlon())))
    out = tmp_path / "h.waypoints"
    code = main(
        [
            "plan",
            str(field),
            "--radius",
            "2.5",
            "--tank",
            "10",
            "--rate",
            "20",
            "--battery",
            "15",
            "--mission",
            str(out),
            "--png",
            str(tmp_path / "s.png"),
        ]
    )
    text = capsys.readouterr().out
    assert code == 0
    written = sorted(p.name for p in tmp_path.glob("h-*.waypoints"))
    assert written == [f"h-{k}.waypoints" for k in range(1, len(written) + 1)] and len(written) >= 3
    assert "sortie  liquid (L)" in text
    assert (tmp_path / "s.png").stat().st_size > 1000
