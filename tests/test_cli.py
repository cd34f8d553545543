"""The command line: outputs, figures and one-line errors with exit code 2."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from sprayplan.cli import main
from sprayplan.core.sprinkler import Paraboloid, synthetic_drops
from sprayplan.experiments.demo import court_latlon
from sprayplan.io.geojson import field_to_geojson

LATLON = court_latlon()


@pytest.fixture
def court(tmp_path):
    path = tmp_path / "court.geojson"
    path.write_text(json.dumps(field_to_geojson(LATLON)))
    return path


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_writes_geojson_and_prints_figures(tmp_path, court, capsys):
    out = tmp_path / "plan.geojson"
    code, text, err = run(capsys, "plan", court, "--radius", "2", "-o", out, "--png", tmp_path / "p.png")
    assert code == 0, err
    assert "reachable coverage" in text and "excursion outside eroded field" in text
    document = json.loads(out.read_text())
    assert any(f["properties"].get("role") == "path" for f in document["features"])
    assert (tmp_path / "p.png").stat().st_size > 1000


def test_plan_with_paraboloid_uses_inscribed_radius(tmp_path, court, capsys):
    out = tmp_path / "plan.geojson"
    code, text, _ = run(
        capsys, "plan", court, "--altitude", "3", "--paraboloid", "0.5,0.6", "--method", "torres", "-o", out
    )
    assert code == 0
    path = next(f for f in json.loads(out.read_text())["features"] if f["properties"]["role"] == "path")
    assert path["properties"]["radius_m"] == pytest.approx(Paraboloid(0.5, 0.6).radius(3.0))
    assert path["properties"]["method"] == "torres"


def test_start_and_end_in_degrees(tmp_path, court, capsys):
    out = tmp_path / "plan.geojson"
    lat, lon = LATLON.mean(axis=0)
    code, _, err = run(
        capsys, "plan", court, "--radius", "2", "--start", f"{lat},{lon}", "--end", f"{lat},{lon}", "-o", out
    )
    assert code == 0, err
    path = next(f for f in json.loads(out.read_text())["features"] if f["properties"]["role"] == "path")
    first = path["geometry"]["coordinates"][0]
    assert first == pytest.approx([lon, lat], abs=1e-8)


def _assert_clean_failure(code, text, err, output, match):
    assert code == 2
    assert text == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sprayplan: error: ")
    assert match in lines[0]
    assert "Traceback" not in err
    assert not output.exists()


def test_missing_file(tmp_path, capsys):
    out = tmp_path / "o.geojson"
    _assert_clean_failure(
        *run(capsys, "plan", tmp_path / "none.geojson", "--radius", "2", "-o", out), out, "no such file"
    )


def test_swapped_coordinates(tmp_path, capsys):
    field = tmp_path / "swapped.csv"
    field.write_text("\n".join(f"{lon},{lat}" for lat, lon in LATLON))
    out = tmp_path / "o.geojson"
    _assert_clean_failure(*run(capsys, "plan", field, "--radius", "2", "-o", out), out, "swapped")


def test_out_of_range(tmp_path, capsys):
    field = tmp_path / "range.csv"
    field.write_text("10,190\n10.001,190\n10.001,190.001\n")
    out = tmp_path / "o.geojson"
    _assert_clean_failure(
        *run(capsys, "plan", field, "--radius", "2", "-o", out), out, "range.csv:1: longitude 190"
    )


@pytest.mark.parametrize(
    "offsets,method,match",
    [
        ([(0, 0), (30, 0), (15, 5), (30, 20), (0, 20)], "paper", "method paper needs a convex field"),
        ([(0, 0), (30, 0), (15, 5), (30, 20), (0, 20)], "torres", "use method spray"),
        ([(0, 0), (30, 20), (30, 0), (0, 20)], "spray", "self-intersecting"),
    ],
)
def test_bad_field_shapes(tmp_path, capsys, offsets, method, match):
    lat0, lon0 = LATLON[0]
    rows = [(lat0 + y * 9e-6, lon0 + x * 9.5e-6) for x, y in offsets]
    field = tmp_path / "bad.csv"
    field.write_text("\n".join(f"{lat},{lon}" for lat, lon in rows))
    out = tmp_path / "o.geojson"
    _assert_clean_failure(
        *run(capsys, "plan", field, "--radius", "2", "--method", method, "-o", out), out, match
    )


def test_footprint_too_large_is_refused_unless_hover_allowed(tmp_path, court, capsys):
    out = tmp_path / "o.geojson"
    code, text, err = run(capsys, "plan", court, "--radius", "9", "-o", out)
    _assert_clean_failure(code, text, err, out, "largest radius that fits is 7.500 m")
    code, text, err = run(capsys, "plan", court, "--radius", "9", "--allow-hover", "-o", out)
    assert code == 0 and "hover" in text
    assert out.exists()


def test_missing_footprint_arguments(tmp_path, court, capsys):
    out = tmp_path / "o.geojson"
    _assert_clean_failure(*run(capsys, "plan", court, "-o", out), out, "--radius")
    _assert_clean_failure(
        *run(capsys, "plan", court, "--paraboloid", "0.5,0.5", "-o", out), out, "--altitude"
    )


def test_fit_prints_estimates(tmp_path, capsys):
    drops = synthetic_drops(Paraboloid(0.5, 0.3), 3.0, 500, 0.05, seed=3)
    path = tmp_path / "drops.csv"
    np.savetxt(path, drops, delimiter=",", header="x,y,z", comments="")
    code, text, _ = run(capsys, "fit", path, "--altitude", "3")
    assert code == 0
    a = float(text.split("A ")[1].split()[0])
    assert a == pytest.approx(0.5, rel=0.02)
    assert "inscribed radius r = 2.4" in text  # sqrt(3 / 0.5) = 2.449


def test_fit_degenerate_data(tmp_path, capsys):
    path = tmp_path / "line.csv"
    path.write_text("x,y,z\n0,0,3\n1,1,2\n2,2,1\n3,3,0.5\n")
    code, text, err = run(capsys, "fit", path)
    assert code == 2 and "one line" in err and len(err.strip().splitlines()) == 1


def test_demo_writes_everything(tmp_path, capsys):
    code, text, _ = run(capsys, "demo", "--out", tmp_path / "demo")
    assert code == 0
    for name in ("plan.geojson", "plan.png", "summary.md"):
        assert (tmp_path / "demo" / name).stat().st_size > 100
    assert "reachable coverage" in text


def test_console_script_entry_point(tmp_path):
    result = subprocess.run([sys.executable, "-m", "sprayplan", "--version"], capture_output=True, text=True)
    assert result.returncode == 0 and "sprayplan" in result.stdout


def test_plan_to_mission_files_imports_no_heavy_module(tmp_path, court):
    """``sprayplan plan`` writing mission files needs neither scipy, matplotlib nor
    pymavlink's connections (their imports took 0.25, 0.4 and 0.1 s of a dense field's 2 s),
    and the file it writes still reads back in pymavlink's own parser."""
    mission = tmp_path / "m.waypoints"
    script = (
        "import sys\n"
        "from sprayplan.cli import main\n"
        f"code = main(['plan', {str(court)!r}, '--radius', '2', '--mission', {str(mission)!r}])\n"
        "print([m for m in ('scipy', 'matplotlib', 'pymavlink.mavutil') if m in sys.modules])\n"
        "sys.exit(code)\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[]"
    from pymavlink import mavwp

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(mission)) > 10


