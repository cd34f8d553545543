"""The map page's HTTP API (``sprayplan serve``) through Starlette's test client: it plans as
the command line plans, refuses bad input with the command line's words and names what
caused it, keeps to its limits, and writes every mission file a reference parser reads."""

from __future__ import annotations

import io
import json
import re
import socket
import subprocess
import sys
import urllib.error
import urllib.request
import zipfile
from pathlib import Path

import numpy as np
import pyogrio
import pytest
import shapely
from pymavlink import mavwp
from shapely.geometry import Polygon, shape
from starlette.testclient import TestClient

from sprayplan.cli import main
from sprayplan.cli.serve import settings_reader
from sprayplan.core.sprinkler import Paraboloid, synthetic_drops
from sprayplan.web.app import create_app

from .webserver import serving

LAT, LON = 19.4675, -99.1933
M_LAT, M_LON = 1 / 110_800.0, 1 / 104_500.0  # degrees per metre, roughly, at this latitude


def ring(points_m) -> list[list[float]]:
    """``[lat, lon]`` of points given in metres east, north of the origin."""
    return [[LAT + y * M_LAT, LON + x * M_LON] for x, y in points_m]


L_FIELD = ring([(0, 0), (60, 0), (60, 20), (25, 20), (25, 45), (0, 45)])
SQUARE = ring([(0, 0), (40, 0), (40, 40), (0, 40)])
BOW_TIE = ring([(0, 0), (40, 40), (40, 0), (0, 40)])
JSON = {"content-type": "application/json"}
BYTES = {"content-type": "application/octet-stream"}


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app(settings_reader()), base_url="http://127.0.0.1")


def plan_request(fields=(L_FIELD,), holes=(), no_spray=(), **settings):
    return {
        "field": {
            "name": "test field",
            "fields": list(fields),
            "holes": list(holes),
            "no_spray": list(no_spray),
        },
        "settings": {"radius": 2.5, **settings},
    }


def write(path, geometries, columns: dict, crs: str | None) -> None:
    """A GIS file written by GDAL (pyogrio), as users' GIS software writes it."""
    pyogrio.raw.write(
        str(path),
        np.array([shapely.to_wkb(g) for g in geometries], dtype=object),
        [np.array(v, dtype=object) for v in columns.values()],
        list(columns),
        crs=crs,
        geometry_type="Polygon",
    )


def lonlat_polygon(rings_latlon) -> Polygon:
    return Polygon([(lon, lat) for lat, lon in rings_latlon])


def features(answer, role):
    return [f for f in answer["layers"]["features"] if f["properties"]["role"] == role]


def test_the_page_and_its_vendored_map_are_served(client):
    page = client.get("/")
    assert page.status_code == 200 and '<div id="map">' in page.text
    for asset in ("/static/app.js", "/static/vendor/leaflet/leaflet.js", "/static/vendor/leaflet/LICENSE"):
        assert client.get(asset).status_code == 200
    assert client.get("/static/../app.py").status_code == 404
    assert page.headers["x-content-type-options"] == "nosniff"
    config = client.get("/api/config").json()
    assert "spray" in config["methods"] and "waypoints" in config["formats"]


