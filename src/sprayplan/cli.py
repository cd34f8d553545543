"""Command line: ``sprayplan plan | fit | demo``.

Errors in the input print one line, ``sprayplan: error: ...``, and exit with code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import __version__
from .api import DEFAULT_ALTITUDE_M, DEFAULT_METHOD, plan
from .errors import InputError, SprayplanError
from .evaluate import Figures, evaluate
from .field import Field
from .flight import Vehicle
from .geodesy import check_latlon
from .planners import available
from .sprinkler import Paraboloid

EXIT_USAGE = 2


def _latlon(text: str) -> tuple[float, float]:
    try:
        lat, lon = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LAT,LON in degrees, got {text!r}") from None
    try:
        check_latlon(lat, lon)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return lat, lon


def _pair(text: str) -> tuple[float, float]:
    try:
        a, b = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers A,B, got {text!r}") from None
    return a, b


def format_figures(figures: Figures) -> str:
    """The judge's figures as a small aligned table."""
    rows = [
        ("path length", f"{figures.path_length_m:.1f} m"),
        ("flight time (model)", f"{figures.flight_time_s:.0f} s"),
        ("turns", f"{figures.turns}"),
        ("coverage of field", f"{figures.coverage_field:.4f}"),
        ("reachable coverage", f"{figures.coverage_reachable:.4f}"),
        ("efficiency", f"{figures.efficiency:.3f}"),
        ("excursion outside field", f"{figures.excursion_outside_field_m:.3f} m"),
        ("excursion outside eroded field", f"{figures.excursion_outside_eroded_m:.3f} m"),
        ("off-target area", f"{figures.off_target_area_m2:.2f} m^2"),
    ]
    width = max(len(name) for name, _ in rows)
    return "\n".join(f"{name:<{width}}  {value}" for name, value in rows)


def describe_footprint(result) -> str:
    f = result.footprint
    heading = 90.0 - math.degrees(f.heading)  # ENU angle from east to compass bearing
    return (
        f"footprint ellipse {f.semi_x:.2f} m (nose) x {f.semi_y:.2f} m, heading held at "
        f"{heading % 360.0:.1f} deg (compass)"
    )


def _footprint_args(args: argparse.Namespace) -> dict:
    """``plan()`` keywords for the footprint: a radius, or a sprinkler flown at an altitude."""
    if args.paraboloid is not None:
        if args.altitude is None:
            raise InputError("--paraboloid needs --altitude H to give the footprint")
        if args.radius is not None:
            raise InputError("give either --radius or --altitude with --paraboloid, not both")
        return {"sprinkler": Paraboloid(*args.paraboloid), "altitude": args.altitude}
    if args.radius is None:
        raise InputError("give the footprint: --radius R, or --altitude H --paraboloid A,B")
    return {
        "radius": args.radius,
        "altitude": args.altitude if args.altitude is not None else DEFAULT_ALTITUDE_M,
    }


def _planner_options(args: argparse.Namespace) -> dict:
    options = {}
    if getattr(args, "corner_altitude", None) is not None:
        options["corner_altitude"] = args.corner_altitude
    if getattr(args, "completion", None) is not None:
        options["completion"] = args.completion
    if options and args.method != "spray":
        raise InputError(f"--corner-altitude and --completion belong to method 'spray', not {args.method!r}")
    return options


def _local(field: Field, latlon: tuple[float, float] | None) -> np.ndarray | None:
    return None if latlon is None else field.to_local(np.array([latlon]))[0]


def _mission_options(args: argparse.Namespace):
    from .mission import MissionOptions

    return MissionOptions(
        firmware=args.firmware,
        actuator=args.actuator,
        end_action=args.end_action,
        corner_hold=args.corner_hold,
    )


