"""The spray footprint on the ground, oriented by the vehicle's heading (ENU metres, rad).

A footprint is an ellipse with semi-axes ``semi_x`` along the sprinkler's x axis (the
vehicle's nose) and ``semi_y`` along its y axis, the nose at ``heading`` (from east,
counter-clockwise). A circle is the case ``semi_x == semi_y``, where the heading does not
matter. An affine map ``T`` (rotate by ``-heading``, then shrink the long axis) turns the
ellipse into a circle of radius ``min(semi_x, semi_y)``, so erosion, sweeping and
coverage of an ellipse are those of a circle in the mapped plane, mapped back. The
footprint scales with ``sqrt(h)`` when the altitude ``h`` changes (the paraboloid's law).
"""

from __future__ import annotations

import functools
import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from .region import QUAD_SEGS
from .region import erode as erode_disc


@dataclass(frozen=True)
class GroundFootprint:
    """Ellipse ``semi_x`` x ``semi_y`` (m) with the x axis at ``heading`` (rad)."""

    semi_x: float
    semi_y: float
    heading: float = 0.0

    @classmethod
    def circle(cls, radius: float) -> GroundFootprint:
        return cls(float(radius), float(radius), 0.0)

    @property
    def is_circle(self) -> bool:
        return math.isclose(self.semi_x, self.semi_y, rel_tol=1e-12)

    @property
    def inscribed_radius(self) -> float:
        return min(self.semi_x, self.semi_y)

    @property
    def long_width(self) -> float:
        """Width (m) along the long axis: ``2 max(semi_x, semi_y)``, the width across the
        lines of a planner that holds the long axis across them."""
        return 2.0 * max(self.semi_x, self.semi_y)

    @property
    def long_axis_angle(self) -> float:
        """Direction (rad) of the ellipse's long axis."""
        return self.heading if self.semi_x >= self.semi_y else self.heading + math.pi / 2.0

    def scaled(self, factor: float) -> GroundFootprint:
        return GroundFootprint(self.semi_x * factor, self.semi_y * factor, self.heading)

    def at_altitude(self, altitude: float, nominal_altitude: float) -> GroundFootprint:
        """The footprint when flying at ``altitude`` instead of ``nominal_altitude`` (m)."""
        return self.scaled(math.sqrt(altitude / nominal_altitude))

    def to_circle_matrix(self) -> np.ndarray:
        """2x2 matrix ``T`` mapping ground vectors to the plane where this footprint is a
        circle of radius :attr:`inscribed_radius`."""
        if self.is_circle:
            return np.eye(2)
        c, s = math.cos(self.heading), math.sin(self.heading)
        rotate = np.array([[c, s], [-s, c]])
        r = self.inscribed_radius
        return np.diag([r / self.semi_x, r / self.semi_y]) @ rotate

    def area(self) -> float:
        return math.pi * self.semi_x * self.semi_y


def apply(matrix: np.ndarray, geometry: BaseGeometry) -> BaseGeometry:
    """Apply a linear map to a shapely geometry (or an array of them)."""
    if np.array_equal(matrix, np.eye(2)):
        return geometry
    return shapely.transform(geometry, lambda xy: apply_points(matrix, xy))


def apply_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a linear map to points ``(n, 2)`` (a copy; written out, since numpy's matmul
    with an inner dimension of 2 is slow on long arrays)."""
    points = np.asarray(points, float)
    if np.array_equal(matrix, np.eye(2)):
        return points.copy()
    x, y = points[:, 0], points[:, 1]
    return np.column_stack([matrix[0, 0] * x + matrix[0, 1] * y, matrix[1, 0] * x + matrix[1, 1] * y])


def sweep(geometry: BaseGeometry, footprint: GroundFootprint) -> BaseGeometry:
    """Minkowski sum of ``geometry`` (or of each of an array of geometries) and the
    footprint (at fixed heading)."""
    if footprint.is_circle:
        return shapely.buffer(geometry, footprint.semi_x, quad_segs=QUAD_SEGS)
    t = footprint.to_circle_matrix()
    swept = shapely.buffer(apply(t, geometry), footprint.inscribed_radius, quad_segs=QUAD_SEGS)
    return apply(np.linalg.inv(t), swept)


def kept_results(maxsize: int) -> Callable[[Callable], Callable]:
    """Keep a function's results for its last ``maxsize`` arguments, as ``lru_cache`` does,
    computed once even when threads ask at the same time: a judge erodes a dense field in
    a thread beside the flight that needs the same region, and two erosions of a
    10,000-vertex field cost a second. The arguments must hash by value (shapely's
    geometries hash their coordinates)."""

    def decorate(function: Callable) -> Callable:
        lock = threading.Lock()
        kept: OrderedDict[tuple, Future] = OrderedDict()

        @functools.wraps(function)
        def wrapper(*args):
            with lock:
                future = kept.get(args)
                mine = future is None
                if mine:
                    future = kept[args] = Future()
                    if len(kept) > maxsize:
                        kept.popitem(last=False)
                else:
                    kept.move_to_end(args)
            if mine:
                try:
                    future.set_result(function(*args))
                except BaseException as error:
                    future.set_exception(error)
                    with lock:
                        if kept.get(args) is future:
                            del kept[args]
            return future.result()

        return wrapper

    return decorate


@kept_results(maxsize=64)
def erode(polygon: BaseGeometry, footprint: GroundFootprint) -> BaseGeometry:
    """Where the footprint's centre may be so that the footprint stays inside ``polygon``
    (kept for the last fields asked: the judge asks once per flight it judges)."""
    if footprint.is_circle:
        return erode_disc(polygon, footprint.semi_x)
    t = footprint.to_circle_matrix()
    return apply(np.linalg.inv(t), erode_disc(apply(t, polygon), footprint.inscribed_radius))


@kept_results(maxsize=64)
def reachable(polygon: BaseGeometry, footprint: GroundFootprint) -> BaseGeometry:
    """Everything a footprint that stays inside ``polygon`` can wet (its opening; kept as
    :func:`erode` is)."""
    return sweep(erode(polygon, footprint), footprint)
