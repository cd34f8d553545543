"""Interchangeable coverage planners, chosen by name (see :func:`available`)."""

from . import choset, paper, spray, torres  # noqa: F401  (importing registers them)
from .base import (
    PlanRequest,
    Route,
    available,
    check_options,
    get_planner,
    needs_convex,
    register,
    takes_spacing,
)

__all__ = [
    "PlanRequest",
    "Route",
    "available",
    "check_options",
    "get_planner",
    "needs_convex",
    "register",
    "takes_spacing",
]
