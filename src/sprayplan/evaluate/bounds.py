"""Lower bounds on the length of a complete plan over a convex field (metres).

All three are for a convex field ``M`` without holes, a disc footprint of radius ``r``, the
vehicle kept in ``M' = erode(M, r)`` and every point of ``M`` within ``r`` of ``M'`` wetted;
``P'`` is the perimeter of ``M'`` and ``M'' = erode(M, 2r)`` what a footprint on the frontier
of ``M'`` cannot wet.

- :func:`area_bound` (issue 21's ``B``): to wet the field's edge the path passes over every
  point of the frontier (length ``>= P'``); every further metre wets at most ``2r`` of
  ``M''``, and a path's two ends add at most a disc: ``B = P' + (area(M'') - pi r^2) / 2r``.
- :func:`depth_bound` (``B'``), with the take-off and landing on the frontier. Let ``delta``
  be a point's depth in ``M'`` (its distance to the frontier) and ``D`` the largest depth
  (the inradius of ``M'``).
  1. The path covers the frontier (length ``>= P'``) and, apart from it, runs through the
     inside of ``M'`` in excursions that leave the frontier and come back (the ends are on
     it), of total length ``L_in``; no frontier point wets the inside of ``M''`` (it lies
     deeper than ``r``).
  2. A footprint centred at depth ``delta < r`` meets ``M''`` only in the cap beyond the
     frontier's supporting line at depth ``r`` (``M'`` is convex), whose width is at most
     ``c(delta) = 2 sqrt(2 r delta - delta^2) < 2r``. A moving footprint wets new ground at
     most at its width across the motion, so an excursion, starting with a footprint that
     meets ``M''`` in no area, wets at most the integral of ``min(2r, c(delta))`` along it.
  3. The deepest point of ``M'`` needs the path within ``r`` of it, so some excursion
     reaches depth ``D - r``; depth changes no faster than the path runs, so on its way in
     and back out it spends at least ``2 d(delta)`` of length at every depth
     ``delta < b = min(r, D - r)``.
  So ``area(M'') <= 2r L_in - W`` with ``W = 2 integral_0^b (2r - c(delta)) d(delta)``, and
  also ``L_in >= 2 (D - r)``: ``B' = P' + max((area(M'') + W) / 2r, 2 (D - r))``; with
  ``D >= 2r`` it is ``B + 2r`` (``W = (4 - pi) r^2``).
- :func:`one_excursion_bound` (``B1``), for plans that take off and land at one frontier
  point and whose *excess* (the flight off the frontier with the frontier flown more than
  once) is one connected piece: every route the spray planner builds, one excursion from
  the frontier and back however it winds inside. By Cauchy-Crofton a path's length is half
  the measure of the lines it crosses, counted with multiplicity. The closed path crosses
  every line through ``M'`` at least twice on the frontier, and a line that also meets the
  excess at least four times (the count is even). So the length is at least ``P'`` plus the
  measure of the lines meeting the excess, which for a connected set is the perimeter of
  its convex hull ``K``. The excess must wet every point of ``M'`` deeper than ``r`` (the
  frontier's footprint reaches depth ``r``), so where ``M''`` has an area ``K + B(r)``
  holds it; ``K`` also holds a frontier point ``A``, so its support function is at least
  ``max(<A, u>, h''(u) - r)``, ``h''`` that of ``M''``. With Cauchy's formula
  ``per(K) = integral over u of (h_K(u) - <A, u>)``:
  ``B1 = P' + min over A of integral_0^2pi (h''(u) - <A, u> - r)^+ du``, or ``B'`` where
  that is larger. A plan of two or more separate excursions (from different points, each
  back to where it left) is not bound by it.

The bounds hold for plans that wet all of ``M''`` (a plan that leaves a sliver dry may be
shorter).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from scipy.optimize import minimize_scalar
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from shapely.geometry.polygon import orient

from ..geometry.polyline import cyclic_next, cyclic_previous, signed_area
from ..geometry.region import convex_offset
from ..geometry.ring import Ring

_XATOL = 1e-9
"""The minimiser's tolerance along a frontier edge (fraction of the edge)."""
_CROFTON_LIPSCHITZ = 4.0
"""The hull term changes by at most ``integral |<dA, u>| du = 4 |dA|`` when ``A`` moves by ``dA``."""


def _ring(polygon: BaseGeometry | np.ndarray) -> np.ndarray:
    """The field's counter-clockwise open ring (m)."""
    shape = polygon if isinstance(polygon, BaseGeometry) else Polygon(polygon)
    shape = orient(shape, 1.0)
    return np.asarray(shape.exterior.coords, float)[:-1]


