"""The seed paper's random-polygon experiment (Section 4.1, Table 3, Figs. 7-8)."""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from pathlib import Path

from .figures import comparison_figure, examples_figure, summary_figure
from .generator import paper_polygons
from .runner import Case, run_cases, write_results
from .tables import summarize, write_tables

# Table 3 of the paper: mean total distance D (m) and simulated flight time (s) per n.
PAPER_TABLE_3 = {
    "paper": {
        3: (76.18, 249),
        4: (98.18, 318),
        5: (126.32, 407),
        6: (128.54, 421),
        7: (149.65, 479),
        8: (153.14, 516),
        9: (143.90, 465),
        10: (155.09, 520),
    },
    "torres": {
        3: (56.33, 227),
        4: (75.50, 288),
        5: (100.62, 370),
        6: (103.43, 389),
        7: (120.33, 441),
        8: (128.66, 478),
        9: (116.68, 430),
        10: (128.96, 478),
    },
    "choset": {
        3: (85.85, 256),
        4: (96.55, 313),
        5: (110.26, 386),
        6: (114.91, 406),
        7: (131.02, 450),
        8: (143.22, 487),
        9: (130.10, 455),
        10: (142.65, 496),
    },
}
PAPER_PLAN_SECONDS = {"paper": 0.06, "torres": 0.136, "choset": 0.60}  # MATLAB, Section 4.1


def paper_cases(seed: int, per_shape: int) -> list[Case]:
    return [Case(n, ring) for n, ring in paper_polygons(seed=seed, per_shape=per_shape)]


def run_random_polygons(
    out: Path,
    radius: float = 5.0,
    seed: int = 2021,
    per_shape: int = 5,
    methods: Sequence[str] = ("paper", "torres", "choset"),
    speed: float = 2.0,
    altitude: float = 5.0,
    repeats: int = 5,
    progress: bool | None = None,
    workers: int = 1,
    scheduler: str | None = None,
) -> list[dict]:
    """Run the experiment and write results.json, table.md/.csv and three figures to ``out``;
    ``workers`` and ``scheduler`` run its plans on Dask (:func:`.runner.run_cases`)."""
    out.mkdir(parents=True, exist_ok=True)
    cases = paper_cases(seed, per_shape)
    records = run_cases(
        cases, methods, radius, speed, altitude, repeats, progress, workers=workers, scheduler=scheduler
    )
    meta = {
        "experiment": "random-polygons",
        "radius": radius,
        "seed": seed,
        "per_shape": per_shape,
        "methods": list(methods),
        "speed": speed,
        "altitude": altitude,
        "repeats": repeats,
        "date": _dt.date.today().isoformat(),
    }
    write_results(records, out / "results.json", meta)
    rows = summarize(records, methods)
    write_tables(rows, methods, out, title=f"Random convex polygons, r = {radius:g} m, seed {seed}")
    examples_figure(records, methods[0], out / "examples.png")
    groups = sorted({r["n"] for r in records})
    picks = [groups[0], groups[len(groups) // 2], groups[-1]] if len(groups) >= 3 else groups
    comparison_figure(records, methods, picks, out / "comparison.png")
    summary_figure(records, methods, out / "summary.png", title=f"r = {radius:g} m, {len(cases)} polygons")
    return records
