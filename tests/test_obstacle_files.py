"""Obstacles and no-spray zones in and out of files: GeoJSON roles, KML placemark names,
``--no-spray FILE``, exclusion geofences read back in pymavlink, a mission per piece."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from pymavlink import mavwp
from shapely.geometry import Polygon

import sprayplan
from sprayplan.cli import main
from sprayplan.core.field import Field
from sprayplan.errors import FieldError, InputError
from sprayplan.geometry.geodesy import GeodeticPoint, enu_to_geodetic
from sprayplan.io import read_field, read_zones
from sprayplan.io.export import export
from sprayplan.io.geojson import field_to_geojson, plan_to_geojson
from sprayplan.vehicle.mavlink import mavlink

ORIGIN = GeodeticPoint(19.467468, -99.193345)


def _latlon(xy) -> np.ndarray:
    xy = np.asarray(xy, float)
    lat, lon = enu_to_geodetic(xy[:, 0], xy[:, 1], ORIGIN)
    return np.column_stack([lat, lon])


def _square(x0, y0, x1, y1):
    return _latlon([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


FIELD = _square(-20, -10, 20, 10)
OBSTACLE = _square(-2, -2, 2, 2)
ZONE = _square(10, -10, 14, 10)


def _feature(latlon, **properties):
    feature = field_to_geojson(latlon)
    feature["properties"].update(properties)
    return feature


def _collection(*features):
    return {"type": "FeatureCollection", "features": list(features)}


def _kml(placemarks):
    body = "".join(
        f"<Placemark><name>{name}</name><Polygon><outerBoundaryIs><LinearRing><coordinates>"
        + " ".join(f"{lon},{lat},0" for lat, lon in np.vstack([ring, ring[:1]]))
        + "</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>"
        for name, ring in placemarks
    )
    return (
        f'<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document>{body}</Document></kml>'
    )


def test_geojson_roles_give_obstacles_and_no_spray_zones(tmp_path):
    path = tmp_path / "site.geojson"
    document = _collection(
        _feature(FIELD, name="plaza"), _feature(OBSTACLE, role="obstacle"), _feature(ZONE, role="no-spray")
    )
    path.write_text(json.dumps(document))
    field = read_field(path)
    assert field.name == "plaza"
    assert len(field.polygon.interiors) == 1
    assert field.polygon.area == pytest.approx(800 - 16, rel=1e-4)
    assert len(field.no_spray) == 1 and field.target.area == pytest.approx(800 - 16 - 80, rel=1e-4)


def test_unknown_role_is_named(tmp_path):
    path = tmp_path / "site.geojson"
    path.write_text(json.dumps(_collection(_feature(FIELD), _feature(OBSTACLE, role="tree"))))
    with pytest.raises(InputError, match="role 'tree'"):
        read_field(path)


def test_kml_placemark_names_mark_obstacles_and_zones(tmp_path):
    path = tmp_path / "site.kml"
    path.write_text(_kml([("plaza", FIELD), ("obstacle: fountain", OBSTACLE), ("No-spray lawn", ZONE)]))
    field = read_field(path)
    assert len(field.polygon.interiors) == 1 and len(field.no_spray) == 1
    assert len(read_zones(path)) == 3


def test_written_plan_reads_back_as_its_field(tmp_path):
    field = Field.from_geodetic(FIELD, ORIGIN, holes=[OBSTACLE], no_spray=[ZONE])
    plan = sprayplan.plan(field, radius=1.5)
    path = tmp_path / "plan.geojson"
    path.write_text(json.dumps(plan_to_geojson(plan)))
    again = read_field(path)
    # coordinates are written to 1e-8 degree (about 1 mm)
    assert again.polygon.area == pytest.approx(field.polygon.area, rel=2e-4)
    assert again.target.area == pytest.approx(field.target.area, rel=2e-4)
    assert len(again.polygon.interiors) == 1 and len(again.no_spray) == 1


ROAD = _square(-2, -15, 2, 15)  # an obstacle that cuts FIELD in two
EAST, WEST = _square(5, -5, 25, 5), _square(-25, -5, -5, 5)


def _parts(field: Field) -> list[float]:
    return sorted(part.area for part in field.parts)


@pytest.mark.parametrize("suffix", [".geojson", ".kml"])
def test_a_field_cut_in_two_reads_back_from_its_plan_file(tmp_path, suffix):
    field = Field.from_geodetic(FIELD, ORIGIN, holes=[ROAD])
    assert len(field.parts) == 2
    plan = sprayplan.plan(field, radius=1.5)
    again = read_field(export(plan, tmp_path / f"plan{suffix}"))
    # coordinates are written to 1e-8 degree (about 1 mm)
    np.testing.assert_allclose(_parts(again), _parts(field), rtol=2e-4)
    moved = shapely.MultiPolygon(
        [Polygon(field.to_local(again.to_geodetic(np.asarray(p.exterior.coords)))) for p in again.parts]
    )
    assert moved.symmetric_difference(field.polygon).area < 0.2  # 1 mm along 110 m of edges
    assert len(sprayplan.plan(again, radius=1.5).missions) == len(plan.missions) == 2


def _ring(latlon) -> list:
    """A closed GeoJSON ring (``[lon, lat]`` positions) of ``(lat, lon)`` rows."""
    return [[float(lon), float(lat)] for lat, lon in np.vstack([latlon, latlon[:1]])]


def test_a_multipolygon_feature_is_one_field_in_two_parts(tmp_path):
    geometry = {"type": "MultiPolygon", "coordinates": [[_ring(EAST)], [_ring(WEST)]]}
    path = tmp_path / "parcels.geojson"
    path.write_text(json.dumps({"type": "Feature", "properties": {"name": "parcels"}, "geometry": geometry}))
    field = read_field(path)
    assert field.name == "parcels"
    np.testing.assert_allclose(_parts(field), [200.0, 200.0], rtol=1e-4)
    plan = sprayplan.plan(field, radius=1.0)
    assert len(plan.missions) == 2
    homes = [
        [
            k
            for k, part in enumerate(field.parts)
            if part.buffer(1e-6).covers(shapely.multipoints(m.waypoints))
        ]
        for m in plan.missions
    ]
    assert sorted(homes) == [[0], [1]]  # a mission inside each part


def test_a_kml_placemark_of_two_polygons_is_one_field_in_two_parts(tmp_path):
    def polygon(latlon):
        closed = np.vstack([latlon, latlon[:1]])
        coordinates = " ".join(f"{lon},{lat},0" for lat, lon in closed)
        ring = f"<LinearRing><coordinates>{coordinates}</coordinates></LinearRing>"
        return f"<Polygon><outerBoundaryIs>{ring}</outerBoundaryIs></Polygon>"

    path = tmp_path / "parcels.kml"
    path.write_text(
        '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark>'
        f"<name>parcels</name><MultiGeometry>{polygon(EAST)}{polygon(WEST)}</MultiGeometry>"
        "</Placemark></Document></kml>"
    )
    np.testing.assert_allclose(_parts(read_field(path)), [200.0, 200.0], rtol=1e-4)
    assert len(read_zones(path)) == 2


def test_overlapping_parts_are_refused_by_name(tmp_path):
    geometry = {"type": "MultiPolygon", "coordinates": [[_ring(FIELD)], [_ring(EAST)]]}
    path = tmp_path / "overlap.geojson"
    path.write_text(json.dumps(geometry))
    with pytest.raises(FieldError, match="parts overlap"):
        read_field(path)


def test_fences_carry_the_obstacle_as_an_exclusion_polygon(tmp_path):
    field = Field.from_geodetic(FIELD, ORIGIN, holes=[OBSTACLE])
    plan = sprayplan.plan(field, radius=1.5)
    fence = mavwp.MissionItemProtocol_Fence()
    fence.load(str(export(plan, tmp_path / "m.fence")))
    items = [fence.item(i) for i in range(fence.count())]
    inclusion = [i for i in items if i.command == mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION]
    exclusion = [i for i in items if i.command == mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION]
    assert len(inclusion) == 4 and len(exclusion) == 4
    assert all(i.param1 == 4 for i in exclusion)
    got = Polygon([field.to_local(np.array([[i.x, i.y]]))[0] for i in exclusion])
    assert got.area == pytest.approx(16.0, rel=1e-3)  # 1e-8 degree (1 mm) coordinates
    document = json.loads(export(plan, tmp_path / "m.plan").read_text())
    kinds = sorted(p["inclusion"] for p in document["geoFence"]["polygons"])
    assert kinds == [False, True]


def test_cli_no_spray_file_and_a_mission_per_piece(tmp_path, capsys):
    site = tmp_path / "site.geojson"
    wall = _square(-1, -15, 1, 15)  # an obstacle right across the field: two pieces
    site.write_text(json.dumps(_collection(_feature(FIELD), _feature(wall, role="obstacle"))))
    zones = tmp_path / "zones.kml"
    zones.write_text(_kml([("lawn", ZONE)]))
    out = tmp_path / "m.waypoints"
    code = main(
        ["plan", str(site), "--radius", "1.5", "--no-spray", str(zones), "--mission", str(out)]
        + ["-o", str(tmp_path / "plan.geojson"), "--png", str(tmp_path / "plan.png")]
    )
    text, err = capsys.readouterr()
    assert code == 0, err
    assert "cannot be reached from the start" in text
    first, second = tmp_path / "m-1.waypoints", tmp_path / "m-2.waypoints"
    assert first.exists() and second.exists() and not out.exists()
    for path in (first, second):
        loader = mavwp.MAVWPLoader()
        assert loader.load(str(path)) > 3
    document = json.loads((tmp_path / "plan.geojson").read_text())
    missions = {f["properties"]["mission"] for f in document["features"] if f["properties"]["role"] == "path"}
    assert missions == {1, 2}
    assert sum(f["properties"]["role"] == "no-spray" for f in document["features"]) == 1
    assert document["features"][-3]["properties"]["role"] == "path"


def test_cli_bad_no_spray_file_is_a_clean_error(tmp_path, capsys):
    site = tmp_path / "site.geojson"
    site.write_text(json.dumps(field_to_geojson(FIELD)))
    code = main(["plan", str(site), "--radius", "1.5", "--no-spray", str(tmp_path / "none.kml")])
    _, err = capsys.readouterr()
    assert code == 2 and "no such file" in err and "Traceback" not in err


def test_a_mission_crossing_an_obstacle_is_never_written(tmp_path):
    from sprayplan.core.plan import Plan

    field = Field.from_geodetic(FIELD, ORIGIN, holes=[OBSTACLE])
    straight = Plan(np.array([(-15.0, 0.0), (15.0, 0.0)]), np.array([True]), field, 1.5, 5.0, 2.0, "hand")
    for suffix in (".waypoints", ".plan", ".fence", ".fen"):
        with pytest.raises(InputError, match="breach its geofence"):
            export(straight, tmp_path / f"m{suffix}")
    assert list(tmp_path.iterdir()) == []


def test_an_interrupted_run_leaves_no_mission_file(tmp_path, capsys, monkeypatch):
    import sprayplan.io.waypoints as waypoints

    site = tmp_path / "site.geojson"
    site.write_text(json.dumps(field_to_geojson(FIELD)))
    real = waypoints.write_items

    def interrupted(items, path):
        from sprayplan.io.atomic import atomic_path

        with atomic_path(path) as tmp:
            tmp.write_text("QGC WPL 110\n0\t1\t0\t16")  # half a mission, then Ctrl-C
            raise KeyboardInterrupt

    monkeypatch.setattr(waypoints, "write_items", interrupted)
    out = tmp_path / "m.waypoints"
    assert main(["plan", str(site), "--radius", "1.5", "--mission", str(out)]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["site.geojson"]
    monkeypatch.setattr(waypoints, "write_items", real)
    assert main(["plan", str(site), "--radius", "1.5", "--mission", str(out)]) == 0
    assert out.read_text().startswith("QGC WPL 110\n")
