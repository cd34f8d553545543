"""``sprayplan fit DROPS.csv``: fit the sprinkler paraboloid to measured drops."""

from __future__ import annotations

import argparse


def add_parser(commands) -> None:
    f = commands.add_parser("fit", help="fit the sprinkler paraboloid to drop data")
    f.add_argument("drops", help="CSV with columns x,y,z in metres")
    f.add_argument("--altitude", type=float, help="known altitude h in metres (else fitted)")
    f.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..core.sprinkler import fit_paraboloid
    from ..io.drops import read_drops

    fit = fit_paraboloid(read_drops(args.drops), altitude=args.altitude)
    h_text = (
        f"{fit.altitude:.4f} +/- {fit.altitude_stderr:.4f} m (fitted)"
        if fit.altitude_stderr is not None
        else f"{fit.altitude:g} m (given)"
    )
    print(f"drops       {fit.n_points}")
    print(f"A           {fit.a:.5f} +/- {fit.a_stderr:.5f} 1/m")
    print(f"B           {fit.b:.5f} +/- {fit.b_stderr:.5f} 1/m")
    print(f"h           {h_text}")
    print(f"residual    {fit.rms:.4f} m RMS")
    footprint = fit.paraboloid.footprint(fit.altitude)
    print(
        f"footprint   ellipse {footprint.semi_axis_x:.3f} x {footprint.semi_axis_y:.3f} m "
        f"(semi-axes), inscribed radius r = {fit.radius:.3f} m"
    )
    return 0
