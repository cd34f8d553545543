"""The sprinkler's lateral deposit pattern and its effective swath (ASABE S386.2).

A *pattern* is the deposit across one pass flown at constant speed, as a function of the
signed offset from the track (metres, left of the direction of travel positive). Its
values are normalised to integrate to one over the offset: each is the share of the
liquid sprayed per metre of track that lands per metre of offset (1/m). With the pump
proportional to ground speed, as ArduPilot's is, the liquid per metre of track is the same
at every speed, so the pattern is too.

The default pattern comes from the footprint under sprayplan's model of the sprinkler
(:mod:`sprayplan.core.sprinkler`): drops land uniformly over the wetted ellipse (the
assumption :func:`~sprayplan.core.sprinkler.synthetic_drops` makes), so the deposit across a
pass is proportional to the ellipse's chord along the track. A measured pattern (deposit at
offsets along a string or a line of cards laid across the flight line) is smoothed by a
penalised spline whose smoothing generalised cross-validation chooses
(:func:`fit_pattern`).

The *effective swath* is the widest pass spacing at which overlapped passes give a
coefficient of variation (CV: standard deviation over mean) of the deposit of at most
``limit`` (25 % in the standard), in a back-and-forth pattern (every other pass flown the
other way, its pattern mirrored) and a racetrack (every pass the same way).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

ASABE_CV_LIMIT = 0.25
"""The standard's largest acceptable coefficient of variation of the overlapped deposit."""
SAMPLES = 801
"""Offsets a pattern is tabulated at, across its width."""
MODES = ("back-and-forth", "racetrack")
PERIOD_SAMPLES = 2000
"""Points per period of overlapped passes at which the deposit's CV is measured."""
TAIL_FRACTION = 0.02
"""A measured pattern's outer tails below this share of its peak are the collectors'
background, not spray: they are set to zero (else the noise floor would set the width)."""
SCAN = (0.5, 2.0)
"""Spacings scanned for the effective swath, in pattern widths (the standard's range)."""


@dataclass(frozen=True, eq=False)
class LateralPattern:
    """Deposit (1/m, integrating to one) at increasing signed ``offsets`` (m, left of the
    track positive), zero outside them; ``source`` says where it came from."""

    offsets: np.ndarray
    deposit: np.ndarray
    source: str = "measured"

    def __post_init__(self) -> None:
        offsets = np.asarray(self.offsets, float).reshape(-1)
        deposit = np.clip(np.asarray(self.deposit, float).reshape(-1), 0.0, None)
        if len(offsets) < 2 or len(offsets) != len(deposit) or np.any(np.diff(offsets) <= 0):
            raise InputError("a pattern needs at least two increasing offsets, each with a deposit")
        total = float(np.trapezoid(deposit, offsets))
        if not math.isfinite(total) or total <= 0:
            raise InputError("a pattern's deposit must be positive somewhere: nothing was measured")
        deposit = deposit / total
        for array in (offsets, deposit):
            array.setflags(write=False)
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "deposit", deposit)

    def __call__(self, offset: np.ndarray) -> np.ndarray:
        """Deposit (1/m) at signed ``offset`` (m), zero beyond the pattern."""
        return np.interp(offset, self.offsets, self.deposit, left=0.0, right=0.0)

    @property
    def width(self) -> float:
        """Full width (m) over which the pattern is tabulated."""
        return float(self.offsets[-1] - self.offsets[0])

    @property
    def wetted(self) -> tuple[float, float]:
        """Offsets (m) between which the pattern deposits: the interpolated deposit runs
        from the last zero sample before the first positive one to the first zero after."""
        positive = self.deposit > 0
        support = positive.copy()
        support[1:] |= positive[:-1]
        support[:-1] |= positive[1:]
        wet = self.offsets[support]
        return float(wet.min()), float(wet.max())

    @property
    def half_width(self) -> float:
        """Farthest offset (m) from the track that receives liquid."""
        return max(abs(edge) for edge in self.wetted)

    @property
    def is_symmetric(self) -> bool:
        """Whether the pattern is its own mirror image (both overlap modes then agree)."""
        return bool(
            np.allclose(self.offsets, -self.offsets[::-1], atol=1e-12 * self.width)
            and np.allclose(self.deposit, self.deposit[::-1], rtol=1e-9, atol=0.0)
        )

    @property
    def centroid(self) -> float:
        """Mean offset (m) of the liquid: how far the pattern drifts off the track."""
        return float(np.trapezoid(self.offsets * self.deposit, self.offsets))

    def mirrored(self) -> LateralPattern:
        """The pattern of a pass flown the other way (offsets mirrored)."""
        return LateralPattern(-self.offsets[::-1], self.deposit[::-1], self.source)

    def scaled(self, factor: float) -> LateralPattern:
        """The pattern ``factor`` times as wide (as the footprint grows with ``sqrt(h)``)."""
        return LateralPattern(self.offsets * factor, self.deposit / factor, self.source)


