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
from ..geometry.coverage import segment_altitudes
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
        """Boolean mask of the cells whose centre is in ``region``: each row of centres is
        cut by the region (GEOS) into the stretches inside it, so the cost grows with the
        rows, not the cells."""
        x, y = self.centres
        ny, nx = self.values.shape
        left, right = x[0] - self.resolution, x[-1] + self.resolution
        ends = np.stack(
            [np.column_stack([np.full(ny, left), y]), np.column_stack([np.full(ny, right), y])], axis=1
        )
        parts, row = shapely.get_parts(
            shapely.intersection(shapely.linestrings(ends), region), return_index=True
        )
        # a row that only touches the region has a point, one that misses it nothing
        stretch = (shapely.get_type_id(parts) == 1) & ~shapely.is_empty(parts)
        low, _, high, _ = shapely.bounds(parts[stretch]).T
        row = row[stretch]
        first = np.clip(np.ceil((low - x[0]) / self.resolution - 1e-9), 0, nx).astype(int)
        last = np.clip(np.floor((high - x[0]) / self.resolution + 1e-9) + 1, 0, nx).astype(int)
        counts = np.zeros((ny, nx + 1), int)
        np.add.at(counts, (row, first), 1)
        np.add.at(counts, (row, last), -1)
        return np.cumsum(counts, axis=1)[:, :nx] > 0

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` in metres, as matplotlib's ``imshow`` takes it."""
        ny, nx = self.values.shape
        return (self.x0, self.x0 + nx * self.resolution, self.y0, self.y0 + ny * self.resolution)


def _segment_dose(
    xs: np.ndarray,
    ys: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    footprint: GroundFootprint,
    pattern: LateralPattern | None,
) -> np.ndarray:
    """Integral of the deposit density along the segment ``a``-``b`` (m) at the grid
    ``xs`` x ``ys`` (m): ``(len(ys), len(xs))``, in 1/m."""
    t = footprint.to_circle_matrix()
    radius = footprint.inscribed_radius if pattern is None else pattern.half_width
    pa, pb = t @ a, t @ b
    along = pb - pa
    plane_length = float(np.hypot(*along))
    if plane_length <= 1e-12:
        return np.zeros((len(ys), len(xs)))
    tangent = along / plane_length
    normal = np.array([-tangent[1], tangent[0]])
    dx, dy = np.meshgrid(xs - a[0], ys - a[1])
    px, py = t[0, 0] * dx + t[0, 1] * dy, t[1, 0] * dx + t[1, 1] * dy  # in the circle plane
    u = px * tangent[0] + py * tangent[1]
    d = px * normal[0] + py * normal[1]
    chord = np.sqrt(np.clip(radius * radius - d * d, 0.0, None))
    inside = np.clip(np.minimum(u + chord, plane_length) - np.maximum(u - chord, 0.0), 0.0, None)
    if pattern is None:
        ground_length = float(np.hypot(*(b - a)))
        return inside * (ground_length / plane_length) / footprint.area()
    density = np.divide(pattern(d), 2.0 * chord, out=np.zeros_like(d), where=chord > 1e-9 * radius)
    return inside * density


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
        points = np.asarray(points, float)
        levels = None if altitudes is None else segment_altitudes(altitudes)
        for k in np.flatnonzero(sprayed):
            scale = 1.0 if levels is None else math.sqrt(max(levels[k], 1e-6) / nominal_altitude)
            shape = footprint.scaled(scale)
            shaped = None if pattern is None else pattern.scaled(scale)
            reach = max(shape.semi_x, shape.semi_y) if shaped is None else shaped.half_width
            # a long diagonal leg's box would hold most of the raster: its pieces' boxes hug it
            pieces = max(1, math.ceil(float(np.hypot(*(points[k + 1] - points[k]))) / (4.0 * reach)))
            ends = points[k] + np.linspace(0.0, 1.0, pieces + 1)[:, None] * (points[k + 1] - points[k])
            for a, b in zip(ends[:-1], ends[1:], strict=True):
                i0 = max(0, int(math.floor((min(a[0], b[0]) - reach - x_min) / resolution)))
                i1 = min(nx, int(math.ceil((max(a[0], b[0]) + reach - x_min) / resolution)) + 1)
                j0 = max(0, int(math.floor((min(a[1], b[1]) - reach - y_min) / resolution)))
                j1 = min(ny, int(math.ceil((max(a[1], b[1]) + reach - y_min) / resolution)) + 1)
                if i0 < i1 and j0 < j1:
                    values[j0:j1, i0:i1] += _segment_dose(xs[i0:i1], ys[j0:j1], a, b, shape, shaped)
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


def dose_figures(plan: Plan, dose: DoseMap) -> DoseFigures:
    """The dose figures of ``dose`` (from :func:`plan_dose` or :func:`track_dose`) over
    ``plan``'s field."""
    target = plan.field.target
    reach = reachable(target, plan.footprint)
    eroded = shapely.intersection(erode(plan.field.polygon, plan.footprint), reach)
    interior = shapely.intersection(erode(plan.field.polygon, plan.footprint.scaled(2.0)), reach)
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
