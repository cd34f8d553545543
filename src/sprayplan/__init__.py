"""sprayplan: coverage path planning for spraying drones.

>>> import sprayplan
>>> p = sprayplan.plan([(0, 0), (40, 0), (40, 25), (0, 25)], radius=5.0, method="paper")
>>> p.waypoints.shape[1], p.spray.dtype.name
(2, 'bool')
"""

from .api import plan
from .core.field import Field
from .core.plan import Plan
from .core.sprinkler import Footprint, Paraboloid, fit_paraboloid, synthetic_drops
from .errors import FieldError, FitError, FootprintTooLargeError, InputError, SprayplanError
from .geometry.geodesy import GeodeticPoint
from .planners import available as available_methods
from .vehicle.flight import Vehicle

__all__ = [
    "Field",
    "FieldError",
    "FitError",
    "Footprint",
    "FootprintTooLargeError",
    "GeodeticPoint",
    "InputError",
    "Paraboloid",
    "Plan",
    "SprayplanError",
    "Vehicle",
    "available_methods",
    "fit_paraboloid",
    "plan",
    "synthetic_drops",
]
__version__ = "0.1.0"
