"""The judge: figures of a plan computed from geometry alone.

Inputs are the waypoint polyline, the per-segment spray flags, the field polygon and the
footprint (a disc of radius ``r``, or an ellipse at a fixed heading), never anything a
planner says about itself. The footprint is swept along every sprayed segment
(:mod:`sprayplan.geometry.coverage`); where a plan changes altitude, the footprint scales
with ``sqrt(altitude / nominal altitude)`` (the paraboloid's law). Areas are in m^2,
distances in m, times in s.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from ..core.plan import Plan
from ..geometry.coverage import (
    as_footprint,
    as_line,
    excursion,
    excursion_of,
    footprint_overhang,
    robust,
    segment_altitudes,
    spray_runs,
    sprayed_region,
)
from ..geometry.footprint import GroundFootprint
from ..geometry.footprint import erode as erode_by
from ..geometry.footprint import reachable as reachable_by
from ..geometry.polyline import heading_changes, path_length
from ..vehicle.flight import Vehicle, flight_time
from .dose import DoseFigures, interior_field, planned_dose

TURN_THRESHOLD_DEG = 10.0
"""A vertex where the heading changes by more than this counts as a turn."""


@dataclass(frozen=True)
class Figures:
    """Every figure of the judge (DESIGN.md, "How a plan is judged")."""

    excursion_outside_field_m: float
    excursion_outside_eroded_m: float
    off_target_area_m2: float
    coverage_field: float
    coverage_reachable: float
    efficiency: float
    path_length_m: float
    sprayed_length_m: float
    turns: int
    flight_time_s: float
    field_area_m2: float
    reachable_area_m2: float
    sprayed_area_m2: float
    dose: DoseFigures | None = None  # the dose of the planned paths, when asked for

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def _eroded_excursion(
    waypoints: np.ndarray,
    field: BaseGeometry,
    footprint: GroundFootprint,
    altitudes: np.ndarray | None,
    nominal_altitude: float | None,
) -> float:
    """Largest distance of the path outside the field eroded by the footprint flown at
    each segment's altitude."""
    seg_alt = np.full(len(waypoints) - 1, np.nan) if altitudes is None else segment_altitudes(altitudes)
    worst = 0.0
    for level in np.unique(seg_alt) if altitudes is not None else [np.nan]:
        chosen = np.flatnonzero(seg_alt == level) if altitudes is not None else np.arange(len(seg_alt))
        scaled = footprint if np.isnan(level) else footprint.at_altitude(level, nominal_altitude)
        lines = [as_line(waypoints[k : k + 2]) for k in chosen]
        path = shapely.union_all(lines) if len(lines) > 1 else lines[0]
        region = erode_by(field, scaled)
        if region.is_empty:
            worst = max(worst, footprint_overhang(path, field, scaled.inscribed_radius))
        else:
            worst = max(worst, excursion_of(path, region))
    return worst


@dataclass(frozen=True)
class Flight:
    """One mission's path: waypoints ``(N, 2)`` m, spray flags ``(N - 1,)``, and per-waypoint
    altitudes (m; ``None``: the nominal altitude throughout)."""

    waypoints: np.ndarray
    spray: np.ndarray
    altitudes: np.ndarray | None = None


def evaluate_path(
    waypoints: np.ndarray,
    spray: np.ndarray,
    field: BaseGeometry,
    footprint: float | GroundFootprint,
    altitude: float = 0.0,
    vehicle: Vehicle | None = None,
    altitudes: np.ndarray | None = None,
    target: BaseGeometry | None = None,
) -> Figures:
    """All figures of a path over ``field`` (metres; its holes are outside it) for a
    footprint (a radius in metres, or a :class:`GroundFootprint`) at the nominal
    ``altitude``; ``altitudes`` (per waypoint) scale it where the plan flies higher or
    lower. ``target`` is what is to be sprayed (default the field; the field less its
    no-spray zones): coverage is measured on it and spray outside it is off target."""
    return evaluate_flights(
        [Flight(waypoints, spray, altitudes)], field, footprint, altitude, vehicle, target
    )


