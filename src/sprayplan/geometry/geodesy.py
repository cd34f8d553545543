"""Geodetic <-> local tangent-plane conversions (WGS84, through pymap3d).

The local frame is ENU: ``x`` east, ``y`` north, metres, tangent at a geodetic origin.
Angles are degrees only here, at the geodetic boundary. Ground points are taken at the
origin's ellipsoidal height; the ENU ``up`` component (the curvature drop, under 1 m within
3 km) is dropped going in and solved for coming back, so a round trip is exact to well under
a millimetre for fields of a few kilometres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d

from ..errors import InputError


@dataclass(frozen=True)
class GeodeticPoint:
    """WGS84 point: latitude and longitude in degrees, ellipsoidal altitude in metres."""

    lat: float
    lon: float
    alt: float = 0.0

    def __post_init__(self) -> None:
        check_latlon(self.lat, self.lon)
        if not math.isfinite(self.alt):
            raise InputError(f"altitude must be finite, got {self.alt!r}")


def check_latlon(lat: float, lon: float, where: str = "") -> None:
    """Raise :class:`InputError` naming ``where`` when a coordinate is out of range."""
    prefix = f"{where}: " if where else ""
    if not (math.isfinite(lat) and math.isfinite(lon)):
        raise InputError(f"{prefix}coordinate ({lat!r}, {lon!r}) is not a finite number")
    if abs(lat) > 90.0:
        hint = " (are latitude and longitude swapped?)" if abs(lon) <= 90.0 else ""
        raise InputError(f"{prefix}latitude {lat:g} is outside [-90, 90]{hint}")
    if abs(lon) > 180.0:
        raise InputError(f"{prefix}longitude {lon:g} is outside [-180, 180]")


def mean_point(latlon: np.ndarray) -> GeodeticPoint:
    """The mean of ``(lat, lon)`` rows (degrees), the longitude averaged round the circle so
    that a field across the antimeridian gets an origin on it: a field's local frame."""
    rows = np.asarray(latlon, float)
    lon0 = float(np.degrees(np.angle(np.mean(np.exp(1j * np.radians(rows[:, 1]))))))
    return GeodeticPoint(float(np.mean(rows[:, 0])), lon0)


def geodetic_to_enu(lat: np.ndarray, lon: np.ndarray, origin: GeodeticPoint) -> tuple[np.ndarray, np.ndarray]:
    """East and north (m) of ground points (degrees) relative to ``origin``."""
    e, n, _u = pymap3d.geodetic2enu(
        np.asarray(lat, float),
        np.asarray(lon, float),
        origin.alt,
        origin.lat,
        origin.lon,
        origin.alt,
    )
    return np.asarray(e, float), np.asarray(n, float)


def enu_to_geodetic(
    east: np.ndarray, north: np.ndarray, origin: GeodeticPoint
) -> tuple[np.ndarray, np.ndarray]:
    """Latitude and longitude (degrees) of ground points at ``east``, ``north`` (m).

    The ``up`` coordinate that puts each point back at the origin's height is found by
    one correction step, which inverts :func:`geodetic_to_enu` exactly for ground points.
    """
    east = np.asarray(east, float)
    north = np.asarray(north, float)
    up = np.zeros_like(east)
    for _ in range(2):
        lat, lon, alt = pymap3d.enu2geodetic(east, north, up, origin.lat, origin.lon, origin.alt)
        up = up - (np.asarray(alt, float) - origin.alt)
    lat, lon, _alt = pymap3d.enu2geodetic(east, north, up, origin.lat, origin.lon, origin.alt)
    lon = (np.asarray(lon, float) + 180.0) % 360.0 - 180.0
    return np.asarray(lat, float), lon


def enu_to_ned(east: np.ndarray, north: np.ndarray, up: np.ndarray | float = 0.0) -> np.ndarray:
    """ENU metres to NED metres, as an array ``(..., 3)`` of north, east, down."""
    east, north, up = np.broadcast_arrays(np.asarray(east, float), north, up)
    return np.stack([north, east, -up], axis=-1)


def ned_to_enu(north: np.ndarray, east: np.ndarray, down: np.ndarray | float = 0.0) -> np.ndarray:
    """NED metres to ENU metres, as an array ``(..., 3)`` of east, north, up."""
    north, east, down = np.broadcast_arrays(np.asarray(north, float), east, down)
    return np.stack([east, north, -down], axis=-1)
