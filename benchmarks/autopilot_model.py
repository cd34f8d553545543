"""What the drone really achieves: the autopilot model on the paper's random polygons.

    python benchmarks/autopilot_model.py --radius 5

For the spray planner's plans: the judge's geometric reachable coverage and modelled time,
then the autopilot model (corners rounded, pump off after 1 s below SPRAY_SPEED_MIN) flying
through every corner, and with the mission's default 1 s holds at sprayed turns sharper
than 30 degrees, for SPRAY_SPEED_MIN = 100 cm/s (ArduPilot's default) and 30 cm/s.
"""

from __future__ import annotations

import argparse
import datetime
import statistics

import sprayplan
from sprayplan.evaluate import evaluate
from sprayplan.experiments.random_polygons import paper_cases
from sprayplan.vehicle.autopilot import AutopilotModel, corner_stops, flown_figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radius", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=2021)
    args = parser.parse_args()
    plans = [sprayplan.plan(c.polygon, radius=args.radius) for c in paper_cases(args.seed, 5)]
    print(f"# {len(plans)} random polygons, spray planner, r = {args.radius:g} m, {datetime.date.today()}\n")
    print(
        "| flight | SPRAY_SPEED_MIN | mean reachable coverage | worst | mean field coverage | mean time (s) |"
    )
    print("|---|---:|---:|---:|---:|---:|")
    geometric = [evaluate(p) for p in plans]
    print(
        f"| plan as drawn (judge) | - | {statistics.fmean(f.coverage_reachable for f in geometric):.4f} | "
        f"{min(f.coverage_reachable for f in geometric):.4f} | "
        f"{statistics.fmean(f.coverage_field for f in geometric):.4f} | "
        f"{statistics.fmean(f.flight_time_s for f in geometric):.1f} |"
    )
    for name, hold in (("flown through every corner", 0.0), ("1 s hold at sprayed turns > 30 deg", 1.0)):
        for minimum in (1.0, 0.3):
            model = AutopilotModel(spray_speed_min=minimum)
            flown = [
                flown_figures(p, model=model, stops=corner_stops(p, 30.0) if hold else None, hold=hold)
                for p in plans
            ]
            print(
                f"| {name} | {minimum * 100:.0f} cm/s | "
                f"{statistics.fmean(f.coverage_reachable for f in flown):.4f} | "
                f"{min(f.coverage_reachable for f in flown):.4f} | "
                f"{statistics.fmean(f.coverage_field for f in flown):.4f} | "
                f"{statistics.fmean(f.flight_time_s for f in flown):.1f} |"
            )


if __name__ == "__main__":
    main()
