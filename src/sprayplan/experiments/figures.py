"""Figures of experiment results, drawn from the records alone (nothing is re-planned)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon

from ..core.field import Field
from ..core.plan import Plan
from ..geometry.footprint import GroundFootprint
from ..plots.plans import draw_plan, new_figure, save_figure


def record_plan(record: dict) -> Plan:
    """A Plan rebuilt from a results record, for drawing."""
    field = Field.from_local(
        Polygon(record["polygon"], record.get("holes", [])), no_spray=record.get("no_spray", [])
    )
    footprint = GroundFootprint(*record["footprint"]) if "footprint" in record else None

    def mission(waypoints, spray, altitudes=None, pieces=()) -> Plan:
        return Plan(
            np.array(waypoints),
            np.array(spray, bool),
            field,
            record["r"],
            record.get("altitude", 1.0),
            0.0,
            record["method"],
            footprint=footprint,
            altitudes=altitudes,
            pieces=pieces,
        )

    pieces = tuple(mission(p["waypoints"], p["spray"]) for p in record.get("pieces", []))
    return mission(record["waypoints"], record["spray"], record.get("altitudes"), pieces)


def _title(record: dict, group_key: str) -> str:
    f = record["figures"]
    group = record[group_key]
    label = f"{group_key} = {group}" if isinstance(group, (int, float)) else str(group)
    return (
        f"{label}, {record['method']}\n"
        f"D = {f['path_length_m']:.0f} m, t = {f['flight_time_s']:.0f} s, "
        f"reach. cov. {f['coverage_reachable']:.3f}, exc. {f['excursion_outside_field_m']:.1f} m"
    )


def examples_figure(records: Sequence[dict], method: str, out: Path, group_key: str = "n") -> Path:
    """One field per group with its path (the paper's Fig. 7)."""
    chosen = {}
    for record in records:
        if record["method"] == method:
            chosen.setdefault(record[group_key], record)
    count = len(chosen)
    cols = min(4, count)
    rows = -(-count // cols)
    fig = new_figure(figsize=(3.6 * cols, 3.6 * rows), dpi=110)
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, record in zip(axes.flat, chosen.values(), strict=False):
        draw_plan(ax, record_plan(record), title=_title(record, group_key), legend=False)
        ax.title.set_fontsize(8)
        ax.tick_params(labelsize=7)
        ax.xaxis.label.set_size(7)
        ax.yaxis.label.set_size(7)
    for ax in list(axes.flat)[count:]:
        ax.axis("off")
    fig.tight_layout()
    return save_figure(fig, out)


def comparison_figure(
    records: Sequence[dict], methods: Sequence[str], groups: Sequence, out: Path, group_key: str = "n"
) -> Path:
    """The same fields side by side for every method (the paper's Fig. 8); spray that
    leaves the field is drawn in orange."""
    fig = new_figure(figsize=(3.8 * len(methods), 3.6 * len(groups)), dpi=110)
    axes = fig.subplots(len(groups), len(methods), squeeze=False)
    for i, group in enumerate(groups):
        for j, method in enumerate(methods):
            record = next(r for r in records if r["method"] == method and r[group_key] == group)
            ax = axes[i, j]
            draw_plan(
                ax,
                record_plan(record),
                title=_title(record, group_key),
                legend=(i == 0 and j == len(methods) - 1),
            )
            ax.title.set_fontsize(8)
            ax.tick_params(labelsize=7)
    fig.tight_layout()
    return save_figure(fig, out)


def summary_figure(records: Sequence[dict], methods: Sequence[str], out: Path, title: str = "") -> Path:
    """Box plots of length, time, reachable coverage and off-target area per method."""
    panels = [
        ("path_length_m", "path length (m)"),
        ("flight_time_s", "flight time, model (s)"),
        ("coverage_reachable", "reachable coverage"),
        ("off_target_area_m2", "off-target area (m²)"),
    ]
    fig = new_figure(figsize=(4.0 * len(panels), 3.6), dpi=110)
    axes = fig.subplots(1, len(panels))
    for ax, (figure, label) in zip(axes, panels, strict=True):
        data = [[r["figures"][figure] for r in records if r["method"] == m] for m in methods]
        ax.boxplot(data, tick_labels=list(methods), showmeans=True)
        ax.set_title(label, fontsize=10)
        ax.tick_params(labelsize=8)
        ax.grid(axis="y", alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return save_figure(fig, out)
