"""``sprayplan plan FIELD ...``: plan a field, print the judge's figures, write the files."""

from __future__ import annotations

import argparse

from ..api import DEFAULT_METHOD, DENSE_VERTICES, SIMPLIFY_TOLERANCE_M, plan
from ..core.pattern import ASABE_CV_LIMIT
from ..errors import InputError
from ..planners import available
from ..planners.common import OBJECTIVES
from ..vehicle.flight import Vehicle
from .common import (
    add_farm_options,
    add_footprint_options,
    add_mission_options,
    autopilot_report,
    describe_footprint,
    fence_firmware,
    fence_note,
    footprint_keywords,
    format_dose,
    format_figures,
    judge,
    latlon,
    local,
    mission_options,
)


def add_parser(commands) -> None:
    p = commands.add_parser("plan", help="plan a field and write the path as GeoJSON")
    p.add_argument(
        "field",
        help="field file: .geojson/.json (lon,lat), .csv (lat,lon), .kml, .poly, .plan, or a farm file "
        "of one field (.shp, .zip, .gpkg, .fgb, ISOXML .xml)",
    )
    add_farm_options(p)
    p.add_argument("--select", metavar="NAME", help="the field of a farm file to plan, by name or id")
    p.add_argument(
        "--no-spray",
        metavar="FILE",
        help="polygons not to spray (flown over with the sprayer off), in any field format",
    )
    p.add_argument("--start", type=latlon, metavar="LAT,LON", help="take-off point")
    p.add_argument("--end", type=latlon, metavar="LAT,LON", help="landing point")
    p.add_argument("-o", "--output", help="GeoJSON of the path, spray flags and figures")
    p.add_argument(
        "--mission",
        action="append",
        default=[],
        metavar="OUT",
        help="write a file, format by suffix: .waypoints .plan .fence .fen .kml .geojson "
        "(repeat for several)",
    )
    add_plan_options(p)
    p.add_argument(
        "--refill",
        type=latlon,
        metavar="LAT,LON",
        help="where to refill and swap batteries (default: take-off)",
    )
    p.add_argument("--png", help="also draw the plan to this PNG")
    add_pattern_option(p)
    p.add_argument(
        "--dose-png", metavar="PNG", help="also draw the dose map (ArduCopter model's flight) to this PNG"
    )
    p.add_argument(
        "--dose-resolution",
        type=float,
        metavar="M",
        help="cell of the dose raster in metres (default a tenth of the footprint radius)",
    )
    p.set_defaults(run=run)


def add_pattern_option(p: argparse.ArgumentParser) -> None:
    """The measured pattern, for ``plan`` and ``batch`` (a file, so not a page setting)."""
    p.add_argument(
        "--pattern",
        metavar="CSV",
        help="the sprinkler's measured lateral pattern (offset_m,deposit): sets the default line "
        "spacing (its effective swath) and the dose (default: the footprint wetted uniformly)",
    )


def add_plan_options(p: argparse.ArgumentParser) -> None:
    """The options of how to plan and fly, shared by ``plan`` and ``batch``."""
    add_footprint_options(p)
    p.add_argument("--method", default=DEFAULT_METHOD, choices=available())
    p.add_argument("--speed", type=float, default=2.0, help="cruise speed in m/s (default 2)")
    p.add_argument(
        "--allow-hover",
        action="store_true",
        help="accept a single hover point when no footprint fits in the field",
    )
    add_mission_options(p)
    p.add_argument(
        "--margin",
        type=float,
        default=0.0,
        metavar="M",
        help="metres added to the erosion for tracking and GPS error (default 0)",
    )
    p.add_argument(
        "--simplify",
        type=float,
        default=SIMPLIFY_TOLERANCE_M,
        metavar="M",
        help=f"a field or a zone of more than {DENSE_VERTICES} vertices is planned "
        f"simplified within 2 M metres, the field inside the real one "
        f"(default {SIMPLIFY_TOLERANCE_M:g}; 0: never)",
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
        "--spray-speed-min",
        type=float,
        default=1.0,
        metavar="M_PER_S",
        help="the autopilot's SPRAY_SPEED_MIN for the flight model (default 1 m/s)",
    )
    p.add_argument(
        "--corner-altitude", type=float, metavar="H_MIN", help="spray: drop to H_MIN at sharp corners"
    )
    p.add_argument("--completion", choices=["ring", "dry-walk"], help="spray: how the frontier is covered")
    p.add_argument(
        "--design",
        choices=["ring", "hybrid", "contour", "best", "cells", "pieces"],
        help="spray: on a convex field the headland ring and lines (default), inner rings then lines "
        "(hybrid), rings as far in as they fit (contour), or the fastest of them (best); on any "
        "other field the fastest (best, default) of cells and pieces",
    )
    p.add_argument(
        "--objective",
        choices=OBJECTIVES,
        help="spray, pieces: fly the fastest route by the flight model (time, default) or the "
        "shortest (length: the paper's measure, and the liquid sprayed)",
    )
    p.add_argument(
        "--spacing",
        type=float,
        metavar="M",
        help="spray, pieces: metres between lines (default the sprinkler's effective swath; "
        "the other methods fly 2 r apart)",
    )
    p.add_argument(
        "--swath-cv",
        type=float,
        default=ASABE_CV_LIMIT,
        metavar="CV",
        help="the effective swath's largest CV of overlapped passes "
        f"(default {ASABE_CV_LIMIT:g}, ASABE S386.2)",
    )
    p.add_argument(
        "--arc-tolerance",
        type=float,
        metavar="M",
        help="spray, pieces: how far outside an arc round an obstacle its fewer, longer legs may pass "
        "(default 0.1 m; 0 flies every chord)",
    )


