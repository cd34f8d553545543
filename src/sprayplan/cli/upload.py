"""``sprayplan upload MISSION --connect ADDRESS``: send a mission to a vehicle and verify it."""

from __future__ import annotations

import argparse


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
    from ..io.mission_files import read_upload
    from ..vehicle.upload import Link, upload

    link = Link(timeout=args.timeout, retries=args.retries, heartbeat_timeout=args.wait)
    upload(args.connect, read_upload(args.mission), link, progress=print)
    return 0
