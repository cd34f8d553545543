"""``sprayplan batch``: a season of fields from a GeoPackage, each into its folder, failures
reported without stopping the rest, resumed after an interrupt, and the same summary on a
real Dask cluster (a scheduler and two workers on loopback) as in one process."""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import example, given
from hypothesis import strategies as st
from pymavlink import mavwp
from pyogrio import raw
from pyproj import Geod

from sprayplan.batch.run import unique_folders
from sprayplan.cli import main
from sprayplan.experiments.farm import synthetic_farm, write_farm

FIELDS = 50
FAILING = {7: "bow-tie", 31: "too small"}
RADIUS = 2.5


@pytest.fixture(scope="module")
def farm(tmp_path_factory) -> Path:
    """50 small fields (0.05-0.15 ha, some with obstacles) with a per-field radius attribute;
    field 8 is a bow-tie and field 32 asks for a footprint larger than itself."""
    fields = synthetic_farm(FIELDS, seed=11, area_ha=(0.05, 0.15), obstacle_share=0.3)
    radius = [RADIUS if k % 3 else 3.0 for k in range(FIELDS)]
    name, polygon = fields[7]
    x0, y0, x1, y1 = polygon.bounds
    fields[7] = (name, shapely.Polygon([(x0, y0), (x1, y1), (x1, y0), (x0, y1)]))
    radius[31] = 40.0
    radius[5] = None  # no attribute value: the command's --radius
    path = tmp_path_factory.mktemp("farm") / "season.gpkg"
    return write_farm(path, fields, {"SWATH_R": radius})


@given(st.lists(st.text(max_size=80), min_size=1, max_size=8))
@example(["North", "North-2", "north", "../../etc/passwd", ".hidden", ""])
def test_folder_names_stay_inside_the_batch_folder_and_differ(names):
    folders = unique_folders(names)
    assert len({f.lower() for f in folders}) == len(folders)
    for folder in folders:
        assert folder and "/" not in folder and "\\" not in folder and not folder.startswith(".")
        assert len(folder) <= 64 and Path(folder).name == folder


