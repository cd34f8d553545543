"""Planning time and quality of ``spray`` on non-convex fields and fields with obstacles.

    python benchmarks/nonconvex_speed.py                     # the README's table
    python benchmarks/nonconvex_speed.py --quick             # one round
    python benchmarks/nonconvex_speed.py --save base.json    # keep the quality figures
    python benchmarks/nonconvex_speed.py --compare base.json # flight time, coverage, excursion against them
    python benchmarks/nonconvex_speed.py --quality-only --random 60 --save base.json  # quality alone

Fields (r = 2.5 m): the non-convex experiment's named fields (L, U, comb, ring, courtyard
with a round fountain, court with an obstacle, plazas with planters, a field with a pylon,
a no-spray strip, a T-junction), a field with five obstacles, and seeded random star fields
with up to three obstacles. Each plan is made from the polygon (a fresh field: no cached
erosion), timed as ``performance.py`` times (median of round medians); each is judged by
``evaluate``: planning-model flight time, reachable coverage and excursion outside the
eroded field. Then the growth of planning time with vertices (random stars of 10 to 50
vertices), holes (0 to 8 obstacles) and area (one field scaled 1 to 8 times), as the slope
of log(time) against log(size).
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np
from performance import timed_rounds  # the same timing as the convex table
from shapely.geometry import Polygon, box

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.experiments.fields import catalogue, star_with_holes

RADIUS_M = 2.5
TARGET_MS = 50.0


def five_obstacles() -> tuple[str, Polygon, tuple]:
    holes = [box(x, y, x + 6.0, y + 4.0) for x, y in ((12, 10), (40, 12), (70, 8), (25, 35), (58, 38))]
    return (
        "field with five obstacles",
        Polygon(box(0, 0, 90, 55).exterior.coords, [h.exterior.coords for h in holes]),
        (),
    )


def fields(random_fields: int) -> list[tuple[str, Polygon, tuple]]:
    named = [(f.name, f.polygon, tuple(f.no_spray)) for f in catalogue(random_fields=random_fields)]
    return [*named[:11], five_obstacles(), *named[11:]]


def plan(polygon: Polygon, no_spray: tuple):
    return sprayplan.plan(polygon, radius=RADIUS_M, no_spray=list(no_spray))


def quality(result) -> dict:
    figures = evaluate(result)
    return {
        "flight_time_s": figures.flight_time_s,
        "coverage_reachable": figures.coverage_reachable,
        "excursion_eroded_m": figures.excursion_outside_eroded_m,
        "waypoints": len(result.waypoints),
    }


def slope(sizes, times) -> float:
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def growth(rounds: int) -> list[str]:
    rng = np.random.default_rng(11)
    lines = []
    vertices = [10, 20, 30, 50]
    stars = [star_with_holes(rng, vertices=n, radius=40.0) for n in vertices]
    times = [
        t for t, _, _ in timed_rounds([lambda p=p: plan(p, ()) for p in stars], [1] * len(stars), rounds)
    ]
    lines.append(_growth_line("vertices", [len(p.exterior.coords) - 1 for p in stars], times))
    counts = [1, 2, 4, 8]
    spots = [(10 + 20 * (k % 4), 10 + 25 * (k // 4)) for k in range(8)]
    holed = [
        Polygon(
            box(0, 0, 90, 60).exterior.coords, [box(x, y, x + 5, y + 4).exterior.coords for x, y in spots[:n]]
        )
        for n in counts
    ]
    times = [
        t for t, _, _ in timed_rounds([lambda p=p: plan(p, ()) for p in holed], [1] * len(holed), rounds)
    ]
    lines.append(_growth_line("holes", counts, times))
    scales = [1, 2, 4, 8]
    base = Polygon(
        [(0, 0), (40, 0), (40, 15), (15, 15), (15, 40), (0, 40)], [box(22, 4, 28, 9).exterior.coords]
    )
    scaled = [
        Polygon(np.asarray(base.exterior.coords) * s, [np.asarray(base.interiors[0].coords) * s])
        for s in scales
    ]
    times = [
        t for t, _, _ in timed_rounds([lambda p=p: plan(p, ()) for p in scaled], [1] * len(scaled), rounds)
    ]
    lines.append(_growth_line("area", [s * s for s in scales], times))
    return lines


def _growth_line(what: str, sizes: list[int], times: list[float]) -> str:
    cells = ", ".join(f"{s}: {t:.1f} ms" for s, t in zip(sizes, times, strict=True))
    return f"- {what}: {cells}; time ~ {what}^{slope(sizes, times):.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one round, one call per field")
    parser.add_argument("--random", type=int, default=6, help="random star fields (default 6)")
    parser.add_argument("--save", type=Path, help="write the quality figures to this JSON")
    parser.add_argument("--compare", type=Path, help="compare quality with a saved JSON")
    parser.add_argument("--no-growth", action="store_true")
    parser.add_argument("--quality-only", action="store_true", help="no timing: quality figures only")
    args = parser.parse_args()
    rounds, repeats = (1, 1) if args.quick else (5, 3)
    chosen = fields(args.random)
    results = {name: quality(plan(polygon, zones)) for name, polygon, zones in chosen}
    timing = (
        [(math.nan, math.nan, math.nan)] * len(chosen)
        if args.quality_only
        else timed_rounds(
            [lambda p=p, z=z: plan(p, z) for _, p, z in chosen], [repeats] * len(chosen), rounds
        )
    )
    before = json.loads(args.compare.read_text()) if args.compare else {}
    print(f"# spray on non-convex fields, r = {RADIUS_M:g} m, {datetime.date.today()}\n")
    head = (
        "| field | vertices | holes | zones | median (ms) | spread (ms) "
        "| flight time (s) | reach. cov. | exc. M' (m) |"
    )
    rule = "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
    if before:
        head += " time vs saved | reach. vs saved |"
        rule += "---:|---:|"
    print(head + "\n" + rule)
    worse, ratios = [], []
    for (name, polygon, zones), (median, low, high) in zip(chosen, timing, strict=True):
        q = results[name]
        line = (
            f"| {name} | {len(polygon.exterior.coords) - 1} | {len(polygon.interiors)} | {len(zones)} "
            f"| {median:.1f} | {low:.1f}-{high:.1f} | {q['flight_time_s']:.1f} "
            f"| {q['coverage_reachable']:.4f} "
            f"| {q['excursion_eroded_m']:.4f} |"
        )
        if name in before:
            ratio = q["flight_time_s"] / before[name]["flight_time_s"]
            delta = q["coverage_reachable"] - before[name]["coverage_reachable"]
            line += f" {ratio:.3f} | {delta:+.5f} |"
            ratios.append((q["flight_time_s"], before[name]["flight_time_s"]))
            if delta < -1e-5 or q["excursion_eroded_m"] > 1e-3:
                worse.append(name)
        print(line)
    medians = [m for m, _, _ in timing]
    if not args.quality_only:
        print(
            f"\n{len(chosen)} fields: median of medians {statistics.median(medians):.1f} ms, slowest "
            f"{max(medians):.1f} ms ({chosen[int(np.argmax(medians))][0]}); target <= {TARGET_MS:g} ms: "
            f"{sum(m <= TARGET_MS for m in medians)} of {len(chosen)} fields"
        )
    if before:
        now, then = np.array(ratios).T
        print(
            f"\nagainst the saved run, {len(ratios)} fields: "
            f"total flight time x{now.sum() / then.sum():.4f}, "
            f"{int((now > 1.005 * then).sum())} fields over 0.5 % slower, {int((now < 0.995 * then).sum())} "
            "over 0.5 % faster; reachable coverage and excursion "
            + ("kept on every field" if not worse else f"worse on {', '.join(worse)}")
        )
        if now.sum() > then.sum() * (1.0 + 1e-9):
            worse.append("total flight time")
    if args.save:
        args.save.write_text(json.dumps(results, indent=1))
    if not args.no_growth:
        print("\nGrowth:")
        for line in growth(1 if args.quick else 3):
            print(line)
    if worse:
        sys.exit(1)


if __name__ == "__main__":
    main()
