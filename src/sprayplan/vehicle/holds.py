"""Where a mission must hold so that the flight wets what the plan does (metres, m^2, s).

An autopilot rounds every corner it flies through (:mod:`sprayplan.vehicle.autopilot`);
most corners lose nothing by it, but a rounded corner of the headland ring leaves the
field's corner dry, and one turning towards an obstacle or the field's edge sprays over
it. A hold (the waypoint's ``param1``) makes the vehicle stop on the corner instead, at
the cost of a stop and a start. The holds are found by flying the mission in the model:
first with none, then, round after round, holding at the sprayed corner next to each piece
of ground that the flight sprays although the plan does not (always), and next to the
largest pieces it leaves dry although the plan wets them, until what is left dry is at most
``budget`` of the reachable area (or no candidate corner is left near it). The pump is taken
never to pause here (``SPRAY_SPEED_MIN`` is advised separately).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from ..core.plan import Plan
from ..geometry.coverage import sprayed_region
from ..geometry.footprint import reachable
from ..geometry.region import polygons_of
from .autopilot import AutopilotModel, FlownPath, fly

CORNER_TURN = math.radians(10.0)
"""Sprayed vertices turning more than this are candidates for a hold."""
MIN_AREA_M2 = 0.02
"""Ground sprayed amiss in pieces smaller than this is not worth a stop."""
BUDGET = 1e-3
"""Share of the reachable area the flight may leave dry beyond what the plan does."""
MAX_ROUNDS = 6


@dataclass(frozen=True)
class HeldFlight:
    """The model's flight of a mission with its needed holds, the pump never pausing, and
    the ground that flight wets (the plan's frame)."""

    flight: FlownPath
    wet: BaseGeometry


def candidate_corners(plan: Plan) -> np.ndarray:
    """Inner waypoints with a sprayed leg on either side that turn by more than
    :data:`CORNER_TURN`."""
    points = plan.waypoints
    a, b = points[1:-1] - points[:-2], points[2:] - points[1:-1]
    turn = np.abs(np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
    sprayed = plan.spray[:-1] | plan.spray[1:]
    moving = (np.hypot(*a.T) > 1e-9) & (np.hypot(*b.T) > 1e-9)
    return np.flatnonzero(sprayed & moving & (turn > CORNER_TURN)) + 1


def needed_holds(
    plan: Plan,
    hold: float,
    model: AutopilotModel | None = None,
    budget: float = BUDGET,
    min_area: float = MIN_AREA_M2,
) -> np.ndarray:
    """Seconds to hold at each waypoint (``hold`` or 0; see the module's text)."""
    return holds_and_flight(plan, hold, model, budget, min_area)[0]


def holds_and_flight(
    plan: Plan,
    hold: float,
    model: AutopilotModel | None = None,
    budget: float = BUDGET,
    min_area: float = MIN_AREA_M2,
) -> tuple[np.ndarray, HeldFlight | None]:
    """:func:`needed_holds` and the model's flight with exactly those holds and the pump
    never pausing, with the ground it wets (``None`` where the last round added holds, or
    nothing was flown): the flight a mission with them flies, whose pump another
    ``SPRAY_SPEED_MIN`` re-runs (:meth:`~sprayplan.vehicle.autopilot.FlownPath.with_pump`)."""
    holds = np.zeros(len(plan.waypoints))
    candidates = candidate_corners(plan)
    if hold <= 0 or not len(candidates):
        return holds, None
    model = replace(model or AutopilotModel(), spray_speed_min=0.0)
    flight = fly(plan, model=model, holds=holds)  # first: a judge may be eroding the field beside it
    target = plan.field.target
    drawn = sprayed_region(plan.waypoints, plan.spray, plan.footprint, plan.altitudes, plan.altitude)
    reach_region = reachable(target, plan.footprint)
    wanted = shapely.intersection(drawn, reach_region)
    allowance = budget * reach_region.area
    allowed = shapely.union(drawn, target)
    corners = shapely.points(plan.waypoints[candidates])
    reach = (
        max(plan.footprint.semi_x, plan.footprint.semi_y) + model.wpnav_radius
    )  # m, corner to what it affects
    for round_ in range(MAX_ROUNDS):
        if round_:
            flight = fly(plan, model=model, holds=holds)
        wet = flight.track.wet(plan.footprint, plan.altitude)
        spilled = [p for p in polygons_of(shapely.difference(wet, allowed)) if p.area > min_area]
        dry = sorted(polygons_of(shapely.difference(wanted, wet)), key=lambda p: -p.area)
        left = sum(p.area for p in dry)
        pieces = list(spilled)
        for piece in dry:
            if left <= allowance:
                break
            pieces.append(piece)
            left -= piece.area
        if not pieces:
            return holds, HeldFlight(flight, wet)
        free = holds[candidates] == 0
        added = False
        for piece in pieces:
            distance = shapely.distance(corners, piece)
            near = np.flatnonzero(free & (distance <= reach))
            if len(near):
                holds[candidates[near[np.argmin(distance[near])]]] = hold
                free[near[np.argmin(distance[near])]] = False
                added = True
        if not added:
            return holds, HeldFlight(flight, wet)
    return holds, None
