"""What several commands share: argument types, the footprint and mission options, and the
figures they print."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..api import DEFAULT_ALTITUDE_M
from ..core.field import Field
from ..core.sprinkler import Paraboloid
from ..errors import InputError
from ..evaluate import Figures
from ..geometry.geodesy import check_latlon


def latlon(text: str) -> tuple[float, float]:
    """``LAT,LON`` in degrees, checked."""
    try:
        lat, lon = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LAT,LON in degrees, got {text!r}") from None
    try:
        check_latlon(lat, lon)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return lat, lon


def pair(text: str) -> tuple[float, float]:
    """``A,B``: two numbers."""
    try:
        a, b = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected two numbers A,B, got {text!r}") from None
    return a, b


def local(field: Field, point: tuple[float, float] | None) -> np.ndarray | None:
    """A ``(lat, lon)`` point in the field's local ENU metres (``None`` stays ``None``)."""
    return None if point is None else field.to_local(np.array([point]))[0]


def add_footprint_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--radius", type=float, help="footprint radius in metres")
    parser.add_argument(
        "--altitude",
        type=float,
        help=f"flight altitude in metres (default {DEFAULT_ALTITUDE_M:g} with --radius)",
    )
    parser.add_argument(
        "--paraboloid", type=pair, metavar="A,B", help="sprinkler envelope coefficients (1/m)"
    )


def footprint_keywords(args: argparse.Namespace) -> dict:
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


def add_mission_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--firmware", choices=["ardupilot", "px4"], default="ardupilot")
    parser.add_argument("--actuator", type=int, default=1, help="PX4: actuator output of the pump, 1..6")
    parser.add_argument(
        "--end-action",
        choices=["land", "rtl"],
        default="land",
        help="land at the end point (default) or return to launch",
    )
    parser.add_argument(
        "--corner-hold",
        type=float,
        default=1.0,
        metavar="SECONDS",
        help="hold at sprayed turns sharper than 30 deg so corners are not cut (0: fly through)",
    )


def mission_options(args: argparse.Namespace):
    from ..vehicle.mission import MissionOptions

    return MissionOptions(
        firmware=args.firmware,
        actuator=args.actuator,
        end_action=args.end_action,
        corner_hold=args.corner_hold,
    )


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


def autopilot_report(result, options, spray_speed_min: float) -> str:
    """What the autopilot model says the drone really achieves, and the advice it gives."""
    from ..vehicle.autopilot import AutopilotModel, corner_stops, flown_figures, recommend_spray_speed_min

    stops = corner_stops(result, options.corner_hold_turn) if options.corner_hold > 0 else None
    model = AutopilotModel(spray_speed_min=spray_speed_min)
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
