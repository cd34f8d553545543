"""``sprayplan demo``: plan the built-in basketball court and write every file."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..api import DEFAULT_METHOD, plan
from ..planners import available
from .common import autopilot_report, describe_footprint, format_dose, format_figures, judge


def add_parser(commands) -> None:
    d = commands.add_parser("demo", help="plan the built-in basketball court example")
    d.add_argument("--out", default="sprayplan-demo", help="output directory")
    d.add_argument("--method", default=DEFAULT_METHOD, choices=available())
    d.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..experiments import demo
    from ..io.atomic import write_text
    from ..io.export import export
    from ..io.geojson import field_to_geojson
    from ..plots.dose import save_dose_png
    from ..plots.plans import save_mission_png, save_plan_png
    from ..vehicle.mission import MissionOptions, build_mission

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    field = demo.court_field()
    radius = demo.SPRINKLER.radius(demo.ALTITUDE_M)
    start = field.to_local(np.array([[demo.COURT_CENTRE.lat, demo.COURT_CENTRE.lon]]))[0]
    result = plan(
        field,
        sprinkler=demo.SPRINKLER,
        start=start,
        end=start,
        method=args.method,
        altitude=demo.ALTITUDE_M,
        speed=demo.SPEED_MPS,
    )
    options = MissionOptions()
    judged = judge(result, options, 1.0)
    figures, report = judged.figures, judged.report
    files = ["plan.geojson", "plan.kml"]
    if args.method in ("spray", "paper"):
        files += ["plan.waypoints", "plan.plan", "plan.fence", "plan.fen"]
    for name in files:
        export(result, out / name, options, figures)
    save_plan_png(
        result,
        out / "plan.png",
        title=f"{field.name}, {result.method}: sprinkler A = {demo.SPRINKLER.a}, B = {demo.SPRINKLER.b} "
        f"at {demo.ALTITUDE_M:g} m",
    )
    save_mission_png(result, build_mission(result, options), out / "mission.png")
    for name, latlon in (("court.geojson", demo.court_latlon()), ("hectare.geojson", demo.hectare_latlon())):
        write_text(out / name, json.dumps(field_to_geojson(latlon, name.split(".")[0])) + "\n")
    plaza = []
    for role, rings in demo.plaza_rings().items():
        for latlon in rings:
            feature = field_to_geojson(latlon, "plaza" if role == "field" else role)
            if role != "field":
                feature["properties"]["role"] = role
            plaza.append(feature)
    write_text(out / "plaza.geojson", json.dumps({"type": "FeatureCollection", "features": plaza}) + "\n")
    files += ["court.geojson", "hectare.geojson", "plaza.geojson"]
    table = format_figures(figures, report.figures.flight_time_s)
    table += "\n" + format_dose(figures.dose, judged.dose_figures)
    save_dose_png(result, judged.dose, judged.dose_figures, out / "dose.png")
    summary = (
        f"# sprayplan demo: {field.name}\n\n"
        f"- field: {demo.COURT_LENGTH_M:g} m x {demo.COURT_WIDTH_M:g} m centred on "
        f"{demo.COURT_CENTRE.lat}, {demo.COURT_CENTRE.lon}\n"
        f"- sprinkler: A = {demo.SPRINKLER.a}, B = {demo.SPRINKLER.b} 1/m at "
        f"{demo.ALTITUDE_M:g} m: footprint radius {radius:.3f} m\n"
        f"- method: {result.method}, speed {demo.SPEED_MPS:g} m/s"
        + ("" if result.footprint.is_circle else f"; {describe_footprint(result)}")
        + f"\n\n```\n{table}\n{autopilot_report(result, options, 1.0, report)}\n```\n"
    )
    write_text(out / "summary.md", summary)
    print(summary.rstrip())
    names = [*files, "plan.png", "mission.png", "dose.png", "summary.md"]
    print(f"\nwrote {', '.join(str(out / n) for n in names)}")
    return 0
