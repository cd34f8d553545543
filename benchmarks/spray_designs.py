"""Measure the spray planner's designs against the paper's method on the paper's random
polygons, with a lower bound on any complete plan's length and the dose of each plan
(sprayplan.evaluate.dose, the uniform footprint); then the elliptical-footprint gain and
the cost of corner finishing.

    python benchmarks/spray_designs.py --radius 5
    python benchmarks/spray_designs.py --radius 2.5

Besides the tables it draws, into ``--out`` (default benchmarks/out), the first heptagon
planned by paper, spray and spray with an elliptical sprinkler (spray-vs-paper-rR.png)
and the first triangle with and without corner finishing (corner-finishing-rR.png).

Lower bounds (sprayplan.evaluate.bounds, whose docstring proves them): the issue's
B = P' + (area(M'') - pi r^2) / 2r, the tighter B' (the depth an excursion must reach and
the band it crosses on its way) and B1, for plans whose flight off the frontier of M' is
one connected excursion (every route the spray planner builds): the perimeter of that
excursion's hull, by Cauchy-Crofton, at least the integral over directions of how far M''
reaches beyond the footprint from the excursion's frontier point.
"""

from __future__ import annotations

import argparse
import datetime
import functools
import math
import statistics
import time
from pathlib import Path

from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.bounds import area_bound, depth_bound, one_excursion_bound
from sprayplan.experiments.random_polygons import paper_cases
from sprayplan.geometry.region import erode
from sprayplan.plots.plans import draw_plan, new_figure, save_figure


@functools.cache
def bounds_of(ring: tuple, radius: float) -> tuple[float, float, float]:
    """B, B' and B1 of a field (m)."""
    return area_bound(ring, radius), depth_bound(ring, radius), one_excursion_bound(ring, radius)


def run(cases, **kwargs):
    rows = []
    for case in cases:
        t0 = time.perf_counter()
        plan = sprayplan.plan(case.polygon, **kwargs)
        ms = 1000 * (time.perf_counter() - t0)
        ring = tuple(map(tuple, case.polygon))
        rows.append((evaluate(plan, dose=True), plan, ms, *bounds_of(ring, plan.radius)))
    return rows


DOSE_ROWS = []


def summary(name, rows, paper):
    f = [r[0] for r in rows]
    length = statistics.fmean(x.path_length_m for x in f)
    flight = statistics.fmean(x.flight_time_s for x in f)
    DOSE_ROWS.append((name, rows))
    cells = [
        name,
        f"{length:.1f}",
        f"{length / paper[0]:.3f}",
        f"{statistics.fmean(x.path_length_m / r[3] for x, r in zip(f, rows, strict=True)):.3f}",
        f"{statistics.fmean(x.path_length_m / r[4] for x, r in zip(f, rows, strict=True)):.3f}",
        f"{statistics.fmean(x.path_length_m / r[5] for x, r in zip(f, rows, strict=True)):.3f}",
        f"{flight:.1f}",
        f"{flight / paper[1]:.3f}",
        f"{statistics.fmean(x.coverage_reachable for x in f):.5f}",
        f"{min(x.coverage_reachable for x in f):.5f}",
        f"{statistics.fmean(x.coverage_field for x in f):.4f}",
        f"{max(x.excursion_outside_eroded_m for x in f):.1e}",
        f"{statistics.fmean(x.off_target_area_m2 for x in f):.1f}",
        f"{statistics.median(r[2] for r in rows):.1f}",
    ]
    print("| " + " | ".join(cells) + " |")


def by_corners(named_rows) -> None:
    """A plan's mean length over the bounds for each corner count of the polygons."""
    name, rows = named_rows
    groups: dict[int, list] = {}
    for figures, plan, _, b, _, b1 in rows:
        corners = len(plan.field.polygon.exterior.coords) - 1
        groups.setdefault(corners, []).append((figures.path_length_m, b, b1))
    print(f"\n{name}, by corner count (mean length / B, B1 / B, length / B1):")
    for corners, found in sorted(groups.items()):
        cells = [statistics.fmean(f[0] / f[1] for f in found), statistics.fmean(f[2] / f[1] for f in found)]
        cells.append(statistics.fmean(f[0] / f[2] for f in found))
        print(f"  {corners:2d} corners: " + ", ".join(f"{c:.3f}" for c in cells))