def test_a_drawn_field_is_planned_as_the_command_line_plans_it(client, tmp_path, capsys):
    answer = client.post("/api/plan", json=plan_request(holes=[ring([(5, 30), (12, 30), (12, 37), (5, 37)])]))
    assert answer.status_code == 200, answer.text
    body = answer.json()
    figures = body["figures"]
    assert figures["excursion_outside_field_m"] == 0.0 and figures["excursion_outside_eroded_m"] <= 1e-6
    assert figures["coverage_reachable"] >= 0.999
    field = lonlat_polygon(L_FIELD)
    for role in ("spray", "transit"):
        for feature in features(body, role):  # in degrees, inside the field (1e-7 deg ~ 1 cm)
            assert shapely.difference(shape(feature["geometry"]), field.buffer(1e-7)).length == 0
    assert features(body, "wetted") and features(body, "eroded") and features(body, "hole")
    names = {p["name"]: p["value"] for p in body["parameters"]}
    assert names["SPRAY_ENABLE"] == "1" and 20 <= int(names["SPRAY_SPEED_MIN"]) <= 100

    drawn = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"name": "test field"},
                "geometry": {"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon in L_FIELD]]},
            },
            {
                "type": "Feature",
                "properties": {"role": "obstacle"},
                "geometry": {
                    "type": "Polygon",
                    "coordinates": [
                        [[lon, lat] for lat, lon in ring([(5, 30), (12, 30), (12, 37), (5, 37)])]
                    ],
                },
            },
        ],
    }
    path = tmp_path / "field.geojson"
    path.write_text(json.dumps(drawn))
    assert main(["plan", str(path), "--radius", "2.5"]) == 0
    printed = capsys.readouterr().out
    assert f"path length                     {figures['path_length_m']:.1f} m" in printed
    assert f"flight time (ArduCopter model)  {figures['flown_time_s']:.0f} s" in printed
    # the page's dose is the planned paths' (the command line's first column)
    assert f"dose at line spacing {figures['line_spacing_m']:.3f} m" in printed
    assert f"dose CV, reachable target     {100 * figures['dose_cv_reachable']:.1f}%" in printed


@pytest.mark.parametrize(
    "settings, words, option",
    [
        ({"bogus": 1}, "unknown setting 'bogus'; the settings are", None),
        ({"radius": "abc"}, "argument --radius: invalid float value: 'abc'", "radius"),
        ({"allow-hover": "yes"}, "--allow-hover is on or off", "allow-hover"),
        ({"method": "zigzag"}, "argument --method: invalid choice: 'zigzag'", "method"),
        ({"radius": -2}, "footprint radius must be a positive finite number", None),
        ({"completion": "ring", "method": "paper"}, "belong to method 'spray'", None),
        ({"rate": 20}, "--rate and --flow need --tank", "rate"),
    ],
)
def test_bad_settings_are_refused_with_the_command_lines_words(client, settings, words, option):
    answer = client.post("/api/plan", json=plan_request(**settings))
    assert answer.status_code == 400
    assert answer.json()["where"] == "settings" and words in answer.json()["error"]


def test_a_bow_tie_and_a_footprint_too_large_are_field_errors_in_the_cli_words(client, tmp_path, capsys):
    answer = client.post("/api/plan", json=plan_request(fields=[BOW_TIE])).json()
    path = tmp_path / "bow.geojson"
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon in BOW_TIE]]}))
    assert main(["plan", str(path), "--radius", "2.5"]) == 2
    cli = capsys.readouterr().err.removeprefix(f"sprayplan: error: {path}: ").strip()
    assert answer["where"] == "field" and answer["error"] == f"the drawn field: {cli}"

    too_large = client.post("/api/plan", json=plan_request(fields=[SQUARE], radius=30)).json()
    assert too_large["where"] == "field" and "does not fit inside the field" in too_large["error"]
    largest = float(re.search(r"largest radius that fits is ([\d.]+) m", too_large["error"]).group(1))
    assert largest == pytest.approx(20.0, abs=0.1)  # half the 40 m square's side
    hover = client.post("/api/plan", json=plan_request(fields=[SQUARE], radius=30, **{"allow-hover": True}))
    assert hover.status_code == 200 and hover.json()["figures"]["path_length_m"] == 0.0


