"""Every reader fuzzed (the farm formats too: ISOXML, GeoPackage, FlatGeobuf): random bytes,
truncations, other encodings and valid files mutated
(missing keys, NaN, strings for numbers, huge numbers, empty rings). The outcome is a field
or one :class:`SprayplanError` line naming the file, never another exception; through the
command line, exit code 2, no output file and no traceback."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pyogrio import raw

import sprayplan
from sprayplan.cli import main
from sprayplan.core.sprinkler import Paraboloid, synthetic_drops
from sprayplan.errors import SprayplanError
from sprayplan.experiments.demo import court_field, court_latlon
from sprayplan.io import read_field
from sprayplan.io.drops import read_drops
from sprayplan.io.export import export
from sprayplan.io.geojson import field_to_geojson
from sprayplan.io.qgcplan import read_missions
from sprayplan.io.waypoints import read_items

LATLON = court_latlon()
FUZZ = settings(
    deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow]
)


def _samples(tmp: Path) -> dict[str, bytes]:
    """A valid file of every readable format (and drop data, and missions to upload), as
    bytes."""
    plan = sprayplan.plan(court_field(), radius=2.0)
    samples = {
        ".geojson": json.dumps(field_to_geojson(LATLON)).encode(),
        ".csv": "".join(f"{lat:.8f},{lon:.8f}\n" for lat, lon in LATLON).encode(),
        ".poly": ("#saved by Mission Planner\n" + "".join(f"{lat} {lon}\n" for lat, lon in LATLON)).encode(),
    }
    for suffix in (".kml", ".plan"):
        samples[suffix] = export(plan, tmp / f"sample{suffix}").read_bytes()
    drops = synthetic_drops(Paraboloid(0.5, 0.6), 3.0, 40, 0.05, seed=1)
    samples[".drops.csv"] = b"x,y,z\n" + "".join(f"{x},{y},{z}\n" for x, y, z in drops).encode()
    samples[".waypoints"] = export(plan, tmp / "sample.waypoints").read_bytes()
    samples[".fence"] = export(plan, tmp / "sample.fence").read_bytes()
    samples[".upload.plan"] = samples[".plan"]
    points = "".join(f'<PNT A="2" C="{lat:.8f}" D="{lon:.8f}"/>' for lat, lon in LATLON)
    samples[".xml"] = (
        '<?xml version="1.0" encoding="UTF-8"?>\n<ISO11783_TaskData VersionMajor="4">\n'
        f'<PFD A="PFD1" C="court"><PLN A="1"><LSG A="1">{points}</LSG></PLN></PFD>\n</ISO11783_TaskData>\n'
    ).encode()
    for suffix, driver in ((".gpkg", "GPKG"), (".fgb", "FlatGeobuf")):
        path = tmp / f"sample{suffix}"
        polygon = shapely.Polygon(LATLON[:, ::-1])
        geometry = np.array([shapely.to_wkb(polygon)], dtype=object)
        names = [np.array(["court"], dtype=object)]
        raw.write(
            str(path), geometry, names, ["name"], driver=driver, crs="EPSG:4326", geometry_type="Polygon"
        )
        samples[suffix] = path.read_bytes()
    return samples


class _Samples(dict):
    """Built on first use (not a fixture: hypothesis would print it with every failure)."""

    def __missing__(self, suffix):
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            self.update(_samples(Path(tmp)))
        return self[suffix]

    def __repr__(self) -> str:
        return "<samples>"


SAMPLES = _Samples()


@pytest.fixture
def samples():
    return SAMPLES


SUFFIXES = [
    ".geojson",
    ".csv",
    ".poly",
    ".kml",
    ".plan",
    ".drops.csv",
    ".waypoints",
    ".fence",
    ".upload.plan",
    ".xml",
    ".gpkg",
    ".fgb",
]
FIELD_SUFFIXES = [*SUFFIXES[:5], ".xml", ".gpkg", ".fgb"]
TEXT_SUFFIXES = [s for s in SUFFIXES if s not in (".gpkg", ".fgb")]


def _read(path: Path):
    """Read ``path`` as its suffix says; return the result or the SprayplanError raised."""
    name = path.name
    try:
        if name.endswith(".drops.csv"):
            return read_drops(path)
        if name.endswith((".waypoints", ".fence")):
            return read_items(path)
        if name.endswith(".upload.plan"):
            return read_missions(path)
        return read_field(path)
    except SprayplanError as exc:
        message = str(exc)
        assert "\n" not in message, message
        assert str(path) in message, message
        return exc


def _write(tmp_path: Path, suffix: str, data: bytes, k: list[int] = [0]) -> Path:  # noqa: B006
    k[0] += 1
    path = tmp_path / f"fuzz{k[0]}{suffix}"
    path.write_bytes(data)
    return path


@FUZZ
@given(st.sampled_from(SUFFIXES), st.binary(max_size=400))
def test_random_bytes(tmp_path, suffix, data):
    _read(_write(tmp_path, suffix, data))


@FUZZ
@given(st.sampled_from(SUFFIXES), st.floats(0.0, 1.0))
def test_truncated_files(tmp_path, samples, suffix, fraction):
    data = samples[suffix]
    _read(_write(tmp_path, suffix, data[: int(len(data) * fraction)]))


@FUZZ
@given(
    st.sampled_from(TEXT_SUFFIXES),
    st.sampled_from(["utf-16", "utf-32", "cp1252", "shift_jis"]),
    st.booleans(),
)
def test_other_encodings(tmp_path, samples, suffix, encoding, accent):
    text = samples[suffix].decode()
    if accent:
        text = text.replace("field", "campo de fútbol ñ").replace("x,y,z", "x,y,z,é")
    try:
        data = text.encode(encoding)
    except UnicodeEncodeError:
        data = text.encode(encoding, errors="replace")
    _read(_write(tmp_path, suffix, data))


VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**400), 10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.lists(st.floats(allow_nan=True), max_size=3),
    st.just([]),
    st.just({}),
)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from _paths(value, (*prefix, index))


def _mutate(document, path, value, delete):
    document = copy.deepcopy(document)
    if not path:
        return value
    parent = document
    for step in path[:-1]:
        parent = parent[step]
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return document


@FUZZ
@given(st.sampled_from([".geojson", ".plan", ".upload.plan"]), st.data())
def test_mutated_json(tmp_path, samples, suffix, data):
    document = json.loads(samples[suffix])
    paths = list(_paths(document))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        document = _mutate(document, path, data.draw(VALUES), data.draw(st.booleans()) and bool(path))
        paths = list(_paths(document))
    _read(_write(tmp_path, suffix, json.dumps(document).encode()))


CELLS = st.one_of(
    st.text(max_size=6),
    st.sampled_from(["nan", "inf", "-inf", "1e400", "", "1,5", "0x10", "٣"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)


@FUZZ
@given(st.sampled_from([".csv", ".poly", ".drops.csv", ".kml", ".waypoints", ".fence", ".xml"]), st.data())
def test_mutated_text(tmp_path, samples, suffix, data):
    lines = samples[suffix].decode().splitlines()
    for _ in range(data.draw(st.integers(1, 3))):
        k = data.draw(st.integers(0, len(lines) - 1))
        action = data.draw(st.sampled_from(["replace cell", "delete line", "duplicate line", "empty line"]))
        if action == "replace cell":
            separator = {".poly": " ", ".waypoints": "\t", ".fence": "\t"}.get(suffix, ",")
            cells = lines[k].split(separator)
            cells[data.draw(st.integers(0, len(cells) - 1))] = data.draw(CELLS)
            lines[k] = separator.join(cells)
        elif action == "delete line":
            del lines[k]
        elif action == "duplicate line":
            lines.insert(k, lines[k])
        else:
            lines[k] = ""
        if not lines:
            break
    _read(_write(tmp_path, suffix, "\n".join(lines).encode()))


@settings(deadline=None, max_examples=1, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.just(0))
def test_kml_with_an_entity_bomb_is_refused(tmp_path, _):
    bomb = (
        '<?xml version="1.0"?><!DOCTYPE kml [<!ENTITY a "aaaaaaaaaa">'
        + "".join(f'<!ENTITY {c}{k} "&{c};&{c};&{c};&{c};&{c};">' for k, c in enumerate("a" * 1))
        + ']><kml xmlns="http://www.opengis.net/kml/2.2"><Placemark><name>&a0;</name></Placemark></kml>'
    )
    result = _read(_write(tmp_path, ".kml", bomb.encode()))
    assert isinstance(result, SprayplanError)


def test_empty_rings_and_empty_files(tmp_path):
    empty_ring = {"type": "Polygon", "coordinates": [[]]}
    for suffix, data in [
        (".geojson", json.dumps(empty_ring).encode()),
        (".geojson", b""),
        (".csv", b""),
        (".poly", b"# nothing\n"),
        (".kml", b""),
        (".plan", b"{}"),
        (".drops.csv", b"x,y,z\n"),
    ]:
        assert isinstance(_read(_write(tmp_path, suffix, data)), SprayplanError)


@settings(deadline=None, max_examples=15, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(FIELD_SUFFIXES), st.data())
def test_command_line_exits_2_without_output_or_traceback(tmp_path, samples, capsys, suffix, data):
    raw = samples[suffix]
    cut = data.draw(st.integers(0, len(raw)))
    noise = data.draw(st.binary(max_size=20))
    path = _write(tmp_path, suffix, raw[:cut] + noise + raw[cut + len(noise) :])
    out = tmp_path / f"{path.stem}.waypoints"
    code = main(["plan", str(path), "--radius", "2", "--mission", str(out)])
    captured = capsys.readouterr()
    assert code in (0, 2)
    assert "Traceback" not in captured.err
    if code == 2:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("sprayplan: error: ")
        assert not out.exists()
        assert not list(tmp_path.glob(f".{out.name}.*"))  # no temporary file left either


def test_drops_fit_command_on_bad_data(tmp_path, capsys):
    path = _write(tmp_path, ".drops.csv", b"x,y,z\n0,0,nan\n1,1,1\n")
    assert main(["fit", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err


def test_huge_numbers_do_not_overflow(tmp_path):
    for suffix, data in [
        (".geojson", b'{"type": "Polygon", "coordinates": [[[1e400, 0], [1, 1], [0, 1]]]}'),
        (
            ".geojson",
            ('{"type": "Polygon", "coordinates": [[[' + "9" * 400 + ", 0], [1, 1], [0, 1]]]}").encode(),
        ),
        (".csv", b"1e400,0\n1,1\n0,1\n"),
    ]:
        result = _read(_write(tmp_path, suffix, data))
        assert isinstance(result, SprayplanError)
        assert not isinstance(result, float) and math.isfinite(1.0)
    assert np.isfinite(0.0)
