"""What every planner receives and returns, and the registry that names them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..core.field import Field
from ..errors import InputError
from ..geometry.footprint import GroundFootprint
from ..vehicle.flight import Vehicle


@dataclass(frozen=True, eq=False)
class PlanRequest:
    """A planning problem in the field's ENU frame: inscribed footprint ``radius`` (m),
    take-off ``start`` and landing ``end`` points (m), vehicle limits, method-specific
    ``options``; ``footprint`` is the sprinkler's ground ellipse at the nominal
    ``altitude`` (m), for planners that can hold a heading (its heading is ignored);
    ``spacing`` (m) is the line spacing for planners that take one."""

    field: Field
    radius: float
    start: np.ndarray
    end: np.ndarray
    vehicle: Vehicle
    options: dict = field(default_factory=dict)
    footprint: GroundFootprint | None = None
    altitude: float = 5.0
    start_is_default: bool = False  # the planner may move a default start or end onto its own
    end_is_default: bool = False  # eroded field (an elliptical footprint's depends on heading)
    spacing: float | None = None  # m between lines, across them; None: the footprint's width


@dataclass(frozen=True, eq=False)
class Route:
    """A planner's answer: waypoints ``(N, 2)`` m from start to end, spray flags ``(N-1,)``,
    optionally per-waypoint altitudes (m) and the footprint as flown (with its heading);
    ``pieces`` are routes of parts of the field the start cannot reach, each its own mission."""

    waypoints: np.ndarray
    spray: np.ndarray
    notes: tuple[str, ...] = ()
    details: dict = field(default_factory=dict)
    altitudes: np.ndarray | None = None
    footprint: GroundFootprint | None = None
    pieces: tuple[Route, ...] = ()


Planner = Callable[[PlanRequest], Route]

_REGISTRY: dict[str, Planner] = {}
_CONVEX_ONLY: set[str] = set()
_OPTIONS: dict[str, tuple[str, ...]] = {}
_SPACED: set[str] = set()


def register(
    name: str, convex_only: bool = False, options: tuple[str, ...] = (), spacing: bool = False
) -> Callable[[Planner], Planner]:
    """Class the decorated function as the planner called ``name``, which takes the keyword
    ``options`` named; ``convex_only`` planners are given convex fields without holes or
    no-spray zones only; ``spacing`` planners fly their lines at the request's spacing (the
    others at the footprint's width)."""

    def decorate(function: Planner) -> Planner:
        _REGISTRY[name] = function
        _OPTIONS[name] = options
        if convex_only:
            _CONVEX_ONLY.add(name)
        if spacing:
            _SPACED.add(name)
        return function

    return decorate


def check_options(name: str, given: dict) -> None:
    """Refuse options the planner ``name`` does not take, naming those it does."""
    unknown = sorted(set(given) - set(_OPTIONS.get(name, ())))
    if unknown:
        takes = ", ".join(_OPTIONS.get(name, ())) or "none"
        raise InputError(f"the {name} planner takes no option {', '.join(unknown)}; its options: {takes}")


def needs_convex(name: str) -> bool:
    return name in _CONVEX_ONLY


def takes_spacing(name: str) -> bool:
    """Whether the planner ``name`` flies its lines at a spacing it is given."""
    return name in _SPACED


def available() -> list[str]:
    """Names of the registered planners."""
    return sorted(_REGISTRY)


def get_planner(name: str) -> Planner:
    try:
        return _REGISTRY[name]
    except KeyError:
        raise InputError(
            f"unknown planning method {name!r}; choose one of {', '.join(available())}"
        ) from None
