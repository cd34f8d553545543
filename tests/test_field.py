import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import Polygon

from sprayplan.core.field import Field, clean_ring
from sprayplan.errors import FieldError
from sprayplan.geometry.geodesy import GeodeticPoint


def test_clean_ring_keeps_orientation_and_drops_repeats_closing_and_collinear():
    ring = clean_ring([(0, 0), (0, 10), (0, 10), (10, 10), (10, 5), (10, 0), (0, 0)])
    assert ring.tolist() == [[0, 0], [0, 10], [10, 10], [10, 0]]
    field = Field.from_local([(0, 0), (0, 10), (10, 10), (10, 0)])
    assert field.vertices.tolist() == [[0, 0], [10, 0], [10, 10], [0, 10]]
    assert Polygon(field.vertices).exterior.is_ccw


def test_field_erodes_exactly_like_the_polygon_given():
    # GEOS's erosion depends slightly on orientation; the plan must match the user's polygon
    ring = [(0, 0), (4.5, 0.3), (4.6, 0.31), (5, 2), (2, 4), (-0.5, 1.5)]
    for coords in (ring, ring[::-1]):
        field = Field.from_local(coords)
        assert shapely.equals_exact(field.polygon.buffer(-0.7), Polygon(coords).buffer(-0.7), 0.0)


def test_first_vertex_is_kept_first():
    ring = clean_ring([(10, 10), (0, 10), (0, 0), (10, 0)])
    assert ring[0].tolist() == [10, 10]


def test_shallow_inward_dent_is_smoothed_as_gps_noise():
    ring = clean_ring([(0, 0), (5, 0.0004), (10, 0), (10, 10), (0, 10)])
    assert len(ring) == 4


@pytest.mark.parametrize(
    "coords,message",
    [
        ([(0, 0), (10, 10), (10, 0), (0, 10)], "self-intersecting"),
        ([(0, 0), (5, 5), (10, 10)], "degenerate"),
        ([(0, 0), (0.5, 0), (0.5, 0.5), (0, 0.5)], "too small"),
        ([(0, 0), (1, 1)], "at least 3"),
        ([(0, 0), (np.nan, 1), (2, 0)], "NaN"),
        ([(0, 0, 1), (1, 1, 1)], "pairs"),
    ],
)
def test_bad_polygons_are_named(coords, message):
    with pytest.raises(FieldError, match=message):
        Field.from_local(coords)


def test_non_convex_field_is_accepted_and_convex_planners_say_so():
    field = Field.from_local([(0, 0), (10, 0), (5, 3), (10, 10), (0, 10)])
    assert not field.is_convex
    with pytest.raises(FieldError, match="method paper needs a convex field"):
        field.require_convex("paper")
    with pytest.raises(FieldError, match="not convex"):
        Field.from_local([(0, 0), (10, 0), (5, 3), (10, 10), (0, 10)], require_convex=True)


def test_interiors_are_obstacles():
    outer = [(0, 0), (20, 0), (20, 20), (0, 20)]
    hole = [(5, 5), (6, 5), (6, 6), (5, 6)]
    field = Field.from_local(Polygon(outer, [hole]))
    assert field.polygon.area == pytest.approx(399.0)
    assert len(field.polygon.interiors) == 1 and not field.is_convex
    assert field.target.equals(field.polygon)


def test_geodetic_field_round_trips():
    latlon = np.array([[19.4674, -99.1934], [19.4674, -99.1932], [19.4677, -99.1932], [19.4677, -99.1934]])
    field = Field.from_geodetic(latlon)
    assert isinstance(field.origin, GeodeticPoint)
    back = field.to_geodetic(field.vertices)
    # the ring starts at the first vertex; compare as sets of corners
    assert np.abs(np.sort(back, axis=0) - np.sort(latlon, axis=0)).max() < 1e-9
    assert field.polygon.area == pytest.approx(33.4 * 21.0, rel=0.02)


def test_flat_outward_vertices_are_kept_so_the_field_does_not_shrink():
    ring = clean_ring([(0, 0), (5, -0.0004), (10, 0), (10, 10), (0, 10)])
    assert len(ring) == 5


@given(st.integers(0, 2**32 - 1), st.integers(4, 300), st.sampled_from([1e-4, 5e-4, 2e-3]))
def test_dropping_dents_in_one_walk_drops_what_one_at_a_time_does(seed, count, noise):
    # reference: drop the first removable vertex, recompute every offset, again
    from sprayplan.core.field import DENT_TOLERANCE_M, _drop_collinear, _scale, _turn_offsets

    def one_at_a_time(ring):
        scale = _scale(ring)
        while len(ring) > 3:
            offsets = _turn_offsets(ring)
            removable = (np.abs(offsets) <= 1e-9 * scale) | ((offsets > 0) & (offsets <= DENT_TOLERANCE_M))
            if not removable.any():
                break
            ring = np.delete(ring, int(np.flatnonzero(removable)[0]), axis=0)
        return ring

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 2.0 * np.pi, count))
    ring = np.column_stack([10.0 * np.cos(t), 6.0 * np.sin(t)]) + rng.normal(0.0, noise, (count, 2))
    if seed % 2:  # midpoints: exactly collinear vertices too
        ring = np.insert(ring, np.arange(1, count), (ring[:-1] + ring[1:]) / 2.0, axis=0)
    np.testing.assert_array_equal(_drop_collinear(ring), one_at_a_time(ring))
