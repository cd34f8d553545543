"""Farm files in: Shapefile (and zipped), GeoPackage, FlatGeobuf and GeoJSON collections
written by GDAL itself (pyogrio), in projected CRSs; ISOXML task data written by hand;
buffer zones; hostile and broken files refused cleanly."""

from __future__ import annotations

import math
import zipfile

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from pyogrio import raw
from pyproj import Transformer

from sprayplan.cli import main
from sprayplan.errors import InputError
from sprayplan.io import read_field
from sprayplan.io.farm import parse_buffers, read_farm, to_field

UTM33 = "EPSG:32633"  # 15 deg E: central Europe in metres


def _utm(lon: float = 15.0, lat: float = 48.0, crs: str = UTM33) -> tuple[float, float]:
    return Transformer.from_crs("EPSG:4326", crs, always_xy=True).transform(lon, lat)


def _write(path, geometries, columns: dict, crs: str | None = UTM33, driver=None, layer=None, **kw):
    raw.write(
        str(path),
        np.array([shapely.to_wkb(g) for g in geometries], dtype=object),
        [np.array(v, dtype=object if isinstance(v[0], str) else float) for v in columns.values()],
        list(columns),
        crs=crs,
        driver=driver,
        layer=layer,
        geometry_type="Polygon",
        **kw,
    )
    return path


def _farm(x0: float, y0: float):
    """Two fields (one with a hole) and a pond on the first one's edge, in metres."""
    north = shapely.Polygon(
        [(x0, y0), (x0 + 200, y0), (x0 + 200, y0 + 150), (x0, y0 + 150)],
        [[(x0 + 50, y0 + 50), (x0 + 60, y0 + 50), (x0 + 60, y0 + 60), (x0 + 50, y0 + 60)]],
    )
    south = shapely.Polygon([(x0 + 300, y0), (x0 + 400, y0), (x0 + 350, y0 + 100)])
    pond = shapely.box(x0 + 100, y0 + 140, x0 + 120, y0 + 160)
    columns = {"NAME": ["North", "South", "pond"], "role": ["", "", "water"], "SWATH_R": [2.5, 3.0, 0.0]}
    return [north, south, pond], columns


@pytest.fixture
def shapefile(tmp_path):
    geometries, columns = _farm(*_utm())
    return _write(tmp_path / "farm.shp", geometries, columns, driver="ESRI Shapefile")


