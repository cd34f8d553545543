"""Missions shaped for the autopilot, step by step, on the plaza with two planters.

    python benchmarks/mission_shape.py          # the autopilot model only (seconds)
    python benchmarks/mission_shape.py --sitl   # and each mission flown in ArduCopter SITL

The plaza of issue 17 (80 m x 50 m, two planters, r = 2.5 m, 2 m/s) planned by ``spray``
with the arcs round the planters flown chord by chord (``--arc-tolerance 0``) or simplified
within 0.1 m (the default), and its mission holding 1 s at every sprayed turn sharper than
30 degrees (``--hold-at sharp``) or only where the flight would otherwise lose coverage
(the default). For each: waypoints, holds, the ``SPRAY_SPEED_MIN`` advised, and the flight
time and reachable coverage of the autopilot model and, with ``--sitl``, of SITL.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import sprayplan  # noqa: E402
from sprayplan.core.field import Field  # noqa: E402
from sprayplan.evaluate.flown import judge_track, recommend_spray_speed_min  # noqa: E402
from sprayplan.experiments.fields import catalogue  # noqa: E402
from sprayplan.io.export import export  # noqa: E402
from sprayplan.vehicle.mission import MissionOptions, mission_holds  # noqa: E402
from tests import sitl  # noqa: E402
from tests.test_sitl import ORIGIN, home_of  # noqa: E402

PLAZA = "plaza with two planters"


def plaza(arc_tolerance: float):
    site = next(f for f in catalogue() if f.name == PLAZA)
    field = Field.from_local(site.polygon, ORIGIN, PLAZA, no_spray=site.no_spray)
    return sprayplan.plan(field, radius=2.5, speed=2.0, arc_tolerance=arc_tolerance)


def sitl_flight(plan, options: MissionOptions, spray_speed_min: float):
    with tempfile.TemporaryDirectory(prefix="sprayplan-shape-") as scratch:
        mission = export(plan, Path(scratch) / "mission.waypoints", options)
        params = {"WP_YAW_BEHAVIOR": 0, "SPRAY_SPEED_MIN": round(spray_speed_min * 100)}
        with sitl.Vehicle(Path(scratch) / "vehicle", home=home_of(plan)) as vehicle:
            telemetry, _, started = sitl.fly_mission(vehicle, mission, params, timeout=3600)
    return judge_track(plan, sitl.as_track(telemetry, plan.field, started)), telemetry.disarmed_at() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sitl", action="store_true", help="fly each mission in SITL as well")
    args = parser.parse_args()
    if args.sitl and not sitl.available():
        sys.exit(f"no SITL: {sitl.why_missing()}")
    print(f"# {PLAZA}, r = 2.5 m, 2 m/s, {datetime.date.today()}\n")
    head = "| arcs | holds | waypoints | held | SPRAY_SPEED_MIN | model time (s) | model reach. cov. |"
    rule = "|---|---|---:|---:|---:|---:|---:|"
    if args.sitl:
        head += " SITL time (s) | SITL reach. cov. |"
        rule += "---:|---:|"
    print(head + "\n" + rule, flush=True)
    for tolerance in (0.0, 0.1):
        plan = plaza(tolerance)
        for policy in ("sharp", "needed"):
            options = MissionOptions(hold_at=policy)
            holds = mission_holds(plan, options)
            advised, model = recommend_spray_speed_min(plan, holds=holds)
            line = (
                f"| {'chords' if tolerance == 0 else f'within {tolerance:g} m'} | {policy} "
                f"| {len(plan.waypoints)} | {int((holds > 0).sum())} | {advised * 100:.0f} cm/s "
                f"| {model.flight_time_s:.0f} | {model.coverage_reachable:.4f} |"
            )
            if args.sitl:
                flown, seconds = sitl_flight(plan, options, advised)
                line += f" {seconds:.0f} | {flown.coverage_reachable:.4f} |"
            print(line, flush=True)


if __name__ == "__main__":
    main()
