"""The pump after a battery failsafe in ArduCopter SITL, with and without the pump guard.

    python benchmarks/sitl_failsafe.py --out failsafe

A 60 m x 30 m field (r = 2.5 m, 4 m/s) is flown in SITL; 40 s into the mission, on a line
with the pump running, the simulated battery sags below ``BATT_LOW_VOLT`` and the
low-battery failsafe (``BATT_FS_LOW_ACT`` 2) switches to RTL. Flown once with stock
ArduCopter and once with ``sprayplan pump-guard``'s Lua script loaded, it prints how long
the pump ran after the vehicle left AUTO and how far the vehicle flew meanwhile, and
draws the pump's PWM round the failsafe to ``failsafe.png``.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shapely.geometry import box  # noqa: E402

import sprayplan  # noqa: E402
from sprayplan.core.field import Field  # noqa: E402
from sprayplan.io.export import export  # noqa: E402
from sprayplan.plots.plans import new_figure, save_figure  # noqa: E402
from sprayplan.vehicle.mission import MissionOptions  # noqa: E402
from tests import sitl  # noqa: E402
from tests.test_sitl import GUARD, ORIGIN, advised_params, home_of  # noqa: E402


def fly(guarded: bool, scratch: Path) -> dict:
    plan = sprayplan.plan(Field.from_local(box(0, 0, 60, 30), ORIGIN, "rectangle"), radius=2.5, speed=4.0)
    options = MissionOptions()
    mission = export(plan, scratch / "mission.waypoints", options)
    params = {**advised_params(plan, options), **sitl.BatteryFailsafe.PARAMS}
    scripts = [GUARD] if guarded else []
    with sitl.Vehicle(scratch / "vehicle", home=home_of(plan), scripts=scripts) as vehicle:
        failsafe = sitl.BatteryFailsafe(vehicle, after_s=40.0)
        telemetry, _, _ = sitl.fly_mission(vehicle, mission, params, on_sample=failsafe)
    left = next(t for t, mode in telemetry.modes if mode != "AUTO")
    positions, pump = telemetry.arrays()
    on = pump[(pump[:, 0] >= left) & (pump[:, 1] > sitl.PUMP_OFF_PWM)]
    last_on = float(on[-1, 0]) if len(on) else left
    during = positions[(positions[:, 0] >= left) & (positions[:, 0] <= last_on)]
    xy = plan.field.to_local(during[:, 1:3]) if len(during) else np.zeros((0, 2))
    return {
        "guard": guarded,
        "modes": [mode for _, mode in telemetry.modes],
        "pump_on_after_auto_s": last_on - left,
        "flown_spraying_outside_auto_m": float(np.hypot(*np.diff(xy, axis=0).T).sum())
        if len(xy) > 1
        else 0.0,
        "pump": pump[(pump[:, 0] > left - 5) & (pump[:, 0] < left + 20)] - [left, 0],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("failsafe"))
    args = parser.parse_args()
    if not sitl.available():
        sys.exit(f"no SITL: {sitl.why_missing()}")
    runs = []
    for guarded in (False, True):
        with tempfile.TemporaryDirectory(prefix="sprayplan-failsafe-") as scratch:
            runs.append(fly(guarded, Path(scratch)))
    lines = [
        "| ArduCopter | modes | pump on after leaving AUTO (s) | flown meanwhile (m) |",
        "|---|---|---:|---:|",
        *(
            f"| {'with pump guard' if r['guard'] else 'stock'} | {' > '.join(r['modes'])} "
            f"| {r['pump_on_after_auto_s']:.2f} | {r['flown_spraying_outside_auto_m']:.1f} |"
            for r in runs
        ),
        f"\nArduCopter SITL, {datetime.date.today()}.",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    fig = new_figure(figsize=(7, 3.5), layout="constrained")
    ax = fig.add_subplot()
    for run in runs:
        label = "with pump guard" if run["guard"] else "stock ArduCopter"
        ax.step(run["pump"][:, 0], run["pump"][:, 1], where="post", label=label)
    ax.axvline(0.0, color="k", lw=0.8, ls="--")
    ax.set(
        xlabel="seconds after the failsafe left AUTO",
        ylabel="pump PWM (µs)",
        title="pump after a battery failsafe",
    )
    ax.legend()
    save_figure(fig, args.out / "failsafe.png")


if __name__ == "__main__":
    main()
