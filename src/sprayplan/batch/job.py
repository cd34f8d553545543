"""One field of a batch: plan it, judge it, render its files, and sum it up in one row.

:func:`plan_job` runs where the task runs (this process or a Dask worker): it writes
nothing where the batch's results go, it returns the files' bytes, so that workers need no
shared disk and an interrupted worker leaves nothing half-written.
"""

from __future__ import annotations

import hashlib
import tempfile
from dataclasses import dataclass, field, replace
from importlib.metadata import version
from pathlib import Path

import numpy as np
import shapely

from ..api import plan
from ..core.field import Field
from ..core.plan import Plan
from ..errors import SprayplanError
from ..evaluate import evaluate
from ..evaluate.dose import planned_dose
from ..io.export import flights, write_outputs
from ..vehicle.autopilot import AutopilotModel, mission_time
from ..vehicle.mission import MissionOptions, mission_holds
from . import DEFAULT_FORMATS, FORMAT_FILES

COLUMNS = (
    "id",
    "name",
    "status",
    "area_ha",
    "length_m",
    "time_s",
    "planned_time_s",
    "liquid_l",
    "sorties",
    "missions",
    "coverage",
    "reachable_coverage",
    "spacing_m",
    "dose_cv",
    "excursion_m",
    "folder",
    "source",
    "error",
)
"""The summary's columns: ``area_ha`` is the field less its obstacles, ``time_s`` the
ArduCopter model's time of every mission (take-off and landing included), ``planned_time_s``
the planning model's; ``liquid_l`` is known when a tank and rate are given; ``excursion_m``
is the path's largest excursion outside the field eroded by the footprint (0 for a safe
plan); ``spacing_m`` is the line spacing and ``dose_cv`` (with the ``dose`` format) the
coefficient of variation of the planned paths' dose over the reachable target
(:mod:`sprayplan.evaluate.dose`)."""


@dataclass(frozen=True)
class FieldJob:
    """A field to plan with ``keywords`` for :func:`sprayplan.plan` and ``options`` for its
    missions, into ``folder``; ``error`` is set, and ``field`` may be ``None``, when it failed
    before planning (the file did not read, a setting from its attributes was bad)."""

    key: str
    name: str
    folder: str
    source: str
    field: Field | None
    keywords: dict = field(default_factory=dict)
    options: MissionOptions = field(default_factory=MissionOptions)
    formats: tuple[str, ...] = DEFAULT_FORMATS
    error: str = ""

    def fingerprint(self) -> str:
        """What the job's result depends on: the field, every setting, sprayplan's version."""
        digest = hashlib.sha256(version("sprayplan").encode())
        for part in (repr(sorted(self.keywords.items())), repr(self.options), repr(self.formats)):
            digest.update(part.encode())
        if self.field is not None:
            digest.update(shapely.to_wkb(self.field.polygon))
            for zone in self.field.no_spray:
                digest.update(shapely.to_wkb(zone))
            digest.update(repr(self.field.origin).encode())
        return digest.hexdigest()


@dataclass(frozen=True)
class FieldOutcome:
    """A job's ``row`` of the summary (:data:`COLUMNS`), its ``files`` (name to bytes), and
    its field and path in WGS84 ``(lon, lat)`` as WKB for the summary's GeoPackage."""

    row: dict
    files: dict[str, bytes] = field(default_factory=dict)
    field_wkb: bytes | None = None
    path_wkb: bytes | None = None


def _lonlat(field: Field, xy: np.ndarray) -> np.ndarray:
    return field.to_geodetic(np.asarray(xy))[:, ::-1]


def field_wkb(field: Field) -> bytes | None:
    """The field's polygon (holes included) in WGS84 ``(lon, lat)``, as WKB."""
    if field.origin is None:
        return None
    return shapely.to_wkb(shapely.transform(field.polygon, lambda xy: _lonlat(field, xy)))