def _offsets(polygon: BaseGeometry | np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """``M'`` and ``M''`` as counter-clockwise rings (``M''`` may be empty)."""
    ring = _ring(polygon)
    return convex_offset(ring, radius), convex_offset(ring, 2.0 * radius)


def _area(ring: np.ndarray) -> float:
    """Area (m^2) of a counter-clockwise ring, 0 for fewer than three points."""
    return signed_area(ring) if len(ring) >= 3 else 0.0


def band_waste(radius: float, depth: float) -> float:
    """Integral (m^2) over depths 0 to ``depth`` (<= r) of ``2r`` minus the cap's width."""

    def area_under(u: float) -> float:  # integral of sqrt(r^2 - u^2) du
        return 0.5 * (u * math.sqrt(max(radius**2 - u**2, 0.0)) + radius**2 * math.asin(u / radius))

    return 2.0 * radius * depth - 2.0 * (area_under(radius) - area_under(radius - depth))


def area_bound(polygon: BaseGeometry | np.ndarray, radius: float) -> float:
    """``B = P' + (area(M'') - pi r^2) / 2r`` (m), at least ``P'``."""
    frontier, inner = _offsets(polygon, radius)
    excess = max(0.0, _area(inner) - math.pi * radius**2) / (2.0 * radius)
    return Ring(frontier).perimeter + excess


def depth_bound(polygon: BaseGeometry | np.ndarray, radius: float) -> float:
    """``B' = P' + max((area(M'') + W) / 2r, 2 (D - r))`` (m), start and end on the frontier."""
    frontier, inner = _offsets(polygon, radius)
    return Ring(frontier).perimeter + _depth_excess(frontier, inner, radius)


def _depth_excess(frontier: np.ndarray, inner: np.ndarray, radius: float) -> float:
    """``B' - P'`` (m): 0 where no point of ``M'`` lies deeper than ``r``."""
    area = _area(inner)
    if area <= 0.0:
        return 0.0
    deepest = shapely.maximum_inscribed_circle(Polygon(frontier), 1e-6 * radius).length
    wasted = 2.0 * band_waste(radius, min(radius, max(deepest - radius, 0.0)))
    return max((area + wasted) / (2.0 * radius), 2.0 * (deepest - radius))


def one_excursion_bound(polygon: BaseGeometry | np.ndarray, radius: float) -> float:
    """``B1`` (m): no complete plan that takes off and lands at one point of the frontier of
    ``M'`` and whose excess (the flight off that frontier and the frontier flown more than
    once) is one connected piece is shorter. At least :func:`depth_bound`."""
    frontier, inner = _offsets(polygon, radius)
    hull = _hull_excess(frontier, inner, radius)
    return Ring(frontier).perimeter + max(hull, _depth_excess(frontier, inner, radius))


def _hull_excess(frontier: np.ndarray, inner: np.ndarray, radius: float) -> float:
    """The least ``integral (h''(u) - <A, u> - r)^+ du`` over frontier points ``A`` (m),
    within the minimiser's tolerance below it."""
    if _area(inner) <= 0.0:  # no point of M' deeper than r
        return 0.0
    vertices, start, width = normal_cones(inner)
    best = math.inf
    for a, b in zip(frontier, cyclic_next(frontier), strict=True):

        def along(t: float, a=a, b=b) -> float:
            return beyond_reach(vertices, start, width, a + t * (b - a), radius)

        found = minimize_scalar(along, bounds=(0.0, 1.0), method="bounded", options={"xatol": _XATOL})
        # convex along the edge (an integral of convex functions of A), so the least lies
        # within xatol of the point found and is below its value by at most the Lipschitz slack
        slack = _CROFTON_LIPSCHITZ * _XATOL * float(np.hypot(*(b - a)))
        best = min(best, min(float(found.fun), along(0.0), along(1.0)) - slack)
    return max(best, 0.0)


def normal_cones(ring: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A convex counter-clockwise ring's distinct vertices with the angle (rad) where each
    one's cone of outward normals starts and its width (rad); a point's cone is the circle."""
    keep = np.hypot(*(ring - cyclic_previous(ring)).T) > 1e-12 * (1.0 + np.abs(ring).max())
    vertices = ring[keep] if keep.any() else ring[:1]
    if len(vertices) == 1:
        return vertices, np.zeros(1), np.full(1, 2.0 * math.pi)
    d = cyclic_next(vertices) - vertices
    normal = np.arctan2(-d[:, 0], d[:, 1])  # outward normal of edge k (vertex k to k + 1)
    start = cyclic_previous(normal)
    return vertices, start, np.mod(normal - start, 2.0 * math.pi)


def beyond_reach(
    vertices: np.ndarray, start: np.ndarray, width: np.ndarray, anchor: np.ndarray, radius: float
) -> float:
    """``integral_0^2pi (h(u) - <anchor, u> - radius)^+ du`` (m) for the convex polygon of
    ``vertices`` with normal cones ``start, width`` (rad; :func:`normal_cones`): on vertex
    ``k``'s cone ``h(u) = <v_k, u>``, so each cone adds ``rho cos(theta - phi) - radius``
    integrated where it is positive, ``rho, phi`` the polar form of ``v_k - anchor``."""
    total = 0.0
    for v, a, w in zip(vertices, start, width, strict=True):
        rho = math.hypot(v[0] - anchor[0], v[1] - anchor[1])
        if rho <= radius:
            continue
        phi = math.atan2(v[1] - anchor[1], v[0] - anchor[0])
        phi = a + ((phi - a + math.pi) % (2.0 * math.pi)) - math.pi
        half = math.acos(radius / rho)
        for centre in (phi, phi + 2.0 * math.pi):
            lo, hi = max(a, centre - half), min(a + w, centre + half)
            if hi > lo:
                total += rho * (math.sin(hi - phi) - math.sin(lo - phi)) - radius * (hi - lo)
    return total
