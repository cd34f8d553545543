"""The geofence an autopilot keeps a plan's vehicle in: the field as the inclusion polygon,
its holes as exclusion polygons, fitted to the fence storage of the autopilot (ENU metres
in, ``(lat, lon)`` degrees out).

An autopilot stores a handful of fence items: ArduPilot ``min(255, storage / 8 bytes)``,
84 on a Pixhawk (``AC_PolyFence_loader::max_items``), a polygon's vertex count in one byte;
PX4 64 (``DM_KEY_FENCE_POINTS_MAX``). Either refuses a longer fence at upload
(``MAV_MISSION_NO_SPACE``), so a field drawn with more vertices, a GNSS track of its edge or
a circle from GIS software, is fenced by a simplified copy: the inclusion inside the field,
each exclusion round its hole, within a few centimetres, far less than the footprint's
radius the path keeps from every edge.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ..core.plan import Plan
from ..errors import InputError
from ..geometry.region import simplified_ring, vertex_count

FENCE_ITEMS_MAX = {"ardupilot": 84, "px4": 64}
"""Fence items (the return point and every polygon vertex) written for each firmware."""
FENCE_TOLERANCE_SHARE = 0.2
"""The fence's edges may lie at most this share of the footprint's inscribed radius from
the field's: the path keeps the whole radius from the field's edge."""
FIRST_TOLERANCE_M = 0.01
"""The first tolerance (m) a fence is simplified within, grown by half until it fits."""


@dataclass(frozen=True)
class Geofence:
    """The fence of a plan: ``inclusion`` and each of ``exclusions`` an ``(n, 2)`` open ring
    of ``(lat, lon)`` degrees; ``vertices`` the field's count and ``within`` (m) how far at
    most the fence's edges lie from the field's (0: the field's own)."""

    inclusion: np.ndarray
    exclusions: tuple[np.ndarray, ...]
    vertices: int
    within: float

    @property
    def items(self) -> int:
        """Fence items it takes: the return point and every vertex."""
        return 1 + len(self.inclusion) + sum(len(ring) for ring in self.exclusions)


@lru_cache(maxsize=4)
def geofence(plan: Plan, firmware: str = "ardupilot") -> Geofence:
    """The fence of ``plan`` for ``firmware`` (plans are immutable and hashed by identity, so
    every fence file written from one plan is computed once). Where holes cut the field
    apart, the part the mission flies in (ArduPilot keeps a vehicle inside every inclusion
    polygon)."""
    parts = plan.field.parts
    inside = [int(np.count_nonzero(shapely.covers(part, shapely.points(plan.waypoints)))) for part in parts]
    polygon = parts[int(np.argmax(inside))]
    budget = FENCE_ITEMS_MAX[firmware] - 1
    shell, holes, within = _fitted(polygon, budget, FENCE_TOLERANCE_SHARE * plan.footprint.inscribed_radius)
    return Geofence(
        plan.field.to_geodetic(shell),
        tuple(plan.field.to_geodetic(hole) for hole in holes),
        vertex_count(polygon),
        within,
    )


def _rings(polygon: Polygon) -> tuple[np.ndarray, list[np.ndarray]]:
    """The open rings (m) of ``polygon``: its shell and its holes."""
    return (
        np.asarray(polygon.exterior.coords)[:-1],
        [np.asarray(hole.coords)[:-1] for hole in polygon.interiors],
    )


def _simpler(ring: np.ndarray, tolerance: float, inside: bool) -> tuple[np.ndarray, float]:
    """``ring`` (an open ring, m) with fewer vertices, inside it (``inside``) or round it,
    and how far (m) at most its edges lie from the ring's: simplified on its own vertices
    within ``tolerance`` where that lies on the wanted side, else that offset by
    ``tolerance`` with mitred corners (which adds no vertex) to the wanted side (``2
    tolerance``); ``ring`` itself and 0 where neither is shorter or on the wanted side."""
    polygon = Polygon(ring)
    own = simplified_ring(polygon, tolerance)

    def wanted(candidate: BaseGeometry) -> bool:
        return (
            isinstance(candidate, Polygon)
            and candidate.is_valid
            and not candidate.is_empty
            and (polygon.covers(candidate) if inside else candidate.covers(polygon))
        )

    for candidate, within in (
        (own, tolerance),
        (shapely.buffer(own, -tolerance if inside else tolerance, join_style="mitre"), 2.0 * tolerance),
    ):
        if wanted(candidate) and len(candidate.exterior.coords) - 1 < len(ring):
            return _rings(candidate)[0], within
    return ring, 0.0


def _fitted(polygon: Polygon, budget: int, largest: float) -> tuple[np.ndarray, list[np.ndarray], float]:
    """The shell inside ``polygon`` and its holes round its own, at most ``budget`` vertices
    together, at the smallest tolerance (m, from 1 cm up by half each time) that fits with
    the edges at most ``largest`` from the polygon's. Raises :class:`InputError` when none
    does."""
    shell, holes = _rings(polygon)
    needed = len(shell) + sum(map(len, holes))
    if needed <= budget:
        return shell, holes, 0.0
    fewest = needed
    tolerance = FIRST_TOLERANCE_M
    while tolerance <= largest:
        rings = [_simpler(shell, tolerance, inside=True)]
        rings += [_simpler(hole, tolerance, inside=False) for hole in holes]
        needed, within = sum(len(ring) for ring, _ in rings), max(w for _, w in rings)
        if within <= largest:
            if needed <= budget:
                return rings[0][0], [ring for ring, _ in rings[1:]], within
            fewest = min(fewest, needed)
        tolerance *= 1.5
    raise InputError(
        f"the field's fence needs {fewest} vertices even {largest:.2g} m from its edges (a "
        f"{FENCE_TOLERANCE_SHARE:.0%} share of the footprint's radius), and the autopilot stores "
        f"{budget + 1} fence items, its return point among them: draw the field or its obstacles "
        "with fewer vertices, or split the field"
    )
