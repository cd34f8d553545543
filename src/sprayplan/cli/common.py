"""What several commands share: argument types, the footprint and mission options, and the
figures they print."""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..api import DEFAULT_ALTITUDE_M
from ..core.field import Field
from ..core.sprinkler import Paraboloid
from ..errors import InputError
from ..evaluate import Figures
from ..geometry.geodesy import check_latlon

if TYPE_CHECKING:  # the flight model and the dose load when a command judges, not at start-up
    from ..evaluate.dose import DoseFigures, DoseMap
    from ..evaluate.flown import FlownReport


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


def buffers(text: str) -> dict[str, float]:
    """``KIND=M[,KIND=M...]``: buffer widths in metres per zone kind."""
    from ..io.farm import parse_buffers

    try:
        return parse_buffers([item for item in text.split(",") if item.strip()])
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_farm_options(parser: argparse.ArgumentParser) -> None:
    """How to read farm files: the layer, the CRS of a file without one, buffer zones."""
    parser.add_argument("--layer", help="the layer of a GeoPackage (or other file) of several layers")
    parser.add_argument(
        "--crs",
        metavar="CRS",
        help="coordinate reference system of a file that declares none (a Shapefile without .prj), "
        "e.g. EPSG:32633",
    )
    parser.add_argument(
        "--buffer",
        type=buffers,
        default={},
        metavar="KIND=M",
        help="no-spray buffer of M metres round zones of a kind (water, road, building, obstacle, ...), "
        "e.g. --buffer water=5 as a pesticide label prescribes; comma-separated for several",
    )


def positive_count(text: str) -> int:
    """A whole number of at least 1 (worker processes)."""
    try:
        count = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if count < 1:
        raise argparse.ArgumentTypeError(f"--workers must be at least 1, got {count}")
    return count


def add_cluster_options(parser: argparse.ArgumentParser, default_workers: int = 1) -> None:
    """Where the tasks run: this process, local Dask worker processes, or a Dask cluster."""
    default = "this process" if default_workers == 1 else f"{default_workers}, one per core"
    parser.add_argument(
        "--workers",
        type=positive_count,
        default=default_workers,
        metavar="N",
        help=f"run on N local Dask worker processes, 1: in this process (default {default})",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster whose scheduler is at ADDRESS (tcp://HOST:8786)",
    )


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
        help="seconds held at corners the flight must not cut, whole seconds on ArduPilot (0: fly through)",
    )
    parser.add_argument(
        "--hold-at",
        choices=["needed", "sharp"],
        default="needed",
        help="hold where the flight would otherwise lose coverage (default), or at every sprayed turn "
        "sharper than 30 deg",
    )


def mission_options(args: argparse.Namespace):
    from ..vehicle.mission import MissionOptions

    return MissionOptions(
        firmware=args.firmware,
        actuator=args.actuator,
        end_action=args.end_action,
        corner_hold=args.corner_hold,
        hold_at=args.hold_at,
    )