def test_plan_writes_several_mission_formats(tmp_path, court, capsys):
    outs = [tmp_path / f"m{s}" for s in (".waypoints", ".plan", ".kml", ".fence", ".fen")]
    args = ["plan", court, "--radius", "2", "--altitude", "4"]
    for out in outs:
        args += ["--mission", out]
    code, text, err = run(capsys, *args)
    assert code == 0, err
    assert all(out.stat().st_size > 100 for out in outs)
    assert "ArduCopter model" in text and "SPRAY_SPEED_MIN" in text


def test_mission_for_a_path_leaving_the_field_is_refused(tmp_path, capsys):
    lat0, lon0 = LATLON[0]
    field = tmp_path / "tri.csv"
    field.write_text(
        "\n".join(f"{lat0 + y * 9e-6},{lon0 + x * 9.5e-6}" for x, y in [(0, 0), (40, 0), (14, 33)])
    )
    out = tmp_path / "t.waypoints"
    _assert_clean_failure(
        *run(capsys, "plan", field, "--radius", "5", "--method", "torres", "--mission", out),
        out,
        "breach its geofence",
    )


def test_unknown_mission_suffix_is_refused_before_planning(tmp_path, court, capsys):
    out = tmp_path / "m.txt"
    _assert_clean_failure(
        *run(capsys, "plan", court, "--radius", "2", "--mission", out), out, "unknown output format"
    )


