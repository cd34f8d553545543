"""A large field: one square kilometre at r = 1 m (about 500 lines), planned by each safe
planner in a fresh process, with its wall time and the process's peak memory (resident
set, interpreter and libraries included), then judged and written as a mission.

    python benchmarks/large_field.py
    python benchmarks/large_field.py --methods spray --radius 0.5
    python benchmarks/large_field.py --methods spray --radius 2.5 --shapes obstacles20

The targets: under 300 MB peak and a few seconds per plan (issue 8); with 20 obstacles at
r = 2.5 m, 1 s and 300 MB (issue 18).
"""

from __future__ import annotations

import argparse
import datetime
import json
import resource
import subprocess
import sys
import tempfile

CHILD = r"""
import json, resource, sys, time
from pathlib import Path
import numpy as np
from shapely import affinity
from shapely.geometry import box
import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.io.export import export
from sprayplan.core.field import Field
from sprayplan.geometry.geodesy import GeodeticPoint

method, radius, out, shape = sys.argv[1], float(sys.argv[2]), Path(sys.argv[3]), sys.argv[4]
polygon = box(0, 0, 1000, 1000)
if shape == "rotated":
    polygon = affinity.rotate(polygon, 17.0, origin=(0, 0))
elif shape == "obstacles":
    polygon = polygon.difference(box(300, 300, 320, 320)).difference(box(600, 550, 640, 560))
elif shape == "obstacles20":  # 20 seeded obstacles of 8 m to 40 m, at least 15 m apart
    rng, holes = np.random.default_rng(7), []
    while len(holes) < 20:
        x, y = rng.uniform(50, 900, 2)
        w, h = rng.uniform(8, 40, 2)
        hole = box(x, y, x + w, y + h)
        if all(hole.distance(other) > 15 for other in holes):
            holes.append(hole)
    for hole in holes:
        polygon = polygon.difference(hole)
field = Field.from_local(polygon, GeodeticPoint(19.4, -99.1))
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
plan = sprayplan.plan(field, radius=radius, method=method)
planned = time.perf_counter() - t0
peak_plan = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t0 = time.perf_counter()
figures = evaluate(plan)
judged = time.perf_counter() - t0
t0 = time.perf_counter()
export(plan, out / f"{method}-{shape}.waypoints")
written = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({
    "lines": plan.details.get("lines") or "-", "waypoints": len(plan.waypoints),
    "plan_s": planned, "judge_s": judged, "write_s": written,
    "rss_start_mb": base / 1024, "rss_plan_mb": peak_plan / 1024, "rss_peak_mb": peak / 1024,
    "coverage_reachable": figures.coverage_reachable, "excursion_m": figures.excursion_outside_eroded_m,
    "length_km": figures.path_length_m / 1000, "flight_h": figures.flight_time_s / 3600,
}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", default="spray,paper")
    parser.add_argument("--radius", type=float, default=1.0)
    parser.add_argument("--shapes", default="square,rotated,obstacles")
    args = parser.parse_args()
    print(f"# large field, 1 km^2, r = {args.radius:g} m, {datetime.date.today().isoformat()}")
    print(
        "| method | field | lines | waypoints | plan (s) | judge (s) | write (s) | peak RSS (MB) "
        "| RSS before planning (MB) | reachable coverage | excursion (m) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for shape in args.shapes.split(","):
            for method in args.methods.split(","):
                if shape.startswith("obstacles") and method == "paper":
                    continue  # the paper's method plans convex fields only
                result = subprocess.run(
                    [sys.executable, "-c", CHILD, method, str(args.radius), tmp, shape],
                    capture_output=True,
                    text=True,
                    check=True,
                )
                row = json.loads(result.stdout.strip().splitlines()[-1])
                print(
                    f"| {method} | {shape} | {row['lines']} | {row['waypoints']} | {row['plan_s']:.2f} "
                    f"| {row['judge_s']:.2f} | {row['write_s']:.2f} | {row['rss_peak_mb']:.0f} "
                    f"| {row['rss_start_mb']:.0f} | {row['coverage_reachable']:.5f} "
                    f"| {row['excursion_m']:.4f} |",
                    flush=True,
                )
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"\nlargest child peak RSS: {children:.0f} MB")


if __name__ == "__main__":
    main()
