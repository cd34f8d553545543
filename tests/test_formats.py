import json

import numpy as np
import pytest
from shapely.geometry import Polygon

import sprayplan
from sprayplan.errors import InputError
from sprayplan.evaluate import evaluate
from sprayplan.experiments.demo import court_latlon
from sprayplan.io import read_field, read_field_shape
from sprayplan.io.drops import read_drops
from sprayplan.io.geojson import field_to_geojson, plan_to_geojson, write_plan

LATLON = court_latlon()


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("wrap", ["polygon", "feature", "collection"])
def test_geojson_polygon_feature_and_collection(tmp_path, wrap):
    feature = field_to_geojson(LATLON, "court")
    document = {
        "polygon": feature["geometry"],
        "feature": feature,
        "collection": {"type": "FeatureCollection", "features": [feature]},
    }[wrap]
    shape = read_field_shape(_write(tmp_path, "f.geojson", json.dumps(document)))
    np.testing.assert_allclose(shape.exterior[:-1], LATLON, atol=1e-8)
    field = read_field(tmp_path / "f.geojson")
    # 8 decimals of a degree are about 1 mm, so the area agrees to ~1e-4
    assert field.polygon.area == pytest.approx(28 * 15, rel=1e-4)


def test_geojson_with_swapped_coordinates_names_position(tmp_path):
    feature = field_to_geojson(LATLON[:, ::-1])  # lat,lon written where lon,lat belongs
    path = _write(tmp_path, "swap.geojson", json.dumps(feature))
    with pytest.raises(InputError, match=r"swap.geojson: ring 0, position 0.*latitude -99.*swapped"):
        read_field(path)


def test_geojson_with_two_polygons_is_refused(tmp_path):
    feature = field_to_geojson(LATLON)
    path = _write(
        tmp_path, "two.geojson", json.dumps({"type": "FeatureCollection", "features": [feature, feature]})
    )
    with pytest.raises(InputError, match="2 field polygons"):
        read_field(path)


def test_geojson_hole_is_an_obstacle(tmp_path):
    feature = field_to_geojson(LATLON)
    ring = feature["geometry"]["coordinates"][0]
    centre = np.mean(np.array(ring[:-1]), axis=0)
    hole = [(centre + d).tolist() for d in np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * 2e-5]
    feature["geometry"]["coordinates"].append(hole)
    field = read_field(_write(tmp_path, "hole.geojson", json.dumps(feature)))
    assert len(field.polygon.interiors) == 1
    outer = read_field(_write(tmp_path, "plain.geojson", json.dumps(field_to_geojson(LATLON))))
    assert outer.polygon.area - field.polygon.area == pytest.approx(Polygon(field.polygon.interiors[0]).area)


def test_invalid_json_names_line(tmp_path):
    with pytest.raises(InputError, match="invalid JSON at line 2"):
        read_field(_write(tmp_path, "bad.geojson", '{"type":\n ]'))


def test_csv_lat_lon_with_and_without_header(tmp_path):
    body = "\n".join(f"{lat:.9f},{lon:.9f}" for lat, lon in LATLON)
    plain = read_field_shape(_write(tmp_path, "a.csv", body))
    headed = read_field_shape(_write(tmp_path, "b.csv", "# court\nlat,lon\n" + body))
    lon_first = "\n".join(f"{lon:.9f},{lat:.9f}" for lat, lon in LATLON)
    swapped_header = read_field_shape(_write(tmp_path, "c.csv", "longitude,latitude\n" + lon_first))
    for shape in (plain, headed, swapped_header):
        np.testing.assert_allclose(shape.exterior, LATLON, atol=1e-9)


def test_csv_errors_name_file_and_line(tmp_path):
    rows = [f"{lat:.7f},{lon:.7f}" for lat, lon in LATLON]
    rows[2] = f"{LATLON[2, 1]:.7f},{LATLON[2, 0]:.7f}"
    with pytest.raises(InputError, match=r"s.csv:3: latitude -99.* swapped"):
        read_field(_write(tmp_path, "s.csv", "\n".join(rows)))
    rows[2] = "19.4,abc"
    with pytest.raises(InputError, match=r"n.csv:3: 'abc' is not a number"):
        read_field(_write(tmp_path, "n.csv", "\n".join(rows)))


def test_unknown_suffix_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="unknown field file type"):
        read_field(tmp_path / "x.dwg")
    with pytest.raises(InputError, match="no such file"):
        read_field(tmp_path / "x.geojson")
    with pytest.raises(InputError, match="no such file"):
        read_field(tmp_path / "x.shp")


def test_plan_geojson_reads_back_within_a_millimetre(tmp_path):
    field = sprayplan.Field.from_geodetic(LATLON)
    plan = sprayplan.plan(field, radius=2.0)
    figures = evaluate(plan)
    path = write_plan(plan, tmp_path / "plan.geojson", figures)
    document = json.loads(path.read_text())
    line = next(f for f in document["features"] if f["properties"]["role"] == "path")
    lonlat = np.array(line["geometry"]["coordinates"])
    back = field.to_local(lonlat[:, ::-1])
    np.testing.assert_allclose(back, plan.waypoints, atol=1e-3)
    assert line["properties"]["spray"] == plan.spray.tolist()
    assert line["properties"]["figures"]["coverage_reachable"] == figures.coverage_reachable
    roles = [f["properties"]["role"] for f in plan_to_geojson(plan)["features"]]
    assert roles == ["field", "eroded field", "path", "start", "end"]


def test_drops_csv(tmp_path):
    drops = read_drops(_write(tmp_path, "d.csv", "z,x,y\n1.0,0.1,0.2\n2.0,0.3,0.4\n"))
    np.testing.assert_array_equal(drops, [[0.1, 0.2, 1.0], [0.3, 0.4, 2.0]])
    with pytest.raises(InputError, match="d2.csv:2: expected 3 columns"):
        read_drops(_write(tmp_path, "d2.csv", "0,0,1\n0,1\n"))
