import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sprayplan.errors import InputError
from sprayplan.geometry.geodesy import (
    GeodeticPoint,
    check_latlon,
    enu_to_geodetic,
    enu_to_ned,
    geodetic_to_enu,
    ned_to_enu,
)

EARTH_M_PER_DEG_LAT = 110_574.0  # at the equator; 110_787 at 19.5 deg


def test_small_offsets_match_metres_per_degree():
    origin = GeodeticPoint(19.467468, -99.193345)
    e, n = geodetic_to_enu(np.array([19.467468 + 1e-4]), np.array([-99.193345]), origin)
    assert n[0] == pytest.approx(11.0787, rel=2e-3)
    assert abs(e[0]) < 1e-6


@given(
    lat0=st.floats(-85, 85),
    lon0=st.floats(-180, 180),
    east=st.floats(-5000, 5000),
    north=st.floats(-5000, 5000),
)
def test_round_trip_within_a_millimetre(lat0, lon0, east, north):
    origin = GeodeticPoint(lat0, lon0, 100.0)
    lat, lon = enu_to_geodetic(np.array([east]), np.array([north]), origin)
    e, n = geodetic_to_enu(lat, lon, origin)
    assert abs(e[0] - east) < 1e-3 and abs(n[0] - north) < 1e-3
    assert -180.0 <= lon[0] < 180.0


def test_antimeridian_field_is_continuous_in_enu():
    origin = GeodeticPoint(-16.5, 179.9999)
    e, n = geodetic_to_enu(np.array([-16.5, -16.5]), np.array([179.9995, -179.9995]), origin)
    assert e[1] - e[0] == pytest.approx(0.001 * 106_700, rel=5e-3)


def test_ned_enu_are_inverse():
    ned = enu_to_ned(np.array([1.0, 2.0]), np.array([3.0, 4.0]), np.array([5.0, 6.0]))
    np.testing.assert_array_equal(ned, [[3.0, 1.0, -5.0], [4.0, 2.0, -6.0]])
    enu = ned_to_enu(ned[:, 0], ned[:, 1], ned[:, 2])
    np.testing.assert_array_equal(enu, [[1.0, 3.0, 5.0], [2.0, 4.0, 6.0]])


def test_out_of_range_latitude_suggests_swap():
    with pytest.raises(InputError, match="swapped"):
        check_latlon(-99.19, 19.46, "f.csv:3")
    with pytest.raises(InputError, match="longitude 190"):
        check_latlon(10.0, 190.0)
