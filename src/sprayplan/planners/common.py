"""Pieces shared by the back-and-forth planners (ENU metres)."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry.footprint import GroundFootprint
from ..geometry.polyline import path_length
from ..vehicle.flight import turn_cost
from .base import PlanRequest

NARROWEST_SHARE = 0.1
"""The closest lines may be: a tenth of the footprint's width (closer only wastes liquid)."""


def spacing_share(request: PlanRequest, footprint: GroundFootprint) -> float:
    """The line spacing asked for, as a share of the footprint's width across the lines
    (``2 r``; an ellipse's long axis, which the planner holds across them): 1 when none was
    asked. Refuses spacings wider than the footprint, which would leave strips dry."""
    if request.spacing is None:
        return 1.0
    width = footprint.long_width
    spacing = float(request.spacing)
    if not math.isfinite(spacing) or spacing <= 0:
        raise InputError(f"line spacing must be a positive number of metres, got {request.spacing!r}")
    share = spacing / width
    if share > 1.0 + 1e-9:
        raise InputError(
            f"line spacing {spacing:g} m is wider than the footprint ({width:.3f} m across the "
            "lines): strips between them would stay dry; give at most the footprint's width"
        )
    if share < NARROWEST_SHARE:
        raise InputError(
            f"line spacing {spacing:g} m is under a tenth of the footprint's width ({width:.3f} m); "
            f"give a spacing of at least {NARROWEST_SHARE * width:.3f} m"
        )
    return min(share, 1.0)


@dataclass(frozen=True)
class Pass:
    """One flight line flown from ``entry`` to ``exit``; ``index`` is its place in the
    sweep and ``forward`` whether it is flown from its low-``u`` end."""

    index: int
    entry: np.ndarray
    exit: np.ndarray
    forward: bool
    entry_s: float = float("nan")  # arc-length positions on a ring, where the ends lie on one
    exit_s: float = float("nan")


def passes(
    lo: np.ndarray,
    hi: np.ndarray,
    reverse: bool,
    first_forward: bool,
    s_lo: np.ndarray | None = None,
    s_hi: np.ndarray | None = None,
) -> list[Pass]:
    """Lines ``lo[k] -> hi[k]`` in sweep order (or reversed), alternating direction;
    ``s_lo``, ``s_hi`` are the ends' ring positions when they lie on a ring."""
    nan = np.full(len(lo), np.nan)
    s_lo = nan if s_lo is None else s_lo
    s_hi = nan if s_hi is None else s_hi
    order = range(len(lo) - 1, -1, -1) if reverse else range(len(lo))
    result = []
    forward = first_forward
    for k in order:
        if forward:
            result.append(Pass(k, lo[k], hi[k], True, float(s_lo[k]), float(s_hi[k])))
        else:
            result.append(Pass(k, hi[k], lo[k], False, float(s_hi[k]), float(s_lo[k])))
        forward = not forward
    return result


def sweep_variants() -> Iterator[tuple[bool, bool]]:
    """The four ways to fly a set of lines: from either side, starting at either end."""
    for reverse in (False, True):
        for first_forward in (True, False):
            yield reverse, first_forward


def cheapest(candidates, cost) -> tuple:
    """The candidate ``(points, spray, ...)`` with the lowest ``cost(points)``."""
    best, best_cost = None, np.inf
    for candidate in candidates:
        value = cost(candidate[0])
        if value < best_cost:
            best, best_cost = candidate, value
    return best


TIME_TOLERANCE = 0.01
"""Routes within 1 % of the fastest count as equally fast (the flight model is not more exact
than that) and the shortest of them is flown: it also sprays and carries less."""
LENGTH_TIE = 1e-9
"""Routes whose lengths differ by less than this fraction are equally long (a route and its
mirror image differ by rounding only); of those the fastest is flown."""


OBJECTIVES = ("time", "length")
"""What a planner ranks its candidate routes by: ``time``, the flight model's (the default:
what a battery and an operator wait for), or ``length``, the path's metres (the paper's
measure; with the pump following ground speed it is also the liquid sprayed)."""


def objective_option(value: object) -> str:
    """The ``objective`` option checked: one of :data:`OBJECTIVES`."""
    if value not in OBJECTIVES:
        raise InputError(f"objective must be one of {', '.join(OBJECTIVES)}, got {value!r}")
    return str(value)


def pickable(times: np.ndarray, fastest: float, objective: str) -> np.ndarray:
    """Which routes of flight ``times`` (s) :func:`pick_route` may still pick when the
    fastest takes ``fastest`` s: by ``time`` those within :data:`TIME_TOLERANCE` of it, by
    ``length`` all."""
    times = np.asarray(times, float)
    if objective == "length":
        return np.ones(times.shape, bool)
    return times <= fastest * (1.0 + TIME_TOLERANCE)


def pick_route(candidates: Sequence[tuple], objective: str = "time") -> tuple:
    """Of ``(time s, length m, ...)`` candidates, by ``time``: the shortest of those within
    :data:`TIME_TOLERANCE` of the fastest; by ``length``: the shortest. Of equally long
    ones the fastest (the first of equals)."""
    times = [c[0] for c in candidates]
    near = [c for c, ok in zip(candidates, pickable(times, min(times), objective), strict=True) if ok]
    shortest = min(c[1] for c in near)
    return min((c for c in near if c[1] <= shortest * (1.0 + LENGTH_TIE)), key=lambda c: c[0])


def by_length(points: np.ndarray) -> float:
    return path_length(points)


def by_turn_cost(speed: float, yaw_rate: float):
    return lambda points: turn_cost(points, speed, yaw_rate)