def test_demo_writes_every_mission_format(tmp_path, capsys):
    code, _, _ = run(capsys, "demo", "--out", tmp_path / "d")
    assert code == 0
    for name in (
        "plan.waypoints",
        "plan.plan",
        "plan.fence",
        "plan.fen",
        "plan.kml",
        "plan.geojson",
        "mission.png",
        "plan.png",
        "summary.md",
    ):
        assert (tmp_path / "d" / name).stat().st_size > 100, name


def test_spray_options_reach_the_planner(tmp_path, court, capsys):
    """--completion and --corner-altitude change the plan the way the API's options do."""
    import sprayplan
    from sprayplan.io import read_field

    field = read_field(court)
    for flags, keywords in (
        (["--completion", "dry-walk"], {"completion": "dry-walk"}),
        (["--corner-altitude", "1"], {"corner_altitude": 1.0}),
    ):
        out = tmp_path / "plan.geojson"
        code, _, err = run(capsys, "plan", court, "--radius", "2", *flags, "-o", out)
        assert code == 0, err
        path = next(f for f in json.loads(out.read_text())["features"] if f["properties"]["role"] == "path")
        expected = sprayplan.plan(field, radius=2.0, **keywords)
        latlon = field.to_geodetic(expected.waypoints)
        assert np.allclose(np.asarray(path["geometry"]["coordinates"])[:, :2], latlon[:, ::-1], atol=1e-9)
        assert len(expected.waypoints) != len(sprayplan.plan(field, radius=2.0).waypoints)


def test_spray_options_are_refused_for_other_methods(court, capsys):
    code, _, err = run(capsys, "plan", court, "--radius", "2", "--method", "paper", "--completion", "ring")
    assert code == 2 and "belong to method 'spray'" in err


def test_plan_prints_and_writes_the_dose(tmp_path, court, capsys):
    out, dose_png = tmp_path / "plan.geojson", tmp_path / "dose.png"
    code, text, err = run(capsys, "plan", court, "--radius", "2", "-o", out, "--dose-png", dose_png)
    assert code == 0, err
    assert "dose CV, interior M''" in text and "ArduCopter model" in text and "liquid off target" in text
    figures = next(f for f in json.loads(out.read_text())["features"] if "figures" in f["properties"])
    dose = figures["properties"]["figures"]["dose"]
    assert dose["off_target_liquid"] <= 1e-9 and 0.0 < dose["cv_eroded"] < 1.0
    assert dose["spacing_m"] == pytest.approx(2 * 2.0 * 0.9815, rel=1e-3)  # the uniform disc's swath
    assert dose_png.stat().st_size > 1000


def test_plan_takes_a_spacing_and_refuses_a_wider_one(tmp_path, court, capsys):
    code, text, err = run(capsys, "plan", court, "--radius", "2", "--spacing", "3")
    assert code == 0, err
    assert "line spacing 3.000 m" in text
    code, _, err = run(capsys, "plan", court, "--radius", "2", "--spacing", "5", "-o", tmp_path / "x.geojson")
    assert code == 2 and "wider than the footprint" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.geojson").exists()