def uniform_pattern(half_width: float, samples: int = SAMPLES) -> LateralPattern:
    """The pattern of a footprint wetted uniformly, ``half_width`` m across the track on
    either side: the chord ``2 sqrt(w^2 - y^2)`` of a disc (or of an ellipse, along the
    track) over its area."""
    if not math.isfinite(half_width) or half_width <= 0:
        raise InputError(f"a pattern's half-width must be a positive number of metres, got {half_width!r}")
    offsets = np.linspace(-half_width, half_width, samples)
    chord = np.sqrt(np.clip(1.0 - np.square(offsets / half_width), 0.0, None))
    return LateralPattern(offsets, chord, "uniform footprint")


def fit_pattern(offsets: np.ndarray, deposit: np.ndarray, samples: int = SAMPLES) -> LateralPattern:
    """A pattern from measured ``deposit`` (any unit) at ``offsets`` (m, left of the track
    positive; repeated offsets, such as several passes over one string, are averaged),
    smoothed by a cubic smoothing spline (``scipy.interpolate.make_smoothing_spline``, its
    smoothing by generalised cross-validation), clipped at zero, and zero outside the band
    round its peak where it stays above :data:`TAIL_FRACTION` of the peak."""
    offsets = np.asarray(offsets, float).reshape(-1)
    deposit = np.asarray(deposit, float).reshape(-1)
    if len(offsets) != len(deposit):
        raise InputError(f"{len(offsets)} offsets for {len(deposit)} deposits")
    if not (np.all(np.isfinite(offsets)) and np.all(np.isfinite(deposit))):
        raise InputError("a pattern sample has a NaN or infinite offset or deposit; remove that row")
    if np.any(deposit < 0):
        row = int(np.flatnonzero(deposit < 0)[0])
        raise InputError(
            f"sample {row + 1} has a negative deposit ({deposit[row]:g}); deposits are amounts "
            "caught, zero or more (subtract the background before, not after)"
        )
    unique, mean = mean_by_offset(offsets, deposit)
    if len(unique) < 5:
        raise InputError(
            f"{len(unique)} distinct offset(s) cannot describe a pattern; measure at least 5 "
            "across the swath (a string or cards every 0.1-0.5 m)"
        )
    if not np.any(mean > 0):
        raise InputError("every deposit is zero: nothing was caught")
    from scipy.interpolate import make_smoothing_spline  # here: scipy is slow to import

    spline = make_smoothing_spline(unique, mean)
    grid = np.linspace(unique[0], unique[-1], samples)
    smooth = np.clip(spline(grid), 0.0, None)
    # the wetted band: outwards from the peak while the deposit stays above the background
    low = smooth < TAIL_FRACTION * smooth.max()
    peak = int(smooth.argmax())
    left = np.flatnonzero(low[:peak])
    right = np.flatnonzero(low[peak:])
    if len(left):
        smooth[: left[-1] + 1] = 0.0
    if len(right):
        smooth[peak + right[0] :] = 0.0
    return LateralPattern(grid, smooth, "measured")


