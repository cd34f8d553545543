"""What timing fewer line directions exactly would cost the spray planner's plans.

    python benchmarks/direction_ranking.py            # 400 random convex fields, about a minute

`spray` ranks its candidate line directions by a closed-form estimate and builds and times
the routes of at most ``EXACT_DIRECTIONS`` of them (12). This plans the same random convex
fields with that limit lowered and prints how much longer the flight becomes (the judge's
flight-time model) against timing every direction: the mean, the worst field and how many
fields lose more than 1 %.
"""

from __future__ import annotations

import argparse
import datetime

import numpy as np
from shapely.geometry import MultiPoint

import sprayplan
from sprayplan.planners import spray
from sprayplan.vehicle.flight import Vehicle, flight_time


def random_fields(count: int, seed: int) -> list[tuple[object, float]]:
    """Convex hulls of 3 to 60 normal points, stretched, with a radius up to 0.15 sqrt(area)."""
    rng = np.random.default_rng(seed)
    cases = []
    while len(cases) < count:
        points = rng.normal(size=(int(rng.integers(3, 60)), 2)) * rng.uniform(10, 200, size=2)
        hull = MultiPoint(points).convex_hull
        if hull.geom_type == "Polygon" and hull.area >= 50:
            cases.append((hull, float(rng.uniform(0.5, 0.15 * np.sqrt(hull.area)))))
    return cases


def flight_times(cases, limit: int) -> np.ndarray:
    kept = spray.EXACT_DIRECTIONS
    spray.EXACT_DIRECTIONS = limit
    try:
        return np.array(
            [flight_time(sprayplan.plan(h, radius=r).waypoints, Vehicle(), 5.0).total for h, r in cases]
        )
    finally:
        spray.EXACT_DIRECTIONS = kept


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fields", type=int, default=400)
    parser.add_argument("--seed", type=int, default=5)
    args = parser.parse_args()
    cases = random_fields(args.fields, args.seed)
    print(f"# {len(cases)} random convex fields (seed {args.seed}), {datetime.date.today()}\n")
    every = flight_times(cases, 10**6)
    print("| directions timed exactly | mean time lost | worst | fields losing > 1 % |")
    print("|---:|---:|---:|---:|")
    for limit in (2, 3, 4, 6, spray.EXACT_DIRECTIONS):
        loss = flight_times(cases, limit) / every - 1.0
        print(f"| {limit} | {100 * loss.mean():.2f} % | {100 * loss.max():.2f} % | {(loss > 0.01).sum()} |")


if __name__ == "__main__":
    main()
