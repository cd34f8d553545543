"""``sprayplan batch`` on a synthetic farm: fields per second serially and on Dask workers,
and peak memory per process.

    python benchmarks/farm_batch.py                          # 2,000 fields, serial and 2 workers
    python benchmarks/farm_batch.py --fields 200 --formats geojson,waypoints,plan,png

The farm (:func:`sprayplan.experiments.farm.synthetic_farm`, seed 2026): real-looking fields
of 1-20 ha round one place, a quarter with one or two round obstacles, as one GeoPackage.
Each run is the real command in a fresh process (``python -m sprayplan batch``) into a new
folder, so that reading, planning, judging, the autopilot model (needed corner holds and
the flight time), every file and the summary are in the figures. Serial: the batch in its
own process (its peak RSS). Workers: a Dask ``LocalCluster`` of single-threaded worker
processes started here on loopback, the batch sent to it with ``--scheduler``; each
worker's peak RSS is asked of the worker itself. The summaries of the runs are compared:
they must be identical.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import io
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pyproj import Geod

from sprayplan.experiments.farm import synthetic_farm, write_farm


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _batch(farm: Path, out: Path, args, *extra: str) -> float:
    command = [sys.executable, "-m", "sprayplan", "batch", str(farm), "--out", str(out)]
    command += ["--radius", str(args.radius), "--formats", args.formats, *extra]
    t0 = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        raise SystemExit(done.stderr)
    print("  " + done.stdout.strip().splitlines()[-1])
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--fields", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--radius", type=float, default=5.0, help="footprint radius, m (default 5)")
    parser.add_argument("--formats", default="geojson,waypoints", help="files per field")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-serial", action="store_true", help="only the run on workers")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory(prefix="farm-batch-") as tmp:
        root = Path(tmp)
        t0 = time.perf_counter()
        fields = synthetic_farm(args.fields, seed=args.seed)
        farm = write_farm(root / "farm.gpkg", fields)
        geod = Geod(ellps="WGS84")
        hectares = sum(abs(geod.geometry_area_perimeter(p)[0]) for _, p in fields) / 1e4
        with_obstacles = sum(1 for _, p in fields if len(p.interiors))
        print(
            f"{datetime.date.today()}: {args.fields} fields (seed {args.seed}; {hectares:,.0f} ha, "
            f"{with_obstacles} with obstacles), r = {args.radius:g} m, formats {args.formats}; "
            f"farm written in {time.perf_counter() - t0:.1f} s"
        )
        rows = []
        summaries = []
        if not args.no_serial:
            out = root / "serial"
            elapsed = _batch(farm, out, args, "--workers", "1")
            peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
            rows.append(("serial (1 process)", elapsed, f"{peak:.0f}"))
            summaries.append((out / "summary.csv").read_text())
        from distributed import Client, LocalCluster

        with (
            LocalCluster(
                n_workers=args.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                host="127.0.0.1",
            ) as cluster,
            Client(cluster) as client,
        ):
            client.run(lambda: __import__("sprayplan.batch.job"))  # workers import once, as in a season
            out = root / "workers"
            elapsed = _batch(farm, out, args, "--scheduler", cluster.scheduler_address)
            peaks = client.run(_peak_mb)
        rows.append(
            (
                f"{args.workers} Dask workers",
                elapsed,
                " / ".join(f"{v:.0f}" for v in peaks.values()),
            )
        )
        summaries.append((out / "summary.csv").read_text())
        print("\n| run | wall time | fields/s | peak RSS per process (MB) |\n|---|---|---|---|")
        for name, elapsed, peak in rows:
            print(f"| {name} | {elapsed:.1f} s | {args.fields / elapsed:.2f} | {peak} |")
        if len(summaries) == 2:
            print(f"\nsummaries identical: {summaries[0] == summaries[1]}")
        rows = [r for r in csv.DictReader(io.StringIO(summaries[-1])) if r["status"] == "ok"]
        figure = {
            c: [float(r[c]) for r in rows]
            for c in ("reachable_coverage", "excursion_m", "length_m", "time_s")
        }
        coverage = figure["reachable_coverage"]
        print(
            f"{len(rows)} fields planned: reachable coverage mean {statistics.mean(coverage):.5f}, "
            f"worst {min(coverage):.5f}; largest excursion {max(figure['excursion_m']):.4f} m; "
            f"{sum(figure['length_m']) / 1000:,.0f} km flown in {sum(figure['time_s']) / 3600:,.0f} h "
            "(ArduCopter model)"
        )


if __name__ == "__main__":
    main()
