"""What the planning margin buys in ArduCopter SITL: off-target area against coverage.

    python benchmarks/sitl_margin.py                       # margins 0, 0.01, 0.02, 0.04 m
    python benchmarks/sitl_margin.py --margins 0,0.03 --out margin

The SITL tests' three flights (``tests/test_sitl.py``: the demo court with its elliptical
sprinkler at 2 m/s, the plaza with two obstacles at 2 m/s, the hectare in three sorties at
4 m/s) are planned with each margin (``sprayplan plan --margin``: the plan is made for the
field shrunk by it and judged on the whole field), flown in a fresh SITL with the
parameters ``sprayplan plan`` advises, and judged on the flown track: reachable coverage
and off-target area. The vehicle tracks its legs a few centimetres off, more at speed; where
a headland leg runs along the field's edge that sprays over it, and the margin trades that
against a dry strip of the margin's width along the edge. Writes ``table.md``,
``results.json`` and ``margin.png`` to ``--out``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shapely.geometry import box  # noqa: E402
from tqdm import tqdm  # noqa: E402

import sprayplan  # noqa: E402
from sprayplan.core.field import Field  # noqa: E402
from sprayplan.evaluate.flown import judge_track  # noqa: E402
from sprayplan.io.export import export  # noqa: E402
from sprayplan.plots.plans import new_figure, save_figure  # noqa: E402
from sprayplan.vehicle.mission import MissionOptions  # noqa: E402
from sprayplan.vehicle.sorties import Resources  # noqa: E402
from tests import sitl  # noqa: E402
from tests.test_sitl import ORIGIN, advised_params, court_plan, home_of, joined, obstacle_plan  # noqa: E402


def hectare_plan(margin: float):
    field = Field.from_local(box(0, 0, 100, 100), ORIGIN, "hectare")
    return sprayplan.plan(
        field, radius=5.0, speed=4.0, resources=Resources(tank=8.0, rate=20.0), margin=margin
    )


FIELDS = {
    "court, elliptical sprinkler, 2 m/s": court_plan,
    "plaza with two obstacles, r = 2.5 m, 2 m/s": obstacle_plan,
    "hectare in sorties, r = 5 m, 4 m/s": hectare_plan,
}


def flown(plan, scratch: Path):
    """The plan's flight in SITL (each sortie in turn, as one track)."""
    options = MissionOptions()
    parts = [s.plan for s in plan.sorties] or [plan]
    tracks = []
    with sitl.Vehicle(scratch / "vehicle", home=home_of(plan)) as vehicle:
        for k, part in enumerate(parts):
            mission = export(part, scratch / f"mission-{k + 1}.waypoints", options)
            telemetry, _, started = sitl.fly_mission(vehicle, mission, advised_params(part, options))
            tracks.append(sitl.as_track(telemetry, plan.field, started))
    return joined(tracks)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--margins", default="0,0.01,0.02,0.04", help="comma-separated metres")
    parser.add_argument("--out", type=Path, default=Path("margin"))
    args = parser.parse_args()
    if not sitl.available():
        sys.exit(f"no SITL: {sitl.why_missing()}")
    margins = [float(m) for m in args.margins.split(",")]
    rows = []
    with tqdm(total=len(FIELDS) * len(margins), desc="flights") as bar:
        for name, make in FIELDS.items():
            for margin in margins:
                plan = make(margin)
                with tempfile.TemporaryDirectory(prefix="sprayplan-margin-") as scratch:
                    figures = judge_track(plan, flown(plan, Path(scratch)))
                rows.append(
                    {
                        "field": name,
                        "margin_m": margin,
                        "coverage_reachable": figures.coverage_reachable,
                        "off_target_m2": figures.off_target_area_m2,
                        "flight_time_s": figures.flight_time_s,
                    }
                )
                bar.update()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(rows, indent=1))
    lines = [
        "| field | margin (m) | flown reachable coverage | off-target (m²) |",
        "|---|---:|---:|---:|",
        *(
            f"| {r['field']} | {r['margin_m']:.2f} | {r['coverage_reachable']:.4f} "
            f"| {r['off_target_m2']:.2f} |"
            for r in rows
        ),
        f"\nArduCopter SITL, {datetime.date.today()}.",
    ]
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    fig = new_figure(figsize=(9, 4), layout="constrained")
    cover, spill = fig.subplots(1, 2)
    for name in FIELDS:
        mine = [r for r in rows if r["field"] == name]
        x = [r["margin_m"] for r in mine]
        cover.plot(x, [r["coverage_reachable"] for r in mine], marker="o", label=name)
        spill.plot(x, [r["off_target_m2"] for r in mine], marker="o", label=name)
    cover.axhline(0.995, color="k", lw=0.8, ls="--")
    spill.axhline(1.0, color="k", lw=0.8, ls="--")
    cover.set(xlabel="margin (m)", ylabel="flown reachable coverage", title="coverage")
    spill.set(xlabel="margin (m)", ylabel="off-target area (m²)", title="spray outside the field")
    spill.legend(fontsize=7)
    save_figure(fig, args.out / "margin.png")


if __name__ == "__main__":
    main()
