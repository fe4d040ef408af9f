"""Overriding a module's settings from Python refuses what the module does not have."""
import os

import pytest

from executive import PortError, default_registry, load_robot_config

ROBOT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "missions", "robots", "sim.yaml")


def test_with_settings_replaces_a_known_setting():
    config = load_robot_config(ROBOT, default_registry())
    tuned = config.with_settings("odometry_corrector", enabled=False)
    assert tuned.modules["odometry_corrector"].settings["enabled"] is False
    assert config.modules["odometry_corrector"].settings["enabled"] is True   # the original is untouched


def test_with_settings_refuses_an_unknown_setting_with_did_you_mean():
    config = load_robot_config(ROBOT, default_registry())
    with pytest.raises(PortError, match=r"odometry_corrector 'two_sensor': unknown setting 'enabeld' "
                                        r"\(did you mean 'enabled'\?\)"):
        config.with_settings("odometry_corrector", enabeld=False)


def test_with_settings_checks_the_value():
    config = load_robot_config(ROBOT, default_registry())
    with pytest.raises(PortError, match="'enabled' must be true or false"):
        config.with_settings("odometry_corrector", enabled="yes")
