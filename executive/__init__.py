"""iStallion executive: the engine. Plugins use only what this module exports."""
from py_trees.common import Status

from .behaviour import Behaviour
from .clock import Clock, SimClock, WallClock
from .config import RobotConfig, load_robot_config
from .entries import (FIELD_SIZE_KEY, MAX_FIELD_TILES, NO_GO_KEY, BlackboardEntry, Zone, ZoneCircle, ZonePolygon,
                      parse_field_size, parse_zones)
from .errors import DriverError, IStallionError, SourceError, SourceErrors, sorted_errors
from .frame import MOTORS, SensorFrame
from .geometry import (TILE_CM, Pose, advance, bearing_deg, centre_across_line, colour_sensor_position,
                       corner_transform, tiles_to_cm, turn_about, turn_all_about, wrap180, wrap360)
from .includes import resolve_include, unknown_top_keys
from .instructions import Instructions, load_instructions
from .mission import Mission, load_mission
from .modules import Module
from .ports import REQUIRED, Output, Parameter, Port, PortError, Setting, check_mapping, did_you_mean, validate_values
from .registry import ConfigKind, Registry, RegistryError, default_registry
from .robot import Geometry, Robot
from .roles import (ROLE_CLASSES, ROLES, BallLauncher, ColourFilter, Detour, Driver, Leg, LightLocalizer,
                    LineCrossing, Link, LocalizationError, Magazine, Maneuver, Motion, Navigator, Salvo,
                    ObstacleAvoider, OdometryCorrector, Odometer, Pathfinder, Pilot, Routine,
                    RunsOnSimulatedWorld, ShotRun, SimulatedDriver, Situation, Trip, UltrasonicFilter,
                    UltrasonicLocalizer)
from .yamlsrc import Where, file_identity, load_file, plain, where_item, where_key, where_of, where_value

__all__ = [
    "Status", "Behaviour", "BlackboardEntry", "FIELD_SIZE_KEY", "MAX_FIELD_TILES", "NO_GO_KEY", "Zone", "ZoneCircle",
    "ZonePolygon", "parse_field_size", "parse_zones", "Clock", "SimClock", "WallClock", "RobotConfig",
    "load_robot_config", "DriverError", "IStallionError", "SourceError", "SourceErrors", "sorted_errors", "MOTORS",
    "SensorFrame", "TILE_CM",
    "Pose", "advance", "bearing_deg", "centre_across_line", "colour_sensor_position", "corner_transform",
    "tiles_to_cm", "turn_about", "turn_all_about", "wrap180", "wrap360",
    "resolve_include", "unknown_top_keys", "Instructions", "load_instructions", "Mission", "load_mission", "Module",
    "REQUIRED", "Output", "Parameter", "Port", "PortError", "Setting", "check_mapping", "did_you_mean",
    "validate_values", "ConfigKind", "Registry", "RegistryError", "default_registry", "Geometry", "Robot",
    # the roles (executive.roles)
    "ROLE_CLASSES", "ROLES", "BallLauncher", "ColourFilter", "Detour", "Driver", "Leg", "LightLocalizer",
    "LineCrossing", "Link", "LocalizationError", "Magazine", "Maneuver", "Motion", "Navigator", "Salvo",
    "ObstacleAvoider", "OdometryCorrector", "Odometer", "Pathfinder", "Pilot", "Routine",
    "RunsOnSimulatedWorld", "ShotRun", "SimulatedDriver", "Situation", "Trip", "UltrasonicFilter",
    "UltrasonicLocalizer",
    "Where", "file_identity", "load_file", "where_item", "where_key", "where_value", "where_of", "plain",
]
__version__ = "0.1.0"
