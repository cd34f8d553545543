"""Dose: how much liquid each point of the ground receives, from a plan or a flown track.

Model. With the pump proportional to ground speed (ArduPilot's sprayer), every metre of
track flown with the pump on releases the same liquid ``q`` (L/m), whatever the speed; it
lands over the footprint as the sprinkler's deposit density ``k`` (1/m^2, integrating to
one), carried with the vehicle. A point ``p`` receives ``q`` times the integral of
``k(p - x(s))`` over the sprayed track ``x(s)``. The pump's pauses below ``SPRAY_SPEED_MIN``
and the curves through turns are in a flown track (the autopilot model's, or telemetry) and
so in its dose; a plan's own polyline is sprayed exactly along its sprayed legs.

Density. The default is uniform over the footprint (the sprinkler model's assumption, see
:mod:`sprayplan.core.pattern`): ``1 / area``, for a circle or a held ellipse, exactly. A
measured lateral pattern ``P(d)`` (offset ``d`` left of the track) on a round footprint is
spread along the track over the footprint's chord at that offset, ``k = P(d) / (2 c(d))``
with ``c(d) = sqrt(R^2 - d^2)`` and ``R`` the pattern's half-width: exact along straight
legs, an assumption at their ends. Footprint and pattern scale with ``sqrt(h)`` where the
altitude changes.

Figures are relative to the *target dose* ``q / s``, the mean dose of parallel passes at
the plan's line spacing ``s``: the pump's rate is set from the application rate at that
spacing. Doses are sampled at the centres of a square raster (ENU metres).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from ..core.pattern import LateralPattern
from ..core.plan import Plan
from ..core.track import Track
from ..errors import InputError
from ..geometry.coverage import flag_runs, segment_altitudes
from ..geometry.footprint import GroundFootprint, erode, reachable

RESOLUTION_FRACTION = 0.1
"""Default raster cell, as a share of the footprint's inscribed radius."""
MAX_CELLS = 4_000_000
"""The default cell grows where a finer one would need more cells than this (32 MB)."""
UNDER, OVER = 0.5, 1.5
"""Under- and over-dosed: below half, above one and a half times the target dose."""


