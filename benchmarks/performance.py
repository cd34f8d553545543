"""Planning time against the number of vertices and of flight lines, for every planner,
with growth exponents, peak memory and, when installed, the opencoverage peer.

    python benchmarks/performance.py                    # the README's table and figure
    python benchmarks/performance.py --quick            # fewer sizes and repeats
    pip install -e ".[bench]"                          # adds the opencoverage peer

Fields: regular n-gons of radius 50 m (circle-like, fixed size) at r = 5 m for the vertex
sweep; regular octagons of radius ``lines x r`` at r = 1 m for the line sweep (about
``lines`` flight lines). The planners get each n-gon as it is (``simplify=0``): by default
a field of more than 500 vertices is planned on a copy simplified within 5 cm, and this
sweep measures the planners themselves at every count. Each figure comes from
``--repeats`` planning calls per round (a tenth as many above 200 vertices or lines; the
call alone: validation, erosion, search and the path), each run of them after a few
warm-up calls. The calls are made in ``--rounds``
rounds, each round timing every field and planner in turn, and the figure is the median of
the round medians, with the lowest and highest round median as the spread: a neighbour on
a shared machine slows whole stretches of seconds (by up to 40 % here), which then spoil
one round of every cell rather than every round of one. The growth exponent is the slope
of log(time) against log(size) over sizes from 20 up. Peak memory is Python's
(tracemalloc, numpy's arrays included; GEOS's own allocations are not seen) for one call
at each size, and the process's peak resident set.

The peer is opencoverage's ``optimal_sweep`` pattern (its own rotation search over 10,000
angles and back-and-forth lines over the field) at the same line spacing 2 r; the ratios
printed are ours over its, for time and for path length.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import resource
import statistics
import time
import tracemalloc
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

import sprayplan
from sprayplan.evaluate import evaluate, evaluate_path
from sprayplan.geometry.region import convex_ring, erode
from sprayplan.geometry.sweep import frontier_sweeps
from sprayplan.plots.plans import new_figure, save_figure

PLANNERS = ("paper", "spray", "torres", "choset")
TARGETS_MS = {10: 1.0, 1000: 50.0}  # issue 9: vertices -> median planning time, paper and spray


def ngon(vertices: int, radius: float) -> np.ndarray:
    angles = 2.0 * math.pi * np.arange(vertices) / vertices + 0.3
    return np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])


WARM_UP = 3
"""Calls made before timing (imports, caches and branch predictors settle)."""
ROUNDS = 5


def timed_rounds(calls: list, repeats: list[int], rounds: int = ROUNDS) -> list[tuple[float, float, float]]:
    """Per call: the median over ``rounds`` rounds of the median wall time (ms) of its
    ``repeats`` calls in that round, and the lowest and highest round median. Each round
    times every call in turn, each after ``WARM_UP`` untimed calls, so a slow stretch of the
    machine spoils one round of many calls rather than every round of one."""
    medians: list[list[float]] = [[] for _ in calls]
    for _ in range(rounds):
        for function, count, found in zip(calls, repeats, medians, strict=True):
            for _ in range(WARM_UP):
                function()
            times = []
            for _ in range(count):
                t0 = time.perf_counter()
                function()
                times.append(1000.0 * (time.perf_counter() - t0))
            found.append(statistics.median(times))
    return [(statistics.median(found), min(found), max(found)) for found in medians]


def peak_kib(function) -> float:
    tracemalloc.start()
    function()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1024.0


def growth(sizes: list[int], medians: list[float]) -> float:
    chosen = [(s, m) for s, m in zip(sizes, medians, strict=True) if s >= 20]
    if len(chosen) < 2:
        return math.nan
    x, y = np.log([s for s, _ in chosen]), np.log([m for _, m in chosen])
    return float(np.polyfit(x, y, 1)[0])


def peer():
    """opencoverage's optimal sweep at line spacing ``2 r``, or None when not installed."""
    try:
        from opencoverage.geometry.map import SurveyMap
        from opencoverage.models import UAV, PinholeCamera
        from opencoverage.patterns.optimal_sweep import OptimalSweepPattern
    except ImportError:
        return None
    camera = PinholeCamera(0.0032, 8.43, 6.55, 4.92, 3.0)

    def plan(ring: np.ndarray, radius: float) -> np.ndarray:
        from shapely.geometry import Polygon

        pattern = OptimalSweepPattern(UAV(), camera, SurveyMap.from_polygon(Polygon(ring)))
        pattern.lateral_spacing = 2.0 * radius
        return np.asarray(pattern.calculate().path, float)

    return plan


