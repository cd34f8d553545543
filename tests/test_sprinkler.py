import math

import numpy as np
import pytest

from sprayplan.core.sprinkler import Paraboloid, fit_paraboloid, synthetic_drops
from sprayplan.errors import FitError, InputError


def test_footprint_semi_axes_and_inscribed_circle():
    p = Paraboloid(0.5, 0.2)
    f = p.footprint(2.0)
    assert f.semi_axis_x == pytest.approx(2.0)
    assert f.semi_axis_y == pytest.approx(math.sqrt(10.0))
    assert f.inscribed_radius == pytest.approx(math.sqrt(2.0 / 0.5))
    assert p.radius(2.0) == pytest.approx(f.inscribed_radius)
    assert f.area == pytest.approx(math.pi * 2.0 * math.sqrt(10.0))


def test_ground_ellipse_is_where_envelope_meets_ground():
    p = Paraboloid(0.3, 0.7)
    f = p.footprint(3.0)
    theta = np.linspace(0, 2 * math.pi, 50)
    x, y = f.semi_axis_x * np.cos(theta), f.semi_axis_y * np.sin(theta)
    np.testing.assert_allclose(p.height(x, y, 3.0), 0.0, atol=1e-12)


def test_altitude_for_radius_inverts_radius():
    p = Paraboloid(0.4, 0.25)
    for r in (0.5, 2.0, 7.5):
        assert p.radius(p.altitude_for_radius(r)) == pytest.approx(r)


@pytest.mark.parametrize("a,b", [(0.0, 1.0), (-1.0, 1.0), (1.0, float("nan")), (1.0, float("inf"))])
def test_paraboloid_rejects_non_positive_or_non_finite(a, b):
    with pytest.raises(InputError):
        Paraboloid(a, b)


def test_synthetic_drops_are_seeded_and_on_envelope_without_noise():
    p = Paraboloid(0.5, 0.3)
    a = synthetic_drops(p, 3.0, 200, 0.05, seed=7)
    b = synthetic_drops(p, 3.0, 200, 0.05, seed=7)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, synthetic_drops(p, 3.0, 200, 0.05, seed=8))
    clean = synthetic_drops(p, 3.0, 200, 0.0, seed=1)
    np.testing.assert_allclose(clean[:, 2], p.height(clean[:, 0], clean[:, 1], 3.0))
    assert clean[:, 2].min() >= -1e-12 and clean[:, 2].max() <= 3.0


@pytest.mark.parametrize("fit_h", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_fit_recovers_parameters_within_two_percent(fit_h, seed):
    truth = Paraboloid(0.45, 0.3)
    drops = synthetic_drops(truth, 3.0, 500, 0.05, seed=seed)
    fit = fit_paraboloid(drops, altitude=None if fit_h else 3.0)
    assert fit.a == pytest.approx(truth.a, rel=0.02)
    assert fit.b == pytest.approx(truth.b, rel=0.02)
    if fit_h:
        assert fit.altitude == pytest.approx(3.0, rel=0.02)
        assert fit.altitude_stderr is not None and fit.altitude_stderr > 0
    else:
        assert fit.altitude_stderr is None
    # the noise level is recovered and the standard errors are honest
    assert fit.rms == pytest.approx(0.05, rel=0.15)
    assert abs(fit.a - truth.a) < 4 * fit.a_stderr
    assert abs(fit.b - truth.b) < 4 * fit.b_stderr


def test_standard_errors_match_scatter_of_repeated_fits():
    truth = Paraboloid(0.45, 0.3)
    fits = [fit_paraboloid(synthetic_drops(truth, 3.0, 300, 0.05, seed=s), altitude=3.0) for s in range(40)]
    spread = np.std([f.a for f in fits])
    mean_se = np.mean([f.a_stderr for f in fits])
    assert 0.6 < spread / mean_se < 1.6


def test_fit_rejects_too_few_points():
    with pytest.raises(FitError, match="cannot determine 3 parameters"):
        fit_paraboloid(np.array([[0.1, 0.2, 2.0], [0.3, 0.1, 1.9]]))


def test_fit_rejects_collinear_points():
    x = np.linspace(-1, 1, 50)
    drops = np.column_stack([x, 2 * x + 0.3, 3 - x**2])
    with pytest.raises(FitError, match="one line"):
        fit_paraboloid(drops)


def test_fit_rejects_inseparable_axes():
    # points only on the diagonals |y| = |x|: x^2 and y^2 are the same column
    x = np.linspace(-1, 1, 40)
    drops = np.column_stack(
        [np.concatenate([x, x]), np.concatenate([x, -x]), 3 - 0.7 * np.concatenate([x, x]) ** 2]
    )
    with pytest.raises(FitError, match="cannot separate"):
        fit_paraboloid(drops, altitude=3.0)


def test_fit_rejects_upward_envelope():
    rng = np.random.default_rng(0)
    xy = rng.uniform(-1, 1, (100, 2))
    drops = np.column_stack([xy, 1 + 0.5 * xy[:, 0] ** 2 + 0.5 * xy[:, 1] ** 2])
    with pytest.raises(FitError, match="does not open downwards"):
        fit_paraboloid(drops, altitude=1.0)


def test_fit_rejects_nan():
    drops = synthetic_drops(Paraboloid(0.5, 0.5), 2.0, 20, 0.01, seed=0)
    drops[3, 1] = np.nan
    with pytest.raises(FitError, match="NaN"):
        fit_paraboloid(drops)
