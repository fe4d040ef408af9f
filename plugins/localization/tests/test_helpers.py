import os

import pytest

from executive import TILE_CM, Pose, default_registry, load_mission, load_robot_config
from plugins.localization.behaviours import corner_start_guess, nearest_crossing, to_field
from plugins.localization.ultrasonic_math import local_heading_to_field

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


@pytest.mark.parametrize("corner, local, field", [(0, 45.0, 45.0), (1, 45.0, 315.0), (2, 270.0, 90.0),
                                                   (3, 180.0, 270.0)])
def test_corner_local_headings(corner, local, field):
    # corner 3 (upper left): its local south wall is the field west wall (local 180 = field 270)
    assert local_heading_to_field(local, corner) == pytest.approx(field)


def test_corner_1_local_west_faces_the_field_south_wall():
    assert local_heading_to_field(270.0, 1) == pytest.approx(180.0)


def test_first_crossing_of_each_corner():
    expect = {0: (1, 1), 1: (11, 1), 2: (11, 11), 3: (1, 11)}
    for corner, (kx, ky) in expect.items():
        p = to_field(Pose(TILE_CM, TILE_CM, 0.0), corner, (12, 12))
        assert (p.x_cm, p.y_cm) == pytest.approx((kx * TILE_CM, ky * TILE_CM))
        g = corner_start_guess(corner, (12, 12))
        assert abs(g.x_cm - p.x_cm) == pytest.approx(TILE_CM / 2) and g.theta_deg == 0.0


def test_nearest_crossing_stays_off_the_walls():
    assert nearest_crossing(40.0, 80.0, (12, 12)) == pytest.approx((TILE_CM, 3 * TILE_CM))
    assert nearest_crossing(3.0, 360.0, (12, 12)) == pytest.approx((TILE_CM, 11 * TILE_CM))


def test_the_missions_and_the_default_robot_load():
    registry = default_registry()
    config = load_robot_config(os.path.join(REPO, "missions", "robots", "sim.yaml"), registry)
    for name in ("localize.yaml", "umbmark.yaml"):
        mission = load_mission(os.path.join(REPO, "missions", name), registry)
        assert mission.requires <= set(config.modules)
    loc = load_mission(os.path.join(REPO, "missions", "localize.yaml"), registry)
    assert loc.blackboard["start_corner"] == 0 and loc.blackboard["field_size"] == [12, 12]


def test_the_localizers_register_under_their_roles_with_their_timeouts():
    from executive import LightLocalizer, Registry, UltrasonicLocalizer
    from plugins.localization import register

    registry = Registry()
    register(registry)   # the registry refuses a module that breaks its role's contract
    us = registry.module_class("ultrasonic_localizer", "wall_edges")
    light = registry.module_class("light_localizer", "crossing")
    assert issubclass(us, UltrasonicLocalizer) and issubclass(light, LightLocalizer)
    assert us(timeout_s=12.0).timeout_s == 12.0 and light().timeout_s == 60.0


def test_a_field_size_given_to_localize_is_bounded_like_the_blackboard_one(tmp_path):
    from executive import SourceErrors

    m = tmp_path / "m.yaml"
    m.write_text("root:\n  localize: {field_size: [65, 12]}\n")
    with pytest.raises(SourceErrors) as err:
        load_mission(str(m), default_registry())
    assert "field_size" in str(err.value) and "1..64" in str(err.value), str(err.value)