def autopilot_report(result, options, spray_speed_min: float) -> str:
    """What the autopilot model says the drone really achieves, and the advice it gives."""
    from .autopilot import AutopilotModel, corner_stops, recommend_spray_speed_min

    stops = corner_stops(result, options.corner_hold_turn) if options.corner_hold > 0 else None
    model = AutopilotModel(spray_speed_min=spray_speed_min)
    from .autopilot import flown_figures

    flown = flown_figures(result, model=model, stops=stops, hold=options.corner_hold)
    advice, advised = recommend_spray_speed_min(result, model=model, stops=stops, hold=options.corner_hold)
    lines = [
        "autopilot model (corners rounded, sprayer off below "
        f"SPRAY_SPEED_MIN = {spray_speed_min * 100:.0f} cm/s)" + (" of mission 1:" if result.pieces else ":"),
        f"  flown reachable coverage {flown.coverage_reachable:.4f}, coverage of field "
        f"{flown.coverage_field:.4f}, flight time {flown.flight_time_s:.0f} s, "
        f"pump paused over {flown.pump_paused_m:.1f} m",
        f"  advice: SPRAY_SPEED_MIN = {advice * 100:.0f} cm/s (flown reachable coverage "
        f"{advised.coverage_reachable:.4f})"
        + (
            ""
            if options.corner_hold > 0
            else "; --corner-hold 1 stops on sharp corners instead of cutting them"
        ),
    ]
    return "\n".join(lines)


def _resources(args: argparse.Namespace):
    from .sorties import Resources

    if args.tank is None and args.battery is None:
        if args.rate is not None or args.flow is not None:
            raise InputError("--rate and --flow need --tank (and/or --battery) to cut the plan into sorties")
        return None
    return Resources(
        tank=args.tank, battery=args.battery, reserve=args.reserve, rate=args.rate, flow=args.flow
    )


