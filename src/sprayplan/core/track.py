"""A flight as flown: where the vehicle was and whether its pump ran, sample by sample.

The same data comes from the autopilot model (:func:`sprayplan.vehicle.autopilot.fly`) and
from a real or simulated vehicle's telemetry, so both are judged by the same function
(:mod:`sprayplan.evaluate.flown`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry.base import BaseGeometry

from ..errors import InputError
from ..geometry.coverage import sprayed_region
from ..geometry.footprint import GroundFootprint

TOLERANCE_M = 0.005
"""A track is swept as the polyline within this of its samples (see
:func:`~sprayplan.geometry.coverage.sprayed_region`): thousands of samples a few centimetres
apart would be swept one by one."""
ALTITUDE_BAND = 0.05
"""Samples within this share of the nominal altitude count as flown at it: a flown
altitude wavers by centimetres, and the footprint with it by a fraction of a percent."""


@dataclass(frozen=True, eq=False)
class Track:
    """Samples in time order: ``time`` (s), ``points`` ``(M, 2)`` (m, the field's ENU
    frame), ``altitudes`` (m above the ground), and ``pumping`` (the pump runs from each
    sample to the next while both are true)."""

    time: np.ndarray
    points: np.ndarray
    altitudes: np.ndarray
    pumping: np.ndarray

    def __post_init__(self) -> None:
        time = np.asarray(self.time, float).reshape(-1)
        points = np.asarray(self.points, float).reshape(-1, 2)
        altitudes = np.asarray(self.altitudes, float).reshape(-1)
        pumping = np.asarray(self.pumping, bool).reshape(-1)
        if not (len(time) == len(points) == len(altitudes) == len(pumping)) or len(time) < 2:
            raise InputError(
                f"a track needs at least two samples with a time, position, altitude and pump state each; "
                f"got {len(time)}, {len(points)}, {len(altitudes)} and {len(pumping)}"
            )
        if not (np.all(np.isfinite(time)) and np.all(np.isfinite(points)) and np.all(np.isfinite(altitudes))):
            raise InputError("a track sample has a NaN or infinite time, position or altitude")
        if np.any(np.diff(time) < 0):
            raise InputError("track samples must be in time order")
        for name, array in (
            ("time", time),
            ("points", points),
            ("altitudes", altitudes),
            ("pumping", pumping),
        ):
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    @property
    def sprayed(self) -> np.ndarray:
        """``(M - 1,)``: whether the pump ran along each step."""
        return self.pumping[:-1] & self.pumping[1:]

    def wet(self, footprint: GroundFootprint, nominal_altitude: float) -> BaseGeometry:
        """Ground the ``footprint`` (as at ``nominal_altitude`` m, scaling with the flown
        altitude) wets where the pump ran."""
        return sprayed_region(
            self.points,
            self.sprayed,
            footprint,
            self.steady_altitudes(nominal_altitude),
            nominal_altitude,
            tolerance=TOLERANCE_M,
        )

    def steady_altitudes(self, nominal_altitude: float) -> np.ndarray:
        """The samples' altitudes (m), those within :data:`ALTITUDE_BAND` of
        ``nominal_altitude`` set to it."""
        altitudes = np.maximum(self.altitudes, 1e-3)
        steady = np.abs(altitudes - nominal_altitude) <= ALTITUDE_BAND * nominal_altitude
        return np.where(steady, nominal_altitude, altitudes)
