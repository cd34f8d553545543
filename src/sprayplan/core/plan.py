"""The plan: plain data that exporters, the judge and the plots read, never re-plan."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.footprint import GroundFootprint
from .field import Field
from .pattern import LateralPattern


@dataclass(frozen=True, eq=False)
class Plan:
    """A coverage plan in the field's local ENU frame.

    ``waypoints`` is ``(N, 2)`` metres, first row the take-off point, last row the landing
    point; ``spray[i]`` says whether the sprayer is on along segment ``i`` (``(N - 1,)``).
    ``radius`` is the inscribed footprint radius (m) at the nominal ``altitude`` (m above
    ground), ``speed`` the cruise speed (m/s). ``footprint`` is the footprint at the nominal
    altitude as the sprinkler is flown (a circle of ``radius`` unless the planner holds a
    heading for an elliptical sprinkler); ``altitudes`` gives each waypoint's altitude
    (defaults to the nominal one everywhere). ``sorties`` are the flights the plan is cut
    into when a tank or battery cannot do it in one (see :mod:`sprayplan.vehicle.sorties`);
    ``pieces`` are further plans, each a mission of its own, for parts of the field that
    cannot be reached from the take-off point without leaving the free region. ``pattern``
    is the sprinkler's measured lateral deposit, which the dose judge spreads over the
    footprint (``None``: the footprint wets uniformly; see :mod:`sprayplan.evaluate.dose`);
    ``spacing`` is the line spacing (m) the plan was made for, to which the pump is set.
    """

    waypoints: np.ndarray
    spray: np.ndarray
    field: Field
    radius: float
    altitude: float
    speed: float
    method: str
    notes: tuple[str, ...] = ()
    hover: bool = False
    details: dict = field(default_factory=dict)
    footprint: GroundFootprint | None = None
    altitudes: np.ndarray | None = None
    sorties: tuple = ()  # sprayplan.vehicle.sorties.Sortie, when the plan was cut for tank and battery
    pieces: tuple[Plan, ...] = ()
    pattern: LateralPattern | None = None  # the sprinkler's measured deposit (None: uniform footprint)
    spacing: float | None = None  # m between lines (None: the footprint's width, 2 r)

    def __post_init__(self) -> None:
        waypoints = np.asarray(self.waypoints, float).reshape(-1, 2)
        spray = np.asarray(self.spray, bool).reshape(-1)
        if len(waypoints) < 2 or len(spray) != len(waypoints) - 1:
            raise ValueError(
                f"a plan needs N >= 2 waypoints and N - 1 spray flags, got {len(waypoints)} and {len(spray)}"
            )
        if self.altitudes is None:
            altitudes = np.full(len(waypoints), float(self.altitude))
        else:
            altitudes = np.asarray(self.altitudes, float).reshape(-1)
            if len(altitudes) != len(waypoints):
                raise ValueError(f"{len(altitudes)} altitudes for {len(waypoints)} waypoints")
            altitudes = np.where(np.isnan(altitudes), float(self.altitude), altitudes)
        for array in (waypoints, spray, altitudes):
            array.setflags(write=False)
        object.__setattr__(self, "waypoints", waypoints)
        object.__setattr__(self, "spray", spray)
        object.__setattr__(self, "altitudes", altitudes)
        if self.footprint is None:
            object.__setattr__(self, "footprint", GroundFootprint.circle(self.radius))

    @property
    def missions(self) -> tuple[Plan, ...]:
        """This plan and its pieces: every mission to fly."""
        return (self, *self.pieces)

    @property
    def start(self) -> np.ndarray:
        return self.waypoints[0]

    @property
    def end(self) -> np.ndarray:
        return self.waypoints[-1]
