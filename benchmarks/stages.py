"""Where one plan's time goes on a small field: the whole call and its main stages, each
timed alone on the same regular n-gon (radius 50 m, r = 5 m) as ``performance.py``.

    python benchmarks/stages.py                  # 10 vertices
    python benchmarks/stages.py --vertices 1000

Each figure is the median of ``--repeats`` calls after a few warm-up calls (as
``performance.py`` times). Erosion gets a freshly validated field each call, as a plan does
(erosions are cached per field), so its line includes validation. The stages are parts of
the whole call; what they leave out is the glue between them (default start point, route
choice, building the chosen route).
"""

from __future__ import annotations

import argparse
import datetime

import numpy as np
from performance import ngon, timed  # the same fields and timing as the table

import sprayplan
from sprayplan.field import Field
from sprayplan.flight import Vehicle
from sprayplan.footprint import GroundFootprint
from sprayplan.planners import spray as spray_planner
from sprayplan.planners.paper import ShortestFrontierRoute
from sprayplan.sweep import frontier_sweeps

RADIUS_M = 5.0


def stages(ring: np.ndarray) -> list[tuple[str, object]]:
    field = Field.from_local(ring)
    m1 = field.eroded_ring(RADIUS_M)
    regions = spray_planner._regions(field, RADIUS_M)
    angles = spray_planner._unique_angles(
        spray_planner._edge_angles(regions.m1) + spray_planner._edge_angles(regions.m2)
    )
    chosen = spray_planner.promising_directions(regions.m2, len(regions.m1), angles, RADIUS_M, Vehicle())
    plane = spray_planner._plane(GroundFootprint.circle(RADIUS_M), 0.0)
    start = m1[0]
    batch = spray_planner.timed_ring_routes(regions, chosen, start, start, plane, Vehicle(), 5.0)
    return [
        ("whole call, paper", lambda: sprayplan.plan(ring, radius=RADIUS_M, method="paper")),
        ("whole call, spray", lambda: sprayplan.plan(ring, radius=RADIUS_M, method="spray")),
        ("validating the field", lambda: Field.from_local(ring)),
        ("eroding it by r (exact check included)", lambda: Field.from_local(ring).eroded(RADIUS_M)),
        ("paper's direction search (frontier_sweeps)", lambda: frontier_sweeps(m1, RADIUS_M)),
        (
            f"spray: 16 routes x {len(chosen)} directions ({len(batch.points)} points) laid out and timed",
            lambda: spray_planner.timed_ring_routes(regions, chosen, start, start, plane, Vehicle(), 5.0),
        ),
        (
            "spray: the paper's shortest route as length bound",
            lambda: ShortestFrontierRoute(m1, RADIUS_M, start, start),
        ),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vertices", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=301)
    args = parser.parse_args()
    ring = ngon(args.vertices, 50.0)
    print(
        f"# stages of one plan, {args.vertices}-gon, r = {RADIUS_M:g} m, {datetime.date.today().isoformat()}"
    )
    for label, function in stages(ring):
        print(f"{label:55s} {timed(function, args.repeats)[0]:8.3f} ms", flush=True)


if __name__ == "__main__":
    main()
