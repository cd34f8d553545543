"""Baseline: Choset's boustrophedon over the whole field, in a fixed direction.

As the seed paper ran it: vertical (north-south) lines over the unshrunk field ``M``,
one footprint width ``2 r`` apart, the first ``r`` inside the western extreme and the last
``r`` inside the eastern one. The vehicle turns like a lawnmower: at the end of a line it
carries on to the level of the longer of the two neighbouring lines, steps across
perpendicularly, and enters the next line, so every line is flown end to end. Where the
next line is longer the turn lies outside the field, which is the collision risk the paper
points out. Of the four corners to start from, the shortest path (with the legs from the
start and to the end) is kept. The sprayer runs from the first line to the last.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry.polyline import PathBuilder
from ..geometry.sweep import SweepFrame, chords
from .base import PlanRequest, Route, register
from .common import by_length, cheapest, passes, sweep_variants


def choset_offsets(v_min: float, v_max: float, radius: float) -> np.ndarray:
    """Line offsets one footprint width apart, the outermost ``r`` inside the extremes."""
    width = v_max - v_min
    count = max(1, math.ceil(width / (2.0 * radius) - 1e-9))
    inset = min(radius, width / 2.0)
    offsets = v_min + radius + 2.0 * radius * np.arange(count)
    return np.clip(offsets, v_min + inset, v_max - inset)


@register("choset", convex_only=True, options=("choset_angle",))
def plan_choset(request: PlanRequest) -> Route:
    radius = request.radius
    vertices = request.field.vertices
    frame = SweepFrame((0.0, 0.0), request.options.get("choset_angle", -math.pi / 2.0))
    v = frame.to_frame(vertices)[:, 1]
    found = chords(vertices, frame, choset_offsets(float(v.min()), float(v.max()), radius))
    ok = found.edge_lo >= 0
    u_lo, u_hi, offs = found.u_lo[ok], found.u_hi[ok], found.v[ok]

    def candidates():
        lo = np.column_stack([u_lo, offs])
        hi = np.column_stack([u_hi, offs])
        for reverse, first_forward in sweep_variants():
            lines = passes(lo, hi, reverse, first_forward)
            path = PathBuilder(request.start)
            path.extend(frame.from_frame(lines[0].entry), spray=False)
            for k, line in enumerate(lines):
                if k:
                    previous = lines[k - 1]
                    # previous.exit and line.entry are at the same side (high u if previous
                    # was flown forward); turn at the farther of the two ends
                    pick = max if previous.forward else min
                    u_turn = pick(previous.exit[0], line.entry[0])
                    turn = [(u_turn, previous.exit[1]), (u_turn, line.entry[1])]
                    path.extend(frame.from_frame(np.array(turn)), spray=True)
                    path.extend(frame.from_frame(line.entry), spray=True)
                path.extend(frame.from_frame(line.exit), spray=True)
            path.extend(request.end, spray=False)
            yield path.build()

    points, spray = cheapest(candidates(), by_length)
    return Route(points, spray, (), {"lines": int(ok.sum()), "angle": frame.angle})
