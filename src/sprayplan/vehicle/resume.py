"""Finish a mission that stopped half way: a plan for what is still dry (ENU metres).

A battery failsafe, a gust or an operator's hand ends a spraying mission early: the
vehicle returned home, and the route has been sprayed up to where it left it. The resumed
mission takes off at a point of the operator's choosing (by default the plan's take-off
point), flies with the sprayer off along a shortest path inside the eroded field to where
spraying stopped, and flies the rest of the route from there, exactly as planned.

Where spraying stopped is a position along the route, found from what is known of it:

- the mission item the vehicle was flying to (``MISSION_CURRENT``): the vehicle was on the
  leg ending at that waypoint, so the resumed route starts at that leg's start (a leg is
  sprayed twice at worst), or, with its position, at its position's foot on that leg;
- a position alone (``--at``, or the last position of a flight log): the earliest point of
  the route within ``tolerance`` of the route's nearest approach to it, so that where the
  route passes a place twice, the earlier pass is resumed (some ground sprayed twice)
  rather than the later (ground left dry).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely

from ..core.plan import Plan
from ..errors import InputError
from ..geometry.polyline import segment_lengths
from .sorties import field_links, route_piece, transit

TOLERANCE_M = 0.5
"""Route passes this much further from a position than the nearest one still count as
near it (a vehicle's position is known to a few decimetres)."""


def _arc_lengths(plan: Plan) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(segment_lengths(plan.waypoints))])


def position_on_leg(plan: Plan, leg: int, point: np.ndarray | None = None) -> float:
    """Arc length (m) along the route where the vehicle was on ``leg`` (the segment from
    waypoint ``leg`` to ``leg + 1``): the foot of ``point`` on it, or its start."""
    if not 0 <= leg < len(plan.spray):
        raise InputError(f"the plan has legs 0 to {len(plan.spray) - 1}, not {leg}")
    cum = _arc_lengths(plan)
    if point is None:
        return float(cum[leg])
    a, b = plan.waypoints[leg], plan.waypoints[leg + 1]
    d = b - a
    length2 = float(d @ d)
    t = 0.0 if length2 <= 0 else float(np.clip((np.asarray(point) - a) @ d / length2, 0.0, 1.0))
    return float(cum[leg] + t * (cum[leg + 1] - cum[leg]))


def position_near(plan: Plan, point: np.ndarray, tolerance: float = TOLERANCE_M) -> float:
    """Arc length (m) of the earliest route point near ``point`` (see the module's text)."""
    point = np.asarray(point, float)
    a, b = plan.waypoints[:-1], plan.waypoints[1:]
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    t = np.where(length2 > 0, np.einsum("ij,ij->i", point - a, d) / np.maximum(length2, 1e-300), 0.0)
    t = np.clip(t, 0.0, 1.0)
    feet = a + t[:, None] * d
    distance = np.hypot(*(feet - point).T)
    near = np.flatnonzero(distance <= distance.min() + tolerance)
    leg = int(near[0])
    cum = _arc_lengths(plan)
    return float(cum[leg] + t[leg] * (cum[leg + 1] - cum[leg]))


def resume(plan: Plan, position: float, takeoff: np.ndarray | None = None) -> Plan:
    """The plan for the route from arc length ``position`` (m) on: take off at ``takeoff``
    (m; default the plan's take-off point), fly there with the sprayer off, then the rest
    of the route."""
    cum = _arc_lengths(plan)
    if not 0.0 <= position <= cum[-1]:
        raise InputError(f"position {position:.1f} m is not on the route (0 to {cum[-1]:.1f} m)")
    if position >= cum[-1] - 1e-6 or not plan.spray[np.searchsorted(cum, position, side="right") - 1 :].any():
        raise InputError("nothing is left to spray after that point: the mission had finished spraying")
    takeoff = plan.start if takeoff is None else np.asarray(takeoff, float)
    if not shapely.covers(plan.field.polygon.buffer(1e-9), shapely.points(takeoff)):
        raise InputError("the take-off point of the resumed mission is outside the field; choose one inside")
    points, spray, altitudes = route_piece(plan, position, float(cum[-1]))
    head = transit(field_links(plan), takeoff, points[0])[:-1]
    waypoints = np.vstack([head, points])
    flags = np.concatenate([np.zeros(len(head), bool), spray])
    heights = np.concatenate([np.full(len(head), plan.altitude), altitudes])
    note = f"resumed at {position:.1f} m of the {cum[-1]:.1f} m route"
    return replace(
        plan,
        waypoints=waypoints,
        spray=flags,
        altitudes=heights,
        notes=(*plan.notes, note),
        sorties=(),
        pieces=(),
        details=dict(plan.details, resumed_at_m=position),
    )