def figure(panels, out: Path) -> Path:
    """Plans side by side, each titled with its name and judged figures."""
    fig = new_figure(figsize=(5.0 * len(panels) + 1.6, 4.4), dpi=110)
    axes = fig.subplots(1, len(panels))
    for k, (ax, (name, plan)) in enumerate(zip(axes, panels, strict=True)):
        f = evaluate(plan)
        title = (
            f"{name}\nD = {f.path_length_m:.0f} m, t = {f.flight_time_s:.0f} s, "
            f"reach. cov. {f.coverage_reachable:.4f}, field cov. {f.coverage_field:.4f}"
        )
        draw_plan(ax, plan, title=title, legend=k == len(panels) - 1)
    fig.tight_layout()
    return save_figure(fig, out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radius", type=float, default=5.0)
    parser.add_argument("--altitude", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=2021)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "out")
    args = parser.parse_args()
    r, h = args.radius, args.altitude
    cases = paper_cases(args.seed, 5)
    today = datetime.date.today()
    print(f"# {len(cases)} random polygons (seed {args.seed}), r = {r:g} m, h = {h:g} m, {today}\n")
    paper_rows = run(cases, radius=r, altitude=h, method="paper")
    paper = (
        statistics.fmean(x[0].path_length_m for x in paper_rows),
        statistics.fmean(x[0].flight_time_s for x in paper_rows),
    )
    print(
        "| plan | mean length (m) | / paper | / B (mean) | / B' (mean) | / B1 (mean) | mean time (s) "
        "| / paper | mean reach. cov. | worst | field cov. | worst exc. M' (m) | off-target (m²) "
        "| plan ms (median) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    summary("paper", paper_rows, paper)
    summary("spray at 2r (the paper's spacing)", run(cases, radius=r, altitude=h, spacing=2 * r), paper)
    summary("spray (ring design, default: effective swath)", run(cases, radius=r, altitude=h), paper)
    summary("spray at 1.7r", run(cases, radius=r, altitude=h, spacing=1.7 * r), paper)
    for design in ("hybrid", "contour", "best"):
        summary(f"spray, design={design}", run(cases, radius=r, altitude=h, design=design), paper)
        summary(
            f"spray, design={design}, at 2r",
            run(cases, radius=r, altitude=h, design=design, spacing=2 * r),
            paper,
        )
    for design in ("contour", "best"):
        summary(
            f"spray, design={design}, objective=length, at 2r",
            run(cases, radius=r, altitude=h, design=design, spacing=2 * r, objective="length"),
            paper,
        )
    summary("spray, completion=dry-walk", run(cases, radius=r, altitude=h, completion="dry-walk"), paper)
    for method in ("torres", "choset"):
        summary(method, run(cases, radius=r, altitude=h, method=method), paper)
    by_corners(next(row for row in DOSE_ROWS if row[0] == "spray, design=best, objective=length, at 2r"))
    print("\ndose of the planned paths (uniform footprint; means over the polygons, CV = sd / mean):")
    print(
        "| plan | spacing (m) | CV reachable | CV M' | CV M'' | < 0.5 target | > 1.5 target "
        "| M' < half its mean | edge band / M' | mean / target | liquid off target (worst) |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, rows in DOSE_ROWS:
        d = [x[0].dose for x in rows]

        def mean(key, d=d):
            values = [getattr(x, key) for x in d if math.isfinite(getattr(x, key))]
            return statistics.fmean(values)

        print(
            f"| {name} | {mean('spacing_m'):.2f} | {mean('cv_reachable'):.3f} | {mean('cv_eroded'):.3f} "
            f"| {mean('cv_interior'):.3f} | {100 * mean('under_dosed'):.1f} % "
            f"| {100 * mean('over_dosed'):.1f} % "
            f"| {100 * mean('eroded_below_half_mean'):.1f} % | {mean('edge_band_relative'):.3f} "
            f"| {mean('mean_relative'):.3f} | {100 * max(x.off_target_liquid for x in d):.1f} % |"
        )
    bounds, tight, single = zip(*(bounds_of(tuple(map(tuple, c.polygon)), r) for c in cases), strict=True)
    frontier = statistics.fmean(erode(Polygon(c.polygon), r).exterior.length for c in cases)
    gain = statistics.fmean(t / b for t, b in zip(tight, bounds, strict=True))
    target = statistics.fmean(1.15 * b / t for t, b in zip(tight, bounds, strict=True))
    print(
        f"\nlower bound on a complete plan: B mean {statistics.fmean(bounds):.1f} m = "
        f"{statistics.fmean(bounds) / paper[0]:.3f} x paper (no complete plan can be shorter): "
        f"the frontier P' {frontier:.1f} m, the interior {statistics.fmean(bounds) - frontier:.1f} m; "
        f"B' mean {statistics.fmean(tight):.1f} m, B' / B {gain:.3f} (1.15 B = {target:.3f} B'); "
        f"B1 (one excursion) mean {statistics.fmean(single):.1f} m, B1 / B "
        f"{statistics.fmean(s / b for s, b in zip(single, bounds, strict=True)):.3f} "
        f"(1.15 B = {statistics.fmean(1.15 * b / s for s, b in zip(single, bounds, strict=True)):.3f} B1)\n"
    )

    b = h / r**2
    sprinkler = sprayplan.Paraboloid(0.5 * b, b)
    ellipse = run(cases, sprinkler=sprinkler, altitude=h)
    circle = run(cases, radius=r, altitude=h)
    lines_c = statistics.fmean(p.details["lines"] or 0 for _, p, *_ in circle)
    lines_e = statistics.fmean(p.details["lines"] or 0 for _, p, *_ in ellipse)
    time_c = statistics.fmean(f.flight_time_s for f, *_ in circle)
    time_e = statistics.fmean(f.flight_time_s for f, *_ in ellipse)
    len_c = statistics.fmean(f.path_length_m for f, *_ in circle)
    len_e = statistics.fmean(f.path_length_m for f, *_ in ellipse)
    print(
        f"elliptical sprinkler A/B = 0.5 (semi-axes {r * math.sqrt(2):.2f} x {r:g} m) against its "
        f"inscribed circle (r = {r:g} m), spray planner:"
    )
    print("| footprint | interior lines (mean) | length (m) | time (s) | worst reach. cov. | worst exc. M' |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, rows, lines, length, flight in (
        ("inscribed circle", circle, lines_c, len_c, time_c),
        ("ellipse, heading held", ellipse, lines_e, len_e, time_e),
    ):
        print(
            f"| {name} | {lines:.2f} | {length:.1f} | {flight:.1f} | "
            f"{min(f.coverage_reachable for f, *_ in rows):.5f} | "
            f"{max(f.excursion_outside_eroded_m for f, *_ in rows):.1e} |"
        )
    fewer, faster = 100 * (1 - lines_e / lines_c), 100 * (1 - time_e / time_c)
    print(f"gain: {fewer:.0f} % fewer lines, {faster:.0f} % less time\n")

    triangles = [c for c in cases if c.group == 3]
    print(f"corner finishing on the triangles, minimum altitude h/3 = {h / 3:.2f} m:")
    print("| plan | mean coverage of field | mean time (s) |")
    print("|---|---:|---:|")
    for name, kwargs in (
        ("paper", {"method": "paper"}),
        ("spray", {}),
        ("spray, corner finishing", {"corner_altitude": h / 3}),
    ):
        rows = run(triangles, radius=r, altitude=h, **kwargs)
        print(
            f"| {name} | {statistics.fmean(f.coverage_field for f, *_ in rows):.4f} | "
            f"{statistics.fmean(f.flight_time_s for f, *_ in rows):.1f} |"
        )

    print(f"\none straight field, 100 m x 60 m at r = {r:g} m: dose CV over M'' by line spacing")
    print("| spacing | lines (m apart) | CV M'' | CV M' | length (m) |")
    print("|---|---:|---:|---:|---:|")
    rectangle = Polygon([(0, 0), (100, 0), (100, 60), (0, 60)])
    for name, spacing in (("2r", 2 * r), ("default (effective swath)", None), ("1.7r", 1.7 * r)):
        plan = sprayplan.plan(rectangle, radius=r, altitude=h, spacing=spacing)
        f = evaluate(plan, dose=True)
        print(
            f"| {name} | {plan.spacing:.3f} | {f.dose.cv_interior:.3f} | {f.dose.cv_eroded:.3f} "
            f"| {f.path_length_m:.1f} |"
        )

    args.out.mkdir(parents=True, exist_ok=True)
    heptagon = next(c for c in cases if c.group == 7).polygon
    drawn = figure(
        [
            (f"paper, r = {r:g} m", sprayplan.plan(heptagon, radius=r, altitude=h, method="paper")),
            (f"spray, r = {r:g} m", sprayplan.plan(heptagon, radius=r, altitude=h)),
            (
                f"spray, ellipse {r * math.sqrt(2):.2f} x {r:g} m, heading held",
                sprayplan.plan(heptagon, sprinkler=sprinkler, altitude=h),
            ),
        ],
        args.out / f"spray-vs-paper-r{r:g}.png",
    )
    triangle = triangles[0].polygon
    corners = figure(
        [
            (f"spray, r = {r:g} m", sprayplan.plan(triangle, radius=r, altitude=h)),
            (
                f"spray, corners finished at {h / 3:.2f} m",
                sprayplan.plan(triangle, radius=r, altitude=h, corner_altitude=h / 3),
            ),
        ],
        args.out / f"corner-finishing-r{r:g}.png",
    )
    print(f"\nfigures: {drawn}, {corners}")


if __name__ == "__main__":
    main()
