"""A field outline as read from a file, before it becomes a :class:`~sprayplan.core.field.Field`;
and a field of a farm file, with its zones and attributes."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.field import Field
from ..errors import FieldError, InputError
from ..geometry.geodesy import GeodeticPoint, check_latlon


@dataclass(frozen=True)
class FieldShape:
    """Outline in degrees: ``exterior`` ``(n, 2)``, ``holes`` (obstacles), ``no_spray``
    zones and the outer rings of the field's further ``parts`` (a field in several pieces)
    as ``(lat, lon)`` rows."""

    exterior: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    name: str = "field"
    source: str = ""
    extras: dict = field(default_factory=dict)
    no_spray: tuple[np.ndarray, ...] = ()
    parts: tuple[np.ndarray, ...] = ()
    origin: tuple[float, float] | None = None  # (lat, lon) of the local frame, when the file says


ZONE_EFFECTS = {
    "obstacle": "hole",
    "building": "hole",
    "windbreak": "hole",
    "water": "no-spray",
    "road": "no-spray",
    "buffer": "no-spray",
    "no-spray": "no-spray",
}
"""What each kind of zone is to the planner."""


@dataclass(frozen=True)
class Zone:
    """A polygon of ``kind`` (a key of :data:`ZONE_EFFECTS`); ``ring`` is ``(lat, lon)`` rows."""

    kind: str
    ring: np.ndarray


@dataclass(frozen=True)
class FarmField:
    """One field of a farm file: ``key`` identifies it in its file (feature id, partfield id),
    ``shape`` is its outline in degrees, ``zones`` what lies in or near it."""

    key: str
    shape: FieldShape
    zones: tuple[Zone, ...] = ()
    attributes: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.shape.name


def short(value: object, limit: int = 60) -> str:
    """``repr`` of a value read from a file, cut to ``limit`` characters for a one-line error."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def number_pair(position: object, where: str, order: str) -> tuple[float, float]:
    """The first two entries of a JSON position as floats, in the file's ``order``
    (``"lon, lat"``); anything else (strings, booleans, too few, too large) is refused."""
    if (
        not isinstance(position, list)
        or len(position) < 2
        or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in position[:2])
    ):
        raise InputError(f"{where}: expected [{order}] numbers, got {short(position)}")
    try:
        return float(position[0]), float(position[1])
    except OverflowError:
        raise InputError(f"{where}: a coordinate is too large to be a number of degrees") from None


def checked_latlon(lat: float, lon: float, where: str) -> tuple[float, float]:
    """Validate one coordinate pair, naming ``where`` (file and line or position)."""
    check_latlon(lat, lon, where)
    return lat, lon


def field_from_shape(shape: FieldShape, no_spray: tuple[np.ndarray, ...] = ()) -> Field:
    """Validate a read outline as a field, with further ``no_spray`` zones in degrees
    (errors name the source file)."""
    try:
        return Field.from_geodetic(
            shape.exterior,
            origin=None if shape.origin is None else GeodeticPoint(*shape.origin),
            name=shape.name,
            holes=shape.holes,
            no_spray=[*shape.no_spray, *no_spray],
            parts=shape.parts,
        )
    except (FieldError, InputError) as exc:
        raise type(exc)(f"{shape.source}: {exc}") from None