def sweep(kind: str, sizes: list[int], planners, repeats: int, rounds: int, peer_plan) -> dict:
    cells = []
    for name in [*planners, *(["opencoverage"] if peer_plan else [])]:
        for size in sizes:
            ring = ngon(size, 50.0) if kind == "vertices" else ngon(8, float(size))
            radius = 5.0 if kind == "vertices" else 1.0
            if name == "opencoverage":
                call = lambda ring=ring, radius=radius: peer_plan(ring, radius)  # noqa: E731
                length = float(np.hypot(*np.diff(call(), axis=0).T).sum())
            else:
                call = lambda ring=ring, radius=radius, name=name: sprayplan.plan(  # noqa: E731
                    ring, radius=radius, method=name, simplify=0
                )
                length = float(np.hypot(*np.diff(call().waypoints, axis=0).T).sum())
            cells.append((name, size, call, length))
    print(f"  {kind}: {len(cells)} cells x {rounds} rounds", flush=True)
    counts = [repeats if size <= 200 else max(3, repeats // 10) for _, size, _, _ in cells]
    figures = timed_rounds([call for _, _, call, _ in cells], counts, rounds)
    rows: dict = {}
    for (name, size, call, length), (median, low, high) in zip(cells, figures, strict=True):
        rows.setdefault(name, []).append(
            {
                "size": size,
                "median_ms": median,
                "low_ms": low,
                "high_ms": high,
                "peak_kib": peak_kib(call),
                "length_m": length,
            }
        )
        print(f"  {kind} {size:5d} {name:12s} {median:9.3f} ms  [{low:.3f}, {high:.3f}]", flush=True)
    return rows


def search_sweep(sizes: list[int], repeats: int, rounds: int) -> list[dict]:
    """The paper's direction search alone (every edge's rotating-calipers sweep of the eroded
    field, costed in closed form by :func:`~sprayplan.geometry.sweep.frontier_sweeps`), per size."""
    rings = [convex_ring(erode(Polygon(ngon(size, 50.0)), 5.0)) for size in sizes]
    calls = [lambda ring=ring: frontier_sweeps(ring, 5.0) for ring in rings]
    figures = timed_rounds(calls, [repeats] * len(sizes), rounds)
    rows = []
    for size, (median, low, high) in zip(sizes, figures, strict=True):
        rows.append({"size": size, "median_ms": median, "low_ms": low, "high_ms": high})
        print(f"  search   {size:5d} {median:9.3f} ms  [{low:.3f}, {high:.3f}]", flush=True)
    return rows


def judged_peer(peer_plan) -> list[str]:
    """The peer's path on two of the fields, judged like ours (sprayer on throughout)."""
    lines = [
        "| field | planner | length (m) | reach. cov. | worst exc. M' (m) | off-target (m²) |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for label, ring, radius in (
        ("10-gon, r = 5 m", ngon(10, 50.0), 5.0),
        ("octagon, 100 lines", ngon(8, 100.0), 1.0),
    ):
        field = Polygon(ring)
        ours = sprayplan.plan(ring, radius=radius)
        path = peer_plan(ring, radius)
        for name, figures in (
            ("spray", evaluate(ours)),
            ("opencoverage", evaluate_path(path, np.ones(len(path) - 1, bool), field, radius)),
        ):
            lines.append(
                f"| {label} | {name} | {figures.path_length_m:.1f} | {figures.coverage_reachable:.4f} | "
                f"{figures.excursion_outside_eroded_m:.2f} | {figures.off_target_area_m2:.1f} |"
            )
    return lines


def table(kind: str, rows: dict) -> str:
    names = list(rows)
    sizes = [r["size"] for r in rows[names[0]]]
    lines = [
        "| " + kind + " | " + " | ".join(f"{n} ms (rounds)" for n in names) + " |",
        "|---:|" + "---:|" * len(names),
    ]
    for k, size in enumerate(sizes):
        cells = [
            f"{rows[n][k]['median_ms']:.2f} ({rows[n][k]['low_ms']:.2f}-{rows[n][k]['high_ms']:.2f})"
            for n in names
        ]
        lines.append(f"| {size} | " + " | ".join(cells) + " |")
    exponents = [f"{growth(sizes, [r['median_ms'] for r in rows[n]]):.2f}" for n in names]
    lines.append("| growth exponent | " + " | ".join(exponents) + " |")
    peaks = [f"{max(r['peak_kib'] for r in rows[n]) / 1024:.1f}" for n in names]
    lines.append("| peak Python memory (MB) | " + " | ".join(peaks) + " |")
    return "\n".join(lines)


def figure(results: dict, out: Path) -> Path:
    fig = new_figure(figsize=(11, 4.2), dpi=110)
    axes = fig.subplots(1, 2)
    for ax, (kind, label) in zip(
        axes,
        [("vertices", "vertices (r = 5 m, radius 50 m)"), ("lines", "flight lines (r = 1 m, octagon)")],
        strict=True,
    ):
        for name, rows in results[kind].items():
            sizes = [r["size"] for r in rows]
            ax.errorbar(
                sizes,
                [r["median_ms"] for r in rows],
                yerr=[
                    [r["median_ms"] - r["low_ms"] for r in rows],
                    [r["high_ms"] - r["median_ms"] for r in rows],
                ],
                marker="o",
                ms=3,
                capsize=2,
                label=name,
            )
        if kind == "vertices":
            search = results["search"]
            ax.plot(
                [r["size"] for r in search],
                [r["median_ms"] for r in search],
                "k--",
                marker=".",
                label="paper's direction search alone",
            )
            ax.plot(list(TARGETS_MS), list(TARGETS_MS.values()), "r*", ms=12, label="targets (paper, spray)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("planning time (ms, median of round medians)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planners", default=",".join(PLANNERS))
    parser.add_argument("--vertices", default="3,4,6,10,20,50,100,200,500,1000")
    parser.add_argument("--lines", default="10,20,50,100,200,500,1000")
    parser.add_argument("--repeats", type=int, default=41, help="calls per field and round")
    parser.add_argument("--rounds", type=int, default=ROUNDS)
    parser.add_argument("--quick", action="store_true", help="fewer sizes and repeats")
    parser.add_argument("--out", default="benchmarks/out", help="directory for performance.json and .png")
    args = parser.parse_args()
    if args.quick:
        args.vertices, args.lines, args.repeats, args.rounds = "10,100,1000", "10,100,1000", 3, 2
    planners = [p for p in args.planners.split(",") if p]
    peer_plan = peer()
    print(
        f"# planning time, {datetime.date.today().isoformat()}; peer: "
        + (
            "opencoverage optimal_sweep"
            if peer_plan
            else "opencoverage not installed (pip install -e '.[bench]')"
        )
    )
    results = {
        "vertices": sweep(
            "vertices",
            [int(v) for v in args.vertices.split(",")],
            planners,
            args.repeats,
            args.rounds,
            peer_plan,
        ),
        "lines": sweep(
            "lines", [int(v) for v in args.lines.split(",")], planners, args.repeats, args.rounds, peer_plan
        ),
        "search": search_sweep([int(v) for v in args.vertices.split(",")], args.repeats, args.rounds),
    }
    print()
    print(table("vertices", results["vertices"]))
    print()
    print(table("lines", results["lines"]))
    print()
    sizes = [r["size"] for r in results["search"]]
    print(
        "direction search alone (frontier_sweeps), ms: "
        + ", ".join(f"{r['size']}: {r['median_ms']:.3f}" for r in results["search"])
        + f"; growth exponent {growth(sizes, [r['median_ms'] for r in results['search']]):.2f}"
    )
    print()
    if peer_plan:
        print("\n".join(judged_peer(peer_plan)))
        print()
    for size, target in TARGETS_MS.items():
        for name in ("paper", "spray"):
            row = next((r for r in results["vertices"].get(name, []) if r["size"] == size), None)
            if row is not None:
                verdict = "met" if row["median_ms"] <= target else "NOT met"
                print(f"target {name} {size} vertices <= {target:g} ms: {row['median_ms']:.3f} ms, {verdict}")
    if peer_plan:
        for kind in ("vertices", "lines"):
            for name in planners:
                ratios_t = [
                    a["median_ms"] / b["median_ms"]
                    for a, b in zip(results[kind][name], results[kind]["opencoverage"], strict=True)
                ]
                ratios_l = [
                    a["length_m"] / b["length_m"]
                    for a, b in zip(results[kind][name], results[kind]["opencoverage"], strict=True)
                ]
                print(
                    f"{kind}: {name} / opencoverage: time x{statistics.median(ratios_t):.2f} "
                    f"(range {min(ratios_t):.2f}-{max(ratios_t):.2f}), "
                    f"length x{statistics.median(ratios_l):.2f} "
                    f"(range {min(ratios_l):.2f}-{max(ratios_l):.2f})"
                )
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"process peak resident set: {rss:.0f} MB")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "performance.json").write_text(json.dumps(results, indent=1) + "\n")
    print(f"wrote {figure(results, out / 'performance.png')} and {out / 'performance.json'}")


if __name__ == "__main__":
    main()
