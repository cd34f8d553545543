"""Non-convex test fields with obstacles and no-spray zones (local ENU metres).

Shapes operators meet: L- and U-shaped plazas, a comb of beds, a courtyard round a
fountain, a sports court with a central obstacle, a plaza with planters, a crop field
with a pylon and with a no-spray strip, and random star-shaped polygons with random
holes (seeded).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box

from .runner import Case


@dataclass(frozen=True)
class TestField:
    name: str
    polygon: Polygon  # exterior with obstacles as interiors
    no_spray: tuple[Polygon, ...] = field(default_factory=tuple)


def _with_holes(outer: Polygon, holes: list[Polygon]) -> Polygon:
    return Polygon(outer.exterior.coords, [h.exterior.coords for h in holes])


def star_with_holes(rng: np.random.Generator, vertices: int = 9, radius: float = 30.0) -> Polygon:
    """A star-shaped polygon (``vertices`` at random angles and radii in ``[0.5, 1] R``)
    with one to three random rectangular obstacles well inside it."""
    while True:
        angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, vertices))
        if np.diff(np.concatenate([angles, [angles[0] + 2.0 * math.pi]])).max() > math.pi / 2:
            continue
        radii = rng.uniform(0.5, 1.0, vertices) * radius
        outer = Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
        if not outer.is_valid:
            continue
        room = shapely.buffer(outer, -6.0)
        holes: list[Polygon] = []
        for _ in range(int(rng.integers(1, 4))):
            for _attempt in range(50):
                x, y = rng.uniform(-radius, radius, 2)
                w, h = rng.uniform(2.0, 8.0, 2)
                hole = shapely.affinity.rotate(
                    box(x - w / 2, y - h / 2, x + w / 2, y + h / 2), rng.uniform(0, 180)
                )
                if room.contains(hole) and all(hole.distance(o) > 6.0 for o in holes):
                    holes.append(hole)
                    break
        if holes:
            return _with_holes(outer, holes)


def catalogue(seed: int = 6, random_fields: int = 6) -> list[TestField]:
    """The named fields, then ``random_fields`` random stars with holes."""
    fountain = Point(20.0, 20.0).buffer(6.0, quad_segs=8)
    planters = [box(x, y, x + 8.0, y + 6.0) for x in (15.0, 35.0, 55.0) for y in (15.0, 40.0)]
    fields = [
        TestField("L", Polygon([(0, 0), (40, 0), (40, 15), (15, 15), (15, 40), (0, 40)])),
        TestField("U", Polygon([(0, 0), (50, 0), (50, 30), (38, 30), (38, 12), (12, 12), (12, 30), (0, 30)])),
        TestField(
            "comb",
            Polygon(
                [(0, 0), (60, 0), (60, 30), (52, 30), (52, 10), (40, 10), (40, 30), (32, 30), (32, 10)]
                + [(20, 10), (20, 30), (12, 30), (12, 10), (0, 10)]
            ),
        ),
        TestField("ring", _with_holes(box(0, 0, 50, 50), [box(17, 17, 33, 33)])),
        TestField("courtyard with fountain", _with_holes(box(0, 0, 40, 40), [fountain])),
        TestField("court with obstacle", _with_holes(box(0, 0, 28, 15), [box(12.5, 6, 15.5, 9)])),
        TestField("plaza with planters", _with_holes(box(0, 0, 80, 60), planters)),
        TestField(
            "plaza with two planters",
            _with_holes(box(0, 0, 80, 50), [box(18, 15, 28, 21), box(50, 28, 60, 34)]),
        ),
        TestField("field with pylon", _with_holes(box(0, 0, 100, 60), [box(58, 28, 62, 32)])),
        TestField("field with no-spray strip", box(0, 0, 60, 40), (box(0, 18, 60, 24),)),
        TestField(
            "T-junction with bench",
            _with_holes(
                Polygon([(0, 30), (60, 30), (60, 45), (38, 45), (38, 80), (22, 80), (22, 45), (0, 45)]),
                [box(28, 55, 32, 65)],
            ),
        ),
    ]
    rng = np.random.default_rng(seed)
    fields += [TestField(f"random star {k + 1}", star_with_holes(rng)) for k in range(random_fields)]
    return fields


def nonconvex_cases(seed: int = 6, random_fields: int = 6) -> list[Case]:
    return [Case(f.name, f.polygon, f.name, f.no_spray) for f in catalogue(seed, random_fields)]
