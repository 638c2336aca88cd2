"""Leader controllers and collision-aware layers, registered by name.

``hold`` keeps the robots still; ``fixed_gain`` is the paper's Method 1, ``adaptive_gain`` its
Method 2 and ``potential_field`` its Method 3. The interface is in
:mod:`herdphys.controllers.base`.
"""

from herdphys.controllers import adaptive_gain, fixed_gain, hold, potential_field
from herdphys.controllers.base import (
    CONTROLLERS,
    LAYERS,
    Context,
    Controller,
    Layer,
    RegistrationError,
    build_controller,
    register,
    register_layer,
)

build = build_controller

# The shipped layers register themselves as any plugin would; imported last, they see the
# interface complete.
from herdphys.controllers import layers  # noqa: E402

__all__ = ["CONTROLLERS", "LAYERS", "Context", "Controller", "Layer", "RegistrationError",
           "adaptive_gain", "build", "fixed_gain", "hold", "layers", "potential_field",
           "register", "register_layer"]