@pytest.mark.parametrize(
    "body, where, words",
    [
        ({"field": {"fields": []}}, "field", "draw the field first"),
        ({"field": {"fields": [[[0, 0], [1, 1]]]}}, "field", "needs at least 3 vertices"),
        ({"field": {"fields": [[[95, 0], [1, 1], [0, 1]]]}}, "field", "vertex 1"),
        ({"field": {"fields": [SQUARE], "bogus": 1}}, "field", "unknown field keys 'bogus'"),
        ({"field": {"fields": [SQUARE]}, "start": [LAT, 200]}, "start", "longitude"),
        ({"field": {"fields": [SQUARE]}, "settings": [1]}, "settings", "settings must be an object"),
        ({"field": {"fields": [SQUARE]}, "extra": 1}, "request", "unknown request keys 'extra'"),
    ],
)
def test_malformed_requests_are_refused_naming_their_part(client, body, where, words):
    answer = client.post("/api/plan", json={"settings": {"radius": 2.5}, **body})
    assert answer.status_code == 400 and answer.json()["where"] == where, answer.text
    assert words in answer.json()["error"]


def test_requests_must_say_their_type_be_json_and_keep_to_the_size_limit():
    small = TestClient(create_app(settings_reader(), max_body=4096), base_url="http://127.0.0.1")
    typed = small.post(
        "/api/plan", content=json.dumps(plan_request()), headers={"content-type": "text/plain"}
    )
    assert typed.status_code == 415 and "application/json" in typed.json()["error"]
    broken = small.post("/api/plan", content=b"{not json", headers=JSON)
    assert broken.status_code == 400 and "not valid JSON" in broken.json()["error"]
    big = small.post("/api/read?name=f.geojson", content=b" " * 5000, headers=BYTES)
    assert big.status_code == 413 and "limit of" in big.json()["error"] and big.json()["where"] == "file"

    def chunks():  # no Content-Length: counted as it arrives
        for _ in range(10):
            yield b" " * 1000

    streamed = small.post("/api/plan", content=chunks(), headers=JSON)
    assert streamed.status_code == 413
    assert small.post("/api/plan", json=plan_request(fields=[SQUARE])).status_code == 200  # still serving


def test_only_the_hosts_it_listens_as_are_answered(client):
    assert client.get("/", headers={"host": "attacker.example"}).status_code == 400  # no DNS rebinding
    assert client.get("/", headers={"host": "localhost:8765"}).status_code == 200


def test_an_unexpected_failure_is_a_message_without_traceback_and_the_server_goes_on():
    def broken(settings):
        raise ZeroDivisionError("a bug")

    app = TestClient(create_app(broken), base_url="http://127.0.0.1", raise_server_exceptions=False)
    answer = app.post("/api/plan", json=plan_request())
    assert answer.status_code == 500 and "ZeroDivisionError" in answer.json()["error"]
    assert "Traceback" not in answer.text and "a bug" not in answer.text
    assert app.get("/api/config").status_code == 200


# --- files in ------------------------------------------------------------------------------


def test_a_dropped_kml_reads_back_as_its_field(client):
    coordinates = " ".join(f"{lon},{lat},0" for lat, lon in [*L_FIELD, L_FIELD[0]])
    kml = f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document><Placemark><name>north block</name>
