"""Non-convex fields with obstacles and no-spray zones: the spray planner's decomposition
against the simpler one-direction sweep, judged like every other plan.

Methods default to ``spray`` (the better of its two route designs per field),
``spray:design=cells`` (decomposition into cells only) and ``pieces`` (one line
direction over the whole field, the pieces of each line in sweep order).
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from pathlib import Path

from .fields import nonconvex_cases
from .figures import comparison_figure, examples_figure, summary_figure
from .runner import run_cases, write_results
from .tables import summarize, write_tables

DEFAULT_METHODS = ("spray", "spray:design=cells", "pieces")
GROUP_KEY = "field"


def run_nonconvex(
    out: Path,
    radius: float = 2.5,
    seed: int = 6,
    random_fields: int = 6,
    methods: Sequence[str] = DEFAULT_METHODS,
    speed: float = 2.0,
    altitude: float = 5.0,
    repeats: int = 1,
    progress: bool | None = None,
    workers: int = 1,
    scheduler: str | None = None,
) -> list[dict]:
    """Run the experiment and write results.json, table.md/.csv and three figures to ``out``;
    ``workers`` and ``scheduler`` run its plans on Dask (:func:`.runner.run_cases`)."""
    out.mkdir(parents=True, exist_ok=True)
    cases = nonconvex_cases(seed, random_fields)
    records = run_cases(
        cases,
        methods,
        radius,
        speed,
        altitude,
        repeats,
        progress,
        group_key=GROUP_KEY,
        workers=workers,
        scheduler=scheduler,
    )
    meta = {
        "experiment": "nonconvex",
        "radius": radius,
        "seed": seed,
        "random_fields": random_fields,
        "methods": list(methods),
        "speed": speed,
        "altitude": altitude,
        "repeats": repeats,
        "date": _dt.date.today().isoformat(),
    }
    write_results(records, out / "results.json", meta)
    rows = summarize(records, methods, GROUP_KEY)
    write_tables(
        rows,
        methods,
        out,
        GROUP_KEY,
        title=f"Non-convex fields with obstacles, r = {radius:g} m, seed {seed}",
    )
    examples_figure(records, methods[0], out / "examples.png", GROUP_KEY)
    names = list(dict.fromkeys(r[GROUP_KEY] for r in records))
    picks = [n for n in ("plaza with planters", "court with obstacle", "comb") if n in names] or names[:3]
    comparison_figure(records, methods, picks, out / "comparison.png", GROUP_KEY)
    summary_figure(records, methods, out / "summary.png", title=f"r = {radius:g} m, {len(cases)} fields")
    return records