def test_a_hover_plans_dose_map_is_refused_before_anything_is_written(tmp_path, capsys):
    path = tmp_path / "small.geojson"
    path.write_text(json.dumps(field_to_geojson(court_latlon()[:, :] * 1.0)))
    out = tmp_path / "hover.geojson"
    code, _, err = run(
        capsys, "plan", path, "--radius", "9", "--allow-hover", "-o", out, "--dose-png", tmp_path / "d.png"
    )
    assert code == 2 and "no dose map" in err
    assert not out.exists() and not (tmp_path / "d.png").exists()


def _pattern_file(tmp_path, rows: str):
    path = tmp_path / "pattern.csv"
    path.write_text("offset_m,deposit\n" + rows)
    return path


def test_pattern_fit_and_swath(tmp_path, capsys):
    offsets = np.arange(-4.0, 4.01, 0.25)
    deposit = 50.0 * np.clip(1.0 - (offsets / 3.0) ** 2, 0.0, None)
    path = _pattern_file(tmp_path, "".join(f"{o},{d}\n" for o, d in zip(offsets, deposit, strict=True)))
    code, text, err = run(
        capsys, "pattern", "fit", path, "--png", tmp_path / "p.png", "-o", tmp_path / "f.csv"
    )
    assert code == 0, err
    half = float(text.split("half-width ")[1].split()[0])
    assert half == pytest.approx(3.0, abs=0.05) and (tmp_path / "p.png").stat().st_size > 1000
    fitted = np.loadtxt(tmp_path / "f.csv", delimiter=",", skiprows=1)
    assert np.trapezoid(fitted[:, 1], fitted[:, 0]) == pytest.approx(1.0, rel=1e-3)
    code, text, err = run(capsys, "pattern", "swath", path, "--png", tmp_path / "cv.png")
    assert code == 0, err
    assert "effective swath" in text
    swath = float(text.split("effective swath ")[1].split()[0])
    assert 3.0 < swath < 6.0 and (tmp_path / "cv.png").stat().st_size > 1000
    code, text, _ = run(capsys, "pattern", "swath", "--radius", "2.5")
    assert code == 0 and "effective swath 4.907 m" in text


@pytest.mark.parametrize(
    "rows,extra,message",
    [
        ("0,1\n1,2\n", [], "distinct offset"),
        ("0,1\n1,-2\n2,1\n3,1\n4,1\n", [], "negative deposit"),
        ("0,1\n1,x\n", [], "not a number"),
        ("0,1\n1,2\n2,3\n3,2\n4,1\n", ["--radius", "2"], "not both"),
    ],
)
def test_bad_pattern_files_are_refused_in_one_line(tmp_path, capsys, rows, extra, message):
    path = _pattern_file(tmp_path, rows)
    action = "swath" if extra else "fit"
    code, _, err = run(capsys, "pattern", action, path, *extra)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_plan_takes_an_objective_for_spray_and_pieces_only(court, capsys):
    lengths = {}
    for objective in ("time", "length"):
        code, text, err = run(
            capsys, "plan", court, "--radius", "2", "--design", "contour", "--objective", objective
        )
        assert code == 0, err
        assert "reachable coverage              1.0000" in text
        lengths[objective] = float(re.search(r"path length\s+([0-9.]+)", text).group(1))
    assert lengths["length"] <= lengths["time"]
    code, _, err = run(capsys, "plan", court, "--radius", "2", "--objective", "length", "--method", "paper")
    assert code == 2 and "--objective belongs to methods 'spray' and 'pieces'" in err
    with pytest.raises(SystemExit) as refused:  # argparse refuses it before the planner runs
        run(capsys, "plan", court, "--radius", "2", "--objective", "fuel")
    assert refused.value.code == 2 and "invalid choice: 'fuel'" in capsys.readouterr().err


def test_plan_takes_a_design_for_spray_only(court, capsys):
    code, text, err = run(capsys, "plan", court, "--radius", "2", "--design", "contour")
    assert code == 0, err
    assert "reachable coverage              1.0000" in text
    code, _, err = run(capsys, "plan", court, "--radius", "2", "--design", "contour", "--method", "paper")
    assert code == 2 and "belong to method 'spray'" in err