def evaluate_flights(
    flights: list[Flight],
    field: BaseGeometry,
    footprint: float | GroundFootprint,
    altitude: float = 0.0,
    vehicle: Vehicle | None = None,
    target: BaseGeometry | None = None,
) -> Figures:
    """The figures of several missions over one field, as one plan: the ground they wet
    together; the worst excursion of any; total length, turns and flight time."""
    footprint = as_footprint(footprint)
    vehicle = vehicle or Vehicle()
    target = field if target is None else target
    wets, excursions, eroded, lengths, sprayed, turns, times = [], [], [], [], [], [], []
    for flight in flights:
        waypoints = np.asarray(flight.waypoints, float)
        spray = np.asarray(flight.spray, bool)
        altitudes = flight.altitudes
        if altitudes is not None and np.allclose(altitudes, altitude):
            altitudes = None
        wets.append(sprayed_region(waypoints, spray, footprint, altitudes, altitude))
        excursions.append(excursion(waypoints, field))
        eroded.append(_eroded_excursion(waypoints, field, footprint, altitudes, altitude))
        lengths.append(path_length(waypoints))
        sprayed.append(sum(path_length(run) for run in spray_runs(waypoints, spray)))
        turns.append(int(np.count_nonzero(heading_changes(waypoints) > math.radians(TURN_THRESHOLD_DEG))))
        times.append(flight_time(waypoints, vehicle, altitude, altitudes).total)
    wet = shapely.union_all(wets) if len(wets) > 1 else wets[0]
    reach = reachable_by(target, footprint)
    target_area = target.area
    reach_area = reach.area
    covered = robust(shapely.intersection, wet, target).area
    covered_reach = robust(shapely.intersection, wet, reach).area if reach_area > 0 else 0.0
    length = float(sum(lengths))
    swath = 2.0 * footprint.inscribed_radius
    swath_area = swath * length if length > 0 else footprint.area()
    return Figures(
        excursion_outside_field_m=max(excursions),
        excursion_outside_eroded_m=max(eroded),
        off_target_area_m2=float(robust(shapely.difference, wet, target).area),
        coverage_field=covered / target_area,
        coverage_reachable=covered_reach / reach_area if reach_area > 0 else 1.0,
        efficiency=covered / swath_area,
        path_length_m=length,
        sprayed_length_m=float(sum(sprayed)),
        turns=int(sum(turns)),
        flight_time_s=float(sum(times)),
        field_area_m2=float(target_area),
        reachable_area_m2=float(reach_area),
        sprayed_area_m2=float(wet.area),
    )


def judged_regions(plan: Plan) -> None:
    """Erode ``plan``'s field into the regions its judging asks for (``M'``, the reachable
    target and the dose's ``M''``), once each: kept by the erosions' cache, so a thread may
    compute them beside the rest of the judging."""
    erode_by(plan.field.polygon, plan.footprint)
    reachable_by(plan.field.target, plan.footprint)
    interior_field(plan)


def evaluate(plan: Plan, vehicle: Vehicle | None = None, dose: bool = False) -> Figures:
    """All figures of ``plan`` and its pieces (every mission it flies) over the field and
    its target; the vehicle defaults to the plan's cruise speed. With ``dose``, also the
    dose figures of its paths (:mod:`.dose`; not of a single hover point, whose pump,
    proportional to ground speed, sprays nothing)."""
    vehicle = vehicle or Vehicle(speed=plan.speed)
    flights = [Flight(m.waypoints, m.spray, m.altitudes) for m in plan.missions]
    figures = evaluate_flights(
        flights, plan.field.polygon, plan.footprint, plan.altitude, vehicle, plan.field.target
    )
    if dose and (found := planned_dose(plan)) is not None:
        figures = replace(figures, dose=found[1])
    return figures
