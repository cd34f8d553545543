import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

from sprayplan.geometry.footprint import GroundFootprint, apply_points, erode, reachable, sweep


def test_circle_matrix_is_identity():
    assert np.array_equal(GroundFootprint.circle(3.0).to_circle_matrix(), np.eye(2))


@pytest.mark.parametrize("heading", [0.0, 0.4, 2.0])
def test_map_turns_the_ellipse_into_its_inscribed_circle(heading):
    f = GroundFootprint(4.0, 2.0, heading)
    t = f.to_circle_matrix()
    angles = np.linspace(0, 2 * math.pi, 60)
    c, s = math.cos(heading), math.sin(heading)
    x_axis, y_axis = np.array([c, s]), np.array([-s, c])
    boundary = 4.0 * np.cos(angles)[:, None] * x_axis + 2.0 * np.sin(angles)[:, None] * y_axis
    np.testing.assert_allclose(np.linalg.norm(apply_points(t, boundary), axis=1), 2.0)


def test_swept_point_is_the_ellipse():
    f = GroundFootprint(4.0, 2.0, math.radians(30))
    shape = sweep(Point(0, 0), f)
    assert shape.area == pytest.approx(math.pi * 8.0, rel=3e-3)
    nose = 4.0 * np.array([math.cos(math.radians(30)), math.sin(math.radians(30))])
    assert shape.buffer(1e-6).covers(Point(*(0.999 * nose)))
    assert not shape.covers(Point(*(1.01 * nose)))


def test_sweep_across_the_long_axis_is_twice_the_long_semi_axis_wide():
    f = GroundFootprint(3.0, 1.0, math.pi / 2)  # nose north: long axis north-south
    band = sweep(LineString([(0, 0), (0, 50)]), f)
    east = GroundFootprint(3.0, 1.0, 0.0)  # long axis east-west, across a north-south line
    wide = sweep(LineString([(0, 0), (0, 50)]), east)
    assert shapely.bounds(band)[2] == pytest.approx(1.0, rel=1e-3)
    assert shapely.bounds(wide)[2] == pytest.approx(3.0, rel=1e-3)


def test_erosion_keeps_the_footprint_inside():
    field = Polygon([(0, 0), (30, 0), (30, 12), (0, 12)])
    f = GroundFootprint(4.0, 2.0, 0.0)
    inner = erode(field, f)
    minx, miny, maxx, maxy = inner.bounds
    assert (minx, miny, maxx, maxy) == pytest.approx((4.0, 2.0, 26.0, 10.0), abs=1e-9)
    for x, y in np.asarray(inner.exterior.coords):
        assert field.buffer(1e-9).covers(sweep(Point(x, y), f))
    assert reachable(field, f).area <= field.area + 1e-9


def test_footprint_scales_with_root_of_altitude():
    f = GroundFootprint(4.0, 2.0, 1.0).at_altitude(1.0, 4.0)
    assert (f.semi_x, f.semi_y, f.heading) == pytest.approx((2.0, 1.0, 1.0))


def test_threads_asking_for_one_erosion_share_one_computation():
    # the judge erodes a field in a thread beside the flight that needs the same region
    import threading
    import time

    from sprayplan.geometry.footprint import kept_results

    calls = []

    @kept_results(maxsize=2)
    def slow(x):
        calls.append(x)
        time.sleep(0.2)
        if x < 0:
            raise ValueError(x)
        return x * 2

    answers = []
    threads = [threading.Thread(target=lambda: answers.append(slow(3))) for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert answers == [6, 6, 6, 6] and calls == [3]
    with pytest.raises(ValueError):
        slow(-1)
    with pytest.raises(ValueError):  # a failure is not kept: asked again, computed again
        slow(-1)
    assert calls == [3, -1, -1]
    slow(4), slow(5), slow(3)  # two kept: 3 was pushed out by 4 and 5
    assert calls == [3, -1, -1, 4, 5, 3]
