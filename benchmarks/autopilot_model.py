"""What the drone really achieves: the autopilot model on the paper's random polygons.

    python benchmarks/autopilot_model.py --radius 5

For the spray planner's plans of the paper's 40 random polygons: the judge's geometric
coverage and time, then the calibrated ArduCopter model (``sprayplan.vehicle.autopilot``,
checked against SITL by ``benchmarks/sitl_calibration.py``) flying the mission with each
hold policy (none: through every corner; ``needed``, the default: 1 s where the flight would
otherwise lose coverage; ``sharp``: 1 s at every sprayed turn sharper than 30 degrees), at
ArduPilot's default ``SPRAY_SPEED_MIN`` (100 cm/s) and at the value ``sprayplan plan``
advises for each mission.
"""

from __future__ import annotations

import argparse
import datetime
import statistics
from dataclasses import replace

from tqdm import tqdm

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.evaluate.flown import flown_figures, recommend_spray_speed_min
from sprayplan.experiments.random_polygons import paper_cases
from sprayplan.vehicle.autopilot import AutopilotModel
from sprayplan.vehicle.mission import MissionOptions, mission_holds

POLICIES = (
    ("no holds: through every corner", MissionOptions(corner_hold=0.0)),
    ("1 s holds where needed (default)", MissionOptions()),
    ("1 s holds at sprayed turns > 30 deg", MissionOptions(hold_at="sharp")),
)


def row(name: str, minimum: str, figures: list) -> str:
    return (
        f"| {name} | {minimum} | {statistics.fmean(f.coverage_reachable for f in figures):.4f} | "
        f"{min(f.coverage_reachable for f in figures):.4f} | "
        f"{statistics.fmean(f.coverage_field for f in figures):.4f} | "
        f"{statistics.fmean(f.flight_time_s for f in figures):.1f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radius", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=2021)
    parser.add_argument("--design", default="ring", help="the spray planner's design (default ring)")
    parser.add_argument("--objective", default="time", choices=["time", "length"])
    args = parser.parse_args()
    plans = [
        sprayplan.plan(c.polygon, radius=args.radius, design=args.design, objective=args.objective)
        for c in paper_cases(args.seed, 5)
    ]
    lines = [
        f"# {len(plans)} random polygons, spray planner (design {args.design}, objective "
        f"{args.objective}), r = {args.radius:g} m, "
        f"{datetime.date.today()}\n",
        "| flight | SPRAY_SPEED_MIN | mean reachable coverage | worst | mean field coverage "
        "| mean time (s) |",
        "|---|---:|---:|---:|---:|---:|",
        row("plan as drawn (judge)", "-", [evaluate(p) for p in plans]),
    ]
    default = AutopilotModel()
    with tqdm(total=len(POLICIES) * len(plans), desc="missions") as bar:
        for name, options in POLICIES:
            at_default, advised = [], []
            for p in plans:
                holds = mission_holds(p, options)
                at_default.append(flown_figures(p, model=replace(default, spray_speed_min=1.0), holds=holds))
                advised.append(recommend_spray_speed_min(p, model=default, holds=holds)[1])
                bar.update()
            lines += [row(name, "100 cm/s", at_default), row(name, "advised", advised)]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
