"""Lateral deposit patterns, their overlap CV and effective swath (ASABE S386.2)."""

import math

import numpy as np
import pytest

from sprayplan.core.pattern import (
    LateralPattern,
    effective_swath,
    fit_pattern,
    overlap_cv,
    under_half_share,
    uniform_pattern,
)
from sprayplan.errors import InputError

WIDTH = 4.0


def box(width: float = WIDTH) -> LateralPattern:
    """Even deposit across ``width`` m: the textbook rectangle."""
    edge = width / 2.0
    return LateralPattern(np.array([-edge, -edge + 1e-9, edge - 1e-9, edge]), np.array([0.0, 1.0, 1.0, 0.0]))


@pytest.mark.parametrize("share", [0.55, 0.7, 0.9])
def test_box_cv_where_passes_overlap_matches_the_hand_computation(share):
    # spacing s in (W/2, W): a share p = (W - s) / s of each period gets two passes, the
    # rest one; mean (1 + p), variance p (1 - p), both in units of one pass's deposit
    spacing = share * WIDTH
    p = (WIDTH - spacing) / spacing
    expected = math.sqrt(p * (1.0 - p)) / (1.0 + p)
    assert overlap_cv(box(), spacing)[0] == pytest.approx(expected, abs=2e-3)


@pytest.mark.parametrize("share", [1.02, 1.2, 1.5])
def test_box_cv_with_gaps_matches_the_hand_computation(share):
    # spacing s > W: a share W / s gets one pass, the rest none: CV sqrt((s - W) / W)
    spacing = share * WIDTH
    assert overlap_cv(box(), spacing)[0] == pytest.approx(math.sqrt((spacing - WIDTH) / WIDTH), rel=0.03)


def test_effective_swath_of_a_rectangular_pattern_is_its_width():
    assert effective_swath(box(), limit=0.02).effective_swath == pytest.approx(WIDTH, rel=2e-3)
    # at the standard's 25 %: sqrt((s - W) / W) = 0.25, so s = 1.0625 W, gaps included
    assert effective_swath(box()).effective_swath == pytest.approx(1.0625 * WIDTH, rel=1e-3)


def test_uniform_disc_cv_at_the_footprint_width_and_its_swath():
    # the figures: parallel passes 2r apart 28 %, 1.7r apart 9 %
    disc = uniform_pattern(1.0)
    assert overlap_cv(disc, [2.0, 1.7]) == pytest.approx([0.284, 0.093], abs=2e-3)
    report = effective_swath(disc)
    assert 1.9 < report.effective_swath < 2.0
    assert overlap_cv(disc, report.effective_swath)[0] == pytest.approx(0.25, abs=1e-4)
    assert overlap_cv(disc, report.effective_swath * 1.001)[0] > 0.25


def test_the_share_under_half_the_mean_matches_the_hand_computation():
    # passes 2r apart, each strip wetted by its own chord 2 sqrt(r^2 - x^2), mean pi r / 2:
    # below half of it where |x| > r sqrt(1 - pi^2 / 64)
    pattern = uniform_pattern(1.0)
    assert under_half_share(pattern, 2.0) == pytest.approx(1.0 - math.sqrt(1.0 - math.pi**2 / 64), abs=1e-3)
    assert under_half_share(pattern, 1.8) == 0.0  # the chords overlap enough everywhere


def test_the_swath_scales_with_the_pattern():
    small, large = uniform_pattern(1.0), uniform_pattern(3.5)
    assert effective_swath(large).effective_swath == pytest.approx(
        3.5 * effective_swath(small).effective_swath
    )
    assert large.half_width == pytest.approx(3.5)
    assert np.trapezoid(large.deposit, large.offsets) == pytest.approx(1.0)


def test_an_asymmetric_pattern_flies_differently_back_and_forth():
    offsets = np.linspace(-3.0, 3.0, 301)
    skewed = LateralPattern(offsets, np.clip(1.0 - ((offsets - 0.8) / 2.2) ** 2, 0.0, None))
    assert skewed.centroid == pytest.approx(0.8, abs=1e-2)
    assert not skewed.is_symmetric and uniform_pattern(2.0).is_symmetric
    back, race = (overlap_cv(skewed, 3.0, mode)[0] for mode in ("back-and-forth", "racetrack"))
    assert back > race + 0.05  # a drifted pattern leaves alternate gaps flown back and forth
    mirrored = skewed.mirrored()
    assert mirrored.centroid == pytest.approx(-skewed.centroid)


def test_a_noisy_pattern_test_is_fitted_back():
    rng = np.random.default_rng(7)
    truth = lambda y: np.clip(1.0 - ((y - 0.4) / 5.0) ** 2, 0.0, None) ** 1.2  # noqa: E731
    offsets = np.repeat(np.arange(-6.5, 6.51, 0.25), 3)  # three passes over one string
    deposit = np.clip(100.0 * truth(offsets) + rng.normal(0.0, 3.0, len(offsets)), 0.0, None)
    fitted = fit_pattern(offsets, deposit)
    grid = fitted.offsets
    exact = truth(grid) / np.trapezoid(truth(grid), grid)
    assert np.trapezoid(np.abs(fitted.deposit - exact), grid) < 0.05  # 5 % of the liquid misplaced
    assert fitted.centroid == pytest.approx(0.4, abs=0.05)
    wet = grid[fitted.deposit > 0]
    assert wet.min() == pytest.approx(-4.6, abs=0.35) and wet.max() == pytest.approx(5.4, abs=0.35)
    swath = effective_swath(fitted).effective_swath
    assert swath == pytest.approx(effective_swath(LateralPattern(grid, exact)).effective_swath, rel=0.03)


@pytest.mark.parametrize(
    "offsets,deposit,message",
    [
        ([0, 1, 2], [1, 2, 1], "distinct offset"),
        ([0, 1, 2, 3, 4, 5], [1, 2, -1, 2, 1, 0], "negative deposit"),
        ([0, 1, 2, 3, 4, 5], [1, 2, math.nan, 2, 1, 0], "NaN"),
        ([0, 1, 2, 3, 4, 5], [0, 0, 0, 0, 0, 0], "nothing was caught"),
        ([0, 1, 2, 3, 4], [1, 2, 3], "offsets for"),
    ],
)
def test_bad_pattern_tests_are_refused_by_name(offsets, deposit, message):
    with pytest.raises(InputError, match=message):
        fit_pattern(np.array(offsets, float), np.array(deposit, float))


def test_a_limit_no_spacing_meets_is_refused():
    with pytest.raises(InputError, match="too uneven"):
        _ = effective_swath(uniform_pattern(1.0), limit=0.01).effective_swath
    with pytest.raises(InputError, match="between 0 and 1"):
        effective_swath(uniform_pattern(1.0), limit=1.5)
