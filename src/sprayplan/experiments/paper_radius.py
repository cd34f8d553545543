"""Which footprint radius do the paper's Table 3 lengths correspond to?

The paper does not state ``r``. For each radius of a sweep, every method plans the same
random polygons, and the mean path length per vertex count is compared with Table 3; the
radius with the smallest root-mean-square relative error is that method's estimate.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..api import plan
from ..geometry.polyline import path_length
from ..io.atomic import write_text
from ..plots.plans import new_figure, save_figure
from .random_polygons import PAPER_TABLE_3, paper_cases
from .tables import to_csv


def parse_radii(text: str) -> np.ndarray:
    """``START:STOP:STEP`` (inclusive) or a comma-separated list, in metres."""
    if ":" in text:
        start, stop, step = (float(v) for v in text.split(":"))
        return np.round(np.arange(start, stop + step / 2, step), 10)
    return np.array([float(v) for v in text.split(",")])


def sweep_radius(
    out: Path,
    radii: Sequence[float],
    methods: Sequence[str] = ("paper", "torres", "choset"),
    seed: int = 2021,
    per_shape: int = 5,
    progress: bool | None = None,
) -> dict:
    """Write ``radius_fit.csv``, ``radius_fit.md`` and ``radius_fit.png``; return the best
    radius and its error per method."""
    out.mkdir(parents=True, exist_ok=True)
    cases = paper_cases(seed, per_shape)
    groups = sorted({c.group for c in cases})
    rows = []
    errors = {m: [] for m in methods}
    tasks = [(m, r) for m in methods for r in radii]
    disable = None if progress is None else not progress
    for method, radius in tqdm(tasks, desc="sweeping r", unit="radius", disable=disable):
        lengths = {n: [] for n in groups}
        for case in cases:
            lengths[case.group].append(
                path_length(plan(case.polygon, radius=radius, method=method).waypoints)
            )
        relative = []
        for n in groups:
            ours = statistics.fmean(lengths[n])
            theirs = PAPER_TABLE_3[method][n][0]
            relative.append(ours / theirs - 1.0)
            rows.append(
                {
                    "method": method,
                    "r": float(radius),
                    "n": n,
                    "mean_length_m": ours,
                    "paper_length_m": theirs,
                    "relative_error": ours / theirs - 1.0,
                }
            )
        errors[method].append(math.sqrt(statistics.fmean(e * e for e in relative)))
    best = {}
    for method in methods:
        k = int(np.argmin(errors[method]))
        best[method] = {"r": float(radii[k]), "rms_relative_error": errors[method][k]}
    write_text(out / "radius_fit.csv", to_csv(rows))
    lines = ["| method | best r (m) | RMS relative error of mean length vs Table 3 |", "|---|---:|---:|"]
    lines += [f"| {m} | {b['r']:g} | {b['rms_relative_error']:.3f} |" for m, b in best.items()]
    write_text(out / "radius_fit.md", "\n".join(lines) + "\n")
    fig = new_figure(figsize=(11, 4), dpi=110)
    left, right = fig.subplots(1, 2)
    for method in methods:
        left.plot(radii, errors[method], marker=".", label=method)
        at_best = [r for r in rows if r["method"] == method and r["r"] == best[method]["r"]]
        line = right.plot(
            groups,
            [r["mean_length_m"] for r in at_best],
            marker="o",
            label=f"{method}, r = {best[method]['r']:g} m",
        )[0]
        right.plot(
            groups,
            [PAPER_TABLE_3[method][n][0] for n in groups],
            ls="--",
            marker="x",
            color=line.get_color(),
            label=f"{method}, paper Table 3",
        )
    left.set_xlabel("footprint radius r (m)")
    left.set_ylabel("RMS relative error of mean length")
    left.grid(alpha=0.3)
    left.legend()
    right.set_xlabel("vertices n")
    right.set_ylabel("mean path length (m)")
    right.grid(alpha=0.3)
    right.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out / "radius_fit.png")
    return best