def planner_options(args: argparse.Namespace) -> dict:
    options = {}
    if getattr(args, "corner_altitude", None) is not None:
        options["corner_altitude"] = args.corner_altitude
    if getattr(args, "completion", None) is not None:
        options["completion"] = args.completion
    if getattr(args, "design", None) is not None:
        options["design"] = args.design
    if options and args.method != "spray":
        raise InputError(
            f"--corner-altitude, --completion and --design belong to method 'spray', not {args.method!r}"
        )
    for name in ("arc_tolerance", "objective"):
        if getattr(args, name, None) is not None:
            if args.method not in ("spray", "pieces"):
                flag = "--" + name.replace("_", "-")
                raise InputError(f"{flag} belongs to methods 'spray' and 'pieces', not {args.method!r}")
            options[name] = getattr(args, name)
    return options


def plan_keywords(args: argparse.Namespace) -> dict:
    """:func:`sprayplan.plan` keywords from the options of :func:`add_plan_options`
    (the points of take-off, landing and refill aside)."""
    return dict(
        method=args.method,
        vehicle=Vehicle(speed=args.speed),
        allow_hover=args.allow_hover,
        margin=args.margin,
        simplify=args.simplify,
        resources=resources(args),
        spacing=args.spacing,
        swath_cv=args.swath_cv,
        pattern=pattern_of(args),
        **footprint_keywords(args),
        **planner_options(args),
    )


def pattern_of(args: argparse.Namespace):
    """The pattern fitted to ``--pattern``'s file, if one was given."""
    if getattr(args, "pattern", None) is None:
        return None
    from .pattern import measured

    return measured(args.pattern)[0]


def resources(args: argparse.Namespace):
    from ..vehicle.sorties import Resources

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


def run(args: argparse.Namespace) -> int:
    from ..io import read_field
    from ..io.export import check_outputs, write_outputs

    outputs = check_outputs(([args.output] if args.output else []) + list(args.mission))
    if args.dose_resolution is not None and not args.dose_resolution > 0:
        raise InputError(
            f"--dose-resolution must be a positive number of metres, got {args.dose_resolution:g}"
        )
    options = mission_options(args)
    field = read_field(args.field, args.no_spray, args.layer, args.crs, args.buffer, args.select)
    result = plan(
        field,
        start=local(field, args.start),
        end=local(field, args.end),
        refill=local(field, args.refill),
        **plan_keywords(args),
    )
    judged = judge(result, options, args.spray_speed_min, args.dose_resolution)
    figures, report = judged.figures, judged.report
    if args.dose_png and judged.dose is None:  # refused before any file is written
        raise InputError(
            "a single hover point sprays nothing at zero ground speed: there is no dose map to draw"
        )
    written = write_outputs(result, outputs, options, figures)
    if args.png:
        from ..plots.plans import save_result_png

        written.append(save_result_png(result, args.png))
    if args.dose_png:
        from ..plots.dose import save_dose_png

        written.append(save_dose_png(result, judged.dose, judged.dose_figures, args.dose_png))
    print(
        f"{field.name}: method {result.method}, footprint radius {result.radius:.3f} m, "
        f"altitude {result.altitude:g} m, {len(result.waypoints)} waypoints"
        + (f", margin {args.margin:g} m" if args.margin else "")
    )
    if not result.footprint.is_circle:
        print(describe_footprint(result))
    for note in result.notes:
        print(f"note: {note}")
    for firmware in sorted({fence_firmware(path, options.firmware) for path in written} - {None}):
        note = fence_note(result, firmware)
        if note:
            print(f"note: {note}")
    print(format_figures(figures, None if report is None else report.figures.flight_time_s))
    if figures.dose is not None:
        print(format_dose(figures.dose, judged.dose_figures))
    if result.sorties:
        print(format_sorties(result))
    if report is not None:
        print(autopilot_report(result, options, args.spray_speed_min, report))
    print(
        "wrote " + ", ".join(map(str, written))
        if written
        else "no output file requested (-o, --mission, --png)"
    )
    return 0
