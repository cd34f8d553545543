"""``sprayplan plan`` end to end on a dense boundary, such as a tractor's GNSS track of a
field's edge: read, plan, judge, the autopilot model's flights and every mission file
written (the issue's scope), then the same with the plan's picture too, each in a fresh
process, with its wall time (median and spread of ``--rounds`` runs) and peak memory.

    python benchmarks/dense_boundary.py                       # 1,000 and 10,000 vertices
    python benchmarks/dense_boundary.py --vertices 10000 --rounds 5
    python benchmarks/dense_boundary.py --vertices 100000,300000 --rounds 1

The field: a 300 m x 200 m rounded rectangle (a superellipse) traced by as many fixes as
``--vertices``, each off the curve by 3 mm of seeded noise (up to 10,000 fixes; beyond,
less, as ``3 mm x (10,000 / n)^1.5``, so that fixes bunched at the rounded corners do not
cross), in WGS84 GeoJSON. The plan is
made on a copy simplified within 5 cm, inside the real field (its note is printed), and
judged on the real one. Target (issue 18): 10,000 vertices in 2 s.

The child may write Python's bytecode cache (``PYTHONDONTWRITEBYTECODE`` is dropped from its
environment) and one untimed run imports everything first: an installed sprayplan runs
from its cache, and recompiling it every time (0.2-0.3 s) is not what a user waits for.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely

ORIGIN = (52.0, 5.0)  # lat, lon (deg)


def write_field(path: Path, vertices: int, seed: int = 1) -> None:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    x = 150.0 * np.sign(np.cos(t)) * np.abs(np.cos(t)) ** 0.3
    y = 100.0 * np.sign(np.sin(t)) * np.abs(np.sin(t)) ** 0.3
    noise = 0.003 * min(1.0, (10_000 / vertices) ** 1.5)  # m (see the module text)
    xy = np.column_stack([x, y]) + rng.normal(0.0, noise, (vertices, 2))
    if not shapely.Polygon(xy).is_valid:
        raise SystemExit("the generated boundary crosses itself: use fewer vertices")
    lat = ORIGIN[0] + xy[:, 1] / 111_320.0
    lon = ORIGIN[1] + xy[:, 0] / (111_320.0 * np.cos(np.radians(ORIGIN[0])))
    ring = np.column_stack([lon, lat]).tolist()
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [[*ring, ring[0]]]}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vertices", default="1000,10000", help="comma-separated counts")
    parser.add_argument("--radius", type=float, default=2.5)
    parser.add_argument("--rounds", type=int, default=3, help="runs of each command (median shown)")
    args = parser.parse_args()
    print(
        f"# sprayplan plan end to end on a dense boundary, r = {args.radius:g} m, {datetime.date.today()}\n"
    )
    print("| vertices | writes | wall (s), median | spread (s) | peak RSS (MB) | note |")
    print("|---:|---|---:|---:|---:|---|")
    environment = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    warm = "import sprayplan.cli, sprayplan.io.export, sprayplan.evaluate.flown, sprayplan.plots.plans"
    subprocess.run([sys.executable, "-c", warm], env=environment, check=True)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for count in (int(v) for v in args.vertices.split(",")):
            field = folder / f"edge-{count}.geojson"
            write_field(field, count)
            missions = [f"-o={folder / 'plan.geojson'}"]
            missions += [f"--mission={folder / ('mission' + s)}" for s in (".waypoints", ".plan", ".kml")]
            for writes, outputs in (
                ("mission files", missions),
                ("mission files and picture", [*missions, f"--png={folder / 'plan.png'}"]),
            ):
                command = [sys.executable, "-c", CHILD, str(field), str(args.radius), *outputs]
                walls, peaks = [], []
                for _ in range(args.rounds):
                    start = time.perf_counter()
                    done = subprocess.run(
                        command, capture_output=True, text=True, check=True, env=environment
                    )
                    walls.append(time.perf_counter() - start)
                    peaks.append(json.loads(done.stdout.strip().splitlines()[-1])["peak_mb"])
                note = next((line[6:] for line in done.stdout.splitlines() if line.startswith("note: ")), "")
                print(
                    f"| {count} | {writes} | {statistics.median(walls):.2f} | "
                    f"{min(walls):.2f}-{max(walls):.2f} | {max(peaks):.0f} | {note} |",
                    flush=True,
                )


CHILD = r"""
import json, resource, sys
from sprayplan.cli import main
field, radius, *outputs = sys.argv[1:]
code = main(["plan", field, "--radius", radius, *outputs])
print(json.dumps({"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
sys.exit(code)
"""

if __name__ == "__main__":
    main()