<Polygon><outerBoundaryIs><LinearRing><coordinates>{coordinates}</coordinates></LinearRing></outerBoundaryIs>
</Polygon></Placemark></Document></kml>"""
    answer = client.post("/api/read?name=north.kml", content=kml.encode(), headers=BYTES)
    assert answer.status_code == 200, answer.text
    (field,) = answer.json()["fields"]
    assert field["name"] == "north block"
    assert lonlat_polygon(field["fields"][0]).equals_exact(lonlat_polygon(L_FIELD), 1e-9)


def test_a_geopackage_of_two_fields_and_a_water_zone_gives_both_fields(client, tmp_path):
    path = tmp_path / "farm.gpkg"
    polygons = [lonlat_polygon(L_FIELD), lonlat_polygon(ring([(100, 0), (140, 0), (140, 30), (100, 30)]))]
    water = lonlat_polygon(ring([(110, 10), (120, 10), (120, 20), (110, 20)]))
    write(
        path, [*polygons, water], {"name": ["north", "south", "pond"], "role": ["", "", "water"]}, "EPSG:4326"
    )
    answer = client.post("/api/read?name=farm.gpkg", content=path.read_bytes(), headers=BYTES)
    assert answer.status_code == 200, answer.text
    fields = answer.json()["fields"]
    assert [f["name"] for f in fields] == ["north", "south"]
    assert len(fields[1]["no_spray"]) == 1 and not fields[0]["no_spray"]  # the pond is the south field's


def test_a_geojson_collection_of_two_fields_gives_both(client):
    def feature(name, latlon):
        return {
            "type": "Feature",
            "properties": {"name": name},
            "geometry": {
                "type": "Polygon",
                "coordinates": [[[lon, lat] for lat, lon in [*latlon, latlon[0]]]],
            },
        }

    collection = {"type": "FeatureCollection", "features": [feature("a", L_FIELD), feature("b", SQUARE)]}
    answer = client.post("/api/read?name=two.geojson", content=json.dumps(collection).encode(), headers=BYTES)
    assert answer.status_code == 200, answer.text
    assert [f["name"] for f in answer.json()["fields"]] == ["a", "b"]


@pytest.mark.filterwarnings("ignore:'crs' was not provided")
def test_a_shapefile_without_prj_needs_a_crs(client, tmp_path):
    folder = tmp_path / "shp"
    folder.mkdir()
    utm = Polygon([(500_000, 2_150_000), (500_060, 2_150_000), (500_060, 2_150_040), (500_000, 2_150_040)])
    write(folder / "plot.shp", [utm], {"name": ["plot"]}, None)
    archive = io.BytesIO()
    with zipfile.ZipFile(archive, "w") as bundle:
        for part in folder.iterdir():
            if part.suffix != ".prj":
                bundle.write(part, part.name)
    refused = client.post("/api/read?name=plot.zip", content=archive.getvalue(), headers=BYTES).json()
    assert refused["where"] == "file" and ".prj" in refused["error"] and "--crs" in refused["error"]
    read = client.post("/api/read?name=plot.zip&crs=EPSG:32614", content=archive.getvalue(), headers=BYTES)
    assert read.status_code == 200, read.text
    (field,) = read.json()["fields"]
    assert abs(np.mean([lat for lat, _ in field["fields"][0]]) - 19.44) < 0.01


@pytest.mark.parametrize(
    "name, data, words",
    [
        ("field.exe", b"MZ", "unknown field file type '.exe'"),
        ("field.kml", b"<kml", "field.kml: not valid XML"),
        ("../../etc/field.geojson", b"{]", "../../etc/field.geojson: invalid JSON"),
        ("field.shp", b"\x00" * 10, "field.shp"),
    ],
)
def test_a_file_that_does_not_parse_is_refused_by_its_name(client, name, data, words):
    answer = client.post(f"/api/read?name={name}", content=data, headers=BYTES)
    assert answer.status_code == 400 and answer.json()["where"] == "file" and words in answer.json()["error"]
    assert "sprayplan-" not in answer.json()["error"]  # the temporary file's path is not shown


def test_drops_fit_recovers_the_sprinkler(client):
    truth = Paraboloid(0.45, 0.3)
    drops = synthetic_drops(truth, 3.0, 400, 0.02, seed=3)
    text = "x,y,z\n" + "\n".join(f"{x:.5f},{y:.5f},{z:.5f}" for x, y, z in drops)
    fit = client.post("/api/fit?name=drops.csv&altitude=3", content=text.encode(), headers=BYTES).json()
    assert fit["a"] == pytest.approx(0.45, rel=0.02) and fit["b"] == pytest.approx(0.3, rel=0.02)
    planned = client.post(
        "/api/plan",
        json={
            **plan_request(fields=[SQUARE]),
            "settings": {"altitude": 3, "paraboloid": [fit["a"], fit["b"]]},
        },
    )
    assert planned.status_code == 200 and planned.json()["radius_m"] == pytest.approx(fit["radius_m"])


def test_drops_that_cannot_be_fitted_are_refused(client):
    few = client.post("/api/fit?name=drops.csv", content=b"x,y,z\n0,0,1\n1,0,0.5\n", headers=BYTES).json()
    assert few == {
        "error": "2 drop(s) cannot determine 3 parameters; measure at least 3 drops (hundreds give useful "
        "error bars)",
        "where": "file",
    }
    altitude = client.post("/api/fit?name=drops.csv&altitude=high", content=b"x,y,z\n", headers=BYTES).json()
    assert altitude == {"error": "altitude must be a number of metres, got 'high'", "where": "settings"}
    suffix = client.post("/api/fit?name=drops.txt", content=b"x,y,z\n", headers=BYTES).json()
    assert suffix["where"] == "file" and "unknown drops file type '.txt'" in suffix["error"]


# --- files out and upload ------------------------------------------------------------------


def test_every_format_downloads_and_reads_back(client, tmp_path):
    body = plan_request()
    field = lonlat_polygon(L_FIELD)
    waypoints = client.post("/api/export/waypoints", json=body)
    assert waypoints.status_code == 200
    assert 'filename="test_field.waypoints"' in waypoints.headers["content-disposition"]
    path = tmp_path / "m.waypoints"
    path.write_bytes(waypoints.content)
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) > 10
    navs = [loader.wp(k) for k in range(1, loader.count()) if loader.wp(k).command == 16]
    assert navs and all(field.buffer(1e-7).contains(shapely.Point(w.y, w.x)) for w in navs)
    plan = client.post("/api/export/plan", json=body).json()
    assert plan["fileType"] == "Plan" and plan["geoFence"]["polygons"]
    assert client.post("/api/export/kml", json=body).content.startswith(b"<?xml")
    geojson = client.post("/api/export/geojson", json=body).json()
    assert geojson["type"] == "FeatureCollection"
    assert client.post("/api/export/fen", json=body).status_code == 200
    assert client.post("/api/export/png", json=body).content.startswith(b"\x89PNG")
    assert client.post("/api/export/shp", json=body).status_code == 404


def test_sorties_download_as_a_zip_of_one_mission_each(client):
    body = plan_request(fields=[ring([(0, 0), (90, 0), (90, 60), (0, 60)])], tank=2, rate=20)
    answer = client.post("/api/plan", json=body).json()
    assert len(answer["sorties"]) >= 2 and answer["figures"]["liquid_l"] > 2
    assert sum(s["liquid_l"] for s in answer["sorties"]) == pytest.approx(
        answer["figures"]["liquid_l"], rel=1e-3
    )
    assert {f["properties"]["flight"] for f in features(answer, "spray")} == set(
        range(1, len(answer["sorties"]) + 1)
    )
    archive = zipfile.ZipFile(io.BytesIO(client.post("/api/export/waypoints", json=body).content))
    assert len(archive.namelist()) == len(answer["sorties"])


@pytest.mark.parametrize(
    "address", ["/tmp/mission.tlog", "file.tlog", "tcp:127.0.0.1", "udp:host:1;rm", None]
)
def test_an_upload_takes_only_a_vehicle_address(client, address):
    answer = client.post("/api/upload", json={**plan_request(), "connect": address})
    assert answer.status_code == 400 and answer.json()["where"] == "upload"
    assert "connect to a vehicle by" in answer.json()["error"]


def test_an_upload_to_no_vehicle_ends_with_the_reason(client):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed once left: nobody listens there
    answer = client.post("/api/upload", json={**plan_request(), "connect": f"tcp:127.0.0.1:{port}"})
    lines = [json.loads(line) for line in answer.text.splitlines()]
    assert answer.status_code == 200 and lines[-1]["where"] == "upload"
    assert f"cannot open tcp:127.0.0.1:{port}" in lines[-1]["error"]


# --- the command -------------------------------------------------------------------------


def test_serve_refuses_a_port_in_use_and_warns_off_loopback(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = subprocess.run(
            [sys.executable, "-m", "sprayplan", "serve", "--port", str(port)],
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert result.returncode == 2 and f"cannot listen on 127.0.0.1:{port}" in result.stderr
    assert "Traceback" not in result.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "sprayplan", "serve", "--tiles", "ftp://x"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and "--tiles must be an http(s) URL" in bad.stderr
    with serving("--host", "0.0.0.0") as wide:
        address = wide.address
        assert address.startswith("http://127.0.0.1:") and "/?token=" in address
        base, token = address.split("?token=")
        with pytest.raises(urllib.error.HTTPError) as refused:  # no token, no answer
            urllib.request.urlopen(base + "api/config", timeout=30)
        assert refused.value.code == 403 and "token it printed" in refused.value.read().decode()
        asked = urllib.request.Request(base + "api/config", headers={"X-Sprayplan-Token": token})
        with urllib.request.urlopen(asked, timeout=30) as answer:
            assert "spray" in json.loads(answer.read())["methods"]
        with urllib.request.urlopen(base, timeout=30) as page:  # the page itself holds no secret
            assert page.status == 200
    assert "WARNING: listening on 0.0.0.0" in wide.stderr and "token" in wide.stderr


def test_a_token_guards_every_api_request_but_not_the_page():
    guarded = TestClient(create_app(settings_reader(), token="s3cret"), base_url="http://127.0.0.1")
    assert guarded.get("/").status_code == 200 and guarded.get("/static/app.js").status_code == 200
    assert guarded.get("/api/config").status_code == 403
    assert guarded.get("/api/config", headers={"X-Sprayplan-Token": "wrong"}).status_code == 403
    planned = guarded.post("/api/plan", json=plan_request(), headers={"X-Sprayplan-Token": "s3cret"})
    assert planned.status_code == 200
    assert guarded.post("/api/plan", json=plan_request()).json()["where"] == "request"


def test_static_files_are_part_of_the_package():
    import sprayplan.web

    static = Path(sprayplan.web.__file__).parent / "static"
    assert (static / "index.html").is_file() and (static / "vendor" / "leaflet" / "leaflet.css").is_file()


def test_every_setting_of_the_page_is_an_option_of_plan(client):
    # the settings panel's inputs are read by sprayplan plan's own parser: each name one of its options
    from sprayplan.cli.serve import settings_parser

    page = client.get("/").text
    names = set(re.findall(r'<(?:input|select)[^>]*\bname="([^"]+)"', page)) - {"footprint", "file-crs"}
    options = {a.option_strings[0][2:] for a in settings_parser()._actions if a.option_strings}
    assert {"spacing", "design", "objective"} <= names and names <= options


def test_the_page_plans_at_the_spacing_and_design_it_is_given(client):
    lines = client.post("/api/plan", json=plan_request(fields=(SQUARE,), spacing=4.0))
    assert lines.status_code == 200, lines.text
    assert lines.json()["figures"]["line_spacing_m"] == 4.0
    contour = client.post("/api/plan", json=plan_request(fields=(SQUARE,), design="contour"))
    assert contour.status_code == 200, contour.text
    assert contour.json()["figures"]["coverage_reachable"] >= 0.999
    shortest = client.post(
        "/api/plan", json=plan_request(fields=(SQUARE,), design="contour", objective="length")
    )
    assert shortest.status_code == 200, shortest.text
    figures = shortest.json()["figures"]
    assert figures["path_length_m"] <= contour.json()["figures"]["path_length_m"]
    assert figures["coverage_reachable"] >= 0.999
    fuel = client.post("/api/plan", json=plan_request(fields=(SQUARE,), objective="fuel"))
    assert fuel.status_code == 400 and "objective" in fuel.json()["error"]
    wide = client.post("/api/plan", json=plan_request(spacing=9.0))
    assert wide.status_code == 400 and "wider than the footprint" in wide.json()["error"]
    assert wide.json()["where"] == "settings"
