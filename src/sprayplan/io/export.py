"""Write a plan in every format an operator loads, chosen by the output file's suffix.

| suffix | what | read by |
|---|---|---|
| ``.waypoints`` | mission, ``QGC WPL 110`` | Mission Planner, QGroundControl, MAVProxy |
| ``.plan`` | mission + inclusion and exclusion geofences + rally point (JSON) | QGroundControl |
| ``.fence`` | mission-protocol fence items, ``QGC WPL 110`` | MAVProxy ``fence load`` |
| ``.fen`` | polygon fence, return point first | Mission Planner |
| ``.kml`` | field, eroded field, spray and transit legs | Google Earth |
| ``.geojson`` | path with spray flags and figures | GIS tools |

A mission that would take the vehicle out of the field (the baselines' turns) is refused:
the autopilot would breach the very geofence written beside it. A plan flies as several
missions when parts of the field cannot be reached from the take-off point (its
``pieces``) or when a tank or battery does not last (its ``sorties``): :func:`flights`
lists them, and each gets its own mission file.
"""

from __future__ import annotations

from pathlib import Path

from ..core.plan import Plan
from ..errors import InputError
from ..evaluate import Figures
from ..geometry.coverage import excursion
from ..vehicle.mission import MissionOptions, build_mission

MISSION_SUFFIXES = (".waypoints", ".plan", ".fence", ".fen")
SUFFIXES = (*MISSION_SUFFIXES, ".kml", ".geojson", ".json")
EXCURSION_LIMIT_M = 1e-3


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise InputError(f"{path}: unknown output format {suffix!r}; use one of {', '.join(SUFFIXES)}")
    return suffix


def flights(plan: Plan) -> list[Plan]:
    """Every mission to fly, in order: each piece of the plan, cut into its sorties."""
    result = []
    for mission in plan.missions:
        result.extend([s.plan for s in mission.sorties] if len(mission.sorties) > 1 else [mission])
    return result


def check_flyable(plan: Plan) -> None:
    """Refuse a plan whose path leaves its field (by more than 1 mm)."""
    outside = excursion(plan.waypoints, plan.field.polygon)
    if outside > EXCURSION_LIMIT_M:
        raise InputError(
            f"the {plan.method} path leaves the field by {outside:.2f} m, so a mission flying it would "
            "breach its geofence; plan with method spray (or paper) for a mission, or write .geojson or "
            ".kml to compare"
        )


def export(
    plan: Plan, path: str | Path, options: MissionOptions | None = None, figures: Figures | None = None
) -> Path:
    """Write ``plan`` to ``path`` in the format its suffix names (atomically)."""
    options = options or MissionOptions()
    path = Path(path)
    suffix = _suffix(path)
    if suffix in MISSION_SUFFIXES:
        check_flyable(plan)
    if suffix == ".waypoints":
        from .waypoints import write_items

        return write_items(build_mission(plan, options).items, path)
    if suffix == ".plan":
        from .qgcplan import write_plan

        return write_plan(plan, build_mission(plan, options), path)
    if suffix == ".fence":
        from .fence import write_fence

        return write_fence(plan, path)
    if suffix == ".fen":
        from .fence import write_fen

        return write_fen(plan, path)
    if suffix == ".kml":
        from .kml import write_plan as write_kml

        return write_kml(plan, path)
    from .geojson import write_plan as write_geojson

    return write_geojson(plan, path, figures)


def _numbered(path: Path, k: int) -> Path:
    return path.with_name(f"{path.stem}-{k}{path.suffix}")


def write_outputs(
    plan: Plan, outputs: list[Path], options: MissionOptions | None = None, figures: Figures | None = None
) -> list[Path]:
    """Write ``plan`` to each output path; a plan flown as several missions (its pieces or
    sorties) gets one mission file each (``NAME-1.waypoints``, ...), as does every format
    when it is cut into sorties. Nothing is written if a mission would leave its field."""
    missions = flights(plan)
    if any(p.suffix.lower() in MISSION_SUFFIXES for p in outputs):
        for mission in missions:
            check_flyable(mission)  # before writing anything
    cut = any(len(m.sorties) > 1 for m in plan.missions)
    written = []
    for path in outputs:
        if len(missions) > 1 and (cut or path.suffix.lower() in MISSION_SUFFIXES):
            from ..evaluate import evaluate

            for k, mission in enumerate(missions, start=1):
                written.append(export(mission, _numbered(path, k), options, evaluate(mission)))
        else:
            written.append(export(plan, path, options, figures))  # every piece in one file
    return written


def check_outputs(paths: list[str | Path]) -> list[Path]:
    """Validate output paths before any planning work (suffixes, duplicates)."""
    result = [Path(p) for p in paths]
    for path in result:
        _suffix(path)
    if len({p.resolve() for p in result}) != len(result):
        raise InputError("the same output file is named twice")
    return result