def format_figures(figures: Figures, flown_time: float | None = None) -> str:
    """The judge's figures as a small aligned table; ``flown_time`` (s) is the ArduCopter
    model's time of the mission as written, shown first."""
    times = [("flight time (ArduCopter model)", f"{flown_time:.0f} s")] if flown_time is not None else []
    rows = [
        ("path length", f"{figures.path_length_m:.1f} m"),
        *times,
        ("flight time (planning model)", f"{figures.flight_time_s:.0f} s"),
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


@dataclass(frozen=True)
class Judged:
    """What the commands print of a plan: the judge's figures (with the dose of the planned
    paths), the ArduCopter model's report, and the dose of the model's flight with its map
    (``None`` for a single hover point, which flies nowhere)."""

    figures: Figures
    report: FlownReport | None
    dose: DoseMap | None
    dose_figures: DoseFigures | None


def judge(result, options, spray_speed_min: float, resolution: float | None = None) -> Judged:
    """Judge ``result`` as ``plan`` and ``demo`` print it (see :class:`Judged`)."""
    from ..evaluate.dose import dose_figures, track_dose
    from ..evaluate.flown import figures_and_report

    figures, report = figures_and_report(result, options, spray_speed_min)
    if report is None:
        return Judged(figures, None, None, None)
    dose = track_dose(result, [report.flight.track], resolution)
    return Judged(figures, report, dose, dose_figures(result, dose))


def format_dose(planned: DoseFigures, flown: DoseFigures | None = None) -> str:
    """The dose figures (:class:`~sprayplan.evaluate.dose.DoseFigures`) of the planned path
    and, when given, of the ArduCopter model's flight, side by side."""
    columns = [planned] if flown is None else [planned, flown]
    rows = [
        ("dose CV, reachable target", lambda d: f"{d.cv_reachable:.1%}"),
        ("dose CV, eroded field M'", lambda d: f"{d.cv_eroded:.1%}"),
        ("dose CV, interior M''", lambda d: f"{d.cv_interior:.1%}"),
        ("under-dosed (< 0.5 target)", lambda d: f"{d.under_dosed:.2%}"),
        ("over-dosed (> 1.5 target)", lambda d: f"{d.over_dosed:.2%}"),
        ("mean dose / target", lambda d: f"{d.mean_relative:.3f}"),
        ("M' below half its mean", lambda d: f"{d.eroded_below_half_mean:.2%}"),
        ("edge band dose / M'", lambda d: f"{d.edge_band_relative:.3f}"),
        ("liquid off target", lambda d: f"{d.off_target_liquid:.2%}"),
    ]
    heads = ["planned"] + (["ArduCopter model"] if flown is not None else [])
    width = max(len(name) for name, _ in rows)
    cells = [[show(d) for d in columns] for _, show in rows]
    widths = [max(len(h), *(len(c[k]) for c in cells)) for k, h in enumerate(heads)]
    lines = [
        f"dose at line spacing {planned.spacing_m:.3f} m (raster {planned.resolution_m:.2f} m), "
        "relative to the target dose:",
        f"{'':<{width}}  " + "  ".join(h.rjust(w) for h, w in zip(heads, widths, strict=True)),
    ]
    for (name, _), row in zip(rows, cells, strict=True):
        lines.append(f"{name:<{width}}  " + "  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)))
    return "\n".join(lines)


def describe_footprint(result) -> str:
    f = result.footprint
    heading = 90.0 - math.degrees(f.heading)  # ENU angle from east to compass bearing
    return (
        f"footprint ellipse {f.semi_x:.2f} m (nose) x {f.semi_y:.2f} m, heading held at "
        f"{heading % 360.0:.1f} deg (compass)"
    )


def autopilot_report(result, options, spray_speed_min: float, report=None) -> str:
    """What the ArduCopter model (calibrated on SITL) says the drone really achieves, and
    the advice it gives; ``report`` is :func:`~sprayplan.evaluate.flown.flown_report`'s
    answer when already computed."""
    from ..evaluate.flown import flown_report

    report = report or flown_report(result, options, spray_speed_min)
    figures, holds, advice, advised = report.figures, report.holds, report.advice, report.advised
    held = int(np.count_nonzero(holds))
    lines = [
        "ArduCopter model (S-curve legs, blended corners, sprayer off below "
        f"SPRAY_SPEED_MIN = {spray_speed_min * 100:.0f} cm/s)" + (" of mission 1:" if result.pieces else ":"),
        f"  flown reachable coverage {figures.coverage_reachable:.4f}, coverage of field "
        f"{figures.coverage_field:.4f}, flight time {figures.flight_time_s:.0f} s, "
        f"pump paused over {figures.pump_paused_m:.1f} m, {held} corner hold{'' if held == 1 else 's'}",
        f"  advice: SPRAY_SPEED_MIN = {advice * 100:.0f} cm/s (flown reachable coverage "
        f"{advised.coverage_reachable:.4f}), WP_YAW_BEHAVIOR = 0 when the heading is held",
    ]
    return "\n".join(lines)


FIRMWARE_NAMES = {"ardupilot": "ArduPilot", "px4": "PX4"}


def fence_firmware(path: object, firmware: str) -> str | None:
    """The firmware whose fence the written file ``path`` holds (a ``.plan`` the mission's,
    ``.fen`` and ``.fence`` ArduPilot's), or None when it holds none."""
    suffix = Path(str(path)).suffix.lower()
    return firmware if suffix == ".plan" else "ardupilot" if suffix in (".fen", ".fence") else None


def fence_note(result, firmware: str) -> str | None:
    """What was done to fit the plan's fence into ``firmware``'s fence storage, if anything."""
    from ..vehicle.geofence import FENCE_ITEMS_MAX, geofence

    fence = geofence(result, firmware)
    if fence.within == 0:
        return None
    sides = "the field's edge inside it" + (", each obstacle's round it" if fence.exclusions else "")
    return (
        f"the fence's {fence.vertices} vertices were simplified to {fence.items - 1} ({sides}, within "
        f"{fence.within:.2g} m), as {FIRMWARE_NAMES[firmware]} stores at most "
        f"{FENCE_ITEMS_MAX[firmware]} fence items"
    )
