"""Leader controllers, registered by ``controller.method`` name.

``hold`` keeps the robots still; ``fixed_gain`` is the paper's Method 1.
"""

from herdphys.controllers import fixed_gain, hold
from herdphys.controllers.base import CONTROLLERS, Controller, build_controller, register

build = build_controller

__all__ = ["CONTROLLERS", "Controller", "build", "fixed_gain", "hold", "register"]
