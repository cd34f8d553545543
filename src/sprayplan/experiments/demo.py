"""The built-in example: a basketball court near the seed paper's start point.

A 28 m x 15 m court (long axis north-south) centred on 19.467468, -99.193345, Bicentennial
Park, Mexico City, where the paper's SITL flight started. The sprinkler's envelope is
``A = 0.5``, ``B = 0.6`` (1/m), flown at 3 m, so the inscribed footprint radius is
``sqrt(3 / 0.6) = 2.24 m``; cruise speed 2 m/s, as in the paper.
"""

from __future__ import annotations

import numpy as np

from ..core.field import Field
from ..core.sprinkler import Paraboloid
from ..geometry.geodesy import GeodeticPoint, enu_to_geodetic

COURT_CENTRE = GeodeticPoint(19.467468, -99.193345)
COURT_LENGTH_M = 28.0
COURT_WIDTH_M = 15.0
SPRINKLER = Paraboloid(0.5, 0.6)
ALTITUDE_M = 3.0
SPEED_MPS = 2.0


def court_latlon() -> np.ndarray:
    """Court corners ``(lat, lon)`` degrees, counter-clockwise from the south-west."""
    half_w, half_l = COURT_WIDTH_M / 2.0, COURT_LENGTH_M / 2.0
    east = np.array([-half_w, half_w, half_w, -half_w])
    north = np.array([-half_l, -half_l, half_l, half_l])
    lat, lon = enu_to_geodetic(east, north, COURT_CENTRE)
    return np.column_stack([lat, lon])


def court_field() -> Field:
    return Field.from_geodetic(court_latlon(), origin=COURT_CENTRE, name="basketball court")


def hectare_latlon() -> np.ndarray:
    """A 100 m x 100 m field (one hectare) 200 m east of the court, ``(lat, lon)`` degrees."""
    east = np.array([200.0, 300.0, 300.0, 200.0])
    north = np.array([-50.0, -50.0, 50.0, 50.0])
    lat, lon = enu_to_geodetic(east, north, COURT_CENTRE)
    return np.column_stack([lat, lon])


PLAZA_OFFSET_M = (0.0, 120.0)
"""The plaza example lies 120 m north of the court."""


def plaza_rings() -> dict[str, list[np.ndarray]]:
    """An 80 m x 60 m plaza with six 8 m x 6 m planters (obstacles) and a lawn strip not
    to spray, as ``(lat, lon)`` rings by role (``field``, ``obstacle``, ``no-spray``)."""

    def ring(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
        east = np.array([x0, x1, x1, x0]) + PLAZA_OFFSET_M[0]
        north = np.array([y0, y0, y1, y1]) + PLAZA_OFFSET_M[1]
        lat, lon = enu_to_geodetic(east, north, COURT_CENTRE)
        return np.column_stack([lat, lon])

    planters = [ring(x, y, x + 8.0, y + 6.0) for x in (-25.0, -5.0, 15.0) for y in (-15.0, 10.0)]
    return {
        "field": [ring(-40.0, -30.0, 40.0, 30.0)],
        "obstacle": planters,
        "no-spray": [ring(-40.0, -3.0, -20.0, 3.0)],
    }
