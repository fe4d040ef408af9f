"""The brick-side device layer, for the executive's side of the ev3 plugin.

The code lives in brick_agent.py so the agent stays one file to copy to a
stock ev3dev brick (Python 3.5, standard library + ev3dev2); the local
connection and the agent run exactly this code. See `Ev3Devices` there.
"""
from .brick_agent import (DEFAULT_PORTS, MOTOR_ROLES, ROLES, SENSOR_MODES, SENSOR_ROLES,  # noqa: F401
                          STOP_ACTIONS, DeviceError, Ev3Devices, stop_every_motor)
