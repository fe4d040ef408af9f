"""iStallion executive: the engine. Plugins use only what this module exports."""
from py_trees.common import Status

from .behaviour import Behaviour
from .clock import Clock, SimClock, WallClock
from .config import RobotConfig, load_robot_config
from .driver import MOTORS, Driver
from .errors import DriverError, IStallionError, SourceError, SourceErrors
from .instructions import Instructions, load_instructions
from .geometry import TILE_CM, Pose, advance, bearing_deg, corner_transform, tiles_to_cm, wrap180, wrap360
from .mission import Mission, load_mission
from .modules import ROLES, Link, Module
from .ports import REQUIRED, Port, PortError, check_mapping, did_you_mean, validate_values
from .registry import ConfigKind, Registry, default_registry
from .robot import Geometry, Robot, SensorFrame
from .yamlsrc import Where, load_file, plain, where_item, where_key, where_of, where_value

__all__ = [
    "Status", "Behaviour", "Clock", "SimClock", "WallClock", "RobotConfig", "load_robot_config",
    "MOTORS", "Driver", "DriverError", "IStallionError", "SourceError", "SourceErrors", "TILE_CM",
    "Pose", "advance", "bearing_deg", "corner_transform", "tiles_to_cm", "wrap180", "wrap360",
    "Mission", "load_mission", "ROLES", "Link", "Module", "REQUIRED", "Port", "PortError", "check_mapping",
    "ConfigKind", "Registry", "default_registry", "Geometry", "Robot", "SensorFrame", "Where",
    "load_file", "where_item", "where_key", "where_value", "where_of", "plain", "did_you_mean",
    "validate_values", "Instructions", "load_instructions",
]
__version__ = "0.1.0"
