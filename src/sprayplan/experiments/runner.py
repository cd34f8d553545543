"""Plan and judge a set of fields with several methods; results as plain records."""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..api import plan
from ..batch.tasks import run_tasks
from ..errors import InputError
from ..evaluate import evaluate
from ..io.atomic import write_text
from ..planners import get_planner
from ..vehicle.flight import Vehicle


@dataclass(frozen=True)
class Case:
    """One field to plan: ``group`` labels the table row (the vertex count ``n`` for the
    paper's experiment), ``polygon`` is an open ring in metres or a shapely Polygon."""

    group: object
    polygon: object
    name: str = ""
    no_spray: tuple = ()


def _ring(polygon: object) -> list:
    exterior = getattr(polygon, "exterior", None)
    coords = np.asarray(exterior.coords)[:-1] if exterior is not None else np.asarray(polygon)
    return coords.tolist()


def _holes(polygon: object) -> list:
    return [np.asarray(h.coords)[:-1].tolist() for h in getattr(polygon, "interiors", [])]


def parse_method(label: str) -> tuple[str, dict]:
    """``"spray:design=cells"`` to ``("spray", {"design": "cells"})``: a planner and its
    options, so that variants of one planner can be compared side by side (a spacing may be
    given in radii, ``"spray:spacing=2r"``; see :func:`in_metres`)."""
    name, _, rest = label.partition(":")
    options = {}
    for item in filter(None, rest.split(",")):
        key, _, value = item.partition("=")
        options[key.strip()] = value.strip()
    return name.strip(), options


@dataclass(frozen=True)
class _Task:
    """One plan of an experiment: a case, a method and the shared settings."""

    case: Case
    method: str
    radius: float
    speed: float
    altitude: float
    repeats: int
    group_key: str


def run_cases(
    cases: Sequence[Case],
    methods: Sequence[str],
    radius: float,
    speed: float = 2.0,
    altitude: float = 5.0,
    repeats: int = 5,
    progress: bool | None = None,
    group_key: str = "n",
    workers: int = 1,
    scheduler: str | None = None,
) -> list[dict]:
    """Plan every case with every method; each record carries the plan, the median
    planning time over ``repeats`` calls, and every judge figure. With ``workers`` > 1 or a
    ``scheduler`` the plans are Dask tasks (:func:`~sprayplan.batch.tasks.run_tasks`): the
    same records, in the same order (planning times then include the workers' sharing of
    the machine)."""
    for method in methods:
        get_planner(parse_method(method)[0])  # unknown names fail before any work
    tasks = [
        _Task(case, method, radius, speed, altitude, repeats, group_key)
        for case in cases
        for method in methods
    ]
    disable = None if progress is None else not progress  # None: show on a terminal only
    with tqdm(total=len(tasks), desc=f"planning r={radius:g} m", unit="plan", disable=disable) as bar:
        return run_tasks(_record, tasks, workers, scheduler, bar)


def in_metres(options: dict, radius: float) -> dict:
    """``options`` with a ``spacing`` given in radii (``"1.7r"``) in metres."""
    spacing = options.get("spacing")
    if isinstance(spacing, str) and spacing.endswith("r"):
        try:
            return dict(options, spacing=float(spacing[:-1]) * radius)
        except ValueError:
            raise InputError(f"spacing {spacing!r} is neither metres nor radii (such as 1.7r)") from None
    return options


def _record(task: _Task) -> dict:
    case, method, radius, group_key = task.case, task.method, task.radius, task.group_key
    vehicle = Vehicle(speed=task.speed)
    name, options = parse_method(method)
    options = in_metres(options, radius)
    times = []
    for _ in range(max(1, task.repeats)):
        t0 = time.perf_counter()
        result = plan(
            case.polygon,
            radius=radius,
            method=name,
            altitude=task.altitude,
            vehicle=vehicle,
            no_spray=case.no_spray,
            **options,
        )
        times.append(1000.0 * (time.perf_counter() - t0))
    figures = evaluate(result, vehicle, dose=True)
    record = {
        "method": method,
        group_key: case.group,
        "polygon": _ring(case.polygon),
        "r": radius,
        "start": result.start.tolist(),
        "end": result.end.tolist(),
        "waypoints": result.waypoints.tolist(),
        "spray": result.spray.tolist(),
        "plan_ms": statistics.median(times),
        "figures": figures.as_dict(),
        "altitude": result.altitude,
        "footprint": [result.footprint.semi_x, result.footprint.semi_y, result.footprint.heading],
    }
    if np.any(result.altitudes != result.altitude):
        record["altitudes"] = result.altitudes.tolist()
    if _holes(case.polygon):
        record["holes"] = _holes(case.polygon)
    if case.no_spray:
        record["no_spray"] = [_ring(z) for z in case.no_spray]
    if result.pieces:
        record["pieces"] = [
            {"waypoints": m.waypoints.tolist(), "spray": m.spray.tolist()} for m in result.pieces
        ]
    if case.name:
        record["name"] = case.name
    if result.notes:
        record["notes"] = list(result.notes)
    return record


def write_results(records: list[dict], path: Path, meta: dict) -> Path:
    """``results.json``: ``{"meta": ..., "cases": [...]}``."""
    return write_text(path, json.dumps({"meta": meta, "cases": records}) + "\n")


def read_results(path: Path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))
