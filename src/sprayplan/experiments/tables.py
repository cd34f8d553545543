"""Tables from experiment records: one row per group (``n``) and a last row over all.

``table.csv`` holds every statistic as a number (times in seconds); ``table.md`` shows
the same numbers in sections narrow enough to read, the first laid out like the seed
paper's Table 3 (mean path length and flight time per method, time as mm:ss).
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..io.atomic import write_text


@dataclass(frozen=True)
class Statistic:
    key: str  # column suffix in table.csv
    label: str  # column label in table.md
    figure: str  # judge figure name, or "plan_ms"
    reduce: Callable[[list[float]], float]
    fmt: Callable[[float], str]


def finite_mean(values: list[float]) -> float:
    """Mean of the finite values (NaN if none): a field too small for an interior, or a
    hover point, has no dose CV."""
    finite = [v for v in values if math.isfinite(v)]
    return statistics.fmean(finite) if finite else math.nan


def mmss(seconds: float) -> str:
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes:02d}:{rest:02d}"


STATISTICS = [
    Statistic("length_m", "D (m)", "path_length_m", statistics.fmean, lambda v: f"{v:.2f}"),
    Statistic("time_s", "t (mm:ss)", "flight_time_s", statistics.fmean, mmss),
    Statistic(
        "coverage_reachable", "reach. cov.", "coverage_reachable", statistics.fmean, lambda v: f"{v:.4f}"
    ),
    Statistic("coverage_field", "field cov.", "coverage_field", statistics.fmean, lambda v: f"{v:.4f}"),
    Statistic(
        "worst_excursion_field_m", "worst exc. M (m)", "excursion_outside_field_m", max, lambda v: f"{v:.2f}"
    ),
    Statistic(
        "worst_excursion_eroded_m",
        "worst exc. M' (m)",
        "excursion_outside_eroded_m",
        max,
        lambda v: f"{v:.3f}",
    ),
    Statistic(
        "off_target_m2", "off-target (m²)", "off_target_area_m2", statistics.fmean, lambda v: f"{v:.1f}"
    ),
    Statistic("plan_ms_median", "plan (ms)", "plan_ms", statistics.median, lambda v: f"{v:.2f}"),
    Statistic("dose_cv_interior", "CV M''", "dose.cv_interior", finite_mean, lambda v: f"{v:.3f}"),
    Statistic("dose_cv_eroded", "CV M'", "dose.cv_eroded", finite_mean, lambda v: f"{v:.3f}"),
    Statistic(
        "dose_below_half",
        "M' < half (%)",
        "dose.eroded_below_half_mean",
        finite_mean,
        lambda v: f"{100 * v:.2f}",
    ),
    Statistic("dose_spacing_m", "spacing (m)", "dose.spacing_m", finite_mean, lambda v: f"{v:.2f}"),
]

SECTIONS = [
    ("Mean path length and modelled flight time (the paper's Table 3)", ["length_m", "time_s"]),
    ("Mean reachable coverage and coverage of the field", ["coverage_reachable", "coverage_field"]),
    (
        "Worst excursion outside the field and the eroded field",
        ["worst_excursion_field_m", "worst_excursion_eroded_m"],
    ),
    ("Mean off-target area and median planning time", ["off_target_m2", "plan_ms_median"]),
    (
        "Dose of the planned paths (uniform footprint): mean CV over the interior M'' and over M', "
        "share of M' below half its mean dose, line spacing",
        ["dose_cv_interior", "dose_cv_eroded", "dose_below_half", "dose_spacing_m"],
    ),
]


def _value(record: dict, figure: str) -> float:
    """A record's figure; ``"dose.x"`` is figure ``x`` of its dose (NaN where it has none,
    such as a single hover point's)."""
    if figure == "plan_ms":
        return float(record["plan_ms"])
    group, _, name = figure.rpartition(".")
    values = record["figures"].get(group) if group else record["figures"]
    return float("nan") if values is None else float(values[name])


def summarize(records: Sequence[dict], methods: Sequence[str], group_key: str = "n") -> list[dict]:
    """Rows ``{group_key: g, "<method>_<stat>": value, ...}`` per group, then ``"all"``."""
    groups = list(dict.fromkeys(r[group_key] for r in records))
    rows = []
    for group in [*groups, "all"]:
        row: dict = {group_key: group}
        for method in methods:
            chosen = [
                r for r in records if r["method"] == method and (group == "all" or r[group_key] == group)
            ]
            for stat in STATISTICS:
                values = [_value(r, stat.figure) for r in chosen]
                row[f"{method}_{stat.key}"] = stat.reduce(values) if values else float("nan")
        rows.append(row)
    return rows


def to_csv(rows: list[dict]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in row.items()})
    return out.getvalue()


def to_markdown(rows: list[dict], methods: Sequence[str], group_key: str = "n", title: str = "") -> str:
    by_key = {s.key: s for s in STATISTICS}
    lines = [f"## {title}", ""] if title else []
    for heading, keys in SECTIONS:
        lines += [f"### {heading}", ""]
        header = [group_key] + [f"{m} {by_key[k].label}" for m in methods for k in keys]
        lines.append("| " + " | ".join(header) + " |")
        lines.append("|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|")
        for row in rows:
            cells = [str(row[group_key])]
            cells += [by_key[k].fmt(row[f"{m}_{k}"]) for m in methods for k in keys]
            if row[group_key] == "all":
                cells = [f"**{c}**" for c in cells]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def write_tables(rows: list[dict], methods: Sequence[str], out: Path, group_key: str = "n", title: str = ""):
    write_text(out / "table.csv", to_csv(rows))
    write_text(out / "table.md", to_markdown(rows, methods, group_key, title))
