"""Leader controllers, registered by ``controller.method`` name.

``hold`` keeps the robots still; ``fixed_gain`` is the paper's Method 1, ``adaptive_gain`` its
Method 2 and ``potential_field`` its Method 3.
"""

from herdphys.controllers import adaptive_gain, fixed_gain, hold, potential_field
from herdphys.controllers.base import CONTROLLERS, Controller, build_controller, register

build = build_controller

__all__ = ["CONTROLLERS", "Controller", "adaptive_gain", "build", "fixed_gain", "hold",
           "potential_field", "register"]
