"""How fast the map page's plan answers: ``POST /api/plan`` against ``sprayplan serve``.

    python benchmarks/web_plan.py            # the README's table
    python benchmarks/web_plan.py --rounds 3

The server is the real command in its own process on loopback (``sprayplan serve --port 0
--tiles ''``); each field is sent as the page sends it (rings of degrees round the paper's
court) with r = 2.5 m and method ``spray``, ``--rounds`` times after one warm-up, and the
median wall time of the answer is printed: the quick answer the page asks for while a
vertex is dragged (``"flown": false``: plan, judge, map layers) and the full one when the
drag ends (with the ArduCopter model's flight, needed holds and ``SPRAY_SPEED_MIN``
advice). Fields: the demo court (convex) and the non-convex experiment's named fields.
"""

from __future__ import annotations

import argparse
import datetime
import json
import re
import statistics
import subprocess
import sys
import time
import urllib.request

import numpy as np

from sprayplan.experiments.demo import COURT_CENTRE
from sprayplan.experiments.fields import catalogue
from sprayplan.geometry.geodesy import enu_to_geodetic

RADIUS_M = 2.5
TARGET_MS = 200.0


def degrees(ring_xy) -> list[list[float]]:
    xy = np.asarray(ring_xy)[:-1]
    lat, lon = enu_to_geodetic(xy[:, 0], xy[:, 1], COURT_CENTRE)
    return np.column_stack([lat, lon]).tolist()


def fields() -> list[tuple[str, dict]]:
    court = [(0, 0), (28, 0), (28, 15), (0, 15), (0, 0)]
    found = [("court 28 x 15 m (convex)", {"fields": [degrees(court)], "holes": [], "no_spray": []})]
    for test in catalogue(random_fields=0):
        found.append(
            (
                test.name,
                {
                    "fields": [degrees(test.polygon.exterior.coords)],
                    "holes": [degrees(h.coords) for h in test.polygon.interiors],
                    "no_spray": [degrees(z.exterior.coords) for z in test.no_spray],
                },
            )
        )
    return found


def post(url: str, body: dict) -> float:
    data = json.dumps(body).encode()
    request = urllib.request.Request(url, data, {"Content-Type": "application/json"})
    began = time.perf_counter()
    with urllib.request.urlopen(request, timeout=120) as answer:
        json.loads(answer.read())
    return (time.perf_counter() - began) * 1000.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    server = subprocess.Popen(
        [sys.executable, "-m", "sprayplan", "serve", "--port", "0", "--tiles", ""],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        address = re.search(r"http://\S+/", server.stdout.readline()).group(0)
        url = address + "api/plan"
        print(
            f"{datetime.date.today()}: POST /api/plan, r = {RADIUS_M} m, method spray, "
            f"median of {args.rounds}"
        )
        print("| field | quick (ms) | full (ms) |")
        print("|---|---:|---:|")
        quick_all, full_all = [], []
        for name, field in fields():
            body = {"field": {"name": name, **field}, "settings": {"radius": RADIUS_M, "method": "spray"}}
            post(url, body)
            quick = statistics.median(post(url, {**body, "flown": False}) for _ in range(args.rounds))
            full = statistics.median(post(url, body) for _ in range(args.rounds))
            quick_all.append(quick)
            full_all.append(full)
            print(f"| {name} | {quick:.0f} | {full:.0f} |", flush=True)
        print(
            f"| median of the fields | {statistics.median(quick_all):.0f} "
            f"| {statistics.median(full_all):.0f} |"
        )
        within = sum(q <= TARGET_MS for q in quick_all)
        print(f"quick answers within {TARGET_MS:.0f} ms: {within} of {len(quick_all)}")
    finally:
        server.terminate()
        server.wait(timeout=30)
    return 0


if __name__ == "__main__":
    sys.exit(main())
