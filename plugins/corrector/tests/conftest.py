"""Behaviour tests here run against the default robot (missions/robots/sim.yaml)."""
import os

import pytest

from executive import load_robot_config

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


@pytest.fixture
def robot_config(istallion_registry):
    return load_robot_config(os.path.join(REPO, "missions", "robots", "sim.yaml"), istallion_registry)
