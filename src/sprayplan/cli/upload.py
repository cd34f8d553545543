"""``sprayplan upload MISSION --connect ADDRESS``: send a mission to a vehicle and verify it."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputError


def add_parser(commands) -> None:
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
    u.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..io.qgcplan import read_missions
    from ..io.waypoints import read_items
    from ..vehicle.mavlink import mavlink
    from ..vehicle.upload import Link, upload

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
