"""Sprinkler model: the spray envelope as an inverted paraboloid.

Under a vehicle hovering at altitude ``h`` (metres above flat ground) the spray fills the
volume under ``z = -A x^2 - B y^2 + h``, with ``x`` and ``y`` the sprinkler's own horizontal
axes in metres (``x`` forward, ``y`` left) and ``A``, ``B`` in 1/m. On the ground (``z = 0``)
the wetted area is the ellipse ``A x^2 + B y^2 <= h``; planners that ignore heading use the
largest circle inside it, of radius ``sqrt(h / max(A, B))``.

Real drops scatter, so observed drops are modelled as ``z = -A x^2 - B y^2 + h + e`` with
``e ~ N(0, sigma)`` and ``A``, ``B`` (optionally ``h``) are fitted by Levenberg-Marquardt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import FitError, InputError


def _positive_finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a positive finite number, got {value!r}")
    return value


@dataclass(frozen=True)
class Footprint:
    """Wetted ellipse on flat ground, semi-axes in metres along the sprinkler's x and y."""

    semi_axis_x: float
    semi_axis_y: float

    @property
    def inscribed_radius(self) -> float:
        """Radius (m) of the largest circle inside the ellipse."""
        return min(self.semi_axis_x, self.semi_axis_y)

    @property
    def area(self) -> float:
        """Area of the ellipse in square metres."""
        return math.pi * self.semi_axis_x * self.semi_axis_y


@dataclass(frozen=True)
class Paraboloid:
    """Spray envelope ``z = -a x^2 - b y^2 + h``; ``a`` and ``b`` in 1/m, both > 0."""

    a: float
    b: float

    def __post_init__(self) -> None:
        _positive_finite("paraboloid coefficient A", self.a)
        _positive_finite("paraboloid coefficient B", self.b)

    def height(self, x: np.ndarray, y: np.ndarray, altitude: float) -> np.ndarray:
        """Envelope height (m) above ground at horizontal offsets ``x``, ``y`` (m)."""
        return altitude - self.a * np.square(x) - self.b * np.square(y)

    def footprint(self, altitude: float) -> Footprint:
        """Ground ellipse when flying at ``altitude`` metres."""
        altitude = _positive_finite("altitude", altitude)
        return Footprint(math.sqrt(altitude / self.a), math.sqrt(altitude / self.b))

    def radius(self, altitude: float) -> float:
        """Inscribed footprint radius (m) at ``altitude`` (m): ``sqrt(h / max(A, B))``."""
        return self.footprint(altitude).inscribed_radius

    def altitude_for_radius(self, radius: float) -> float:
        """Altitude (m) whose inscribed footprint radius is ``radius`` (m)."""
        radius = _positive_finite("radius", radius)
        return radius * radius * max(self.a, self.b)


def synthetic_drops(
    paraboloid: Paraboloid,
    altitude: float,
    n: int,
    sigma: float,
    seed: int | None = None,
) -> np.ndarray:
    """``n`` drops ``(x, y, z)`` in metres on the envelope with Gaussian noise ``sigma`` (m).

    Horizontal positions are uniform over the ground ellipse, so the heights span
    ``[0, altitude]``; the same seed gives the same drops.
    """
    if n < 1:
        raise InputError(f"number of drops must be at least 1, got {n}")
    if not math.isfinite(sigma) or sigma < 0:
        raise InputError(f"noise sigma must be a finite number >= 0, got {sigma!r}")
    footprint = paraboloid.footprint(altitude)
    rng = np.random.default_rng(seed)
    radial = np.sqrt(rng.uniform(0.0, 1.0, n))
    angle = rng.uniform(0.0, 2.0 * math.pi, n)
    x = footprint.semi_axis_x * radial * np.cos(angle)
    y = footprint.semi_axis_y * radial * np.sin(angle)
    z = paraboloid.height(x, y, altitude) + rng.normal(0.0, sigma, n)
    return np.column_stack([x, y, z])