def mean_by_offset(offsets: np.ndarray, deposit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct offsets (increasing) and the mean deposit at each (several passes over
    one string measure each offset more than once)."""
    unique, inverse = np.unique(offsets, return_inverse=True)
    return unique, np.bincount(inverse, weights=deposit) / np.bincount(inverse)


def overlap_deposit(pattern: LateralPattern, spacing: float, mode: str = MODES[0]) -> np.ndarray:
    """The deposit of many passes ``spacing`` m apart, sampled at evenly spaced offsets over
    one period (two passes: a back-and-forth pattern repeats every second pass) far from
    the outermost passes."""
    if mode not in MODES:
        raise InputError(f"unknown overlap mode {mode!r}; choose one of {', '.join(MODES)}")
    if not (math.isfinite(spacing) and spacing > 0):
        raise InputError("pass spacings must be positive numbers of metres")
    back = pattern.mirrored() if mode == "back-and-forth" else pattern
    reach = max(abs(pattern.offsets[0]), abs(pattern.offsets[-1]))
    period = 2.0 * spacing
    y = (np.arange(PERIOD_SAMPLES) + 0.5) * (period / PERIOD_SAMPLES)  # midpoints: no pass's edge
    total = np.zeros_like(y)
    for k in range(-math.ceil(reach / spacing) - 2, math.ceil((reach + period) / spacing) + 3):
        total += (back if k % 2 else pattern)(y - k * spacing)
    return total


def overlap_cv(pattern: LateralPattern, spacing: float | np.ndarray, mode: str = MODES[0]) -> np.ndarray:
    """CV of the deposit of many passes ``spacing`` m apart (one value per spacing),
    measured over one period far from the outermost passes."""
    result = []
    for s in np.atleast_1d(np.asarray(spacing, float)):
        total = overlap_deposit(pattern, float(s), mode)
        mean = total.mean()
        result.append(total.std() / mean if mean > 0 else math.inf)
    return np.array(result)


def under_half_share(pattern: LateralPattern, spacing: float, mode: str = MODES[0]) -> float:
    """Share of the ground under passes ``spacing`` m apart whose deposit is below half of
    the mean."""
    total = overlap_deposit(pattern, spacing, mode)
    return float(np.mean(total < 0.5 * total.mean()))


@dataclass(frozen=True)
class SwathReport:
    """The effective swath of a pattern: CV at each scanned ``spacings`` (m) per mode, the
    ``limit``, and the widest spacing (m) within it per mode (``None``: none is)."""

    spacings: np.ndarray
    cv: dict[str, np.ndarray]
    limit: float
    widest: dict[str, float | None]

    @property
    def effective_swath(self) -> float:
        """The widest spacing (m) within the limit whichever way the passes are flown."""
        widths = [w for w in self.widest.values() if w is not None]
        if len(widths) < len(self.widest):
            worst = min(float(c.min()) for c in self.cv.values())
            raise InputError(
                f"the pattern is too uneven for any spacing: its best CV is {worst:.1%} "
                f"(limit {self.limit:.0%}); check the pattern test or raise the limit"
            )
        return min(widths)


def effective_swath(pattern: LateralPattern, limit: float = ASABE_CV_LIMIT, steps: int = 151) -> SwathReport:
    """The ASABE S386.2 procedure: overlapped passes at spacings from half to twice the
    pattern's width (``steps`` of them), the widest with CV at most ``limit`` in each mode,
    refined between the scanned spacings by bisection."""
    if not math.isfinite(limit) or not 0 < limit < 1:
        raise InputError(f"the CV limit must be a fraction between 0 and 1, got {limit!r}")
    width = 2.0 * pattern.half_width
    spacings = np.linspace(SCAN[0] * width, SCAN[1] * width, steps)
    if pattern.is_symmetric:  # a mirrored pass deposits as the pass itself
        same = overlap_cv(pattern, spacings, MODES[0])
        cv = dict.fromkeys(MODES, same)
    else:
        cv = {mode: overlap_cv(pattern, spacings, mode) for mode in MODES}
    widest: dict[str, float | None] = {}
    for mode, values in cv.items():
        within = np.flatnonzero(values <= limit)
        if len(within) == 0:
            widest[mode] = None
            continue
        last = int(within[-1])
        if last == len(spacings) - 1:
            widest[mode] = float(spacings[last])
            continue
        lo, hi = float(spacings[last]), float(spacings[last + 1])
        for _ in range(30):
            middle = 0.5 * (lo + hi)
            lo, hi = (middle, hi) if overlap_cv(pattern, middle, mode)[0] <= limit else (lo, middle)
        widest[mode] = lo
    return SwathReport(spacings, cv, limit, widest)
