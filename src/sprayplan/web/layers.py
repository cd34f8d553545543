"""A plan as the map page draws it: GeoJSON layers in WGS84 (``[lon, lat]``), the judge's
and the ArduCopter model's figures, the sorties and the autopilot parameters to set.

Everything is computed in the field's local ENU metres and turned into degrees last.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import mapping
from shapely.geometry.base import BaseGeometry

from ..core.plan import Plan
from ..evaluate import Figures
from ..evaluate.flown import FlownReport
from ..geometry.coverage import robust, spray_runs, sprayed_region
from ..geometry.footprint import erode, reachable
from ..io.export import flights

DISPLAY_TOLERANCE_M = 0.05
"""Areas drawn on the map are simplified within this (display only; figures are exact)."""
SPECK_M2 = 0.01
"""Dry or off-target pieces smaller than this are numerical slivers, not spots to show."""
COORDINATE_DECIMALS = 8


def _degrees(plan: Plan, geometry: BaseGeometry) -> dict | None:
    """A local-metre geometry as a GeoJSON geometry in degrees (``None`` when empty)."""
    if geometry is None or geometry.is_empty:
        return None
    if geometry.geom_type in ("Polygon", "MultiPolygon", "GeometryCollection"):
        geometry = shapely.simplify(geometry, DISPLAY_TOLERANCE_M)

    def to_lonlat(xy: np.ndarray) -> np.ndarray:
        return np.round(plan.field.to_geodetic(xy)[:, ::-1], COORDINATE_DECIMALS)

    return mapping(shapely.transform(geometry, to_lonlat))


def _areas(geometry: BaseGeometry) -> BaseGeometry:
    """The polygons of ``geometry`` larger than a speck."""
    parts = [g for g in getattr(geometry, "geoms", [geometry]) if g.geom_type == "Polygon"]
    return shapely.MultiPolygon([g for g in parts if g.area >= SPECK_M2])


def _feature(plan: Plan, role: str, geometry: BaseGeometry, **properties) -> dict | None:
    shape = _degrees(plan, geometry)
    return (
        None
        if shape is None
        else {"type": "Feature", "properties": {"role": role, **properties}, "geometry": shape}
    )


def _flight_features(plan: Plan, flight: Plan, number: int) -> list[dict]:
    points = flight.waypoints
    runs = [shapely.LineString(run) for run in spray_runs(points, flight.spray)]
    transits = [shapely.LineString(points[k : k + 2]) for k in np.flatnonzero(~flight.spray)]
    found = [
        _feature(plan, "spray", shapely.MultiLineString(runs), flight=number) if runs else None,
        _feature(plan, "transit", shapely.MultiLineString(transits), flight=number) if transits else None,
        _feature(plan, "start", shapely.Point(points[0]), flight=number),
        _feature(plan, "end", shapely.Point(points[-1]), flight=number),
    ]
    return [f for f in found if f is not None]


def plan_layers(plan: Plan) -> dict:
    """The plan's map layers as a GeoJSON FeatureCollection; each feature's ``role`` is one
    of field, hole, no-spray, eroded, wetted, dry (reachable but not wetted), unreachable
    (no footprint inside the field can wet it), off-target, spray, transit, start, end;
    path features carry their ``flight`` (1, 2, ... in flying order)."""
    field = plan.field
    wet = shapely.union_all(
        [sprayed_region(m.waypoints, m.spray, m.footprint, m.altitudes, m.altitude) for m in plan.missions]
    )
    reach = reachable(field.target, plan.footprint)
    features = [
        _feature(plan, "field", shapely.MultiPolygon([shapely.Polygon(p.exterior) for p in field.parts])),
        *[_feature(plan, "hole", shapely.Polygon(h)) for p in field.parts for h in p.interiors],
        *[_feature(plan, "no-spray", zone) for zone in field.no_spray],
        _feature(plan, "eroded", erode(field.polygon, plan.footprint)),
        _feature(plan, "wetted", wet),
        _feature(plan, "unreachable", _areas(robust(shapely.difference, field.target, reach))),
        _feature(plan, "dry", _areas(robust(shapely.difference, reach, wet))),
        _feature(plan, "off-target", _areas(robust(shapely.difference, wet, field.target))),
    ]
    for number, flight in enumerate(flights(plan), start=1):
        features.extend(_flight_features(plan, flight, number))
    return {"type": "FeatureCollection", "features": [f for f in features if f is not None]}


def sortie_rows(plan: Plan) -> list[dict]:
    """Each sortie of each mission: liquid (L), time (s), distance (m), sprayed area (m^2)."""
    rows = []
    for mission in plan.missions:
        for sortie in mission.sorties:
            rows.append(
                {
                    "flight": len(rows) + 1,
                    "liquid_l": round(sortie.liquid, 3),
                    "time_s": round(sortie.time, 1),
                    "distance_m": round(sortie.distance, 1),
                    "sprayed_m2": round(sortie.sprayed_area, 1),
                }
            )
    return rows


def autopilot_parameters(plan: Plan, report: FlownReport | None, firmware: str) -> list[dict]:
    """The parameters an ArduCopter needs for this mission (docs/missions.md), with why."""
    if firmware != "ardupilot":
        return []
    rows = [
        ("SPRAY_ENABLE", "1", "enables DO_SPRAYER; then SERVOn_FUNCTION = 22 on the pump's output"),
    ]
    if report is not None:
        rows.append(
            (
                "SPRAY_SPEED_MIN",
                f"{report.advice * 100:.0f}",
                "cm/s; the largest that keeps flown reachable coverage "
                f"{report.advised.coverage_reachable:.4f}",
            )
        )
    rows += [
        ("FENCE_ENABLE", "1", "the mission's inclusion fence is the field itself (.plan, .fen)"),
        (
            "FENCE_MARGIN",
            f"{max(math.floor(plan.radius * 8) / 10, 0.1):g}",
            f"m; below the footprint radius {plan.radius:.2f} m the path keeps from the fence",
        ),
    ]
    if not plan.footprint.is_circle:
        rows.append(
            ("WP_YAW_BEHAVIOR", "0", "keeps the heading the mission sets for the elliptical sprinkler")
        )
    rows.append(("SCR_ENABLE", "1", "with sprayplan pump-guard's script: the pump stays off outside AUTO"))
    return [{"name": n, "value": v, "why": w} for n, v, w in rows]


def figures_table(figures: Figures, report: FlownReport | None, plan: Plan) -> dict:
    """The figures panel: the judge's figures, the ArduCopter model's flight, the liquid."""
    table = {
        k: (round(v, 6) if isinstance(v, float) else v) for k, v in figures.as_dict().items() if k != "dose"
    }
    table["line_spacing_m"] = plan.spacing
    if figures.dose is not None:
        for name in ("cv_reachable", "cv_interior", "under_dosed", "over_dosed"):
            value = getattr(figures.dose, name)  # NaN where there is no interior: JSON has no NaN
            table[f"dose_{name}"] = round(value, 6) if math.isfinite(value) else None
    if report is not None:
        table["flown_time_s"] = round(report.figures.flight_time_s, 1)
        table["flown_coverage_reachable"] = round(report.figures.coverage_reachable, 6)
    liquid = [s.liquid for m in plan.missions for s in m.sorties]
    table["liquid_l"] = round(sum(liquid), 3) if liquid else None
    table["missions"] = len(flights(plan))
    return table
