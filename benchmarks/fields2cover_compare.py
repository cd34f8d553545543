"""``spray`` against Fields2Cover 2.1 on the non-convex benchmark fields, both judged by
sprayplan's judge.

    apt-get install -y libgdal32 libgeos-c1v5 libtinyxml2-9     # Fields2Cover's run-time libraries
    pip install ../shared/wheels/fields2cover-2.1.0-cp311-cp311-linux_x86_64.whl
    python benchmarks/fields2cover_compare.py

Fields2Cover is set up as its tutorials do for a field with obstacles, at sprayplan's
spacing: a headland of ``r`` inside the field and round every obstacle
(``HG_Const_gen``), so that the footprint stays inside; boustrophedon decomposition
(``DECOMP_Boustrophedon``, split lines across x); in every cell the fewest swaths
``2r`` apart in the best direction (``SG_BruteForce`` with ``OBJ_NSwath``); swaths in
boustrophedon order (``RP_Boustrophedon``), cells in the decomposition's order. Its route
planner (``RP_RoutePlannerBase.genRoute``) does not work in the wheel built for this
machine, so consecutive swaths are joined by straight transits, sprayer off; where a
transit crosses an obstacle the judge's excursion shows it. No-spray zones are not given
to Fields2Cover (it has no such notion), so the field with a no-spray strip is left out.
Planning time: median of 3 calls each (Fields2Cover's calls only, not the conversion).

    python benchmarks/fields2cover_compare.py --paper 5     # the paper's 40 polygons, r = 5 m

``--paper R``: the paper's random polygons (convex) at r = R with Fields2Cover's headland
set-up: the headland ring flown once round M's eroded frontier from the take-off point
(as ``spray``'s ring), then Fields2Cover's swaths ``2r`` apart over the field inside a
headland of ``2r`` (what the ring does not wet), in boustrophedon order, joined by straight
transits, and back. Lengths are against the lower bounds of ``spray_designs.py``.
"""

from __future__ import annotations

import argparse
import datetime
import math
import statistics
import time

import numpy as np
import shapely
from nonconvex_speed import RADIUS_M, fields
from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.bounds import area_bound, depth_bound
from sprayplan.evaluate.figures import evaluate_path
from sprayplan.experiments.random_polygons import paper_cases
from sprayplan.geometry.region import erode
from sprayplan.geometry.ring import Ring

try:
    import fields2cover as f2c
except ImportError as exc:  # its wheel and Debian libraries are not installed
    raise SystemExit(f"Fields2Cover is not importable ({exc}); see this script's docstring") from None

CALLS = 3


def _ring(coords) -> object:
    return f2c.LinearRing(f2c.VectorPoint([f2c.Point(float(x), float(y)) for x, y in coords]))


