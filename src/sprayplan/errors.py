"""Errors a user can fix.

Every error raised for bad input derives from :class:`SprayplanError`. Its message is one
line that names the problem and says what to do; the command line prints it and exits
with code 2, without a traceback.
"""

from __future__ import annotations


class SprayplanError(Exception):
    """Base class of errors caused by the input, not by a bug."""


class InputError(SprayplanError):
    """A file or argument cannot be read or has values out of range."""


class FieldError(SprayplanError):
    """The field polygon is unusable (degenerate, self-intersecting, non-convex, ...)."""


class FootprintTooLargeError(FieldError):
    """No footprint of the requested radius fits inside the field."""

    def __init__(self, radius: float, max_radius: float, what: str | None = None) -> None:
        self.radius = radius
        self.max_radius = max_radius
        digits = 3
        while digits < 9 and f"{radius:.{digits}f}" == f"{max_radius:.{digits}f}":
            digits += 1  # show where the two differ
        what = what or f"footprint radius {radius:.{digits}f} m"
        super().__init__(
            f"{what} does not fit inside the field: the largest radius that fits is "
            f"{max_radius:.{digits}f} m; fly lower, use a smaller sprinkler, or pass --allow-hover to "
            "accept a single hover point"
        )


class FitError(SprayplanError):
    """Drop data cannot determine the sprinkler paraboloid."""
