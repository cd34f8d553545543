"""``sprayplan pump-guard --out DIR``: write the Lua script that keeps ArduCopter's pump off
outside AUTO (see ``sprayplan/vehicle/scripts/pump_guard.lua``)."""

from __future__ import annotations

import argparse
from importlib.resources import files
from pathlib import Path

from ..errors import InputError

SCRIPT = "pump_guard.lua"


def add_parser(commands) -> None:
    g = commands.add_parser(
        "pump-guard", help="write the ArduCopter Lua script that keeps the pump off outside AUTO"
    )
    g.add_argument("--out", default=".", help="folder to write pump_guard.lua to (default: here)")
    g.set_defaults(run=run)


def script_text() -> str:
    return files("sprayplan.vehicle").joinpath("scripts", SCRIPT).read_text(encoding="utf-8")


def run(args: argparse.Namespace) -> int:
    from ..io.atomic import write_text

    out = Path(args.out)
    if not out.is_dir():
        raise InputError(f"{out}: no such folder")
    path = write_text(out / SCRIPT, script_text())
    print(
        f"wrote {path}: copy it to the autopilot's APM/scripts/ folder, set SCR_ENABLE 1 and reboot; "
        "outside AUTO (a failsafe's RTL, a pilot's LOITER) it holds the pump and spinner at their minimum"
    )
    return 0