def _gap(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from a vertex of either ring to the nearest of the other (rings may
    come back in another orientation or from another first vertex)."""
    d = np.hypot(*(a[:, None, :] - b[None, :, :]).transpose(2, 0, 1))
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def _back_to_utm(ring_latlon: np.ndarray, crs: str = UTM33) -> np.ndarray:
    to = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    return np.column_stack(to.transform(ring_latlon[:, 1], ring_latlon[:, 0]))


def test_shapefile_fields_in_their_crs_round_trip_within_a_centimetre(shapefile):
    fields = read_farm(shapefile)
    assert [f.name for f in fields] == ["North", "South"]
    geometries, _ = _farm(*_utm())
    for farm, original in zip(fields, geometries, strict=False):
        back = _back_to_utm(farm.shape.exterior)
        assert _gap(back, np.asarray(original.exterior.coords)[:-1]) < 0.01
    hole = _back_to_utm(fields[0].shape.holes[0])
    assert _gap(hole, np.asarray(geometries[0].interiors[0].coords)[:-1]) < 0.01
    assert [z.kind for z in fields[0].zones] == ["water"] and fields[1].zones == ()
    assert fields[0].attributes["SWATH_R"] == 2.5


@given(
    lon=st.floats(-177.0, 177.0),
    lat=st.floats(-70.0, 70.0),
    size=st.floats(20.0, 2000.0),
    seed=st.integers(0, 2**31),
)
def test_any_utm_zone_round_trips_within_a_centimetre(tmp_path_factory, lon, lat, size, seed):
    zone = int((lon + 180) // 6) + 1
    crs = f"EPSG:{32600 + zone if lat >= 0 else 32700 + zone}"
    x0, y0 = _utm(lon, lat, crs)
    rng = np.random.default_rng(seed)
    ring = shapely.MultiPoint(rng.uniform(0, size, (12, 2)) + (x0, y0)).convex_hull
    if ring.geom_type != "Polygon" or ring.area < 10:
        return
    path = _write(tmp_path_factory.mktemp("utm") / "f.gpkg", [ring], {"name": ["f"]}, crs=crs, driver="GPKG")
    (farm,) = read_farm(path)
    back = _back_to_utm(farm.shape.exterior, crs)
    assert _gap(back, np.asarray(ring.exterior.coords)[:-1]) < 0.01


def test_zipped_shapefile_reads_as_the_shapefile(shapefile, tmp_path):
    archive = tmp_path / "farm.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for part in shapefile.parent.glob("farm.*"):
            if part.suffix != ".zip":
                z.write(part, part.name)
    plain, zipped = read_farm(shapefile), read_farm(archive)
    assert [f.name for f in zipped] == [f.name for f in plain]
    assert all(np.array_equal(a.shape.exterior, b.shape.exterior) for a, b in zip(plain, zipped, strict=True))


def test_shapefile_without_prj_is_refused_by_name_unless_crs_is_given(shapefile):
    shapefile.with_suffix(".prj").unlink()
    with pytest.raises(InputError, match=r"farm\.shp: declares no coordinate reference system.*\.prj.*--crs"):
        read_farm(shapefile)
    fields = read_farm(shapefile, crs=UTM33)
    assert np.abs(fields[0].shape.exterior - (48.0, 15.0)).sum(axis=1).min() < 1e-7


def test_a_crs_that_contradicts_the_file_is_refused(shapefile):
    with pytest.raises(InputError, match="declares EPSG:32633, which --crs EPSG:32632 contradicts"):
        read_farm(shapefile, crs="EPSG:32632")


def test_geopackage_layers_flatgeobuf_and_geojson_collections(tmp_path):
    geometries, columns = _farm(*_utm())
    gpkg = _write(tmp_path / "farm.gpkg", geometries, columns, driver="GPKG", layer="fields")
    _write(gpkg, geometries[:1], {"NAME": ["other"]}, driver="GPKG", layer="other", append=True)
    with pytest.raises(InputError, match=r"has 2 layers \(fields, other\); choose one with --layer"):
        read_farm(gpkg)
    with pytest.raises(InputError, match="no layer 'nope'; its layers are fields, other"):
        read_farm(gpkg, layer="nope")
    assert [f.name for f in read_farm(gpkg, layer="fields")] == ["North", "South"]
    fgb = _write(tmp_path / "farm.fgb", geometries, columns, driver="FlatGeobuf")
    assert sorted(f.name for f in read_farm(fgb)) == ["North", "South"]  # in its index's order
    lonlat = [shapely.transform(g, lambda xy: _to_lonlat(xy)) for g in geometries]
    collection = _write(tmp_path / "farm.geojson", lonlat, columns, crs="EPSG:4326", driver="GeoJSON")
    fields = read_farm(collection)
    assert [f.name for f in fields] == ["North", "South"]
    north = next(f for f in read_farm(fgb) if f.name == "North")
    assert _gap(fields[0].shape.exterior, north.shape.exterior) < 1e-7


def _to_lonlat(xy: np.ndarray) -> np.ndarray:
    to = Transformer.from_crs(UTM33, "EPSG:4326", always_xy=True)
    return np.column_stack(to.transform(xy[:, 0], xy[:, 1]))


def test_name_field_picks_the_attribute_and_a_missing_one_is_named(shapefile):
    assert [f.name for f in read_farm(shapefile, name_field="SWATH_R")] == ["2.5", "3.0"]
    with pytest.raises(InputError, match="no attribute 'CROP'.*its attributes are NAME, role, SWATH_R"):
        read_farm(shapefile, name_field="CROP")


def test_water_buffer_is_a_no_spray_zone_of_the_prescribed_width(shapefile):
    north = read_farm(shapefile, reach_m=5.0)[0]
    plain, buffered = to_field(north), to_field(north, parse_buffers(["water=5"]))
    assert plain.polygon.area == pytest.approx(buffered.polygon.area)
    (pond,) = plain.no_spray
    (zone,) = buffered.no_spray
    # 20 m x 20 m (in true metres: UTM's scale is 0.9996 on its central meridian) grown by 5 m
    side = 20.0 / 0.9996
    assert pond.area == pytest.approx(side**2, rel=1e-4)
    assert zone.area == pytest.approx(side**2 + 4 * side * 5 + math.pi * 25, rel=2e-3)
    assert zone.contains(pond)


def test_water_beside_the_field_counts_only_through_its_buffer(tmp_path):
    x0, y0 = _utm()
    field = shapely.box(x0, y0, x0 + 100, y0 + 100)
    ditch = shapely.box(x0 - 6, y0, x0 - 2, y0 + 100)  # 2 m west of the field's edge
    path = _write(
        tmp_path / "f.gpkg", [field, ditch], {"name": ["f", "ditch"], "role": ["", "water"]}, driver="GPKG"
    )
    assert to_field(read_farm(path)[0]).no_spray == ()
    buffered = to_field(read_farm(path, reach_m=5)[0], {"water": 5.0})
    (zone,) = buffered.no_spray
    strip = zone.intersection(buffered.polygon)
    assert strip.area == pytest.approx(3.0 * 100 / 0.9996**2, rel=0.02)  # 5 m - 2 m of the field


def test_buffer_options_are_checked():
    assert parse_buffers(["water=5", "road=2.5"]) == {"water": 5.0, "road": 2.5}
    for bad in ("lake=5", "water", "water=-1", "water=x"):
        with pytest.raises(InputError, match="--buffer"):
            parse_buffers([bad])


def test_plan_reads_a_farm_file_of_one_field_and_refuses_several(shapefile, tmp_path, capsys):
    geometries, columns = _farm(*_utm())
    one = _write(tmp_path / "one.gpkg", geometries[:1], {"NAME": ["North"]}, driver="GPKG")
    assert main(["plan", str(one), "--radius", "2.5", "-o", str(tmp_path / "p.geojson")]) == 0
    assert "North: method spray" in capsys.readouterr().out
    assert main(["plan", str(shapefile), "--radius", "2.5"]) == 2
    assert "holds 2 fields ('North', 'South'); choose one with --select NAME" in capsys.readouterr().err
    assert main(["plan", str(shapefile), "--radius", "2.5", "--select", "South"]) == 0
    assert "South: method spray" in capsys.readouterr().out
    assert main(["plan", str(shapefile), "--radius", "2.5", "--select", "East"]) == 2
    assert "no field named or numbered 'East'; its fields: 'North', 'South'" in capsys.readouterr().err


ISOXML = """<?xml version="1.0" encoding="UTF-8"?>
<ISO11783_TaskData VersionMajor="4" VersionMinor="2" DataTransferOrigin="1">
  <PFD A="PFD1" C="Big meadow" D="26000">
    <PLN A="1" B="boundary">
      <LSG A="1">{outer}</LSG>
      <LSG A="2">{hole}</LSG>
    </PLN>
    <PLN A="3" B="pond"><LSG A="1">{pond}</LSG></PLN>
    <PLN A="10" B="headland"><LSG A="1">{outer}</LSG></PLN>
  </PFD>
  <PFD A="PFD2" C="guidance only"/>
</ISO11783_TaskData>
"""


def _points(rows) -> str:
    return "".join(f'<PNT A="2" C="{lat:.7f}" D="{lon:.7f}"/>' for lat, lon in rows)


def _square(lat, lon, dlat, dlon):
    return [(lat, lon), (lat, lon + dlon), (lat + dlat, lon + dlon), (lat + dlat, lon)]


@pytest.fixture
def taskdata(tmp_path):
    text = ISOXML.format(
        outer=_points(_square(48.0, 15.0, 0.0012, 0.002)),
        hole=_points(_square(48.0004, 15.0004, 0.0002, 0.0002)),
        pond=_points(_square(48.0008, 15.0012, 0.0002, 0.0003)),
    )
    path = tmp_path / "TASKDATA.XML"
    path.write_text(text, encoding="utf-8")
    return path


def test_isoxml_partfield_with_a_hole_and_a_water_surface(taskdata):
    (farm,) = read_farm(taskdata)  # the partfield without a boundary is not a field
    assert farm.key == "PFD1" and farm.name == "Big meadow"
    assert len(farm.shape.holes) == 1 and [z.kind for z in farm.zones] == ["water"]  # headland ignored
    field = to_field(farm, {"water": 5.0})
    outer = shapely.Polygon(field.to_local(np.array(_square(48.0, 15.0, 0.0012, 0.002))))
    hole = shapely.Polygon(field.to_local(np.array(_square(48.0004, 15.0004, 0.0002, 0.0002))))
    assert field.polygon.area == pytest.approx(outer.area - hole.area, rel=1e-9)
    (zone,) = field.no_spray
    pond = shapely.Polygon(field.to_local(np.array(_square(48.0008, 15.0012, 0.0002, 0.0003))))
    assert zone.contains(pond) and zone.area > pond.buffer(4.99).area
    assert read_field(taskdata, buffers={"water": 5.0}).no_spray[0].area == pytest.approx(zone.area)


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol9 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
]>
<ISO11783_TaskData><PFD A="&lol9;"/></ISO11783_TaskData>
"""


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (BILLION_LAUGHS, "refused, the XML declares entities"),
        ("<ISO11783_TaskData><PFD A='1'>", "not well-formed XML"),
        ("<TaskData/>", "not ISOXML task data"),
        (ISOXML.format(outer='<PNT C="48" D="east"/>' * 3, hole="", pond=""), "D='east' is not a number"),
        (ISOXML.format(outer='<PNT C="48" D="15"/>' * 2, hole="", pond=""), "needs at least 3 points"),
        (ISOXML.format(outer='<PNT C="98" D="15"/>' * 3, hole="", pond=""), "latitude"),
    ],
)
def test_hostile_and_broken_isoxml_is_refused(tmp_path, capsys, text, message):
    path = tmp_path / "TASKDATA.XML"
    path.write_text(text, encoding="utf-8")
    assert main(["plan", str(path), "--radius", "2.5"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_truncated_and_corrupt_gis_files_are_refused_cleanly(shapefile, tmp_path, capsys):
    data = shapefile.read_bytes()
    shapefile.write_bytes(data[: len(data) // 2])
    assert main(["plan", str(shapefile), "--radius", "2.5"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sprayplan: error:") and "farm.shp" in err and "Traceback" not in err
    junk = tmp_path / "junk.gpkg"
    junk.write_bytes(b"SQLite format 3\x00" + bytes(500))
    assert main(["plan", str(junk), "--radius", "2.5"]) == 2
    assert "junk.gpkg: cannot be read as a GIS file" in capsys.readouterr().err


def test_a_role_that_is_not_known_is_refused(tmp_path):
    x0, y0 = _utm()
    path = _write(
        tmp_path / "f.gpkg", [shapely.box(x0, y0, x0 + 50, y0 + 50)], {"role": ["pond"]}, driver="GPKG"
    )
    with pytest.raises(InputError, match="role 'pond'; use field, obstacle, building"):
        read_farm(path)
