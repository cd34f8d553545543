import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sprayplan.geometry.calipers import (
    edge_angles_unwrapped,
    edge_antipodes,
    edge_antipodes_brute_force,
    edge_heights,
    extents,
    min_width_edge,
)
from sprayplan.geometry.polyline import cyclic_next
from sprayplan.geometry.region import convex_ring

from .conftest import convex_polygons


@given(convex_polygons(max_vertices=60))
def test_rotating_calipers_match_brute_force(polygon):
    ring = convex_ring(polygon)
    fast = edge_antipodes(ring)
    slow = edge_antipodes_brute_force(ring)
    for i in range(len(ring)):
        # ties (parallel edges) may pick either vertex; the heights must agree
        assert abs(edge_heights(ring, i, fast[i]) - edge_heights(ring, i, slow[i])) <= 1e-9 * (
            1 + abs(edge_heights(ring, i, slow[i]))
        )


@given(convex_polygons())
def test_min_width_is_the_smallest_projection_extent(polygon):
    ring = convex_ring(polygon)
    _, width = min_width_edge(ring)
    angles = np.linspace(0, np.pi, 3600, endpoint=False)
    normals = np.column_stack([np.cos(angles), np.sin(angles)])
    extents = np.ptp(ring @ normals.T, axis=0)
    assert width <= extents.min() + 1e-9 * width
    # sampling every 0.05 degrees overestimates the minimum by at most ~diameter x 4e-4
    assert width >= extents.min() - 1e-3 * np.ptp(ring, axis=0).max()


@given(convex_polygons(max_vertices=80), st.lists(st.floats(-10.0, 10.0), min_size=1, max_size=20))
def test_extents_are_the_least_and_greatest_projections(polygon, angles):
    ring = convex_ring(polygon)
    low, high = extents(ring, np.array(angles))
    projection = ring @ np.column_stack([np.cos(angles), np.sin(angles)]).T
    scale = float(np.abs(ring).max())
    assert np.allclose(low, projection.min(axis=0), rtol=0, atol=1e-9 * scale)
    assert np.allclose(high, projection.max(axis=0), rtol=0, atol=1e-9 * scale)


@given(convex_polygons(max_vertices=80))
def test_edge_angles_unwrap_like_numpy(polygon):
    ring = convex_ring(polygon)
    d = cyclic_next(ring) - ring
    assert np.array_equal(edge_angles_unwrapped(ring), np.unwrap(np.arctan2(d[:, 1], d[:, 0])))