@dataclass(frozen=True)
class FitResult:
    """Fitted paraboloid with one-sigma standard errors (same units as the estimates)."""

    a: float
    b: float
    altitude: float
    a_stderr: float
    b_stderr: float
    altitude_stderr: float | None  # None when the altitude was given, not fitted
    rms: float  # residual root mean square (m)
    n_points: int

    @property
    def paraboloid(self) -> Paraboloid:
        return Paraboloid(self.a, self.b)

    @property
    def radius(self) -> float:
        """Inscribed footprint radius (m) at the fit's altitude."""
        return self.paraboloid.radius(self.altitude)


def fit_paraboloid(drops: np.ndarray, altitude: float | None = None) -> FitResult:
    """Fit ``A``, ``B`` (and ``h`` unless ``altitude`` is given) to drops ``(x, y, z)`` in metres.

    Uses Levenberg-Marquardt (``scipy.optimize.least_squares(method="lm")``) on the vertical
    residuals. Raises :class:`FitError` when the data cannot determine the parameters:
    too few points, all points on one line, parameters not separable, or a fitted envelope
    that does not open downwards (``A <= 0`` or ``B <= 0``).
    """
    drops = np.asarray(drops, dtype=float)
    if drops.ndim != 2 or drops.shape[1] != 3:
        raise FitError(f"drop data must have three columns x, y, z; got shape {drops.shape}")
    if not np.all(np.isfinite(drops)):
        raise FitError("drop data contains NaN or infinite values; remove those rows")
    fit_altitude = altitude is None
    if not fit_altitude:
        altitude = _positive_finite("altitude", altitude)
    n_params = 3 if fit_altitude else 2
    n = len(drops)
    if n < n_params:
        raise FitError(
            f"{n} drop(s) cannot determine {n_params} parameters; measure at least {n_params} "
            "drops (hundreds give useful error bars)"
        )
    x, y, z = drops.T
    centred = np.column_stack([x - x.mean(), y - y.mean()])
    spread = np.linalg.svd(centred, compute_uv=False)
    if spread[0] == 0.0 or spread[-1] <= 1e-9 * spread[0]:
        raise FitError(
            "all drops lie on one line, which cannot determine both A and B; "
            "measure drops spread over the whole footprint"
        )
    columns = [np.square(x), np.square(y)] + ([-np.ones(n)] if fit_altitude else [])
    jacobian = np.column_stack(columns)
    if np.linalg.matrix_rank(jacobian) < n_params:
        raise FitError(
            "the drops cannot separate A, B"
            + (" and h" if fit_altitude else "")
            + "; measure drops at varied distances along both sprinkler axes"
        )

    def residuals(p: np.ndarray) -> np.ndarray:
        h = p[2] if fit_altitude else altitude
        return z - (h - p[0] * columns[0] - p[1] * columns[1])

    h0 = float(z.max()) if fit_altitude else altitude
    scale = float(np.mean(columns[0] + columns[1])) or 1.0
    p0 = np.array([h0 / scale, h0 / scale] + ([h0] if fit_altitude else []))
    from scipy.optimize import least_squares  # here: scipy is most of sprayplan's import time

    solution = least_squares(residuals, p0, jac=lambda _p: jacobian, method="lm")
    if not solution.success:
        raise FitError(f"Levenberg-Marquardt did not converge: {solution.message}")
    p = solution.x
    if p[0] <= 0 or p[1] <= 0:
        raise FitError(
            f"fitted envelope does not open downwards (A = {p[0]:.4g}, B = {p[1]:.4g}); "
            "check that z is the drop height above ground and x, y are centred on the nozzle"
        )
    ssr = float(np.sum(solution.fun**2))
    dof = n - n_params
    variance = ssr / dof if dof > 0 else 0.0
    covariance = np.linalg.inv(jacobian.T @ jacobian) * variance
    stderr = np.sqrt(np.diag(covariance))
    fitted_h = float(p[2]) if fit_altitude else float(altitude)
    if fitted_h <= 0:
        raise FitError(f"fitted altitude {fitted_h:.4g} m is not above ground; check the z column")
    return FitResult(
        a=float(p[0]),
        b=float(p[1]),
        altitude=fitted_h,
        a_stderr=float(stderr[0]),
        b_stderr=float(stderr[1]),
        altitude_stderr=float(stderr[2]) if fit_altitude else None,
        rms=math.sqrt(ssr / n),
        n_points=n,
    )
