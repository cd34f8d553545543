"""Are the plans the same? Plan seeded random fields with every planner and save or compare
the waypoints and spray flags.

    python benchmarks/plan_identity.py --save before.npz          # on one commit
    python benchmarks/plan_identity.py --compare before.npz       # on another

Fields: ``--fields`` random convex polygons (3 to 12 vertices, radius 15-60 m, r = 2.5 or
5 m) planned by ``paper``, ``spray``, ``spray`` with ``completion=dry-walk``, ``spray``
with an elliptical sprinkler, ``torres`` and ``choset``; and as many random star-shaped
fields with one to three obstacles (r = 2.5 m, every fifth with a no-spray strip) planned
by ``spray`` and ``pieces``. Only the public entry point ``sprayplan.core.plan`` is called, so
the script runs unchanged on any commit. A plan is the same when its waypoints agree to
``--tolerance`` metres and its spray flags exactly; the comparison prints how many
differ, and the worst deviation.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from shapely.geometry import box
from tqdm import tqdm

import sprayplan
from sprayplan.experiments.fields import star_with_holes
from sprayplan.experiments.generator import PolygonSpec, random_convex_polygon

CONVEX_METHODS = (
    ("paper", {}),
    ("spray", {}),
    ("spray-dry-walk", {"method": "spray", "completion": "dry-walk"}),
    ("spray-ellipse", {"method": "spray", "sprinkler": sprayplan.Paraboloid(0.25, 0.5), "altitude": 5.0}),
    ("torres", {}),
    ("choset", {}),
)
NONCONVEX_METHODS = (("spray", {}), ("pieces", {}))


def cases(count: int, seed: int):
    """``(key, polygon, keywords)`` for every plan, seeded."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        n = int(rng.integers(3, 13))
        spec = PolygonSpec(radius=float(rng.uniform(15.0, 60.0)))
        ring = random_convex_polygon(n, rng, spec)
        radius = float(rng.choice([2.5, 5.0]))
        for name, keywords in CONVEX_METHODS:
            keywords = {"method": name, **keywords}
            if "sprinkler" not in keywords:
                keywords["radius"] = radius
            yield f"convex-{k}-{name}", ring, keywords
    rng = np.random.default_rng(seed + 1)
    for k in range(count):
        polygon = star_with_holes(rng, vertices=int(rng.integers(6, 12)), radius=float(rng.uniform(25, 45)))
        keywords = {"radius": 2.5}
        if k % 5 == 4:
            x0, y0, x1, y1 = polygon.bounds
            middle = (y0 + y1) / 2.0
            keywords["no_spray"] = [box(x0, middle - 2.0, x1, middle + 2.0)]
        for name, extra in NONCONVEX_METHODS:
            yield f"nonconvex-{k}-{name}", polygon, {"method": name, **keywords, **extra}


def plan_all(count: int, seed: int) -> dict[str, np.ndarray]:
    """Every plan's waypoints (its pieces' after it, separated by a NaN row) and flags."""
    arrays: dict[str, np.ndarray] = {}
    todo = list(cases(count, seed))
    for key, polygon, keywords in tqdm(todo, desc="plans", unit="plan"):
        try:
            result = sprayplan.plan(polygon, **keywords)
        except Exception as exc:  # a planner's fault is part of what must stay the same
            arrays[f"{key}/error"] = np.array(f"{type(exc).__name__}: {exc}")
            continue
        points, flags = [], []
        for mission in result.missions:
            points += [mission.waypoints, np.full((1, 2), np.nan)]
            flags += [mission.spray, np.array([False])]
        arrays[f"{key}/waypoints"] = np.concatenate(points)
        arrays[f"{key}/spray"] = np.concatenate(flags)
    return arrays


def compare(saved: dict[str, np.ndarray], now: dict[str, np.ndarray], tolerance: float) -> int:
    """Print what differs; return the number of plans that differ."""
    plans = sorted({key.rsplit("/", 1)[0] for key in (*saved, *now)})
    differing, worst = [], 0.0
    for name in plans:
        before = {k.rsplit("/", 1)[1]: v for k, v in saved.items() if k.rsplit("/", 1)[0] == name}
        after = {k.rsplit("/", 1)[1]: v for k, v in now.items() if k.rsplit("/", 1)[0] == name}
        if before.keys() != after.keys():
            differing.append(f"{name}: {sorted(before)} before, {sorted(after)} now")
            continue
        if "error" in before:
            if str(before["error"]) != str(after["error"]):
                differing.append(f"{name}: error {before['error']} -> {after['error']}")
            continue
        a, b = before["waypoints"], after["waypoints"]
        if a.shape != b.shape or not np.array_equal(before["spray"], after["spray"]):
            differing.append(f"{name}: {len(a)} -> {len(b)} points or other spray flags")
            continue
        deviation = float(np.nanmax(np.abs(a - b))) if len(a) else 0.0
        worst = max(worst, deviation)
        if deviation > tolerance:
            differing.append(f"{name}: waypoints differ by {deviation:.3g} m")
    for line in differing:
        print(f"  differs: {line}")
    print(
        f"{len(plans)} plans compared, {len(differing)} differ; largest waypoint deviation among "
        f"the rest {worst:.3g} m (tolerance {tolerance:g} m)"
    )
    return len(differing)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--save", metavar="FILE.npz", help="plan and save the plans")
    action.add_argument("--compare", metavar="FILE.npz", help="plan and compare with saved plans")
    parser.add_argument("--fields", type=int, default=200, help="fields of each kind (default 200)")
    parser.add_argument("--seed", type=int, default=16)
    parser.add_argument("--tolerance", type=float, default=1e-9, help="metres (default 1e-9)")
    args = parser.parse_args()
    began = time.perf_counter()
    now = plan_all(args.fields, args.seed)
    print(f"planned in {time.perf_counter() - began:.0f} s")
    if args.save:
        np.savez_compressed(args.save, **now)
        print(f"saved {len({k.rsplit('/', 1)[0] for k in now})} plans to {args.save}")
        return 0
    with np.load(args.compare) as saved:
        return 1 if compare(dict(saved), now, args.tolerance) else 0


if __name__ == "__main__":
    sys.exit(main())