def format_sorties(result) -> str:
    rows = [("sortie", "liquid (L)", "time", "distance (m)", "sprayed (m^2)")]
    for k, s in enumerate(result.sorties, start=1):
        minutes, seconds = divmod(round(s.time), 60)
        rows.append(
            (
                str(k),
                f"{s.liquid:.2f}",
                f"{minutes}:{seconds:02d}",
                f"{s.distance:.0f}",
                f"{s.sprayed_area:.0f}",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows)


def _numbered(path: Path, k: int) -> Path:
    return path.with_name(f"{path.stem}-{k}{path.suffix}")


def command_plan(args: argparse.Namespace) -> int:
    from .export import MISSION_SUFFIXES, check_flyable, check_outputs, export, flights
    from .formats import read_field

    outputs = check_outputs(([args.output] if args.output else []) + list(args.mission))
    options = _mission_options(args)
    field = read_field(args.field, args.no_spray)
    result = plan(
        field,
        start=_local(field, args.start),
        end=_local(field, args.end),
        method=args.method,
        vehicle=Vehicle(speed=args.speed),
        allow_hover=args.allow_hover,
        margin=args.margin,
        resources=_resources(args),
        refill=_local(field, args.refill),
        **_footprint_args(args),
        **_planner_options(args),
    )
    figures = evaluate(result)
    missions = flights(result)
    if any(p.suffix.lower() in MISSION_SUFFIXES for p in outputs):
        for mission in missions:
            check_flyable(mission)  # before writing anything
    cut = any(len(m.sorties) > 1 for m in result.missions)
    written = []
    for path in outputs:
        if len(missions) > 1 and (cut or path.suffix.lower() in MISSION_SUFFIXES):
            for k, mission in enumerate(missions, start=1):
                written.append(export(mission, _numbered(path, k), options, evaluate(mission)))
        else:
            written.append(export(result, path, options, figures))  # every piece in one file
    if args.png:
        from .plot import save_plan_png, save_sorties_png

        title = f"{field.name}: {result.method}, r = {result.radius:.2f} m"
        if len(result.sorties) > 1:
            save_sorties_png(result, args.png, title=f"{title}, {len(result.sorties)} sorties")
        else:
            save_plan_png(result, args.png, title=title)
        written.append(Path(args.png))
    print(
        f"{field.name}: method {result.method}, footprint radius {result.radius:.3f} m, "
        f"altitude {result.altitude:g} m, {len(result.waypoints)} waypoints"
        + (f", margin {args.margin:g} m" if args.margin else "")
    )
    if not result.footprint.is_circle:
        print(describe_footprint(result))
    for note in result.notes:
        print(f"note: {note}")
    print(format_figures(figures))
    if result.sorties:
        print(format_sorties(result))
    if not result.hover:
        print(autopilot_report(result, options, args.spray_speed_min))
    print(
        "wrote " + ", ".join(map(str, written))
        if written
        else "no output file requested (-o, --mission, --png)"
    )
    return 0


def command_upload(args: argparse.Namespace) -> int:
    from .formats.qgcplan import read_missions
    from .formats.waypoints import read_items
    from .mavlink import mavlink
    from .upload import Link, upload

    path = Path(args.mission)
    suffix = path.suffix.lower()
    if suffix == ".plan":
        missions = read_missions(path)
    elif suffix in (".waypoints", ".fence"):
        items = read_items(path)
        fence = suffix == ".fence" or all(5000 <= i.command < 5100 for i in items)
        missions = [(mavlink.MAV_MISSION_TYPE_FENCE if fence else mavlink.MAV_MISSION_TYPE_MISSION, items)]
    else:
        raise InputError(f"{path}: upload takes a .waypoints, .fence or .plan file")
    link = Link(timeout=args.timeout, retries=args.retries, heartbeat_timeout=args.wait)
    upload(args.connect, missions, link, progress=print)
    return 0


def command_fit(args: argparse.Namespace) -> int:
    from .formats.drops import read_drops
    from .sprinkler import fit_paraboloid

    fit = fit_paraboloid(read_drops(args.drops), altitude=args.altitude)
    h_text = (
        f"{fit.altitude:.4f} +/- {fit.altitude_stderr:.4f} m (fitted)"
        if fit.altitude_stderr is not None
        else f"{fit.altitude:g} m (given)"
    )
    print(f"drops       {fit.n_points}")
    print(f"A           {fit.a:.5f} +/- {fit.a_stderr:.5f} 1/m")
    print(f"B           {fit.b:.5f} +/- {fit.b_stderr:.5f} 1/m")
    print(f"h           {h_text}")
    print(f"residual    {fit.rms:.4f} m RMS")
    footprint = fit.paraboloid.footprint(fit.altitude)
    print(
        f"footprint   ellipse {footprint.semi_axis_x:.3f} x {footprint.semi_axis_y:.3f} m "
        f"(semi-axes), inscribed radius r = {fit.radius:.3f} m"
    )
    return 0


def command_demo(args: argparse.Namespace) -> int:
    from . import demo
    from .atomic import write_text
    from .export import export
    from .mission import MissionOptions, build_mission
    from .plot import save_mission_png, save_plan_png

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
    figures = evaluate(result)
    options = MissionOptions()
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
    from .formats.geojson import field_to_geojson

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
    table = format_figures(figures)
    summary = (
        f"# sprayplan demo: {field.name}\n\n"
        f"- field: {demo.COURT_LENGTH_M:g} m x {demo.COURT_WIDTH_M:g} m centred on "
        f"{demo.COURT_CENTRE.lat}, {demo.COURT_CENTRE.lon}\n"
        f"- sprinkler: A = {demo.SPRINKLER.a}, B = {demo.SPRINKLER.b} 1/m at "
        f"{demo.ALTITUDE_M:g} m: footprint radius {radius:.3f} m\n"
        f"- method: {result.method}, speed {demo.SPEED_MPS:g} m/s"
        + ("" if result.footprint.is_circle else f"; {describe_footprint(result)}")
        + f"\n\n```\n{table}\n{autopilot_report(result, options, 1.0)}\n```\n"
    )
    write_text(out / "summary.md", summary)
    print(summary.rstrip())
    print(f"\nwrote {', '.join(str(out / n) for n in [*files, 'plan.png', 'mission.png', 'summary.md'])}")
    return 0


def _methods(text: str) -> list[str]:
    from .experiments.runner import parse_method

    names = [name.strip() for name in re.split(r",(?![^,:]*=)", text) if name.strip()]
    unknown = [name for name in names if parse_method(name)[0] not in available()]
    if not names or unknown:
        raise argparse.ArgumentTypeError(
            f"unknown method(s) {', '.join(unknown) or text!r}; known: {', '.join(available())}"
        )
    return names


def _report_experiment(out: Path, records: list) -> int:
    print((out / "table.md").read_text(encoding="utf-8"))
    print(
        f"{len(records)} plans; wrote results.json, table.md, table.csv, examples.png, "
        f"comparison.png, summary.png to {out}"
    )
    return 0


def command_experiment_random(args: argparse.Namespace) -> int:
    from .experiments.random_polygons import run_random_polygons

    out = Path(args.out)
    records = run_random_polygons(
        out,
        radius=args.radius,
        seed=args.seed,
        per_shape=args.per_shape,
        methods=args.methods,
        speed=args.speed,
        altitude=args.altitude,
        repeats=args.repeats,
    )
    return _report_experiment(out, records)


def command_experiment_nonconvex(args: argparse.Namespace) -> int:
    from .experiments.nonconvex import run_nonconvex

    out = Path(args.out)
    records = run_nonconvex(
        out,
        radius=args.radius,
        seed=args.seed,
        random_fields=args.random_fields,
        methods=args.methods,
        speed=args.speed,
        repeats=args.repeats,
    )
    return _report_experiment(out, records)


def command_experiment_radius(args: argparse.Namespace) -> int:
    from .experiments.paper_radius import parse_radii, sweep_radius

    try:
        radii = parse_radii(args.radii)
    except ValueError:
        raise InputError(
            f"--radii: expected START:STOP:STEP or a list R1,R2,..., got {args.radii!r}"
        ) from None
    if len(radii) == 0 or not np.all(np.isfinite(radii)) or np.any(radii <= 0):
        raise InputError(f"--radii must give positive radii, got {args.radii!r}")
    out = Path(args.out)
    sweep_radius(out, radii, args.methods, args.seed, args.per_shape)
    print((out / "radius_fit.md").read_text(encoding="utf-8"))
    print(f"wrote radius_fit.csv, radius_fit.md, radius_fit.png to {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sprayplan", description="Coverage path planning for spraying drones."
    )
    parser.add_argument("--version", action="version", version=f"sprayplan {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    commands = parser.add_subparsers(dest="command", required=True)

    p = commands.add_parser("plan", help="plan a field and write the path as GeoJSON")
    p.add_argument("field", help="field file: .geojson/.json (lon,lat) or .csv (lat,lon)")
    p.add_argument("--radius", type=float, help="footprint radius in metres")
    p.add_argument(
        "--altitude",
        type=float,
        help=f"flight altitude in metres (default {DEFAULT_ALTITUDE_M:g} with --radius)",
    )
    p.add_argument("--paraboloid", type=_pair, metavar="A,B", help="sprinkler envelope coefficients (1/m)")
    p.add_argument("--method", default=DEFAULT_METHOD, choices=available())
    p.add_argument(
        "--no-spray",
        metavar="FILE",
        help="polygons not to spray (flown over with the sprayer off), in any field format",
    )
    p.add_argument("--start", type=_latlon, metavar="LAT,LON", help="take-off point")
    p.add_argument("--end", type=_latlon, metavar="LAT,LON", help="landing point")
    p.add_argument("--speed", type=float, default=2.0, help="cruise speed in m/s (default 2)")
    p.add_argument(
        "--allow-hover",
        action="store_true",
        help="accept a single hover point when no footprint fits in the field",
    )
    p.add_argument("-o", "--output", help="GeoJSON of the path, spray flags and figures")
    p.add_argument(
        "--mission",
        action="append",
        default=[],
        metavar="OUT",
        help="write a file, format by suffix: .waypoints .plan .fence .fen .kml .geojson "
        "(repeat for several)",
    )
    p.add_argument("--firmware", choices=["ardupilot", "px4"], default="ardupilot")
    p.add_argument("--actuator", type=int, default=1, help="PX4: actuator output of the pump, 1..6")
    p.add_argument(
        "--end-action",
        choices=["land", "rtl"],
        default="land",
        help="land at the end point (default) or return to launch",
    )
    p.add_argument(
        "--corner-hold",
        type=float,
        default=1.0,
        metavar="SECONDS",
        help="hold at sprayed turns sharper than 30 deg so corners are not cut (0: fly through)",
    )
    p.add_argument(
        "--margin",
        type=float,
        default=0.0,
        metavar="M",
        help="metres added to the erosion for tracking and GPS error (default 0)",
    )
    p.add_argument("--tank", type=float, metavar="LITRES", help="tank volume: cut the plan into sorties")
    p.add_argument("--battery", type=float, metavar="MINUTES", help="usable flight time per battery")
    p.add_argument(
        "--reserve",
        type=float,
        default=2.0,
        metavar="MINUTES",
        help="battery minutes kept in reserve (default 2)",
    )
    p.add_argument("--rate", type=float, metavar="L_PER_HA", help="application rate, litres per hectare")
    p.add_argument("--flow", type=float, metavar="L_PER_MIN", help="fixed pump flow instead of a rate")
    p.add_argument(
        "--refill",
        type=_latlon,
        metavar="LAT,LON",
        help="where to refill and swap batteries (default: take-off)",
    )
    p.add_argument(
        "--spray-speed-min",
        type=float,
        default=1.0,
        metavar="M_PER_S",
        help="the autopilot's SPRAY_SPEED_MIN for the flight model (default 1 m/s)",
    )
    p.add_argument("--png", help="also draw the plan to this PNG")
    p.set_defaults(run=command_plan)

    f = commands.add_parser("fit", help="fit the sprinkler paraboloid to drop data")
    f.add_argument("drops", help="CSV with columns x,y,z in metres")
    f.add_argument("--altitude", type=float, help="known altitude h in metres (else fitted)")
    f.set_defaults(run=command_fit)

    u = commands.add_parser("upload", help="upload a mission to a vehicle over MAVLink and verify it")
    u.add_argument("mission", help="a .waypoints, .fence or .plan file")
    u.add_argument(
        "--connect",
        required=True,
        metavar="ADDRESS",
        help="pymavlink address: udpout:HOST:PORT, udpin:0.0.0.0:PORT, tcp:HOST:PORT, /dev/ttyUSB0",
    )
    u.add_argument("--timeout", type=float, default=1.0, help="seconds to wait for each answer (default 1)")
    u.add_argument("--retries", type=int, default=5, help="silent timeouts tolerated (default 5)")
    u.add_argument("--wait", type=float, default=5.0, help="seconds to wait for the vehicle's heartbeat")
    u.set_defaults(run=command_upload)

    d = commands.add_parser("demo", help="plan the built-in basketball court example")
    d.add_argument("--out", default="sprayplan-demo", help="output directory")
    d.add_argument("--method", default=DEFAULT_METHOD, choices=available())
    d.set_defaults(run=command_demo)

    e = commands.add_parser("experiment", help="reproducible experiments")
    experiments = e.add_subparsers(dest="experiment", required=True)
    rp = experiments.add_parser("random-polygons", help="the paper's random convex polygons (Table 3)")
    rp.add_argument("--radius", type=float, default=5.0, help="footprint radius in metres (default 5)")
    rp.add_argument("--seed", type=int, default=2021)
    rp.add_argument("--per-shape", type=int, default=5, help="polygons per vertex count (default 5)")
    rp.add_argument(
        "--methods",
        type=_methods,
        default=["paper", "torres", "choset"],
        help="comma-separated planner names (default paper,torres,choset)",
    )
    rp.add_argument("--speed", type=float, default=2.0, help="cruise speed in m/s (default 2)")
    rp.add_argument(
        "--altitude",
        type=float,
        default=DEFAULT_ALTITUDE_M,
        help=f"flight altitude for take-off and landing time (default {DEFAULT_ALTITUDE_M:g} m)",
    )
    rp.add_argument("--repeats", type=int, default=5, help="planning calls timed per plan (median)")
    rp.add_argument("--out", required=True, help="output directory")
    rp.set_defaults(run=command_experiment_random)
    nc = experiments.add_parser("nonconvex", help="non-convex fields with obstacles and no-spray zones")
    nc.add_argument("--radius", type=float, default=2.5, help="footprint radius in metres (default 2.5)")
    nc.add_argument("--seed", type=int, default=6, help="seed of the random fields (default 6)")
    nc.add_argument("--random-fields", type=int, default=6, help="random stars with holes (default 6)")
    nc.add_argument(
        "--methods",
        type=_methods,
        default=["spray", "spray:design=cells", "pieces"],
        help="comma-separated planners, NAME or NAME:OPTION=VALUE (default spray,spray:design=cells,pieces)",
    )
    nc.add_argument("--speed", type=float, default=2.0, help="cruise speed in m/s (default 2)")
    nc.add_argument("--repeats", type=int, default=1, help="planning calls timed per plan (median)")
    nc.add_argument("--out", required=True, help="output directory")
    nc.set_defaults(run=command_experiment_nonconvex)
    pr = experiments.add_parser("paper-radius", help="estimate the r behind the paper's Table 3")
    pr.add_argument("--radii", default="1:9:0.25", help="START:STOP:STEP or R1,R2,... in metres")
    pr.add_argument("--methods", type=_methods, default=["paper", "torres", "choset"])
    pr.add_argument("--seed", type=int, default=2021)
    pr.add_argument("--per-shape", type=int, default=5)
    pr.add_argument("--out", required=True, help="output directory")
    pr.set_defaults(run=command_experiment_radius)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except SprayplanError as exc:
        if args.debug:
            raise
        print(f"sprayplan: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        if args.debug:
            raise
        print(f"sprayplan: error: {exc.filename or ''}: {exc.strerror}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("sprayplan: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
