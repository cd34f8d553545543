"""Round fields drawn with many short edges, as GIS software draws a circle (256 vertices):
each planned on every vertex (``simplify=0``) and as ``sprayplan.plan`` plans it, on a copy
that loses at most ``ROUND_LOSS`` of its area; printed: the vertices kept, how close to the
edge, the ArduCopter model's flight time, the reachable coverage and the planning time.

    python benchmarks/round_fields.py
    python benchmarks/round_fields.py --radius 5 --speed 5

ArduCopter plans each leg to stop at the end of the next, so it crawls a ring of half-metre
legs; the model (calibrated on SITL, see docs/ardupilot.md) flies as it does.
"""

from __future__ import annotations

import argparse
import datetime
import time

import numpy as np
import shapely
from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.flown import flown_figures
from sprayplan.geometry.region import vertex_count


def _wavy(vertices: int, seed: int = 3) -> Polygon:
    """A smooth non-convex field: a circle of radius 30 m with waves of up to 40 % on its
    radius (the one the tests use)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    radius = 30.0 * (
        1.0 + sum(rng.uniform(0.0, 0.4 / k) * np.sin(k * t + rng.uniform(0, 6.3)) for k in (2, 3, 5))
    )
    return Polygon(np.column_stack([radius * np.cos(t), radius * np.sin(t)]))


def _d_shape() -> Polygon:
    """A plaza of radius 25 m cut by a straight side, drawn with 256 points on its circle."""
    disc = shapely.Point(0.0, 0.0).buffer(25.0, quad_segs=64)
    return shapely.intersection(disc, shapely.box(-30.0, -30.0, 15.0, 30.0))


FIELDS = {
    "circle R 20 m, 256 vertices": lambda: shapely.Point(0, 0).buffer(20.0, quad_segs=64),
    "circle R 20 m, 400 vertices": lambda: shapely.Point(0, 0).buffer(20.0, quad_segs=100),
    "circle R 60 m, 256 vertices": lambda: shapely.Point(0, 0).buffer(60.0, quad_segs=64),
    "circle R 100 m, 256 vertices": lambda: shapely.Point(0, 0).buffer(100.0, quad_segs=64),
    "D-shaped plaza R 25 m": _d_shape,
    "wavy field, 500 vertices": lambda: _wavy(500),
}


def _planned(polygon: Polygon, radius: float, speed: float, **options) -> tuple[object, float]:
    started = time.perf_counter()
    plan = sprayplan.plan(polygon, radius=radius, speed=speed, **options)
    return plan, time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radius", type=float, default=2.5, help="footprint radius (m)")
    parser.add_argument("--speed", type=float, default=4.0, help="spray speed (m/s)")
    args = parser.parse_args()
    print(f"{datetime.date.today()}  r = {args.radius} m, {args.speed} m/s")
    print(
        f"{'field':30s} {'vertices':>13s} {'within m':>9s} {'model s':>15s} {'ratio':>6s} "
        f"{'reachable':>17s} {'plan s':>11s}"
    )
    for name, make in FIELDS.items():
        polygon = make()
        exact, exact_s = _planned(polygon, args.radius, args.speed, simplify=0)
        plan, plan_s = _planned(polygon, args.radius, args.speed)
        note = next((n for n in plan.notes if "simplified" in n), "")
        within = note.split("within ")[1].split(" m")[0] if note else "-"
        kept = note.split("simplified to ")[1].split(" ")[0] if note else str(vertex_count(polygon))
        t_exact, t_plan = flown_figures(exact).flight_time_s, flown_figures(plan).flight_time_s
        c_exact = evaluate(exact).coverage_reachable
        c_plan = evaluate(plan).coverage_reachable
        print(
            f"{name:30s} {vertex_count(polygon):>6d} -> {kept:>4s} {within:>9s} "
            f"{t_exact:>6.0f} -> {t_plan:>5.0f} {t_plan / t_exact:>6.2f} "
            f"{c_exact:.5f}->{c_plan:.5f} {exact_s:>5.2f}/{plan_s:<5.2f}"
        )


if __name__ == "__main__":
    main()