def _rows(out: Path) -> list[dict]:
    with open(out / "summary.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _batch(farm: Path, out: Path, *extra: str, formats: str = "geojson,waypoints") -> list[str]:
    return [
        "batch",
        str(farm),
        "--out",
        str(out),
        "--radius",
        str(RADIUS),
        "--attribute",
        "radius=SWATH_R",
        "--formats",
        formats,
        *extra,
    ]


@pytest.fixture(scope="module")
def serial(farm, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    assert main([*_batch(farm, out), "--workers", "1"]) == 1  # some failed
    return out


def test_every_field_is_planned_into_its_folder_and_failures_are_reported(serial, capsys):
    rows = _rows(serial)
    assert len(rows) == FIELDS
    failed = {int(r["id"]) - 1: r for r in rows if r["status"] == "failed"}
    assert set(failed) == set(FAILING)
    assert "self-intersect" in failed[7]["error"]
    assert "does not fit inside the field" in failed[31]["error"]
    for row in rows:
        folder = serial / row["folder"]
        assert folder.parent == serial and folder.is_dir()
        if row["status"] != "ok":
            continue
        assert float(row["reachable_coverage"]) >= 0.995 and float(row["excursion_m"]) <= 1e-3
        plan = json.loads((folder / "plan.geojson").read_text())
        (path,) = [f for f in plan["features"] if f["properties"].get("role") == "path"]
        assert path["properties"]["radius_m"] == (3.0 if (int(row["id"]) - 1) % 3 == 0 else RADIUS)
        missions = sorted(folder.glob("mission*.waypoints"))
        assert len(missions) == int(row["missions"])
        loader = mavwp.MAVWPLoader()  # the reference parser reads what ArduPilot is sent
        loader.load(str(missions[0]))
        assert loader.count() > 3


def test_the_geopackage_has_one_row_per_field_with_its_figures(serial):
    rows = _rows(serial)
    for layer, kind in (("fields", "Polygon"), ("paths", "MultiLineString")):
        meta, _, geometries, data = raw.read(str(serial / "plans.gpkg"), layer=layer)
        assert meta["crs"] == "EPSG:4326" and meta["geometry_type"] == kind
        columns = dict(zip(meta["fields"], data, strict=True))
        assert list(columns["name"]) == [r["name"] for r in rows]
        ok = np.array([r["status"] == "ok" for r in rows])
        assert np.allclose(
            columns["length_m"][ok], [float(r["length_m"]) for r in rows if r["status"] == "ok"]
        )
        present = np.array([g is not None for g in geometries])
        assert present[ok].all()
    fields = shapely.from_wkb(raw.read(str(serial / "plans.gpkg"), layer="fields")[2][ok])
    paths = shapely.from_wkb(raw.read(str(serial / "plans.gpkg"), layer="paths")[2][ok])
    assert all(f.buffer(1e-6).contains(p) for f, p in zip(fields, paths, strict=True))  # paths inside fields
    geod = Geod(ellps="WGS84")
    hectares = [abs(geod.geometry_area_perimeter(f)[0]) / 1e4 for f in fields]
    listed = [float(r["area_ha"]) for r in rows if r["status"] == "ok"]
    assert np.allclose(hectares, listed, rtol=1e-3)


def test_a_second_run_skips_every_finished_field(farm, serial, capsys):
    stamps = {p: p.stat().st_mtime_ns for p in serial.glob("*/mission.waypoints")}
    before = _rows(serial)
    assert main([*_batch(farm, serial), "--workers", "1"]) == 1
    assert f"{FIELDS - len(FAILING)} already done" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in serial.glob("*/mission.waypoints")} == stamps
    assert _rows(serial) == before


def test_other_settings_plan_again(farm, serial, tmp_path, capsys):
    out = tmp_path / "copy"
    subprocess.run(["cp", "-r", str(serial), str(out)], check=True)
    assert main([*_batch(farm, out), "--speed", "3", "--workers", "1"]) == 1
    assert " 0 already done" in capsys.readouterr().out
    times = {r["id"]: float(r["planned_time_s"]) for r in _rows(out) if r["status"] == "ok"}
    assert all(times[r["id"]] < float(r["planned_time_s"]) for r in _rows(serial) if r["status"] == "ok")


def test_interrupted_batch_resumes_where_it_stopped(farm, tmp_path):
    out = tmp_path / "season"
    command = [sys.executable, "-m", "sprayplan", *_batch(farm, out)]  # on local Dask workers
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while len(list(out.glob("*/result.json"))) < 5 and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    done = len(list(out.glob("*/result.json")))
    assert 5 <= done < FIELDS
    assert len(_rows(out)) == done  # the summary of what was finished is written
    assert not list(out.rglob("*.tmp"))  # nothing half-written
    again = subprocess.run(command, capture_output=True, text=True, timeout=600)
    finished_ok = sum(1 for r in _rows(out) if r["status"] == "ok")
    assert again.returncode == 1 and len(_rows(out)) == FIELDS and finished_ok == FIELDS - len(FAILING)
    skipped = int(again.stdout.split(" already done")[0].rsplit(" ", 1)[1])
    assert done - len(FAILING) <= skipped <= done


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster(tmp_path):
    """A real Dask scheduler and two single-threaded worker processes on loopback."""
    pytest.importorskip("distributed", reason="dask.distributed is in the test extra")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
         "--dashboard-address", ":0", "--no-dashboard"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=tmp_path,
    )  # fmt: skip
    workers = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                address,
                "--nthreads",
                "1",
                "--no-dashboard",
                "--name",
                f"w{k}",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
            cwd=tmp_path,
        )  # fmt: skip
        for k in range(2)
    ]
    from distributed import Client

    with Client(address, timeout="60s") as client:
        client.wait_for_workers(2, timeout=60)
    yield address
    for process in [*workers, scheduler]:
        process.terminate()
    for process in [*workers, scheduler]:
        process.wait(timeout=30)