def f2c_swaths(
    polygon: Polygon, radius: float, headland: float | None = None
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Fields2Cover's swaths ``2 radius`` apart inside a headland of ``headland`` metres
    (default ``radius``), in its order, as (start, end) pairs (m)."""
    cells = f2c.Cells(f2c.Cell(_ring(polygon.exterior.coords)))
    for hole in polygon.interiors:
        cells.addRing(0, _ring(hole.coords))
    inner = f2c.HG_Const_gen().generateHeadlands(cells, radius if headland is None else headland)
    decomposition = f2c.DECOMP_Boustrophedon()
    decomposition.setSplitAngle(0.5 * math.pi)
    parts = decomposition.decompose(inner)
    by_cell = f2c.SG_BruteForce().generateBestSwaths(f2c.OBJ_NSwath(), 2.0 * radius, parts)
    order = f2c.RP_Boustrophedon()
    found = []
    for k in range(by_cell.size()):
        swaths = order.genSortedSwaths(by_cell.at(k))
        for i in range(swaths.size()):
            a, b = swaths.at(i).startPoint(), swaths.at(i).endPoint()
            found.append((np.array([a.getX(), a.getY()]), np.array([b.getX(), b.getY()])))
    return found


def as_path(swaths, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints from ``start`` through every swath and back, spray on along swaths only."""
    points, spray = [start], []
    for a, b in swaths:
        points += [a, b]
        spray += [False, True]
    points.append(start)
    spray.append(False)
    return np.array(points), np.array(spray)


def headland_plan(polygon: Polygon, radius: float, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The headland set-up of ``--paper``: once round ``M'`` from its point nearest ``start``,
    then Fields2Cover's swaths over the field inside a ``2r`` headland, and back."""
    ring = Ring(np.asarray(shapely.orient_polygons(erode(polygon, radius)).exterior.coords)[:-1])
    s, foot = ring.nearest(start)
    loop = np.vstack([foot, ring.walk(s, None, True), foot])
    swaths, back = as_path(f2c_swaths(polygon, radius, 2.0 * radius), foot)
    return np.vstack([loop, swaths[1:]]), np.concatenate([np.ones(len(loop) - 1, bool), back])


def paper(radius: float) -> None:
    cases = paper_cases(2021, 5)
    print(
        f"# spray against Fields2Cover 2.1's headland set-up, the paper's {len(cases)} polygons, "
        f"r = {radius:g} m, {datetime.date.today()}\n"
    )
    print(
        "| planner | mean length (m) | / B | / B' | mean time (s) | mean reach. cov. | worst "
        "| worst exc. M' (m) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    rows: dict[str, list] = {
        "spray at 2r": [],
        "spray, design=contour, at 2r": [],
        "Fields2Cover headland": [],
    }
    for case in cases:
        bounds = (area_bound(case.polygon, radius), depth_bound(case.polygon, radius))
        ring = sprayplan.plan(case.polygon, radius=radius, spacing=2.0 * radius)
        contour = sprayplan.plan(case.polygon, radius=radius, spacing=2.0 * radius, design="contour")
        waypoints, spray = headland_plan(Polygon(case.polygon), radius, ring.waypoints[0])
        theirs = evaluate_path(waypoints, spray, ring.field.polygon, radius, ring.altitude)
        for name, figures in zip(rows, (evaluate(ring), evaluate(contour), theirs), strict=True):
            rows[name].append((figures, bounds))
    for name, found in rows.items():
        f = [x for x, _ in found]
        print(
            f"| {name} | {statistics.fmean(x.path_length_m for x in f):.1f} "
            f"| {statistics.fmean(x.path_length_m / b[0] for x, b in found):.3f} "
            f"| {statistics.fmean(x.path_length_m / b[1] for x, b in found):.3f} "
            f"| {statistics.fmean(x.flight_time_s for x in f):.1f} "
            f"| {statistics.fmean(x.coverage_reachable for x in f):.5f} "
            f"| {min(x.coverage_reachable for x in f):.5f} "
            f"| {max(x.excursion_outside_eroded_m for x in f):.1e} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paper", type=float, metavar="R", help="the paper's polygons at r = R m")
    args = parser.parse_args()
    if args.paper is not None:
        paper(args.paper)
        return
    print(f"# spray against Fields2Cover 2.1, r = {RADIUS_M:g} m, {datetime.date.today()}\n")
    print(
        "| field | planner | plan (ms) | length (m) | flight time (s) | reach. cov. | off-target (m²) "
        "| exc. field (m) | exc. M' (m) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, polygon, zones in fields(6):
        if zones:
            continue
        times = []
        for _ in range(CALLS):
            t = time.perf_counter()
            # at Fields2Cover's swath width 2r: the same lines apart, not the effective swath
            ours = sprayplan.plan(polygon, radius=RADIUS_M, no_spray=list(zones), spacing=2.0 * RADIUS_M)
            times.append(1e3 * (time.perf_counter() - t))
        theirs_times = []
        for _ in range(CALLS):
            t = time.perf_counter()
            swaths = f2c_swaths(polygon, RADIUS_M)
            theirs_times.append(1e3 * (time.perf_counter() - t))
        waypoints, spray = as_path(swaths, ours.waypoints[0])
        rows = [
            ("spray", statistics.median(times), evaluate(ours)),
            (
                "Fields2Cover",
                statistics.median(theirs_times),
                evaluate_path(waypoints, spray, ours.field.polygon, RADIUS_M, ours.altitude),
            ),
        ]
        for planner, ms, f in rows:
            print(
                f"| {name} | {planner} | {ms:.1f} | {f.path_length_m:.1f} | {f.flight_time_s:.1f} "
                f"| {f.coverage_reachable:.4f} | {f.off_target_area_m2:.1f} "
                f"| {f.excursion_outside_field_m:.2f} | {f.excursion_outside_eroded_m:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
