"""Pure physics core (numpy/numba; no ROS): chain, friction, drive, integrator, model."""

from .config import PARAMETERS, SPECS, ParamSpec, RigConfig
from .errors import ConfigError, StateError
from .integrator import COLUMN, OUTPUT_FIELDS
from .model import Commands, Outputs, RigModel

__all__ = ["COLUMN", "OUTPUT_FIELDS", "PARAMETERS", "SPECS", "Commands", "ConfigError", "Outputs",
           "ParamSpec", "RigConfig", "RigModel", "StateError"]