def test_a_dask_cluster_gives_the_same_summary_and_files(farm, serial, dask_cluster, tmp_path):
    out = tmp_path / "cluster"
    assert main([*_batch(farm, out), "--scheduler", dask_cluster]) == 1
    assert _rows(out) == _rows(serial)
    for row in _rows(serial):
        if row["status"] == "ok":
            for name in ("plan.geojson", "mission.waypoints"):
                assert (out / row["folder"] / name).read_bytes() == (
                    serial / row["folder"] / name
                ).read_bytes()


def test_local_worker_processes_by_default_give_the_same_summary(farm, serial, tmp_path):
    out = tmp_path / "local"
    assert main(_batch(farm, out)) == 1  # one worker process per core, on this machine 2
    assert _rows(out) == _rows(serial)


def test_an_unreachable_scheduler_is_a_clear_error(farm, tmp_path, capsys):
    address = f"tcp://127.0.0.1:{_free_port()}"
    assert main([*_batch(farm, tmp_path / "x"), "--scheduler", address]) == 2
    assert f"cannot reach the Dask scheduler at {address}" in capsys.readouterr().err


def test_experiment_on_local_workers_gives_the_serial_records():
    pytest.importorskip("distributed", reason="dask.distributed is in the test extra")
    from sprayplan.experiments.fields import nonconvex_cases
    from sprayplan.experiments.runner import run_cases

    cases = nonconvex_cases(seed=3, random_fields=2)[-4:]
    serial = run_cases(cases, ["spray", "pieces"], 2.5, repeats=1, progress=False)
    parallel = run_cases(cases, ["spray", "pieces"], 2.5, repeats=1, progress=False, workers=2)

    def plain(records):
        return [{k: v for k, v in r.items() if k != "plan_ms"} for r in records]

    assert plain(parallel) == plain(serial)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--attribute", "colour=X"], "--attribute 'colour=X': expected OPTION=ATTRIBUTE"),
        (["--attribute", "radius=NOPE"], "no attribute 'NOPE' for --attribute radius=NOPE"),
        (["--formats", "png,exe"], "unknown format(s) exe"),
        (["--workers", "0"], "--workers must be at least 1"),
        (["--buffer", "lake=3"], "--buffer 'lake=3'"),
    ],
)
def test_bad_batch_options_are_refused(farm, tmp_path, capsys, extra, message):
    code = None
    try:
        code = main(["batch", str(farm), "--out", str(tmp_path / "o"), "--radius", "2.5", *extra])
    except SystemExit as exc:  # argparse refuses its own options with exit code 2
        code = exc.code
    captured = capsys.readouterr()
    if "NOPE" in message:  # every field fails with the message; the batch goes on
        assert code == 1 and message in captured.err
    else:
        assert code == 2 and message in captured.err


def test_the_dose_format_draws_each_fields_dose_and_fills_its_cv(tmp_path):
    fields = synthetic_farm(3, seed=5, area_ha=(0.05, 0.1), obstacle_share=0.0)
    farm = write_farm(tmp_path / "three.gpkg", fields, {"SWATH_R": [RADIUS] * 3})
    out = tmp_path / "dosed"
    assert main(_batch(farm, out, "--workers", "1", formats="geojson,dose")) == 0
    for row in _rows(out):
        assert (out / row["folder"] / "dose.png").stat().st_size > 1000
        assert 0.0 < float(row["dose_cv"]) < 1.0
        assert float(row["spacing_m"]) == pytest.approx(2 * RADIUS * 0.9815, rel=1e-3)
    plain = tmp_path / "plain"
    assert main(_batch(farm, plain, "--workers", "1", formats="geojson")) == 0
    assert all(row["dose_cv"] == "" for row in _rows(plain))