def _path_wkb(result: Plan) -> bytes | None:
    if result.field.origin is None:
        return None
    lines = [
        shapely.LineString(_lonlat(result.field, m.waypoints))
        for m in result.missions
        if len(m.waypoints) > 1
    ]
    return shapely.to_wkb(shapely.MultiLineString(lines)) if lines else None


def _row(job: FieldJob, **values) -> dict:
    row = dict.fromkeys(COLUMNS)
    row.update(id=job.key, name=job.name, folder=job.folder, source=job.source, **values)
    return row


def _hectares(job: FieldJob) -> float | None:
    """The field's area (ha), its obstacles excluded (no-spray zones are part of it)."""
    return None if job.field is None else round(job.field.polygon.area / 1e4, 4)


def failed(job: FieldJob, message: str) -> FieldOutcome:
    """The outcome of a job that failed, with the error's message."""
    return FieldOutcome(
        _row(job, status="failed", error=message, area_ha=_hectares(job)),
        field_wkb=None if job.field is None else field_wkb(job.field),
    )


def _render(result: Plan, job: FieldJob, figures, dose) -> dict[str, bytes]:
    with tempfile.TemporaryDirectory(prefix="sprayplan-") as tmp:
        folder = Path(tmp)
        outputs = [folder / FORMAT_FILES[f] for f in job.formats if f not in ("png", "dose")]
        written = write_outputs(result, outputs, job.options, figures)
        if "png" in job.formats:
            from ..plots.plans import save_result_png

            written.append(save_result_png(result, folder / FORMAT_FILES["png"]))
        if dose is not None:
            from ..plots.dose import save_dose_png

            written.append(save_dose_png(result, dose, figures.dose, folder / FORMAT_FILES["dose"]))
        return {path.name: path.read_bytes() for path in written}


def _flown_time(result: Plan, options: MissionOptions) -> float:
    """The ArduCopter model's seconds for every mission of the plan, as written."""
    model = AutopilotModel()
    return sum(
        mission_time(m.waypoints, m.spray, m.altitudes, m.speed, mission_holds(m, options), model)
        for m in flights(result)
    )


def plan_job(job: FieldJob) -> FieldOutcome:
    """Plan, judge and render one field; a field that cannot be planned (an input error or
    an unexpected failure) becomes a failed row with its message, never an exception."""
    if job.error or job.field is None:
        return failed(job, job.error or "the field could not be read")
    try:
        result = plan(job.field, **job.keywords)
        figures, dose = evaluate(result), None
        if "dose" in job.formats and (found := planned_dose(result)) is not None:
            dose, dosed = found
            figures = replace(figures, dose=dosed)
        files = _render(result, job, figures, dose)
        time_s = None if result.hover else _flown_time(result, job.options)
    except SprayplanError as exc:
        return failed(job, str(exc))
    except Exception as exc:  # a bug must not stop the season's other fields
        return failed(job, f"internal error ({type(exc).__name__}: {exc}); please report it")
    sorties = [s for mission in result.missions for s in mission.sorties]
    row = _row(
        job,
        status="ok",
        area_ha=_hectares(job),
        length_m=round(figures.path_length_m, 2),
        time_s=None if time_s is None else round(time_s, 1),
        planned_time_s=round(figures.flight_time_s, 1),
        liquid_l=round(sum(s.liquid for s in sorties), 2) if sorties else None,
        sorties=len(sorties) or len(result.missions),
        missions=len(flights(result)),
        coverage=round(figures.coverage_field, 6),
        reachable_coverage=round(figures.coverage_reachable, 6),
        spacing_m=round(result.spacing, 4) if result.spacing else None,
        dose_cv=None if figures.dose is None else round(figures.dose.cv_reachable, 4),
        excursion_m=round(figures.excursion_outside_eroded_m, 4),
        error="",
    )
    return FieldOutcome(row, files, field_wkb(job.field), _path_wkb(result))
