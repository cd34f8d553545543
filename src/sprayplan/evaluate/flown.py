"""Figures of a flight as flown: a recorded track or the autopilot model's (metres, m^2, s).

A track is judged like a plan: the footprint swept along every step where the pump ran,
over the field, its target and its reachable part; how far the vehicle strayed outside the
field and the eroded field. The same function judges a SITL or real flight's telemetry and
the autopilot model's simulation (:func:`sprayplan.vehicle.autopilot.fly`).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from ..core.plan import Plan
from ..core.track import TOLERANCE_M, Track
from ..geometry.coverage import as_line, excursion_of, robust
from ..geometry.footprint import erode, reachable
from ..vehicle.autopilot import AutopilotModel, FlownPath, fly
from ..vehicle.flight import Vehicle
from ..vehicle.mission import MissionOptions, mission_flight, mission_holds
from .figures import Figures, evaluate, judged_regions

ADVICE_TOLERANCE = 1e-3
"""The advised ``SPRAY_SPEED_MIN`` loses at most this share of reachable coverage."""
ADVICE_MARGIN = 0.1
"""... and so does a setting this share above it: the pump must not run at the edge of its
threshold. A round plaza drawn with 64 vertices is crawled round its headland ring at
0.807 m/s in the model; advised at 80 cm/s, ArduCopter SITL's pump paused on that ring
(reachable coverage 0.921, the model's 0.9989); at 60 cm/s it did not (0.9984)."""


@dataclass(frozen=True)
class FlownFigures:
    """What a flight achieved; the pump's pauses and the corners cut are known only for
    the autopilot model's flights (``None`` for a recorded track)."""

    flight_time_s: float
    coverage_field: float
    coverage_reachable: float
    off_target_area_m2: float
    excursion_outside_field_m: float
    excursion_outside_eroded_m: float
    pump_paused_m: float | None = None  # sprayer commanded on but the pump stopped (m of path)
    pauses: int | None = None
    max_corner_cut_m: float | None = None


def judge_track(
    plan: Plan, track: Track, same_path: FlownFigures | None = None, wet: BaseGeometry | None = None
) -> FlownFigures:
    """The figures of ``track``, a flight of ``plan`` (in its field's frame); its sampled
    path is measured as the polyline within :data:`~sprayplan.core.track.TOLERANCE_M` of the
    samples (the wet ground as in :meth:`~sprayplan.core.track.Track.wet`, the excursions to
    within that). ``same_path``: the figures of a flight along the very same positions (the
    same flight with the pump run otherwise), whose excursions are this one's; ``wet``: the
    ground it wets, when known."""
    wet = track.wet(plan.footprint, plan.altitude) if wet is None else wet
    target = plan.field.target
    covered = robust(shapely.intersection, wet, target).area
    return FlownFigures(
        flight_time_s=track.duration,
        coverage_field=covered / target.area,
        coverage_reachable=_reachable_coverage(plan, wet),
        off_target_area_m2=float(robust(shapely.difference, wet, target).area),
        **(_excursions(plan, track) if same_path is None else _excursions_of(same_path)),
    )


def _reachable_coverage(plan: Plan, wet: BaseGeometry) -> float:
    """Share of the plan's reachable target that ``wet`` covers."""
    reach = reachable(plan.field.target, plan.footprint)
    return robust(shapely.intersection, wet, reach).area / reach.area if reach.area > 0 else 1.0


def _excursions(plan: Plan, track: Track) -> dict[str, float]:
    path = shapely.simplify(as_line(track.points), TOLERANCE_M, preserve_topology=False)
    return {
        "excursion_outside_field_m": excursion_of(path, plan.field.polygon),
        "excursion_outside_eroded_m": excursion_of(path, erode(plan.field.polygon, plan.footprint)),
    }


def _excursions_of(figures: FlownFigures) -> dict[str, float]:
    return {
        "excursion_outside_field_m": figures.excursion_outside_field_m,
        "excursion_outside_eroded_m": figures.excursion_outside_eroded_m,
    }


def flown_figures(
    plan: Plan,
    vehicle: Vehicle | None = None,
    model: AutopilotModel | None = None,
    holds: np.ndarray | None = None,
) -> FlownFigures:
    """The autopilot model's flight of ``plan`` (``holds`` as in
    :func:`~sprayplan.vehicle.autopilot.fly`), judged."""
    return judged(plan, fly(plan, vehicle, model, holds))


def judged(
    plan: Plan, flown: FlownPath, same_path: FlownFigures | None = None, wet: BaseGeometry | None = None
) -> FlownFigures:
    """The figures of the autopilot model's flight ``flown`` of ``plan`` (``same_path`` and
    ``wet`` as in :func:`judge_track`)."""
    ds = np.hypot(*np.diff(flown.points, axis=0).T)
    sprayed = flown.pumping[:-1] & flown.pumping[1:]
    lost = flown.commanded[:-1] & ~sprayed
    starts = np.flatnonzero(lost & ~np.concatenate([[False], lost[:-1]]))
    return replace(
        judge_track(plan, flown.track, same_path, wet),
        pump_paused_m=float(ds[lost].sum()),
        pauses=int(len(starts)),
        max_corner_cut_m=flown.corner_cut,
    )


class _Pumped:
    """One flight with its pump run by different ``SPRAY_SPEED_MIN`` settings, each distinct
    run of the pump swept and judged once: a setting often pauses it nowhere another does
    not."""

    def __init__(self, plan: Plan, flown: FlownPath, wet: BaseGeometry | None = None) -> None:
        """``wet``: the ground ``flown`` wets with its pump run as it is, when known."""
        self._plan, self._flown = plan, flown
        self._wets: list[tuple[np.ndarray, BaseGeometry]] = [] if wet is None else [(flown.pumping, wet)]
        self._judged: list[tuple[np.ndarray, FlownFigures]] = []

    def flight(self, model: AutopilotModel) -> FlownPath:
        return self._flown.with_pump(model)

    def _wet(self, path: FlownPath) -> BaseGeometry:
        for pumping, wet in self._wets:
            if np.array_equal(pumping, path.pumping):
                return wet
        wet = path.track.wet(self._plan.footprint, self._plan.altitude)
        self._wets.append((path.pumping, wet))
        return wet

    def coverage_reachable(self, model: AutopilotModel) -> float:
        """The flight's reachable coverage alone (what the advice compares)."""
        return _reachable_coverage(self._plan, self._wet(self.flight(model)))

    def figures(self, model: AutopilotModel) -> FlownFigures:
        path = self.flight(model)
        for pumping, figures in self._judged:
            if np.array_equal(pumping, path.pumping):
                return figures
        same_path = self._judged[0][1] if self._judged else None
        figures = judged(self._plan, path, same_path, self._wet(path))
        self._judged.append((path.pumping, figures))
        return figures


def recommend_spray_speed_min(
    plan: Plan,
    vehicle: Vehicle | None = None,
    model: AutopilotModel | None = None,
    holds: np.ndarray | None = None,
    tolerance: float = ADVICE_TOLERANCE,
    flown: FlownPath | None = None,
) -> tuple[float, FlownFigures]:
    """The largest ``SPRAY_SPEED_MIN`` (m/s, from 1.0 down) whose flight, and the flight
    with a setting :data:`ADVICE_MARGIN` above it, lose less than ``tolerance`` of reachable
    coverage against the flight with the pump never pausing (``flown``: the model's flight
    of ``plan`` with these holds, when already flown)."""
    model = model or AutopilotModel()
    flown = fly(plan, vehicle, model, holds) if flown is None else flown
    return _recommend(_Pumped(plan, flown), model, tolerance)


def _recommend(pumped: _Pumped, model: AutopilotModel, tolerance: float) -> tuple[float, FlownFigures]:
    never_paused = replace(model, spray_speed_min=0.0)
    best = pumped.coverage_reachable(never_paused)

    def keeps(setting: float) -> bool:
        return pumped.coverage_reachable(replace(model, spray_speed_min=setting)) >= best - tolerance

    for candidate in (1.0, 0.8, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1):
        # the higher setting first: it is the one that fails, and then the candidate need not be swept
        if keeps(candidate * (1.0 + ADVICE_MARGIN)) and keeps(candidate):
            return candidate, pumped.figures(replace(model, spray_speed_min=candidate))
    return 0.0, pumped.figures(never_paused)


@dataclass(frozen=True)
class FlownReport:
    """What the ArduCopter model says of a mission as written: its flight judged, the holds
    (s per waypoint), the advised ``SPRAY_SPEED_MIN`` (m/s) and the flight with it, and the
    flight itself (its track, for the dose)."""

    figures: FlownFigures
    holds: np.ndarray
    advice: float
    advised: FlownFigures
    flight: FlownPath


def flown_report(plan: Plan, options: MissionOptions, spray_speed_min: float) -> FlownReport:
    """The ArduCopter model's flight of ``plan``'s mission as ``options`` write it (its
    holds) with the pump stopping below ``spray_speed_min`` (m/s), and the advice."""
    holds = mission_holds(plan, options)
    model = AutopilotModel(spray_speed_min=spray_speed_min)
    # finding the holds flew this mission already: only its pump runs again (and for the advice)
    kept = mission_flight(plan, options)
    if kept is not None:
        pumped = _Pumped(plan, kept.flight, kept.wet)
    else:
        pumped = _Pumped(plan, fly(plan, model=model, holds=holds))
    advice, advised = _recommend(pumped, model, ADVICE_TOLERANCE)
    figures = pumped.figures(model)
    return FlownReport(figures, holds, advice, advised, pumped.flight(model))


def figures_and_report(
    plan: Plan, options: MissionOptions, spray_speed_min: float, dose: bool = True
) -> tuple[Figures, FlownReport | None]:
    """:func:`~sprayplan.evaluate.figures.evaluate` (with the dose when ``dose``) and
    :func:`flown_report` of ``plan`` (``None`` for a single hover point, which flies
    nowhere), the field's judged regions eroded in a thread while the model flies: GEOS
    frees the GIL, and a dense field's erosions take as long as the flight."""
    if plan.hover:
        return evaluate(plan, dose=dose), None
    with ThreadPoolExecutor(max_workers=1) as beside:
        beside.submit(judged_regions, plan)
        report = flown_report(plan, options, spray_speed_min)
        return evaluate(plan, dose=dose), report
