"""``sprayplan resume PLAN.geojson --at LAT,LON | --log FLIGHT.tlog | --connect ADDRESS``:
a mission for what a stopped mission left dry."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InputError
from .common import add_mission_options, format_figures, latlon, local, mission_options


def add_parser(commands) -> None:
    r = commands.add_parser("resume", help="a mission for the rest of a plan whose flight stopped")
    r.add_argument("plan", help="the plan's GeoJSON, as 'sprayplan plan -o PLAN.geojson' wrote it")
    where = r.add_mutually_exclusive_group(required=True)
    where.add_argument("--at", type=latlon, metavar="LAT,LON", help="where spraying stopped")
    where.add_argument("--log", metavar="FLIGHT.tlog", help="the flight's telemetry log: where AUTO was left")
    where.add_argument("--connect", metavar="ADDRESS", help="ask the vehicle which mission item it was at")
    r.add_argument(
        "--from", dest="takeoff", type=latlon, metavar="LAT,LON", help="take-off point (default the plan's)"
    )
    r.add_argument(
        "--mission", action="append", default=[], metavar="OUT", help="mission file to write (repeat)"
    )
    r.add_argument("-o", "--output", help="GeoJSON of the resumed plan")
    r.add_argument("--wait", type=float, default=5.0, help="seconds to wait for the vehicle (--connect)")
    add_mission_options(r)
    r.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..evaluate import evaluate
    from ..io.export import check_outputs, export
    from ..io.geojson import read_plan
    from ..vehicle.mission import build_mission
    from ..vehicle.resume import position_near, position_on_leg, resume

    outputs = check_outputs(([args.output] if args.output else []) + list(args.mission))
    if not outputs:
        raise InputError(
            "name the resumed mission: --mission OUT.waypoints (or .plan), and/or -o OUT.geojson"
        )
    options = mission_options(args)
    plan = read_plan(args.plan)
    if plan.pieces:
        raise InputError(
            f"{args.plan} holds {len(plan.missions)} missions; resume one mission's plan at a time"
        )
    if args.at is not None:
        position = position_near(plan, local(plan.field, args.at))
        how = "nearest the given point"
    else:
        if args.log is not None:
            from ..io.tlog import read_mission_stop

            stop = read_mission_stop(args.log)
            item, point = stop.item, local(plan.field, (stop.lat, stop.lon))
        else:
            from ..vehicle.upload import Link, current_item

            item, point = current_item(args.connect, Link(heartbeat_timeout=args.wait)), None
        if item is None:
            position, how = position_near(plan, point), "nearest where AUTO was left"
        else:
            items = np.asarray(build_mission(plan, options).waypoint_items)
            waypoint = int(np.searchsorted(items, item))  # DO items run before the next waypoint
            if not 1 <= waypoint < len(plan.waypoints):
                raise InputError(f"mission item {item} is not a leg of this plan's mission")
            position = position_on_leg(plan, waypoint - 1, point)
            how = f"on the leg to mission item {items[waypoint]}"
    takeoff = None if args.takeoff is None else local(plan.field, args.takeoff)
    resumed = resume(plan, position, takeoff)
    figures = evaluate(resumed)
    written = [export(resumed, path, options, figures) for path in outputs]
    print(f"{plan.field.name}: resuming at {position:.1f} m along the route ({how})")
    print(format_figures(figures))
    print("wrote " + ", ".join(map(str, written)))
    return 0
