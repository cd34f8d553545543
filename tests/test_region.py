"""Erosion: exact for convex fields, robust where GEOS's negative buffer fails."""

import numpy as np
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from sprayplan.geometry.region import ARC_SAFETY, convex_offset, convex_ring, erode, reachable, segments_of

from .conftest import convex_polygons, inradius


def half_plane_erosion(ring: np.ndarray, r: float) -> Polygon:
    """Reference: clip a box by every edge's half-plane moved in by ``r``."""
    clip = box(*ring.min(axis=0), *ring.max(axis=0))
    for i in range(len(ring)):
        p, q = ring[i], ring[(i + 1) % len(ring)]
        d = (q - p) / np.hypot(*(q - p))
        n = np.array([-d[1], d[0]])
        base = p + r * n
        far = 1e5 * d
        clip = clip.intersection(
            Polygon([base - far, base + far, base + far + 1e5 * n, base - far + 1e5 * n])
        )
    return clip


@given(convex_polygons(max_vertices=40), st.floats(0.01, 1.2))
def test_convex_offset_equals_half_plane_intersection(polygon, fraction):
    ring = convex_ring(polygon)
    r = fraction * inradius(polygon)
    exact = convex_offset(ring, r)
    reference = half_plane_erosion(ring, r)
    if len(exact) == 0:
        assert reference.area <= 1e-9 * polygon.area
        return
    got = Polygon(exact)
    assert got.symmetric_difference(reference).area <= 1e-7 * max(reference.area, 1e-9) + 1e-12
    # and erode() never exceeds the exact erosion
    assert erode(polygon, r).difference(got.buffer(1e-9 * np.sqrt(polygon.area))).area <= 1e-12


def test_thin_hexagon_that_geos_erodes_to_nothing():
    hexagon = Polygon(
        [
            (-0.2823959491903851, 1.58134533754956),
            (0.2496621697906346, -1.5338103907351939),
            (-0.0221708640626535, -1.5117573597249008),
            (-1.586700597767444, 1.018470943983767),
            (-1.5617467469511808, 1.3096854641673785),
            (-0.6488821869288547, 1.6825865633212982),
        ]
    )
    assert shapely.buffer(hexagon, -0.5).is_empty  # the GEOS failure this guards against
    eroded = erode(hexagon, 0.5)
    assert eroded.area > 0.1
    coords = shapely.points(shapely.get_coordinates(eroded))
    np.testing.assert_allclose(shapely.distance(coords, hexagon.exterior), 0.5, rtol=1e-9)


def test_rhombus_eroded_past_its_inradius_is_empty():
    rhombus = Polygon(
        [
            (0, 0),
            (2.6998622554395455, -2.9698484809834995),
            (5.399724510879091, 0),
            (2.699862255439545, 2.9698484809835),
        ]
    )
    assert not shapely.buffer(rhombus, -2.0).is_empty  # GEOS leaves an inverted sliver
    assert erode(rhombus, 2.0).is_empty
    assert not erode(rhombus, 1.99).is_empty


def test_square_erodes_to_a_point_then_nothing():
    square = Polygon([(0, 0), (4, 0), (4, 4), (0, 4)])
    assert erode(square, 1.0).equals(Polygon([(1, 1), (3, 1), (3, 3), (1, 3)]))
    assert erode(square, 2.0000001).is_empty
    assert reachable(square, 1.0).area < square.area


def test_non_convex_erosion_uses_geos():
    ell = Polygon([(0, 0), (20, 0), (20, 8), (8, 8), (8, 20), (0, 20)])
    eroded = erode(ell, 2.0)
    assert eroded.area > 0 and not eroded.difference(ell.buffer(-2.0)).area


def test_a_dense_boundary_s_small_dent_between_the_eroded_vertices_is_kept_away():
    """A dense L of 2,000 fixes, one pushed 4 mm in halfway along an edge: the erosion of the
    simplified copy, whose nearest vertices are metres from the dent, is deepened there."""
    corners = np.array([(0, 0), (60, 0), (60, 20), (20, 20), (20, 50), (0, 50), (0, 0)], float)
    pieces = [np.linspace(a, b, 400, endpoint=False) for a, b in zip(corners[:-1], corners[1:], strict=True)]
    ring = np.vstack(pieces)
    dent = np.argmin(np.hypot(ring[:, 0] - 30.0, ring[:, 1]))
    ring[dent, 1] += 0.004
    field = Polygon(ring)
    eroded = erode(field, 2.5)
    assert shapely.distance(eroded.boundary, field.exterior) >= 2.5 * (1.0 - 1e-9)


@given(st.integers(0, 2**32 - 1), st.sampled_from([300, 1500]), st.floats(0.5, 3.0))
def test_a_noisy_gnss_boundary_erodes_deep_enough_and_no_deeper_than_needed(seed, count, radius):
    # a field's edge traced by GNSS fixes a few centimetres apart with millimetres of noise:
    # GEOS simplifies such a boundary when it erodes it, and may leave points too close
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 2.0 * np.pi, count))
    bumps = 1.0 + 0.2 * np.sin(3.0 * t + rng.uniform(0, 6))  # star-like, non-convex
    ring = np.column_stack([40.0 * bumps * np.cos(t), 25.0 * bumps * np.sin(t)])
    field = Polygon(ring + rng.normal(0.0, 0.003, ring.shape))
    assume(field.is_valid)
    eroded = erode(field, radius)
    assert field.covers(eroded)
    depth = shapely.distance(shapely.points(shapely.get_coordinates(eroded)), field.exterior)
    assert depth.min() >= radius * (1.0 - 1e-9)  # every vertex (its chords: ARC_SAFETY)
    assert shapely.distance(eroded.boundary, field.exterior) >= radius * (1.0 - 1e-9)  # and every chord
    # and it keeps all ground deeper than the chords' margin and GEOS's 1 % simplification
    # need: what no segment's disc of radius 1.011 ARC_SAFETY r reaches
    edges = segments_of(field.exterior)
    deeper = field.difference(shapely.union_all(shapely.buffer(edges, 1.011 * ARC_SAFETY * radius)))
    assert deeper.difference(eroded).area <= 1e-6 * field.area
