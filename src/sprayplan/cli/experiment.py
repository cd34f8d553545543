"""``sprayplan experiment random-polygons | nonconvex | paper-radius``: reproducible runs."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np

from ..api import DEFAULT_ALTITUDE_M
from ..errors import InputError
from ..planners import available
from .common import add_cluster_options


def _methods(text: str) -> list[str]:
    from ..experiments.runner import parse_method

    names = [name.strip() for name in re.split(r",(?![^,:]*=)", text) if name.strip()]
    unknown = [name for name in names if parse_method(name)[0] not in available()]
    if not names or unknown:
        raise argparse.ArgumentTypeError(
            f"unknown method(s) {', '.join(unknown) or text!r}; known: {', '.join(available())}"
        )
    return names


def add_parser(commands) -> None:
    e = commands.add_parser("experiment", help="reproducible experiments")
    experiments = e.add_subparsers(dest="experiment", required=True)
    rp = experiments.add_parser("random-polygons", help="the paper's random convex polygons (Table 3)")
    rp.add_argument("--radius", type=float, default=5.0, help="footprint radius in metres (default 5)")
    rp.add_argument("--seed", type=int, default=2021)
    rp.add_argument("--per-shape", type=int, default=5, help="polygons per vertex count (default 5)")
    rp.add_argument(
        "--methods",
        type=_methods,
        default=["paper", "torres", "choset"],
        help="comma-separated planner names (default paper,torres,choset)",
    )
    rp.add_argument("--speed", type=float, default=2.0, help="cruise speed in m/s (default 2)")
    rp.add_argument(
        "--altitude",
        type=float,
        default=DEFAULT_ALTITUDE_M,
        help=f"flight altitude for take-off and landing time (default {DEFAULT_ALTITUDE_M:g} m)",
    )
    rp.add_argument("--repeats", type=int, default=5, help="planning calls timed per plan (median)")
    rp.add_argument("--out", required=True, help="output directory")
    add_cluster_options(rp)
    rp.set_defaults(run=run_random_polygons)
    nc = experiments.add_parser("nonconvex", help="non-convex fields with obstacles and no-spray zones")
    nc.add_argument("--radius", type=float, default=2.5, help="footprint radius in metres (default 2.5)")
    nc.add_argument("--seed", type=int, default=6, help="seed of the random fields (default 6)")
    nc.add_argument("--random-fields", type=int, default=6, help="random stars with holes (default 6)")
    nc.add_argument(
        "--methods",
        type=_methods,
        default=["spray", "spray:design=cells", "pieces"],
        help="comma-separated planners, NAME or NAME:OPTION=VALUE (default spray,spray:design=cells,pieces)",
    )
    nc.add_argument("--speed", type=float, default=2.0, help="cruise speed in m/s (default 2)")
    nc.add_argument("--repeats", type=int, default=1, help="planning calls timed per plan (median)")
    nc.add_argument("--out", required=True, help="output directory")
    add_cluster_options(nc)
    nc.set_defaults(run=run_nonconvex)
    pr = experiments.add_parser("paper-radius", help="estimate the r behind the paper's Table 3")
    pr.add_argument("--radii", default="1:9:0.25", help="START:STOP:STEP or R1,R2,... in metres")
    pr.add_argument("--methods", type=_methods, default=["paper", "torres", "choset"])
    pr.add_argument("--seed", type=int, default=2021)
    pr.add_argument("--per-shape", type=int, default=5)
    pr.add_argument("--out", required=True, help="output directory")
    pr.set_defaults(run=run_paper_radius)


def _report(out: Path, records: list) -> int:
    print((out / "table.md").read_text(encoding="utf-8"))
    print(
        f"{len(records)} plans; wrote results.json, table.md, table.csv, examples.png, "
        f"comparison.png, summary.png to {out}"
    )
    return 0


def run_random_polygons(args: argparse.Namespace) -> int:
    from ..experiments.random_polygons import run_random_polygons

    out = Path(args.out)
    records = run_random_polygons(
        out,
        radius=args.radius,
        seed=args.seed,
        per_shape=args.per_shape,
        methods=args.methods,
        speed=args.speed,
        altitude=args.altitude,
        repeats=args.repeats,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    return _report(out, records)


def run_nonconvex(args: argparse.Namespace) -> int:
    from ..experiments.nonconvex import run_nonconvex

    out = Path(args.out)
    records = run_nonconvex(
        out,
        radius=args.radius,
        seed=args.seed,
        random_fields=args.random_fields,
        methods=args.methods,
        speed=args.speed,
        repeats=args.repeats,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    return _report(out, records)


def run_paper_radius(args: argparse.Namespace) -> int:
    from ..experiments.paper_radius import parse_radii, sweep_radius

    try:
        radii = parse_radii(args.radii)
    except ValueError:
        raise InputError(
            f"--radii: expected START:STOP:STEP or a list R1,R2,..., got {args.radii!r}"
        ) from None
    if len(radii) == 0 or not np.all(np.isfinite(radii)) or np.any(radii <= 0):
        raise InputError(f"--radii must give positive radii, got {args.radii!r}")
    out = Path(args.out)
    sweep_radius(out, radii, args.methods, args.seed, args.per_shape)
    print((out / "radius_fit.md").read_text(encoding="utf-8"))
    print(f"wrote radius_fit.csv, radius_fit.md, radius_fit.png to {out}")
    return 0
