"""The random-polygon experiment: generator, runner, tables and figures."""

import csv
import json
import math
import statistics

import numpy as np
import pytest
from shapely.geometry import Polygon

from sprayplan.cli import main
from sprayplan.experiments.generator import is_strictly_convex, paper_polygons, random_convex_polygon
from sprayplan.experiments.tables import STATISTICS, finite_mean


def test_generated_polygons_are_strictly_convex_with_radii_in_range():
    polygons = paper_polygons(seed=11, per_shape=20)
    assert [n for n, _ in polygons] == [n for n in range(3, 11) for _ in range(20)]
    for n, ring in polygons:
        assert ring.shape == (n, 2)
        assert is_strictly_convex(ring)
        assert Polygon(ring).is_valid and Polygon(ring).exterior.is_ccw
        radii = np.hypot(ring[:, 0], ring[:, 1])
        assert np.all(radii >= 20.0) and np.all(radii <= 21.0)
        angles = np.unwrap(np.arctan2(ring[:, 1], ring[:, 0]))
        assert angles[0] == 0.0 and np.all(np.diff(angles) > 0) and angles[-1] < 2 * math.pi


def test_same_seed_same_polygons_other_seed_others():
    a = paper_polygons(seed=5)
    b = paper_polygons(seed=5)
    c = paper_polygons(seed=6)
    assert all(np.array_equal(x, y) for (_, x), (_, y) in zip(a, b, strict=True))
    assert not all(np.array_equal(x, y) for (_, x), (_, y) in zip(a, c, strict=True))


def test_non_convex_draws_are_redrawn():
    # with 10-rad additions almost every draw has a step beyond pi; the result stays convex
    from sprayplan.experiments.generator import PolygonSpec

    rng = np.random.default_rng(0)
    for _ in range(20):
        ring = random_convex_polygon(5, rng, PolygonSpec(max_angle_add=3.0))
        assert is_strictly_convex(ring)


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp")
    code = main(
        [
            "experiment",
            "random-polygons",
            "--per-shape",
            "1",
            "--repeats",
            "1",
            "--radius",
            "5",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    return out


def test_outputs_exist(small_run):
    for name in ("results.json", "table.md", "table.csv", "examples.png", "comparison.png", "summary.png"):
        assert (small_run / name).stat().st_size > 200, name


def test_results_json_reads_back(small_run):
    document = json.loads((small_run / "results.json").read_text())
    cases = document["cases"]
    assert len(cases) == 3 * 8
    keys = {"method", "n", "polygon", "r", "start", "end", "waypoints", "spray", "plan_ms", "figures"}
    for case in cases:
        assert keys <= set(case)
        assert len(case["spray"]) == len(case["waypoints"]) - 1
        assert case["waypoints"][0] == case["start"] and case["waypoints"][-1] == case["end"]
        assert len(case["polygon"]) == case["n"]
        assert case["figures"]["path_length_m"] > 0
    assert document["meta"]["methods"] == ["paper", "torres", "choset"]


def _figure(case: dict, name: str) -> float:
    """A figure of a results.json case, ``dose.x`` from its dose (NaN where it has none)."""
    if name == "plan_ms":
        return case["plan_ms"]
    if name.startswith("dose."):
        dose = case["figures"]["dose"]
        return math.nan if dose is None else dose[name.removeprefix("dose.")]
    return case["figures"][name]


def test_every_table_mean_equals_recomputation_from_results(small_run):
    cases = json.loads((small_run / "results.json").read_text())["cases"]
    with open(small_run / "table.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["n"] for r in rows] == [str(n) for n in range(3, 11)] + ["all"]
    reducers = {
        "fmean": statistics.fmean,
        "max": max,
        "median": statistics.median,
        "finite_mean": finite_mean,
    }
    checked = 0
    for row in rows:
        for method in ("paper", "torres", "choset"):
            chosen = [
                c for c in cases if c["method"] == method and (row["n"] == "all" or str(c["n"]) == row["n"])
            ]
            for stat in STATISTICS:
                values = [_figure(c, stat.figure) for c in chosen]
                expected = reducers[stat.reduce.__name__](values)
                assert float(row[f"{method}_{stat.key}"]) == pytest.approx(
                    expected, rel=1e-9, abs=1e-12, nan_ok=True
                )
                checked += 1
    assert checked == 9 * 3 * len(STATISTICS)


def test_paper_method_is_safe_and_complete_in_the_experiment(small_run):
    cases = json.loads((small_run / "results.json").read_text())["cases"]
    for case in (c for c in cases if c["method"] == "paper"):
        assert case["figures"]["excursion_outside_eroded_m"] <= 1e-6
        assert case["figures"]["coverage_reachable"] >= 0.999


def test_unknown_method_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["experiment", "random-polygons", "--methods", "paper,nope", "--out", str(tmp_path)])
    assert info.value.code == 2
    assert "nope" in capsys.readouterr().err


def test_paper_radius_sweep(tmp_path):
    code = main(
        [
            "experiment",
            "paper-radius",
            "--radii",
            "5,6",
            "--methods",
            "paper",
            "--per-shape",
            "1",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    with open(tmp_path / "radius_fit.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 * 8
    assert "| paper |" in (tmp_path / "radius_fit.md").read_text()