@dataclass(frozen=True, eq=False)
class DoseMap:
    """Relative dose (dose / target dose) at the centres of a raster: ``values[j, i]`` at
    ``(x0 + (i + 1/2) resolution, y0 + (j + 1/2) resolution)`` (m, ENU); ``spacing`` (m) is
    the line spacing whose parallel passes give the target dose."""

    x0: float
    y0: float
    resolution: float
    values: np.ndarray
    spacing: float

    @property
    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell centres' ``x`` ``(nx,)`` and ``y`` ``(ny,)`` in metres."""
        ny, nx = self.values.shape
        return (
            self.x0 + (np.arange(nx) + 0.5) * self.resolution,
            self.y0 + (np.arange(ny) + 0.5) * self.resolution,
        )

    def inside(self, region: BaseGeometry) -> np.ndarray:
        """Boolean mask of the cells whose centre is in ``region`` (polygons, holes and all):
        an even-odd scanline over the region's edges, each edge crossing the rows of centres
        between its ends (half-open in ``y``, so a vertex on a row counts once). The cost
        grows with the edges and the rows they cross, not with the cells."""
        x, y = self.centres
        ny, nx = self.values.shape
        rings = shapely.get_rings(shapely.get_parts(region))
        coords, ring = shapely.get_coordinates(rings, return_index=True)
        edge = ring[1:] == ring[:-1]
        a, b = coords[:-1][edge], coords[1:][edge]
        low, high = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])
        # rows j with low <= y_j < high, y_j = y0 + (j + 1/2) resolution
        first = np.clip(np.ceil((low - self.y0) / self.resolution - 0.5), 0, ny).astype(int)
        stop = np.clip(np.ceil((high - self.y0) / self.resolution - 0.5), 0, ny).astype(int)
        count = np.maximum(stop - first, 0)
        which = np.repeat(np.arange(len(a)), count)
        row = np.repeat(first, count) + np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        ea, eb = a[which], b[which]
        crossing = ea[:, 0] + (y[row] - ea[:, 1]) * (eb[:, 0] - ea[:, 0]) / (eb[:, 1] - ea[:, 1])
        order = np.lexsort((crossing, row))
        row, crossing = row[order], crossing[order]
        # a closed ring crosses every row an even number of times: inside between pairs
        enter, leave, row = crossing[0::2], crossing[1::2], row[0::2]
        begin = np.clip(np.ceil((enter - self.x0) / self.resolution - 0.5), 0, nx).astype(int)
        end = np.clip(np.ceil((leave - self.x0) / self.resolution - 0.5), 0, nx).astype(int)
        marks = np.zeros((ny, nx + 1), int)
        np.add.at(marks, (row, begin), 1)
        np.add.at(marks, (row, end), -1)
        return np.cumsum(marks, axis=1)[:, :nx] > 0

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` in metres, as matplotlib's ``imshow`` takes it."""
        ny, nx = self.values.shape
        return (self.x0, self.x0 + nx * self.resolution, self.y0, self.y0 + ny * self.resolution)


def _segment_dose(
    xs: np.ndarray,
    ys: np.ndarray,
    a: tuple[float, float],
    b: tuple[float, float],
    to_circle: tuple[float, float, float, float],
    footprint: GroundFootprint,
    pattern: LateralPattern | None,
) -> np.ndarray:
    """Integral of the deposit density along the segment ``a``-``b`` (m) at the grid
    ``xs`` x ``ys`` (m): ``(len(ys), len(xs))``, in 1/m; ``to_circle`` is the footprint's
    :meth:`~sprayplan.geometry.footprint.GroundFootprint.to_circle_matrix` by rows."""
    t00, t01, t10, t11 = to_circle
    radius = footprint.inscribed_radius if pattern is None else pattern.half_width
    gx, gy = b[0] - a[0], b[1] - a[1]
    px, py = t00 * gx + t01 * gy, t10 * gx + t11 * gy
    plane_length = math.hypot(px, py)
    if plane_length <= 1e-12:
        return np.zeros((len(ys), len(xs)))
    tx, ty = px / plane_length, py / plane_length
    # along (u) and across (d) the leg in the circle plane: each is linear in the cell's
    # ground offset from ``a``, so a column's part plus a row's part
    dx, dy = xs - a[0], (ys - a[1])[:, None]
    u = (tx * t00 + ty * t10) * dx + (tx * t01 + ty * t11) * dy
    d = (tx * t10 - ty * t00) * dx + (tx * t11 - ty * t01) * dy
    chord = np.sqrt(np.clip(radius * radius - d * d, 0.0, None))
    inside = np.clip(np.minimum(u + chord, plane_length) - np.maximum(u - chord, 0.0), 0.0, None)
    if pattern is None:
        return inside * (math.hypot(gx, gy) / plane_length / footprint.area())
    density = np.divide(pattern(d), 2.0 * chord, out=np.zeros_like(d), where=chord > 1e-9 * radius)
    return inside * density


RUN_TOLERANCE_FRACTION = 0.02
"""A sprayed run's polyline is simplified within this share of the raster cell before its
legs are laid: a flown track's samples (every few centimetres) become its few straight
stretches and curves, and the dose moves by far less than a cell's width."""


def _sprayed_runs(
    points: np.ndarray,
    sprayed: np.ndarray,
    altitudes: np.ndarray | None,
    nominal_altitude: float,
    resolution: float,
) -> list[tuple[np.ndarray, float]]:
    """Each maximal run of sprayed steps at one altitude (m) as its polyline (m), simplified
    within :data:`RUN_TOLERANCE_FRACTION` of ``resolution``. Along a straight stretch the
    dose of the whole is the sum of its parts' (the pump proportional to ground speed)."""
    points = np.asarray(points, float)
    sprayed = np.asarray(sprayed, bool)
    levels = np.full(len(sprayed), nominal_altitude) if altitudes is None else segment_altitudes(altitudes)
    runs = flag_runs(sprayed, levels)  # (first, last + 1) step ranges
    if not runs:
        return []
    chains = [points[a : b + 1] for a, b in runs]
    lines = shapely.linestrings(
        np.concatenate(chains), indices=np.repeat(np.arange(len(chains)), [len(c) for c in chains])
    )
    simple = shapely.simplify(lines, RUN_TOLERANCE_FRACTION * resolution, preserve_topology=False)
    return [
        (shapely.get_coordinates(line), float(levels[a])) for line, (a, _) in zip(simple, runs, strict=True)
    ]


def deposit(
    steps: list[tuple[np.ndarray, np.ndarray, np.ndarray | None]],
    footprint: GroundFootprint,
    nominal_altitude: float,
    bounds: tuple[float, float, float, float],
    resolution: float,
    spacing: float,
    pattern: LateralPattern | None = None,
) -> DoseMap:
    """The relative dose over ``bounds`` (m: min x, min y, max x, max y) of polylines
    sprayed along the flagged steps: ``steps`` holds each flight's points ``(M, 2)`` (m),
    sprayed flags ``(M - 1,)`` and altitudes ``(M,)`` (m; ``None``: the nominal one)."""
    if pattern is not None and not footprint.is_circle:
        raise InputError(
            "a measured pattern is for a round footprint; an elliptical sprinkler's dose uses "
            "its uniform footprint (give no pattern)"
        )
    if not math.isfinite(resolution) or resolution <= 0:
        raise InputError(
            f"the dose raster's resolution must be a positive number of metres, got {resolution!r}"
        )
    x_min, y_min, x_max, y_max = bounds
    nx = max(1, math.ceil((x_max - x_min) / resolution - 1e-9))  # a whole number of cells stays one
    ny = max(1, math.ceil((y_max - y_min) / resolution - 1e-9))
    values = np.zeros((ny, nx))
    xs = x_min + (np.arange(nx) + 0.5) * resolution
    ys = y_min + (np.arange(ny) + 0.5) * resolution
    for points, sprayed, altitudes in steps:
        for run, level in _sprayed_runs(points, sprayed, altitudes, nominal_altitude, resolution):
            scale = math.sqrt(max(level, 1e-6) / nominal_altitude)
            shape = footprint.scaled(scale)
            shaped = None if pattern is None else pattern.scaled(scale)
            reach = max(shape.semi_x, shape.semi_y) if shaped is None else shaped.half_width
            to_circle = tuple(shape.to_circle_matrix().ravel().tolist())
            for start, stop in zip(run[:-1], run[1:], strict=True):
                # a long diagonal leg's box would hold most of the raster: its pieces' boxes hug it
                pieces = max(1, math.ceil(float(np.hypot(*(stop - start))) / (4.0 * reach)))
                ends = start + np.linspace(0.0, 1.0, pieces + 1)[:, None] * (stop - start)
                for a, b in zip(ends[:-1].tolist(), ends[1:].tolist(), strict=True):
                    i0 = max(0, int(math.floor((min(a[0], b[0]) - reach - x_min) / resolution)))
                    i1 = min(nx, int(math.ceil((max(a[0], b[0]) + reach - x_min) / resolution)) + 1)
                    j0 = max(0, int(math.floor((min(a[1], b[1]) - reach - y_min) / resolution)))
                    j1 = min(ny, int(math.ceil((max(a[1], b[1]) + reach - y_min) / resolution)) + 1)
                    if i0 < i1 and j0 < j1:
                        values[j0:j1, i0:i1] += _segment_dose(
                            xs[i0:i1], ys[j0:j1], a, b, to_circle, shape, shaped
                        )
    return DoseMap(x_min, y_min, resolution, values * spacing, spacing)


def default_resolution(plan: Plan) -> float:
    """A tenth of the footprint's inscribed radius, coarser where the raster would need
    more than :data:`MAX_CELLS` cells."""
    x_min, y_min, x_max, y_max = _bounds(plan)
    area = (x_max - x_min) * (y_max - y_min)
    return max(RESOLUTION_FRACTION * plan.footprint.inscribed_radius, math.sqrt(area / MAX_CELLS))


def _bounds(plan: Plan) -> tuple[float, float, float, float]:
    reach = max(plan.footprint.semi_x, plan.footprint.semi_y)
    if plan.pattern is not None:
        reach = max(reach, plan.pattern.half_width)
    x_min, y_min, x_max, y_max = plan.field.polygon.bounds
    return (x_min - reach, y_min - reach, x_max + reach, y_max + reach)


def plan_spacing(plan: Plan) -> float:
    """The line spacing (m) the plan was made for (``2 r`` for plans that do not say)."""
    return float(plan.spacing or 2.0 * plan.radius)


def plan_dose(plan: Plan, resolution: float | None = None) -> DoseMap:
    """The dose of ``plan``'s own paths (every mission), the pump on along each sprayed leg."""
    steps = [(m.waypoints, m.spray, m.altitudes) for m in plan.missions]
    return _dose(plan, steps, resolution)


def track_dose(plan: Plan, tracks: list[Track], resolution: float | None = None) -> DoseMap:
    """The dose of flown ``tracks`` of ``plan`` (the autopilot model's flight, SITL's or a
    real one's telemetry, in the field's frame): the pump on between samples where it ran."""
    steps = [(t.points, t.sprayed, t.steady_altitudes(plan.altitude)) for t in tracks]
    return _dose(plan, steps, resolution)


def planned_dose(plan: Plan, resolution: float | None = None) -> tuple[DoseMap, DoseFigures] | None:
    """The dose map of ``plan``'s own paths and its figures; ``None`` for a single hover
    point, whose pump, proportional to ground speed, sprays nothing."""
    if plan.hover:
        return None
    dose = plan_dose(plan, resolution)
    return dose, dose_figures(plan, dose)


def _dose(plan: Plan, steps, resolution: float | None) -> DoseMap:
    resolution = default_resolution(plan) if resolution is None else float(resolution)
    return deposit(
        steps, plan.footprint, plan.altitude, _bounds(plan), resolution, plan_spacing(plan), plan.pattern
    )


@dataclass(frozen=True)
class DoseFigures:
    """The judge's dose figures (DESIGN.md, "Dose"): coefficients of variation (standard
    deviation over mean) of the dose over the reachable target, over ``M'`` (the eroded
    field) and over the interior ``M'' = erode(M, 2 r)``, each within the reachable target;
    the reachable target's shares under- and over-dosed and its mean dose, relative to the
    target dose; the share of ``M'`` below half of ``M'``'s mean dose; the edge band's
    (reachable target outside ``M'``) mean dose over ``M'``'s; the share of the liquid that
    lands outside the target; the spacing (m) and raster cell (m)."""

    cv_reachable: float
    cv_eroded: float
    cv_interior: float
    under_dosed: float
    over_dosed: float
    mean_relative: float
    eroded_below_half_mean: float
    edge_band_relative: float
    off_target_liquid: float
    spacing_m: float
    resolution_m: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def _cv(values: np.ndarray) -> float:
    mean = float(values.mean()) if len(values) else 0.0
    return float(values.std() / mean) if mean > 0 else math.nan


def interior_field(plan: Plan) -> BaseGeometry:
    """The interior ``M'' = erode(M, 2 r)`` of ``plan``'s field, as ``M'`` eroded by ``r``
    (erosions by discs compose; ``M'`` is the judge's already and, eroded from a dense
    field's simplified copy, has far fewer vertices than the field; each is kept by the
    erosion's cache)."""
    return erode(erode(plan.field.polygon, plan.footprint), plan.footprint)


def dose_figures(plan: Plan, dose: DoseMap) -> DoseFigures:
    """The dose figures of ``dose`` (from :func:`plan_dose` or :func:`track_dose`) over
    ``plan``'s field."""
    target = plan.field.target
    reach = reachable(target, plan.footprint)
    eroded = shapely.intersection(erode(plan.field.polygon, plan.footprint), reach)
    interior = shapely.intersection(interior_field(plan), reach)
    values = dose.values
    in_reach, in_eroded = dose.inside(reach), dose.inside(eroded)
    in_interior, in_target = dose.inside(interior), dose.inside(target)
    on_reach, on_eroded = values[in_reach], values[in_eroded]
    band = values[in_reach & ~in_eroded]
    eroded_mean = float(on_eroded.mean()) if len(on_eroded) else math.nan
    total = float(values.sum())
    return DoseFigures(
        cv_reachable=_cv(on_reach),
        cv_eroded=_cv(on_eroded),
        cv_interior=_cv(values[in_interior]),
        under_dosed=float(np.mean(on_reach < UNDER)) if len(on_reach) else math.nan,
        over_dosed=float(np.mean(on_reach > OVER)) if len(on_reach) else math.nan,
        mean_relative=float(on_reach.mean()) if len(on_reach) else math.nan,
        eroded_below_half_mean=float(np.mean(on_eroded < 0.5 * eroded_mean)) if len(on_eroded) else math.nan,
        edge_band_relative=float(band.mean()) / eroded_mean if len(band) and eroded_mean > 0 else math.nan,
        off_target_liquid=float(values[~in_target].sum()) / total if total > 0 else 0.0,
        spacing_m=dose.spacing,
        resolution_m=dose.resolution,
    )
