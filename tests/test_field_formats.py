"""Field input from KML, Mission Planner .poly and QGroundControl .plan files."""

import json

import numpy as np
import pytest

import sprayplan
from sprayplan.errors import InputError
from sprayplan.experiments.demo import court_field, court_latlon
from sprayplan.io import read_field, read_field_shape
from sprayplan.io.export import export

LATLON = court_latlon()


def _kml(rings):
    def coords(ring):
        return " ".join(f"{lon:.9f},{lat:.9f},0" for lat, lon in np.vstack([ring, ring[:1]]))

    inner = "".join(
        f"<innerBoundaryIs><LinearRing><coordinates>{coords(h)}</coordinates></LinearRing></innerBoundaryIs>"
        for h in rings[1:]
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document>
<Placemark><name>a point</name><Point><coordinates>-99.19,19.46,0</coordinates></Point></Placemark>
<Placemark><name>court</name><Polygon><outerBoundaryIs><LinearRing>
<coordinates>
{coords(rings[0])}
</coordinates></LinearRing></outerBoundaryIs>{inner}</Polygon></Placemark>
</Document></kml>
"""


def test_kml_first_polygon_of_first_placemark_with_one(tmp_path):
    path = tmp_path / "court.kml"
    path.write_text(_kml([LATLON]))
    shape = read_field_shape(path)
    assert shape.name == "court"
    np.testing.assert_allclose(shape.exterior[:-1], LATLON, atol=1e-9)
    assert read_field(path).polygon.area == pytest.approx(420, rel=1e-5)


def test_kml_inner_rings_are_kept(tmp_path):
    centre = LATLON.mean(axis=0)
    hole = centre + np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * 2e-5
    path = tmp_path / "hole.kml"
    path.write_text(_kml([LATLON, hole]))
    assert len(read_field_shape(path).holes) == 1
    field = read_field(path)
    assert len(field.polygon.interiors) == 1
    assert field.polygon.area == pytest.approx(420 - 4.0 * 2e-5 * 111e3 * 2e-5 * 105e3, rel=0.02)


def test_kml_swapped_coordinates_name_the_line(tmp_path):
    path = tmp_path / "swap.kml"
    path.write_text(_kml([LATLON[:, ::-1]]))
    with pytest.raises(InputError, match=r"swap.kml:6 .*latitude -99.* swapped"):
        read_field(path)


def test_poly_with_comments_and_optional_closing_point(tmp_path):
    body = "\n".join(f"{lat:.9f} {lon:.9f}" for lat, lon in LATLON)
    open_ring = tmp_path / "a.poly"
    open_ring.write_text("#saved by Mission Planner\n" + body + "\n")
    closed = tmp_path / "b.poly"
    closed.write_text(body + f"\n{LATLON[0, 0]:.9f} {LATLON[0, 1]:.9f}\n")
    for path in (open_ring, closed):
        assert read_field(path).polygon.area == pytest.approx(420, rel=1e-5)
    bad = tmp_path / "c.poly"
    bad.write_text(
        body.replace(f"{LATLON[2, 0]:.9f} {LATLON[2, 1]:.9f}", f"{LATLON[2, 1]:.9f} {LATLON[2, 0]:.9f}")
    )
    with pytest.raises(InputError, match=r"c.poly:3: latitude .* swapped"):
        read_field(bad)


def test_plan_inclusion_fence_is_the_field(tmp_path):
    plan = sprayplan.plan(court_field(), radius=2.0)
    path = export(plan, tmp_path / "court.plan")
    field = read_field(path)
    assert field.polygon.area == pytest.approx(420, rel=1e-5)


def test_plan_inclusion_fences_are_the_parts_of_one_field(tmp_path):
    document = json.loads(
        export(sprayplan.plan(court_field(), radius=2.0), tmp_path / "court.plan").read_text()
    )
    inclusion = next(p for p in document["geoFence"]["polygons"] if p["inclusion"])
    beside = dict(inclusion, polygon=[[lat, lon + 5e-4] for lat, lon in inclusion["polygon"]])  # 52 m east
    document["geoFence"]["polygons"].append(beside)
    path = tmp_path / "two.plan"
    path.write_text(json.dumps(document))
    field = read_field(path)
    assert [part.area for part in field.parts] == pytest.approx([420, 420], rel=1e-4)


def test_plan_survey_polygon_when_there_is_no_fence(tmp_path):
    document = {
        "fileType": "Plan",
        "version": 1,
        "geoFence": {"version": 2, "circles": [], "polygons": []},
        "mission": {
            "items": [{"type": "ComplexItem", "complexItemType": "survey", "polygon": LATLON.tolist()}]
        },
    }
    path = tmp_path / "survey.plan"
    path.write_text(json.dumps(document))
    assert read_field(path).polygon.area == pytest.approx(420, rel=1e-5)
    document["mission"]["items"] = []
    path.write_text(json.dumps(document))
    with pytest.raises(InputError, match="no inclusion geofence polygon and no survey polygon"):
        read_field(path)
