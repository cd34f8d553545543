"""Where one plan's time goes on a small field: the whole call and its main stages, each
timed alone on the same regular n-gon (radius 50 m, r = 5 m) as ``performance.py``.

    python benchmarks/stages.py                  # 10 vertices
    python benchmarks/stages.py --vertices 1000

Each figure is timed as ``performance.py`` times: the median of the medians of
``--repeats`` calls in each of its rounds. Erosion gets a freshly validated field each
call, as a plan does (erosions are cached per field), so its line includes validation. The
stages are parts of the whole call; what they leave out is the glue between them (default
start point, route choice, building the chosen route). The last line is the whole
``spray`` call with its route batch and its length bound answered from a first call's
results: what is left however fast those two stages were made (compiled, say).
"""

from __future__ import annotations

import argparse
import datetime

import numpy as np
from performance import ngon, timed_rounds  # the same fields and timing as the table

import sprayplan
from sprayplan.core.field import Field
from sprayplan.geometry.footprint import GroundFootprint
from sprayplan.geometry.sweep import frontier_sweeps
from sprayplan.planners import spray as spray_planner
from sprayplan.planners.paper import ShortestFrontierRoute
from sprayplan.planners.spray import timed_ring_routes
from sprayplan.vehicle.flight import Vehicle

RADIUS_M = 5.0


def stages(ring: np.ndarray) -> list[tuple[str, object]]:
    field = Field.from_local(ring)
    m1 = field.eroded_ring(RADIUS_M)
    regions = spray_planner._regions(field, RADIUS_M, 2.0 * RADIUS_M)
    angles = spray_planner._unique_angles(
        spray_planner._edge_angles(regions.m1) + spray_planner._edge_angles(regions.m2)
    )
    chosen = spray_planner.promising_directions(
        regions.m2, len(regions.m1), angles, 2.0 * RADIUS_M, Vehicle()
    )
    plane = spray_planner._plane(GroundFootprint.circle(RADIUS_M), 0.0)
    start = m1[0]
    batch = timed_ring_routes(regions, chosen, start, start, plane, Vehicle(), 5.0, 2.0 * RADIUS_M)
    return [
        ("whole call, paper", lambda: sprayplan.plan(ring, radius=RADIUS_M, method="paper")),
        ("whole call, spray", lambda: sprayplan.plan(ring, radius=RADIUS_M, method="spray")),
        ("validating the field", lambda: Field.from_local(ring)),
        ("eroding it by r (exact check included)", lambda: Field.from_local(ring).eroded(RADIUS_M)),
        ("paper's direction search (frontier_sweeps)", lambda: frontier_sweeps(m1, RADIUS_M)),
        (
            f"spray: 16 routes x {len(chosen)} directions ({len(batch.points)} points) laid out and timed",
            lambda: timed_ring_routes(regions, chosen, start, start, plane, Vehicle(), 5.0, 2.0 * RADIUS_M),
        ),
        (
            "spray: the paper's shortest route as length bound",
            lambda: ShortestFrontierRoute(m1, RADIUS_M, start, start),
        ),
        ("whole call, spray, batch and bound precomputed", without_batch_and_bound(ring)),
    ]


def answered_once(function):
    """``function`` answering every call with its first call's result."""
    results = []

    def answer(*args):
        if not results:
            results.append(function(*args))
        return results[0]

    return answer


def without_batch_and_bound(ring: np.ndarray):
    """The whole ``spray`` call with its two array-heavy stages answered from a first call's
    results (swapped into the planner's module for each call only)."""
    batch, bound = answered_once(timed_ring_routes), answered_once(ShortestFrontierRoute)

    def call():
        spray_planner.timed_ring_routes, spray_planner.ShortestFrontierRoute = batch, bound
        try:
            return sprayplan.plan(ring, radius=RADIUS_M, method="spray")
        finally:
            spray_planner.timed_ring_routes = timed_ring_routes
            spray_planner.ShortestFrontierRoute = ShortestFrontierRoute

    return call


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vertices", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=101, help="calls per stage and round")
    args = parser.parse_args()
    ring = ngon(args.vertices, 50.0)
    print(
        f"# stages of one plan, {args.vertices}-gon, r = {RADIUS_M:g} m, {datetime.date.today().isoformat()}"
    )
    labels, calls = zip(*stages(ring), strict=True)
    for label, (median, low, high) in zip(
        labels, timed_rounds(list(calls), [args.repeats] * len(calls)), strict=True
    ):
        print(f"{label:55s} {median:8.3f} ms  [{low:.3f}, {high:.3f}]")


if __name__ == "__main__":
    main()
