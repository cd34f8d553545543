"""The autopilot model against ArduCopter SITL, field by field.

    python benchmarks/sitl_calibration.py            # every field, two vehicles at a time
    python benchmarks/sitl_calibration.py --only L,U --jobs 1

Each field is planned by ``spray``, its mission written as ``sprayplan plan --mission``
writes it (default options: 1 s holds where the flight would otherwise lose coverage),
uploaded with ``sprayplan upload`` to a fresh ArduCopter SITL (``../shared/sitl``, speedup
10, ``WP_YAW_BEHAVIOR`` 0, ``SPRAY_SPEED_MIN`` as ``sprayplan plan`` advises it), standing at
the plan's take-off point, and flown from ``MISSION_START`` to disarming. The same mission
is flown by the autopilot model (:func:`sprayplan.vehicle.autopilot.fly`), and both flights
are judged by the same function (:func:`sprayplan.evaluate.flown.judge_track`): flight
time, reachable coverage, off-target area and each corner's cut (distance from the
waypoint to the flown path). Writes ``table.md``, ``table.csv``, ``results.json`` and
``model-vs-sitl.png`` to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from shapely.geometry import Point, Polygon, box
from tqdm import tqdm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import sprayplan  # noqa: E402
from sprayplan.core.field import Field  # noqa: E402
from sprayplan.evaluate.flown import judge_track, recommend_spray_speed_min  # noqa: E402
from sprayplan.experiments import demo  # noqa: E402
from sprayplan.experiments.fields import catalogue  # noqa: E402
from sprayplan.experiments.random_polygons import paper_cases  # noqa: E402
from sprayplan.geometry.geodesy import GeodeticPoint  # noqa: E402
from sprayplan.io.export import export  # noqa: E402
from sprayplan.plots.plans import new_figure, save_figure  # noqa: E402
from sprayplan.vehicle.autopilot import AutopilotModel, fly  # noqa: E402
from sprayplan.vehicle.mission import MissionOptions, mission_holds  # noqa: E402
from tests import sitl  # noqa: E402

ORIGIN = GeodeticPoint(*sitl.HOME[:2])
SITL_PARAMS = {"WP_YAW_BEHAVIOR": 0}


@dataclass(frozen=True)
class Case:
    name: str
    polygon: Polygon
    radius: float | None
    speed: float
    no_spray: tuple = ()
    sprinkler: bool = False  # the demo's elliptical sprinkler at its altitude
    keywords: dict = field(default_factory=dict)


def cases() -> list[Case]:
    named = {f.name: f for f in catalogue(random_fields=2)}
    paper = paper_cases(2021, 5)
    chosen = [
        Case("court, elliptical sprinkler", Polygon(demo.court_field().polygon), None, 2.0, sprinkler=True),
        Case("rectangle 60 x 30", box(0, 0, 60, 30), 2.5, 4.0),
        Case("hectare", box(0, 0, 100, 100), 5.0, 4.0),
        Case("round plaza, 64 vertices", Point(0.0, 0.0).buffer(20.0, quad_segs=16), 2.5, 4.0),
        # as GIS software draws a circle: planned on 128 of its vertices, and as drawn
        Case("round plaza, 256 vertices", Point(0.0, 0.0).buffer(20.0, quad_segs=64), 2.5, 4.0),
        Case(
            "round plaza, 256 vertices as drawn",
            Point(0.0, 0.0).buffer(20.0, quad_segs=64),
            2.5,
            4.0,
            keywords={"simplify": 0},
        ),
    ]
    for index, radius, speed in (
        (5, 5.0, 4.0),
        (15, 5.0, 4.0),
        (25, 5.0, 2.0),
        (10, 2.5, 2.0),
        (20, 2.5, 4.0),
        (39, 2.5, 2.0),
    ):
        case = paper[index]
        chosen.append(
            Case(
                f"paper {len(case.polygon)}-gon #{index}, r = {radius:g}",
                Polygon(case.polygon),
                radius,
                speed,
            )
        )
    for name, radius, speed in (
        ("L", 2.5, 2.0),
        ("U", 2.5, 4.0),
        ("comb", 2.5, 2.0),
        ("ring", 5.0, 4.0),
        ("courtyard with fountain", 2.5, 2.0),
        ("court with obstacle", 2.5, 2.0),
        ("field with no-spray strip", 2.5, 4.0),
        ("T-junction with bench", 2.5, 4.0),
        ("random star 1", 2.5, 2.0),
        ("random star 2", 2.5, 4.0),
        ("plaza with two planters", 2.5, 2.0),
    ):
        test = named[name]
        chosen.append(Case(name, test.polygon, radius, speed, tuple(test.no_spray)))
    return chosen


def plan_of(case: Case):
    field = Field.from_local(case.polygon, ORIGIN, case.name, no_spray=case.no_spray)
    if case.sprinkler:
        start = field.to_local(np.array([[demo.COURT_CENTRE.lat, demo.COURT_CENTRE.lon]]))[0]
        return sprayplan.plan(
            field,
            sprinkler=demo.SPRINKLER,
            altitude=demo.ALTITUDE_M,
            speed=case.speed,
            start=start,
            end=start,
        )
    return sprayplan.plan(field, radius=case.radius, speed=case.speed, **case.keywords)


def corner_cuts(points: np.ndarray, altitudes: np.ndarray, waypoints: np.ndarray) -> np.ndarray:
    """Distance (m) from each inner waypoint to the flown path at flight altitude."""
    aloft = points[altitudes > 0.8 * altitudes.max()]
    return np.array([np.min(np.hypot(*(aloft - w).T)) for w in waypoints[1:-1]])


def run(case: Case, out: Path | None = None) -> dict:
    plan = plan_of(case)
    options = MissionOptions()
    holds = mission_holds(plan, options)
    advised, _ = recommend_spray_speed_min(plan, holds=holds)
    model = fly(plan, model=AutopilotModel(spray_speed_min=advised), holds=holds)
    lat, lon = plan.field.to_geodetic(plan.start)[0]
    params = {**SITL_PARAMS, "SPRAY_SPEED_MIN": round(advised * 100)}
    with tempfile.TemporaryDirectory(prefix="sprayplan-sitl-") as scratch:
        mission = export(plan, Path(scratch) / "mission.waypoints", options)
        began = time.monotonic()
        with sitl.Vehicle(Path(scratch) / "vehicle", home=(lat, lon, sitl.HOME[2])) as vehicle:
            telemetry, _, started = sitl.fly_mission(vehicle, mission, params, timeout=3600)
        wall = time.monotonic() - began
    track = sitl.as_track(telemetry, plan.field, started)
    if out is not None:  # both flights, to look at where they differ
        tracks = out / "tracks"
        tracks.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(
            tracks / f"{case.name.replace(' ', '_').replace(',', '').replace('#', '')}.npz",
            **{f"sitl_{k}": getattr(track, k) for k in ("time", "points", "altitudes", "pumping")},
            **{f"model_{k}": getattr(model.track, k) for k in ("time", "points", "altitudes", "pumping")},
            holds=holds,
        )
    sitl_time = telemetry.disarmed_at() - started
    flown, modelled = judge_track(plan, track), judge_track(plan, model.track)
    cut_sitl = corner_cuts(track.points, track.altitudes, plan.waypoints)
    cut_model = corner_cuts(model.points, model.altitudes, plan.waypoints)
    return {
        "name": case.name,
        "radius": plan.radius,
        "speed": case.speed,
        "waypoints": len(plan.waypoints),
        "holds": int(np.count_nonzero(holds)),
        "spray_speed_min_cms": round(advised * 100),
        "sitl_time_s": sitl_time,
        "model_time_s": float(model.time[-1]),
        "time_error": float(model.time[-1] / sitl_time - 1.0),
        "sitl_reachable": flown.coverage_reachable,
        "model_reachable": modelled.coverage_reachable,
        "coverage_error": modelled.coverage_reachable - flown.coverage_reachable,
        "max_cut_sitl_m": float(cut_sitl.max(initial=0.0)),
        "max_cut_model_m": float(cut_model.max(initial=0.0)),
        "max_cut_difference_m": float(np.abs(cut_sitl - cut_model).max(initial=0.0)),
        "sitl_excursion_field_m": flown.excursion_outside_field_m,
        "sitl_excursion_eroded_m": flown.excursion_outside_eroded_m,
        "sitl_off_target_m2": flown.off_target_area_m2,
        "model_off_target_m2": modelled.off_target_area_m2,
        "wall_s": wall,
    }


COLUMNS = [
    ("field", "name", "{}"),
    ("r (m)", "radius", "{:.2f}"),
    ("v (m/s)", "speed", "{:g}"),
    ("waypoints", "waypoints", "{}"),
    ("holds", "holds", "{}"),
    ("SPRAY_SPEED_MIN", "spray_speed_min_cms", "{}"),
    ("SITL time (s)", "sitl_time_s", "{:.1f}"),
    ("model time (s)", "model_time_s", "{:.1f}"),
    ("time error", "time_error", "{:+.1%}"),
    ("SITL reach. cov.", "sitl_reachable", "{:.4f}"),
    ("model reach. cov.", "model_reachable", "{:.4f}"),
    ("cut SITL / model (m)", None, None),
    ("worst cut diff. (m)", "max_cut_difference_m", "{:.2f}"),
    ("SITL exc. M / M' (m)", None, None),
    ("off-target SITL / model (m²)", None, None),
]


def cell(row: dict, key, form, title) -> str:
    if title.startswith("cut SITL"):
        return f"{row['max_cut_sitl_m']:.2f} / {row['max_cut_model_m']:.2f}"
    if title.startswith("off-target"):
        return f"{row['sitl_off_target_m2']:.2f} / {row['model_off_target_m2']:.2f}"
    if title.startswith("SITL exc."):
        return f"{row['sitl_excursion_field_m']:.2f} / {row['sitl_excursion_eroded_m']:.2f}"
    return form.format(row[key])


def write(rows: list[dict], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(rows, indent=1))
    with open(out / "table.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| " + " | ".join(t for t, _, _ in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for row in rows:
        lines.append("| " + " | ".join(cell(row, k, f, t) for t, k, f in COLUMNS) + " |")
    errors = np.array([r["time_error"] for r in rows])
    coverage = np.array([r["coverage_error"] for r in rows])
    cuts = np.array([r["max_cut_difference_m"] for r in rows])
    summary = (
        f"\n{len(rows)} fields, {datetime.date.today()}: model time within "
        f"{np.abs(errors).max():.1%} of SITL "
        f"(mean {errors.mean():+.1%}, mean |error| {np.abs(errors).mean():.1%}); reachable coverage within "
        f"{np.abs(coverage).max():.4f}; corner cuts within {cuts.max():.2f} m."
    )
    (out / "table.md").write_text("\n".join(lines) + "\n" + summary + "\n")
    print("\n".join(lines) + "\n" + summary)
    fig = new_figure(figsize=(6, 5))
    ax = fig.add_subplot()
    sitl_t = [r["sitl_time_s"] for r in rows]
    ax.scatter(sitl_t, [r["model_time_s"] for r in rows], color="#1f77b4")
    top = max(sitl_t) * 1.05
    ax.plot([0, top], [0, top], color="k", lw=0.8)
    ax.fill_between(
        [0, top], [0, 0.95 * top], [0, 1.05 * top], color="#2ca02c", alpha=0.15, label="within 5 %"
    )
    ax.set(
        xlabel="ArduCopter SITL flight time (s)",
        ylabel="model flight time (s)",
        title="autopilot model vs SITL",
    )
    ax.legend()
    save_figure(fig, out / "model-vs-sitl.png")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=2, help="vehicles flying at once (default 2)")
    parser.add_argument("--only", help="comma-separated field names")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "out" / "sitl"))
    args = parser.parse_args()
    if not sitl.available():
        print(f"skipped: {sitl.why_missing()}")
        return 0
    chosen = cases()
    if args.only:
        wanted = {args.only, *args.only.split(",")}  # a name may hold a comma itself
        chosen = [c for c in chosen if c.name in wanted]
    out = Path(args.out)
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(
            tqdm(
                pool.map(run, chosen, [out] * len(chosen)),
                total=len(chosen),
                desc="SITL flights",
                unit="field",
            )
        )
    write(rows, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
