"""Pictures of deposit: a pattern test, the CV of overlapped passes against their spacing,
and a plan's dose map (matplotlib without pyplot; metres, doses relative to the target)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import TwoSlopeNorm

from ..core.pattern import LateralPattern, SwathReport, mean_by_offset
from ..core.plan import Plan
from ..evaluate.dose import OVER, UNDER, DoseFigures, DoseMap
from ..geometry.footprint import erode
from .plans import ERODED_COLOUR, FIELD_COLOUR, _outline, new_figure, save_figure

DOSE_COLOURS = "RdBu"
"""Diverging: red under the target dose, white at it, blue over it."""


def save_pattern_png(
    pattern: LateralPattern,
    path: str | Path,
    samples: tuple[np.ndarray, np.ndarray] | None = None,
) -> Path:
    """The pattern (normalised deposit against offset) and, when given, the measured
    ``samples`` (offsets m, deposits) scaled as the pattern is."""
    fig = new_figure(figsize=(7, 3.6), dpi=120)
    ax = fig.subplots()
    if samples is not None:
        offsets, deposit = samples
        scale = float(
            np.trapezoid(np.interp(pattern.offsets, *mean_by_offset(offsets, deposit)), pattern.offsets)
        )
        ax.plot(
            offsets, deposit / scale if scale > 0 else deposit, ".", color="#888888", ms=3, label="measured"
        )
    ax.plot(pattern.offsets, pattern.deposit, color=FIELD_COLOUR, lw=2, label=f"pattern ({pattern.source})")
    ax.axvline(0.0, color="#555555", lw=0.8, ls=":")
    ax.axvline(pattern.centroid, color=ERODED_COLOUR, lw=0.8, label=f"centroid {pattern.centroid:+.2f} m")
    ax.set_xlabel("offset from the track, left positive (m)")
    ax.set_ylabel("deposit (share per m)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def save_swath_png(report: SwathReport, path: str | Path, title: str | None = None) -> Path:
    """CV of overlapped passes against their spacing, both ways of flying them, with the
    limit and the effective swath."""
    fig = new_figure(figsize=(7, 3.8), dpi=120)
    ax = fig.subplots()
    styles = {"back-and-forth": "-", "racetrack": "--"}
    for mode, cv in report.cv.items():
        ax.plot(report.spacings, 100.0 * cv, styles[mode], lw=1.5, label=mode)
    ax.axhline(100.0 * report.limit, color=ERODED_COLOUR, lw=0.8, label=f"limit {report.limit:.0%}")
    widths = [w for w in report.widest.values() if w is not None]
    if len(widths) == len(report.widest):
        swath = report.effective_swath
        ax.axvline(swath, color="#333333", lw=0.8, ls=":", label=f"effective swath {swath:.2f} m")
    ax.set_ylim(0.0, min(100.0, 100.0 * float(max(c.max() for c in report.cv.values())) * 1.05))
    ax.set_xlabel("pass spacing (m)")
    ax.set_ylabel("CV of the deposit (%)")
    ax.set_title(title or "CV of overlapped passes (ASABE S386.2)", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def save_dose_png(plan: Plan, dose: DoseMap, figures: DoseFigures, path: str | Path) -> Path:
    """The dose map over the field: dose over the target dose, from under-dosed red
    through white to over-dosed blue, the field and its eroded field outlined."""
    fig = new_figure(figsize=(8, 6.4), dpi=120)
    ax = fig.subplots()
    inside = dose.inside(plan.field.target)
    shown = np.where(inside | (dose.values > 0), dose.values, np.nan)
    image = ax.imshow(
        shown,
        origin="lower",
        extent=dose.extent,
        cmap=DOSE_COLOURS,
        norm=TwoSlopeNorm(vcenter=1.0, vmin=0.0, vmax=2.0),
        interpolation="nearest",
    )
    _outline(ax, plan.field.polygon, color=FIELD_COLOUR, lw=1.2, label="field")
    _outline(
        ax,
        erode(plan.field.polygon, plan.footprint),
        color=ERODED_COLOUR,
        lw=0.8,
        ls="--",
        label="eroded field M'",
    )
    bar = fig.colorbar(image, ax=ax, shrink=0.8)
    bar.set_label("dose / target dose")
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(
        f"{plan.field.name}: dose of lines {figures.spacing_m:.2f} m apart\n"
        f"CV {figures.cv_reachable:.1%} (M' {figures.cv_eroded:.1%}), under {UNDER:g}x target "
        f"{figures.under_dosed:.1%}, over {OVER:g}x {figures.over_dosed:.1%}",
        fontsize=9,
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, path)
